#!/usr/bin/env python3
"""deploy/experiment in CI-short form: --runs 2 over a small N list on the built-in city with
short trips. Checks that results.csv has one row per run with every column filled where the
run finished, results.md a row per N and every feature, and that the PNG and SVG plots exist
and are valid (PNG signature, SVG parses as XML); no fleet process is left behind; and that
deploy/compare-sumo skips a built-in-city run (no OSM file) with exit 0."""
import argparse
import csv
import shutil
import time
import xml.etree.ElementTree as ET
from pathlib import Path

from proc_util import REPO, Failures, alive, fleet_pids, run, stop_pids, test_domain

parser = argparse.ArgumentParser()
parser.add_argument("--out", required=True)
parser.add_argument("--n", default="4,8")
parser.add_argument("--runs", type=int, default=2)
parser.add_argument("--map", default="grid:3x3")
parser.add_argument("--timeout", type=float, default=420.0)
args = parser.parse_args()
out = Path(args.out)
shutil.rmtree(out, ignore_errors=True)
ns = [int(x) for x in args.n.split(",")]

t0 = time.time()
cmd = [str(REPO / "deploy" / "experiment"), "--no-build", "--out", str(out), "--runs", str(args.runs),
       "--n", args.n, "--map", args.map, "--seed", "3",
       "--set", f"dds.domain_id={test_domain()}", "--set", "fleet.max_route_m=200"]
try:
    p = run(cmd, timeout=args.timeout)
    code, stdout, stderr = p.returncode, p.stdout, p.stderr
except Exception as e:  # timeout: stop what the current fleet started
    code, stdout, stderr = None, "", str(e)
    for pids in out.glob("N*/run*/pids"):
        stop_pids(fleet_pids(pids.parent))
took = time.time() - t0
print(stdout[-4000:])
print(stderr[-4000:])
f = Failures()
f.check(code in (0, 1), f"deploy/experiment finished (exit {code}) in {took:.0f} s")
total = len(ns) * args.runs
f.check(f"[{total}/{total}]" in stderr and "elapsed" in stderr and "left" in stderr,
        "progress lines with runs done / total, elapsed and the time left")

rows = list(csv.DictReader(open(out / "results.csv"))) if (out / "results.csv").exists() else []
f.check(len(rows) == len(ns) * args.runs, f"results.csv has {len(ns)} x {args.runs} rows ({len(rows)})")
if rows:
    columns = list(rows[0])
    for key in ["n", "run", "seed", "vendor", "map", "status", "time_scale", "timeout_s",
                "arrived", "agents", "collisions", "real_time_factor", "possible_conflicts",
                "crossroad_coordinations_per_agent", "platoon_coordinations_per_agent",
                "mean_delay_pct", "mean_crossroad_coordination_s", "max_crossroad_coordination_s",
                "agents_no_coordination", "agents_crossroad_only", "agents_platoon_only",
                "agents_both", "orders", "acks", "messages.vehicle_state.sent"]:
        f.check(key in columns, f"results.csv has column {key}")
    f.check(sorted((int(r["n"]), int(r["run"])) for r in rows) ==
            sorted((n, r) for n in ns for r in range(args.runs)), "one row per (N, run)")
    f.check(all(int(r["seed"]) == 3 + int(r["run"]) for r in rows), "run r uses seed 3 + r")
    finished = [r for r in rows if r["status"] == "ok" or r["status"].startswith("failed:")]
    f.check(len(finished) == len(rows), f"every run finished ({[r['status'] for r in rows]})")
    # Empty when all is well; the escape times are empty without static obstacles (no escape).
    always_empty = {"exit_codes", "order_ack_round_trip_s_median", "vehicles_unobserved",
                    "escape_plan_ms_median", "escape_plan_ms_p99"}
    empty = sorted({k for r in finished for k, v in r.items() if v == "" and k not in always_empty})
    f.check(not empty, f"every field of the finished runs filled ({empty})")
    f.check(all(int(r["vehicles"]) == int(r["n"]) for r in finished), "fleet.vehicles = N in every run")
    ok = [r for r in rows if r["status"] == "ok"]
    f.check(len(ok) >= len(rows) - 1, f"at most one run not ok ({len(rows) - len(ok)})")

md = (out / "results.md").read_text() if (out / "results.md").exists() else ""
f.check(bool(md), "results.md written")
for n in ns:
    f.check(f"| {n} |" in md and f"N = {n}" in md, f"results.md has N={n} in the runs and features tables")
for feature in ["(1) possible conflicts", "(4) mean delay %", "(9) agents with both"]:
    f.check(feature in md, f"results.md has {feature}")

for name in ("features", "coordination"):
    png = out / f"{name}.png"
    svg = out / f"{name}.svg"
    f.check(png.exists() and png.stat().st_size > 1000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n",
            f"{png.name} is a PNG")
    try:
        root = ET.parse(svg).getroot()
        f.check(root.tag.endswith("svg"), f"{svg.name} parses as SVG")
    except (OSError, ET.ParseError) as e:
        f.check(False, f"{svg.name} parses as SVG ({e})")

# deploy/compare-sumo on a built-in-city run: no OSM file, so it skips with a clear message.
if (out / "N6" / "run0" / "config.json").exists():
    c = run([str(REPO / "deploy" / "compare-sumo"), str(out / "N6" / "run0")], timeout=60)
    f.check(c.returncode == 0 and "SKIPPED" in c.stdout and "needs an OSM map" in c.stdout,
            f"deploy/compare-sumo skips a grid:RxC run (exit {c.returncode}: {c.stdout.strip()[:200]})")

left = [pid for pids in out.glob("N*/run*/pids") for pid in fleet_pids(pids.parent) if alive(pid)]
f.check(not left, f"no fleet process left behind ({left})")
f.finish()
