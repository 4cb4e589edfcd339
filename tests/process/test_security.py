#!/usr/bin/env python3
"""DDS Security (security.enabled), one vendor at a time (mixed secure sessions are broken
upstream, cyclonedds#1547). Usage: test_security.py fleet|isolation|config --vendor V --out DIR

fleet      deploy/fleet with security.enabled on grid:3x3, 6 vehicles (time scale 2): every agent arrives, no
           collision, each process got its own identity in its own vendor file, none is left.
isolation  coopnav-wire-peer processes on one domain with a fresh PKI (deploy/security/make-pki):
             A  infrastructure-0 identity, publishes orders               (allowed)
             B  vehicle-0 identity, tries to publish orders and states    (orders not allowed)
             C  no credentials, publishes slot tables
             R1 observer identity, reads orders, states, slot tables
             R2 no credentials, reads orders, states, slot tables
           B's order writer is refused by the middleware at creation (both vendors); R1 hears
           A's orders and B's states and nothing from C; R2 hears C (so it is up and on the
           domain) and nothing from A or B; C is not heard by R1.
config     deploy/fleet refuses, with one line and exit code 2, nothing started: mixed vendor,
           a missing security file, a permissions document not signed by the CA.
"""
import argparse
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

from proc_util import BIN, REPO, Failures, alive, fleet_pids, run, run_fleet, stop, test_domain

sys.path.insert(0, str(REPO / "deploy" / "lib"))
import securitylib  # noqa: E402

parser = argparse.ArgumentParser()
parser.add_argument("case", choices=["fleet", "isolation", "config"])
parser.add_argument("--vendor", required=True, choices=["fastdds", "cyclonedds"])
parser.add_argument("--out", required=True)
parser.add_argument("--domain", type=int, help="DDS domain (default: one claimed by test_domain())")
args = parser.parse_args()
out = Path(args.out).resolve()
shutil.rmtree(out, ignore_errors=True)
out.mkdir(parents=True)
domain = args.domain if args.domain is not None else test_domain()
V = args.vendor
PEER = BIN / "coopnav-wire-peer"


def case_fleet(f):
    t0 = time.time()
    p = run_fleet(out, ["--set", "map=grid:3x3", "--set", "fleet.vehicles=6", "--set", f"dds.vendor={V}",
                        "--set", f"dds.domain_id={domain}", "--set", "security.enabled=true",
                        "--set", "fleet.time_scale=2", "--set", "fleet.timeout_s=200"], timeout=230)
    took = time.time() - t0
    print(p.stdout)
    print(p.stderr[-3000:])
    f.check(p.returncode == 0, f"secure deploy/fleet exit code 0 (got {p.returncode}) in {took:.0f} s")
    summary = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}
    f.check(summary.get("vendors_used") == [V], f"every process on {V} ({summary.get('vendors_used')})")
    f.check(summary.get("agents", 0) > 0 and summary.get("arrived") == summary.get("agents"),
            f"every agent arrived ({summary.get('arrived')}/{summary.get('agents')})")
    f.check(summary.get("collisions") == 0, f"no collision ({summary.get('collisions')})")
    f.check(summary.get("orders", 0) > 0 and summary.get("acks", 0) > 0,
            f"orders {summary.get('orders')} answered by ACKs {summary.get('acks')} (through access control)")
    names = ["observer", "infrastructure-0"] + [f"vehicle-{i}" for i in range(6)]
    ext = "fastdds.xml" if V == "fastdds" else "cyclonedds.xml"
    marker = "dds.sec.auth.plugin" if V == "fastdds" else "<Security>"
    for name in names:
        vf = out / "dds" / f"{name}.{ext}"
        text = vf.read_text() if vf.exists() else ""
        f.check(marker in text and f"/{name}.pem" in text and f"/{name}.permissions.p7s" in text,
                f"{name} has its own identity and permissions in {vf.name}")
    f.check((out / "security" / "ca.pem").exists() and (out / "security" / "governance.p7s").exists(),
            "the run's PKI is in OUT/security")
    left = [pid for pid in fleet_pids(out) if alive(pid)]
    f.check(not left, f"no process left behind ({left})")


def vendor_file(ident, pki):
    """The wire peer's vendor configuration: the shipped file, with identity `ident` (None =
    no credentials at all)."""
    if V == "fastdds":
        text = (REPO / "deploy" / "dds" / "fastdds.xml").read_text()
        path = out / f"{ident or 'nobody'}.fastdds.xml"
        path.write_text(securitylib.fastdds_profile(text, securitylib.check_files(pki, ident)) if ident else text)
        return ["--set", f"dds.fastdds_profiles={path}"]
    text = (REPO / "deploy" / "dds" / "cyclonedds.xml").read_text()
    path = out / f"{ident or 'nobody'}.cyclonedds.xml"
    path.write_text(securitylib.cyclonedds_config(text, securitylib.check_files(pki, ident)) if ident else text)
    return ["--set", f"dds.cyclonedds_uri=file://{path}"]


def peer(name, mode, ident, pki, topics, extra=()):
    argv = [str(PEER), mode, "--set", f"dds.vendor={V}", "--set", f"dds.domain_id={domain}",
            "--topics", ",".join(topics), "--keys", "3"] + vendor_file(ident, pki) + list(extra)
    log = open(out / f"{name}.log", "w")
    return subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                            start_new_session=True), out / f"{name}.log"


def samples(text, topic):
    for line in text.splitlines():
        if line.startswith(f"samples {topic} "):
            return int(line.split()[2])
    return None


