#!/usr/bin/env python3
"""deploy/fleet run on one vendor (default: the default fleet, 20 vehicles on the built-in
city; --set changes it): every agent arrives, no collision (with each other or a static
obstacle), the summary is complete, and no process is left behind. With --obstacles the cars
must have dodged; with --closures some car must have replanned around a closed lane (D* Lite),
and no goal may be cut off. A --map that does not exist makes the test report SKIPPED (exit 77)."""
import argparse
import json
import shutil
import time
from pathlib import Path

from proc_util import REPO, Failures, alive, run, test_domain

parser = argparse.ArgumentParser()
parser.add_argument("--vendor", required=True)
parser.add_argument("--out", required=True)
parser.add_argument("--set", action="append", default=[], dest="sets")
parser.add_argument("--map", help="map file; the test is skipped when it is absent")
parser.add_argument("--timeout", type=float, default=400.0)
parser.add_argument("--obstacles", type=int, default=0,
                    help="static obstacles (obstacles.count): then the cars must dodge them")
parser.add_argument("--closures", type=int, default=0,
                    help="closed lanes (obstacles.closures): then some car must replan around one")
args = parser.parse_args()
if args.map:
    if not Path(args.map).exists():
        print(f"[  SKIPPED ] {args.map} not found (needs ../shared/maps beside the checkout)")
        raise SystemExit(77)
    args.sets.append(f"map={args.map}")
if args.obstacles:
    args.sets.append(f"obstacles.count={args.obstacles}")
if args.closures:
    args.sets.append(f"obstacles.closures={args.closures}")
out = Path(args.out)
shutil.rmtree(out, ignore_errors=True)

t0 = time.time()
p = run([str(REPO / "deploy" / "fleet"), "run", "--no-build", "--quiet", "--out", str(out),
         "--set", f"dds.vendor={args.vendor}", "--set", f"dds.domain_id={test_domain()}"] +
        [x for kv in args.sets for x in ("--set", kv)],
        timeout=args.timeout)
print(p.stdout)
print(p.stderr[-3000:])
f = Failures()
f.check(p.returncode == 0, f"deploy/fleet exit code 0 (got {p.returncode}) in {time.time() - t0:.0f} s")
summary = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}
f.check(bool(summary), "summary.json written")
for key in ["vendor", "vehicles", "agents", "dynamic_obstacles", "infrastructure_processes",
            "processes_started", "arrived", "collisions", "sim_time_s", "wall_time_s",
            "real_time_factor", "messages"]:
    f.check(key in summary, f"summary has {key}")
if summary:
    f.check(summary["vendor"] == args.vendor, f"vendor {summary['vendor']}")
    expected = {"fastdds": ["fastdds"], "cyclonedds": ["cyclonedds"], "mixed": ["cyclonedds", "fastdds"]}
    f.check(summary["vendors_used"] == expected[args.vendor],
            f"processes report vendors {summary['vendors_used']}")
    cfg = json.loads((out / "config.json").read_text())
    # Under dds.fastdds_discovery=server, passing here means the clients found each other
    # through coopnav-discovery-server (a client does no multicast discovery).
    discovery = "none" if args.vendor == "cyclonedds" else cfg["dds.fastdds_discovery"]
    f.check(summary.get("fastdds_discovery") == discovery,
            f"Fast DDS discovery {summary.get('fastdds_discovery')} (expected {discovery})")
    n = cfg["fleet.vehicles"]
    n_dyn = int(n * cfg["fleet.dynamic_ratio"] + 0.5)
    k = cfg["fleet.infrastructure"]
    f.check(summary["vehicles"] == n and summary["agents"] == n - n_dyn and summary["dynamic_obstacles"] == n_dyn,
            f"{n} vehicles = {n - n_dyn} agents + {n_dyn} dynamic obstacles")
    k += cfg["fleet.standby_owners"]
    started = n + k + 1 + (summary.get("fastdds_discovery") == "server")  # + coopnav-discovery-server
    f.check(summary["processes_started"] == started, f"{started} processes started ({summary['processes_started']})")
    f.check(summary["arrived"] == n - n_dyn, f"every agent arrived ({summary['arrived']}/{n - n_dyn})")
    f.check(summary["collisions"] == 0, f"no collision ({summary['collisions']})")
    f.check(summary["static_collisions"] == 0,
            f"no collision with a static obstacle ({summary['static_collisions']} of {summary['static_obstacles']} obstacles)")
    if args.obstacles:
        f.check(summary["static_obstacles"] == args.obstacles, f"{args.obstacles} static obstacles placed")
        f.check(summary["dodges"] > 0 and summary["dodges_completed"] > 0,
                f"cars dodged them (started {summary['dodges']}, completed {summary['dodges_completed']}, "
                f"escape median {summary['escape_plan_ms_median']} ms, p99 {summary['escape_plan_ms_p99']} ms)")
    if args.closures:
        f.check(summary["closed_lanes"] == args.closures, f"{args.closures} lanes closed")
        f.check(summary["replans"] > 0, f"cars replanned around them ({summary['replans']} replans)")
        f.check(summary["goals_cut_off"] == {}, f"no goal cut off ({summary['goals_cut_off']})")
    f.check(summary["vehicles_unobserved"] == [],
            f"the observer heard every vehicle that departed (never heard: {summary['vehicles_unobserved']})")
    f.check(summary["sim_time_s"] > 10.0, f"the run lasted {summary['sim_time_s']} s of sim time")
    states = summary["messages"].get("vehicle_state", {})
    f.check(states.get("sent", 0) > 0 and states.get("delivered", 0) > states.get("sent", 0),
            f"vehicle states sent {states.get('sent')} and delivered to several readers {states.get('delivered')}")
    f.check(summary["orders"] > 0 and summary["acks"] > 0, f"orders {summary['orders']} answered by ACKs {summary['acks']}")
pids = [int(line.split()[0]) for line in (out / "pids").read_text().splitlines()] if (out / "pids").exists() else []
f.check(len(pids) == summary.get("processes_started", -1), f"{len(pids)} PIDs recorded")
left = [pid for pid in pids if alive(pid)]
f.check(not left, f"no process left behind ({left})")
logs = list((out / "logs").glob("vehicle-*.log"))
f.check(len(logs) == summary.get("vehicles", -1) and all("departed" in l.read_text() for l in logs), "every vehicle logged its departure")
f.finish()
