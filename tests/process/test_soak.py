#!/usr/bin/env python3
"""The CI soak (W7): deploy/soak on one vendor for about 90 simulated seconds of traffic
under 20 % drop, 0-300 ms lateness, 5 % duplicates and 5 % reordering on every topic of every
reader: no collision, every agent arrived, the faults were really injected, and no process
is left behind. The 10-minute soak with baselines is deploy/soak itself (README)."""
import argparse
import json
import shutil
import time
from pathlib import Path

from proc_util import REPO, Failures, alive, run, test_domain

parser = argparse.ArgumentParser()
parser.add_argument("--vendor", required=True)
parser.add_argument("--out", required=True)
parser.add_argument("--minutes", type=float, default=1.5)
parser.add_argument("--timeout", type=float, default=560.0)
args = parser.parse_args()
out = Path(args.out)
shutil.rmtree(out, ignore_errors=True)

t0 = time.time()
p = run([str(REPO / "deploy" / "soak"), "--no-build", "--quiet", "--no-baseline",
         "--vendors", args.vendor, "--minutes", str(args.minutes), "--vehicles", "16",
         "--map", "grid:3x3", "--out", str(out), "--set", f"dds.domain_id={test_domain()}"],
        timeout=args.timeout)
print(p.stdout)
print(p.stderr[-3000:])
f = Failures()
f.check(p.returncode == 0, f"deploy/soak exit code 0 (got {p.returncode}) in {time.time() - t0:.0f} s")
report = json.loads((out / "soak.json").read_text()) if (out / "soak.json").exists() else {}
s = report.get("runs", {}).get(f"{args.vendor}-faults", {})
f.check(bool(s), "soak.json has the faulted run")
if s:
    f.check(s["collisions"] == 0, f"no collision ({s['collisions']})")
    f.check(s["arrived"] == s["agents"], f"every agent arrived ({s['arrived']}/{s['agents']})")
    f.check(s["sim_time_s"] > 60.0 * args.minutes * 0.75, f"traffic lasted {s['sim_time_s']} s of sim time")
    totals = {k: sum(m.get(k, 0) for m in s["messages"].values())
              for k in ("delivered", "dropped", "delayed", "duplicated", "reordered")}
    received = totals["delivered"] + totals["dropped"]
    f.check(received > 0 and 0.15 < totals["dropped"] / received < 0.25,
            f"about 20 % of received samples dropped ({totals['dropped']} of {received})")
    for k in ("delayed", "duplicated", "reordered"):
        f.check(totals[k] > 0, f"samples {k}: {totals[k]}")
    for topic in ("order", "ack", "slots", "ownership", "vehicle_state"):
        f.check(s["messages"].get(topic, {}).get("dropped", 0) > 0, f"faults hit topic {topic}")
    pids_file = out / f"{args.vendor}-faults" / "pids"
    pids = [int(line.split()[0]) for line in pids_file.read_text().splitlines()] if pids_file.exists() else []
    f.check(len(pids) == s["processes_started"], f"{len(pids)} PIDs recorded")
    left = [pid for pid in pids if alive(pid)]
    f.check(not left, f"no process left behind ({left})")
f.finish()
