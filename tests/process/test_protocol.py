#!/usr/bin/env python3
"""Coordination protocol with real processes (W4): an agent that never answers orders (its
order reader drops everything) is treated as a dynamic obstacle by the crossroad owner: the
owner's ACK timeouts fire, the agent gets no slot, never enters a crossroad (no slot, no
entry), and nobody collides. The others get through, except those queued behind it.

  test_protocol.py --vendor V --out DIR"""
import argparse
import json
import math
import shutil
from pathlib import Path

from proc_util import REPO, Failures, alive, run, test_domain

parser = argparse.ArgumentParser()
parser.add_argument("--vendor", required=True)
parser.add_argument("--out", required=True)
args = parser.parse_args()
out = Path(args.out)
shutil.rmtree(out, ignore_errors=True)

SILENT = 1  # the agent that never hears an order
p = run([str(REPO / "deploy" / "fleet"), "run", "--no-build", "--quiet", "--out", str(out),
         "--set", f"dds.vendor={args.vendor}", "--set", f"dds.domain_id={test_domain()}",
         "--set", "fleet.vehicles=6", "--set", "fleet.dynamic_ratio=0",
         "--set", "vehicle.max_trip_s=130", "--set", "fleet.timeout_s=170",
         # Only the silent agent gives up early; the others have time to finish their trips.
         "--vehicle-set", f"{SILENT}:vehicle.max_trip_s=60",
         "--vehicle-set", f"{SILENT}:faults.drop=1.0", "--vehicle-set", f"{SILENT}:faults.topics=[order]"],
        timeout=240)
print(p.stdout)
print(p.stderr[-3000:])
f = Failures()
f.check(p.returncode == 1, f"deploy/fleet reports the run failed (exit {p.returncode}): the silent agent cannot arrive")


def load(path):
    try:
        return json.loads((out / path).read_text())
    except (OSError, json.JSONDecodeError):
        return {}


summary = load("summary.json")
owner = load("infrastructure/infrastructure-0.json")
silent = load(f"vehicles/vehicle-{SILENT}.json")
f.check(summary.get("collisions") == 0, f"no collision ({summary.get('collisions')})")
f.check(owner.get("ack_timeouts", 0) >= 1, f"the owner's ACK timeouts fired ({owner.get('ack_timeouts')})")
f.check(silent.get("orders") == 0 and silent.get("acks") == 0,
        f"the silent agent heard no order and sent no ACK ({silent.get('orders')} / {silent.get('acks')})")
f.check(silent.get("slots") == 0 and silent.get("crossings") == 0,
        f"... so it got no slot and entered no crossroad ({silent.get('slots')} / {silent.get('crossings')})")
f.check(silent.get("crossroads_on_route", 0) >= 1, "its route has a crossroad to stop at")
f.check(silent.get("outcome") == "gave up after vehicle.max_trip_s", f"it gave up ({silent.get('outcome')})")

# Everyone else arrived, or stands queued behind the silent agent.
last = {}
trace = out / "trace.jsonl"
for line in trace.read_text().splitlines() if trace.exists() else []:
    r = json.loads(line)
    last[r["id"]] = r
others = [load(f"vehicles/vehicle-{i}.json") for i in range(summary.get("vehicles", 0)) if i != SILENT]
arrived = [v for v in others if v.get("arrived")]
f.check(len(arrived) >= 1, f"{len(arrived)} of the other {len(others)} agents arrived")
for v in others:
    if v.get("arrived"):
        continue
    me, it = last.get(v.get("vehicle_id")), last.get(SILENT)
    near = me and it and math.hypot(me["x"] - it["x"], me["y"] - it["y"]) < 50.0 and me["v"] < 0.5
    f.check(bool(near), f"vehicle {v.get('vehicle_id')} did not arrive: it waits behind the silent agent")

pids = [int(x.split()[0]) for x in (out / "pids").read_text().splitlines() if x.strip()] if (out / "pids").exists() else []
left = [pid for pid in pids if alive(pid)]
f.check(not left, f"no process left behind ({left})")
f.finish()
