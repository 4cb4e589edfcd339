#!/usr/bin/env python3
"""Network-level faults (W7 item 2): the fleet split across network namespaces that the run
makes (owners and observer in one, the vehicles in two others, each joined by a veth to a
bridge), DDS over UDP between them. Mixed vendors, so both vendors' traffic crosses.

  split    deploy/soak --network netns --baseline-only: every agent arrives, no collision,
           orders and ACKs crossed (every namespace's eth0 sent and received), nothing left.
  netem    the same under tc netem on the veths (--injection netem): loss, delay, duplicates,
           reordering of packets. SKIPPED (exit 77) on a kernel without sch_netem: it cannot
           be installed from a package.
  cleanup  SIGTERM to deploy/soak mid-run removes its namespaces and stops its processes;
           after a SIGKILL (which nothing can clean up after) the next split removes the
           namespaces of the dead driver.

Namespaces need root: without it, FAIL where CI is set (CI runs as root), SKIPPED elsewhere.
"""
import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from proc_util import REPO, Failures, alive, fleet_pids, stop_pids, test_domain

import netns  # deploy/lib, on the path through proc_util

parser = argparse.ArgumentParser()
parser.add_argument("case", choices=("split", "netem", "cleanup"))
parser.add_argument("--out", required=True)
parser.add_argument("--timeout", type=float, default=400.0)
args = parser.parse_args()
out = Path(args.out)
shutil.rmtree(out, ignore_errors=True)

reason = netns.unavailable_reason(netem=args.case == "netem")
if reason:
    must = os.environ.get("CI") and "root" in reason
    print(f"{'FAIL' if must else 'SKIPPED'}: {reason}")
    sys.exit(1 if must else 77)

VEHICLES = 10
SOAK = [str(REPO / "deploy" / "soak"), "--no-build", "--quiet", "--vendors", "mixed", "--map", "grid:3x3",
        "--vehicles", str(VEHICLES), "--network", "netns", "--vehicle-namespaces", "2",
        "--set", "fleet.max_route_m=250", "--set", f"dds.domain_id={test_domain()}"]


def namespaces_of(pid):
    p = subprocess.run(["ip", "-j", "netns", "list"], capture_output=True, text=True)
    names = [n["name"] for n in json.loads(p.stdout or "[]")]
    return [n for n in names if n.startswith(f"{netns.PREFIX}{pid}-")]


