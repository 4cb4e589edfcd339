#!/usr/bin/env python3
"""Every executable: --help, bad input (one-line error naming the key or file, exit code 2,
nothing left running), clean stop on SIGINT/SIGTERM, and docs/CONFIG.md in step with the
schema. Usage: test_executables.py bad_input|help|signals|config_doc"""
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from proc_util import BIN, EXECUTABLES, REPO, Failures, alive, run, stop, test_domain

PROCESSES = ["coopnav-vehicle", "coopnav-infrastructure", "coopnav-observer"]


def case_help(f):
    for exe in EXECUTABLES:
        p = run([str(BIN / exe), "--help"], timeout=10)
        f.check(p.returncode == 0 and "Usage" in p.stdout and len(p.stdout.splitlines()) > 3,
                f"{exe} --help prints usage (exit {p.returncode})")
    p = run([str(REPO / "deploy" / "fleet"), "--help"], timeout=10)
    f.check(p.returncode == 0 and "usage: deploy/fleet" in p.stdout, "deploy/fleet --help")
    p = run([str(REPO / "deploy" / "fleet"), "run", "--help"], timeout=10)
    f.check(p.returncode == 0 and "--set" in p.stdout and "--out" in p.stdout, "deploy/fleet run --help")
    p = run([str(REPO / "deploy" / "fleet"), "view", "--help"], timeout=10)
    f.check(p.returncode == 0 and "--port" in p.stdout and "DIR" in p.stdout, "deploy/fleet view --help")


def case_bad_input(f):
    tmp = Path(tempfile.mkdtemp(prefix="coopnav-bad-"))
    broken = tmp / "broken.yaml"
    broken.write_text("fleet: {vehicles: [1, 2\n")
    wrong_shape = tmp / "wrong.yaml"
    wrong_shape.write_text("fleet:\n  vehicles: many\n")
    not_osm = tmp / "not-a-map.osm"
    not_osm.write_text("hello, I am not XML\n")
    # (arguments, environment, text the one error line must contain, executables)
    every = EXECUTABLES[:4]
    table = [
        (["--set", "nope.key=1"], {}, "nope.key", every),
        (["--set", "fleet.vehicles=abc"], {}, "fleet.vehicles", every),
        (["--set", "fleet.vehicles=0"], {}, "fleet.vehicles", every),
        (["--set", "faults.drop=1.5"], {}, "faults.drop", every),
        (["--set", "faults.delay_ms=[1]"], {}, "faults.delay_ms", every),
        (["--set", "dds.vendor=opensplice"], {}, "dds.vendor", every),
        (["--set", "novalue"], {}, "novalue", every),
        (["--config", "/nonexistent/coopnav.yaml"], {}, "/nonexistent/coopnav.yaml", every),
        (["--config", str(broken)], {}, str(broken), every),
        (["--config", str(wrong_shape)], {}, "fleet.vehicles", every),
        ([], {"COOPNAV_DDS_VENDOR": "bogus"}, "COOPNAV_DDS_VENDOR", PROCESSES),
        (["--set", "map=/nonexistent/city.osm"], {}, "/nonexistent/city.osm", PROCESSES),
        (["--set", f"map={not_osm}"], {}, str(not_osm), PROCESSES),
        (["--set", "map=grid:0x3"], {}, "grid:0x3", PROCESSES),
        (["--set", "fleet.trips=0-1-2"], {}, "fleet.trips", every),
        (["--set", "fleet.trips=[0-1-x]"], {}, "fleet.trips[0]", PROCESSES),
        (["--set", "fleet.trips=[0-1-2, 0-5-10]"], {}, "fleet.trips[1]", PROCESSES),
        (["--set", "obstacles.count=1000"], {}, "obstacles.count", PROCESSES),
        (["--set", "obstacles.closures=1"], {}, "obstacles.closures", PROCESSES),  # 30 m sensor: too short
        (["--set", "vehicle.id=20"], {}, "vehicle.id", ["coopnav-vehicle"]),
        (["--set", "infrastructure.id=1"], {}, "infrastructure.id", ["coopnav-infrastructure"]),
        (["--no-such-option"], {}, "--no-such-option", PROCESSES),
        (["--set", "locality.hearing_m=40"], {}, "locality.hearing_m", PROCESSES),
        (["--set", "locality.tile_m=-5"], {}, "locality.tile_m", every),
        (["--set", "dds.vendor=cyclonedds"], {}, "dds.vendor must be fastdds", ["coopnav-discovery-server"]),
        (["--set", "dds.vendor=fastdds"], {}, "dds.fastdds_profiles must name a server profile",
         ["coopnav-discovery-server"]),
    ]
    for args, env, needle, exes in table:
        for exe in exes:
            argv = [str(BIN / exe)] + args + ["--set", f"dds.domain_id={test_domain()}"]
            try:
                p = run(argv, timeout=20, env=env)
            except subprocess.TimeoutExpired:
                f.check(False, f"{exe} {' '.join(args)}: still running after 20 s (it should refuse to start)")
                continue
            lines = [l for l in p.stderr.splitlines() if l.strip()]
            f.check(p.returncode == 2 and len(lines) == 1 and needle in lines[0],
                    f"{exe} {' '.join(args)} {env or ''} -> exit {p.returncode}, {lines}")
    # deploy/fleet: the same errors, and nothing left behind.
    for args, needle in [(["--set", "fleet.vehicles=-1"], "fleet.vehicles"),
                         (["--set", "map=/nonexistent/city.osm"], "/nonexistent/city.osm"),
                         (["--set", "fleet.trips=[0-5-10]"], "fleet.trips[0]"),
                         (["--vehicle-set", "1:fleet.seed=7"], "fleet.seed must be the same"),
                         (["--vehicle-set", "1:locality.tile_m=50"], "locality.tile_m must be the same"),
                         (["--config", "/nonexistent/coopnav.yaml"], "/nonexistent/coopnav.yaml"),
                         (["--set", "dds.vendor=mixed", "--set", "dds.fastdds_discovery=server"],
                          "dds.fastdds_discovery=server: every process must use Fast DDS")]:
        out = tmp / f"fleet-{len(args)}-{abs(hash(needle))}"
        p = run([str(REPO / "deploy" / "fleet"), "run", "--no-build", "--out", str(out)] + args +
                ["--set", f"dds.domain_id={test_domain()}"], timeout=60)
        lines = [l for l in p.stderr.splitlines() if l.strip()]
        f.check(p.returncode == 2 and len(lines) == 1 and needle in lines[0],
                f"deploy/fleet run {' '.join(args)} -> exit {p.returncode}, {lines}")
        pids = [int(l.split()[0]) for l in (out / "pids").read_text().splitlines()] if (out / "pids").exists() else []
        f.check(not [pid for pid in pids if alive(pid)], f"  ... and left no process ({pids})")