def case_isolation(f):
    pki = out / "pki"
    p = run([str(REPO / "deploy" / "security" / "make-pki"), str(pki), "--vehicles", "1", "--owners", "1"],
            timeout=120)
    f.check(p.returncode == 0, f"make-pki: {p.stdout.strip()} {p.stderr.strip()}")
    listen_s = 20
    procs = {}
    try:
        procs["R1"] = peer("R1-observer", "receive", "observer", pki, ["order", "vehicle_state", "slots"],
                           ["--timeout", str(listen_s)])
        procs["R2"] = peer("R2-nobody", "receive", None, pki, ["order", "vehicle_state", "slots"],
                           ["--timeout", str(listen_s)])
        procs["A"] = peer("A-infrastructure", "send", "infrastructure-0", pki, ["order"])
        procs["B"] = peer("B-vehicle", "send", "vehicle-0", pki, ["order", "vehicle_state"])
        procs["C"] = peer("C-nobody", "send", None, pki, ["slots"])
        t0 = time.time()
        for r in ("R1", "R2"):
            try:
                procs[r][0].wait(timeout=listen_s + 60)
            except subprocess.TimeoutExpired:
                pass
        print(f"receivers done in {time.time() - t0:.0f} s")
    finally:
        for proc, _ in procs.values():
            stop(proc)
    text = {k: log.read_text(errors="replace") for k, (_, log) in procs.items()}
    for k, t in text.items():
        print(f"--- {k} ---\n" + "\n".join(l for l in t.splitlines()
                                            if "refused" in l or "created" in l or l.startswith(("samples", "types", "vendor=", "received"))))
    f.check(all(f"vendor={V}" in t for t in text.values()), f"every peer on {V}")
    # The refusal, as each vendor reports it (fastdds_participant / cyclonedds_participant).
    refusal = {"fastdds": "writer refused order: fastdds: cannot create writer on coopnav_coordination_order",
               "cyclonedds": "writer refused order: cyclonedds: cannot create writer on coopnav_coordination_order: Not Allowed By Security"}[V]
    f.check(refusal in text["B"], f"vehicle identity's order writer refused at creation ('{refusal}')")
    if V == "fastdds":
        f.check("coopnav_coordination_order topic not found in allow rule" in text["B"],
                "Fast DDS logs the reason: 'coopnav_coordination_order topic not found in allow rule'")
    f.check("writer created vehicle_state" in text["B"], "vehicle identity's state writer created")
    f.check("writer created order" in text["A"], "infrastructure identity's order writer created")
    f.check("writer created slots" in text["C"], "the uncredentialed peer's writer exists (it is merely not heard)")
    f.check((samples(text["R1"], "order") or 0) > 0 and "received CoordinationOrder ok" in text["R1"],
            f"observer hears the infrastructure's orders ({samples(text['R1'], 'order')} samples)")
    f.check((samples(text["R1"], "vehicle_state") or 0) > 0 and "received VehicleState ok" in text["R1"],
            f"observer hears the vehicle's states ({samples(text['R1'], 'vehicle_state')} samples)")
    f.check(samples(text["R1"], "slots") == 0,
            f"observer hears nothing from the uncredentialed peer ({samples(text['R1'], 'slots')} slot samples in {listen_s} s)")
    f.check((samples(text["R2"], "slots") or 0) > 0,
            f"the uncredentialed reader is on the domain: it hears the uncredentialed writer ({samples(text['R2'], 'slots')})")
    f.check(samples(text["R2"], "order") == 0 and samples(text["R2"], "vehicle_state") == 0,
            f"the uncredentialed reader hears nothing of the secure peers (orders {samples(text['R2'], 'order')}, "
            f"states {samples(text['R2'], 'vehicle_state')} in {listen_s} s)")


def case_config(f):
    def refused(sets, must, what):
        o = out / what.replace(" ", "-")
        p = run_fleet(o, ["--set", "map=grid:3x3", "--set", "fleet.vehicles=2", "--set", f"dds.domain_id={domain}",
                          "--set", "security.enabled=true"] + [a for s in sets for a in ("--set", s)], timeout=120)
        lines = [l for l in p.stderr.strip().splitlines() if l.strip()]
        f.check(p.returncode == 2 and len(lines) == 1 and must in lines[0],
                f"{what}: exit {p.returncode}, one line naming '{must}': {lines[-1] if lines else ''}")
        f.check(not [pid for pid in fleet_pids(o)], f"{what}: nothing started")

    refused(["dds.vendor=mixed"], "cyclonedds#1547", "mixed vendor")
    pki = out / "pki"
    run([str(REPO / "deploy" / "security" / "make-pki"), str(pki), "--vehicles", "2", "--owners", "1"], timeout=120)
    missing = out / "pki-missing"
    shutil.copytree(pki, missing)
    (missing / "vehicle-1.key").unlink()
    refused([f"dds.vendor={V}", f"security.dir={missing}"], "vehicle-1.key", "missing key")
    forged = out / "pki-forged"
    shutil.copytree(pki, forged)
    other = out / "pki-other"
    run([str(REPO / "deploy" / "security" / "make-pki"), str(other), "--vehicles", "1", "--owners", "0"], timeout=120)
    shutil.copy(other / "vehicle-0.permissions.p7s", forged / "vehicle-0.permissions.p7s")
    refused([f"dds.vendor={V}", f"security.dir={forged}"], "vehicle-0.permissions.p7s", "permissions of another CA")
    refused([f"dds.vendor={V}", f"security.dir={out / 'nowhere'}"], "is not a folder", "no such folder")


f = Failures()
{"fleet": case_fleet, "isolation": case_isolation, "config": case_config}[args.case](f)
f.finish()