def soak(extra, out_dir):
    proc = subprocess.Popen(SOAK + extra + ["--out", str(out_dir)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        stdout, stderr = proc.communicate(timeout=args.timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        stdout, stderr = proc.communicate()
        stderr += f"\ndeploy/soak killed after {args.timeout} s"
    print(stdout)
    print(stderr[-3000:])
    return proc, stdout


def check_run(f, proc, run_dir, label):
    f.check(proc.returncode == 0, f"deploy/soak exit code 0 (got {proc.returncode})")
    report = json.loads((out / "soak.json").read_text()) if (out / "soak.json").exists() else {}
    s = report.get("runs", {}).get(f"mixed-{label}", {})
    f.check(bool(s), f"soak.json has the {label} run")
    if not s:
        return {}
    f.check(s["collisions"] == 0, f"no collision ({s['collisions']})")
    f.check(s["arrived"] == s["agents"], f"every agent arrived ({s['arrived']}/{s['agents']})")
    f.check(s["vehicles_unobserved"] == [], f"the observer heard every vehicle ({s['vehicles_unobserved']})")
    f.check(s["vendors_used"] == ["cyclonedds", "fastdds"], f"both vendors ran ({s['vendors_used']})")
    # Owners are in namespace infra, vehicles in veh0/veh1: orders and ACKs crossed a veth.
    f.check(s["orders"] > 0 and s["acks"] > 0, f"orders {s['orders']} and ACKs {s['acks']} between namespaces")
    spaces = s.get("network", {}).get("namespaces", {})
    f.check(sorted(spaces) == ["infra", "veh0", "veh1"], f"three namespaces ({sorted(spaces)})")
    for role, st in spaces.items():
        f.check((st.get("tx_packets") or 0) > 100 and (st.get("rx_packets") or 0) > 100,
                f"{role} ({st['address']}) eth0 sent {st.get('tx_packets')} and received {st.get('rx_packets')} packets")
    pids = fleet_pids(run_dir)
    f.check(len(pids) == s["processes_started"], f"{len(pids)} PIDs recorded")
    left = [pid for pid in pids if alive(pid)]
    f.check(not left, f"no process left behind ({left})")
    f.check(not namespaces_of(proc.pid), f"no namespace left behind ({namespaces_of(proc.pid)})")
    return s


def wait_for_vehicles(proc, run_dir, limit=90.0):
    """Until the run's namespaces exist and its vehicles have started (or the driver ended)."""
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline and proc.poll() is None:
        # Every PID written (observer, one owner, the vehicles): a SIGKILL cannot then land
        # between a child's start and its PID's record, which would leave it unfindable.
        if namespaces_of(proc.pid) and len(fleet_pids(run_dir)) >= VEHICLES + 2:
            return True
        time.sleep(0.2)
    return False


f = Failures()
t0 = time.time()
if args.case == "split":
    proc, _ = soak(["--baseline-only", "--minutes", "0.5"], out)
    check_run(f, proc, out / "mixed-baseline", "baseline")
elif args.case == "netem":
    # Lighter than the app-level CI soak (20 %, 0-300 ms): netem repeats the loss on every
    # packet of DDS's own repairs and discovery, and a 2-core host runs the fleet beside it.
    proc, _ = soak(["--no-baseline", "--injection", "netem", "--minutes", "0.5", "--drop", "0.1",
                    "--delay-ms", "0,100", "--duplicate", "0.02", "--reorder", "0.02"], out)
    s = check_run(f, proc, out / "mixed-faults", "faults")
    spaces = s.get("network", {}).get("namespaces", {}) if s else {}
    dropped = sum(x.get("netem_dropped") or 0 for x in spaces.values())
    f.check(dropped > 0, f"netem dropped {dropped} packets")
else:
    for sig in (signal.SIGTERM, signal.SIGKILL):
        run_out = out / sig.name
        proc = subprocess.Popen(SOAK + ["--baseline-only", "--minutes", "2", "--out", str(run_out)],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        run_dir = run_out / "mixed-baseline"
        try:
            started = wait_for_vehicles(proc, run_dir)
            f.check(started, f"{sig.name}: the fleet started in namespaces {namespaces_of(proc.pid)}")
            proc.send_signal(sig)
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
                f.check(False, f"{sig.name}: deploy/soak ended within 60 s")
            pids = fleet_pids(run_dir)
            if sig == signal.SIGKILL:
                # A killed driver leaves its fleet and namespaces: the fleet is stopped by its
                # PIDs, and the next split (here called directly) removes the namespaces.
                f.check(bool(namespaces_of(proc.pid)), "SIGKILL: the namespaces outlive the driver")
                stop_pids(pids)
                removed = netns.remove_stale()
                ours = [n for n in removed if n.startswith(f"{netns.PREFIX}{proc.pid}-")]
                f.check(len(ours) == 4, f"SIGKILL: remove_stale removed the driver's 4 namespaces ({ours})")
            else:
                f.check(proc.returncode != 0, f"SIGTERM: deploy/soak reports the interrupted run "
                                              f"(exit {proc.returncode})")
            left = [pid for pid in pids if alive(pid)]
            f.check(not left, f"{sig.name}: no process left behind ({left} of {len(pids)})")
            f.check(not namespaces_of(proc.pid), f"{sig.name}: no namespace left ({namespaces_of(proc.pid)})")
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            stop_pids(fleet_pids(run_dir))
            for ns in namespaces_of(proc.pid):
                subprocess.run(["ip", "netns", "del", ns], capture_output=True)
print(f"{args.case}: {time.time() - t0:.0f} s")
f.finish()