def case_signals(f):
    tmp = Path(tempfile.mkdtemp(prefix="coopnav-sig-"))
    for exe, sig in [("coopnav-infrastructure", signal.SIGTERM), ("coopnav-observer", signal.SIGINT),
                     ("coopnav-vehicle", signal.SIGTERM), ("coopnav-vehicle", signal.SIGINT)]:
        out = tmp / f"{exe}-{sig}"
        argv = [str(BIN / exe), "--set", f"dds.domain_id={test_domain()}", "--set", f"run.out_dir={out}",
                "--set", "fleet.vehicles=2"]
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(1.5)
        f.check(proc.poll() is None, f"{exe} is running")
        t0 = time.time()
        proc.send_signal(sig)
        try:
            _, err = proc.communicate(timeout=5)
        except subprocess.TimeoutExpired:
            stop(proc)
            f.check(False, f"{exe} did not stop within 5 s of {signal.Signals(sig).name}")
            continue
        expected = 1 if exe == "coopnav-vehicle" else 0  # a vehicle stopped early has not arrived
        f.check(proc.returncode == expected,
                f"{exe} stops on {signal.Signals(sig).name} in {time.time() - t0:.2f} s with exit {proc.returncode}")
        f.check(any((out / "stats").glob("*.json")), f"  ... after writing its traffic counters")
        f.check("stop" in err, f"  ... and logging that it stops")


def case_config_doc(f):
    p = run([str(BIN / "coopnav-config"), "--markdown"], timeout=10)
    doc = (REPO / "docs" / "CONFIG.md")
    f.check(p.returncode == 0, "coopnav-config --markdown")
    f.check(doc.exists() and doc.read_text() == p.stdout,
            "docs/CONFIG.md is what `build/bin/coopnav-config --markdown` prints (regenerate it)")
    p = run([str(BIN / "coopnav-config"), "--json", "--set", "fleet.vehicles=7"], timeout=10)
    f.check(p.returncode == 0 and json.loads(p.stdout)["fleet.vehicles"] == 7, "coopnav-config --json applies --set")


if __name__ == "__main__":
    failures = Failures()
    {"help": case_help, "bad_input": case_bad_input, "signals": case_signals,
     "config_doc": case_config_doc}[sys.argv[1]](failures)
    failures.finish()
