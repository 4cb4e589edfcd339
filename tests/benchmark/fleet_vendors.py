#!/usr/bin/env python3
"""Fleet benchmark (not a test): the same fleet on each DDS vendor, one after the other, and
the study's nine features side by side (MISSION.md "Evaluation"). Defaults are W4's
acceptance run: 50 vehicles (25 % dynamic) on Krems, 2 infrastructure processes, routes up
to 800 m and 480 s per run, as the Krems fleet tests (unbounded, the 50 routes drawn on Krems
are 2.3 km median and 6.7 km at most, and 10 of 37 agents had arrived when the default 240 s
ran out).

  tests/benchmark/fleet_vendors.py [--map ../shared/maps/krems.osm] [--vehicles 50]
                                   [--owners 2] [--vendors fastdds cyclonedds mixed]
                                   [--max-route-m 800] [--timeout-s 480]
                                   [--out runs/fleet-vendors] [--set KEY=VALUE ...]

Each run is `deploy/fleet run --no-build` (build first: deploy/fleet builds, tests/run too);
its folder keeps summary.json, logs and trace.jsonl. Prints one Markdown table; exit 0 if
every run succeeded (all agents arrived, no collision)."""
import argparse
import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
p.add_argument("--map", default=str((REPO / ".." / "shared" / "maps" / "krems.osm").resolve()))
p.add_argument("--vehicles", type=int, default=50)
p.add_argument("--owners", type=int, default=2)
p.add_argument("--vendors", nargs="+", default=["fastdds", "cyclonedds", "mixed"],
               choices=["fastdds", "cyclonedds", "mixed"])
p.add_argument("--max-route-m", type=float, default=800.0, help="fleet.max_route_m (0: no bound)")
p.add_argument("--timeout-s", type=float, default=480.0, help="fleet.timeout_s of each run")
p.add_argument("--out", default=str(REPO / "runs" / "fleet-vendors"))
p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
args = p.parse_args()
if not args.map.startswith("grid:") and not Path(args.map).exists():
    sys.exit(f"fleet_vendors.py: map {args.map} not found (pass --map grid:4x4 or a .osm file)")

COLUMNS = [("arrived", lambda s: f"{s['arrived']}/{s['agents']}"),
           ("collisions", lambda s: s["collisions"]),
           ("RTF (misses %)", lambda s: f"{s['real_time_factor']} ({s['control_deadline_miss_pct']})"),
           ("possible conflicts", lambda s: s["possible_conflicts"]),
           ("crossroad coord./agent", lambda s: s["crossroad_coordinations_per_agent"]),
           ("platoon coord./agent", lambda s: s["platoon_coordinations_per_agent"]),
           ("mean delay %", lambda s: s["mean_delay_pct"]),
           ("crossroad coord. mean / max s",
            lambda s: f"{s['mean_crossroad_coordination_s']} / {s['max_crossroad_coordination_s']}"),
           ("none / crossroad / platoon / both",
            lambda s: f"{s['agents_no_coordination']} / {s['agents_crossroad_only']} / "
                      f"{s['agents_platoon_only']} / {s['agents_both']}"),
           ("orders / ACK timeouts", lambda s: f"{s['orders']} / {s['ack_timeouts']}")]

rows = []
ok = True
for vendor in args.vendors:
    out = Path(args.out) / vendor
    cmd = [str(REPO / "deploy" / "fleet"), "run", "--no-build", "--quiet", "--out", str(out),
           "--set", f"map={args.map}", "--set", f"fleet.vehicles={args.vehicles}",
           "--set", f"fleet.infrastructure={args.owners}", "--set", f"dds.vendor={vendor}",
           "--set", f"fleet.max_route_m={args.max_route_m}", "--set", f"fleet.timeout_s={args.timeout_s}"]
    for kv in args.set:
        cmd += ["--set", kv]
    print(f"running {vendor} ...", file=sys.stderr, flush=True)
    code = subprocess.run(cmd, stdout=subprocess.DEVNULL).returncode
    summary_path = out / "summary.json"
    if not summary_path.exists():
        rows.append(f"| {vendor} | no summary (deploy/fleet exit {code}) |")
        ok = False
        continue
    s = json.loads(summary_path.read_text())
    ok = ok and code == 0
    rows.append("| " + " | ".join([vendor] + [str(f(s)) for _, f in COLUMNS]) + " |")

print(f"{args.vehicles} vehicles, {args.owners} infrastructure processes, map {args.map}, "
      + (f"routes up to {args.max_route_m:g} m\n" if args.max_route_m > 0 else "no route bound\n"))
print("| vendor | " + " | ".join(name for name, _ in COLUMNS) + " |")
print("|---" * (len(COLUMNS) + 1) + "|")
print("\n".join(rows))
sys.exit(0 if ok else 1)
