#!/usr/bin/env python3
"""deploy/bench-scale on one tiny fleet (8 vehicles, one vendor, the built-in grid:3x3 city, so
it runs anywhere): the run is a row of bench-scale.csv and bench-scale.md with every column
filled and sane (PSS > 0, CPU > 0, deliveries > 0, RTF in (0, 1], processes = vehicles +
owners + observer, every agent arrived, no collision), the plot is written as PNG and SVG,
and no process is left behind. A missing map is a one-line error with exit 2."""
import argparse
import csv
import shutil
import subprocess
import time
from pathlib import Path

from proc_util import REPO, Failures, alive, fleet_pids, run, stop_pids, test_domain

parser = argparse.ArgumentParser()
parser.add_argument("--out", required=True)
parser.add_argument("--vendor", default="cyclonedds")
parser.add_argument("--timeout", type=float, default=170.0, help="bound of the bench run, wall s")
args = parser.parse_args()
out = Path(args.out)
shutil.rmtree(out, ignore_errors=True)
N, OWNERS = 8, 1
run_dir = out / f"{args.vendor}-n{N}-s1"

f = Failures()
bench = str(REPO / "deploy" / "bench-scale")
p = run([bench, "--no-build", "--map", str(out / "no-such-map.osm"), "--out", str(out / "bad")], timeout=60)
f.check(p.returncode == 2 and "not found" in p.stderr and len(p.stderr.strip().splitlines()) == 1,
        f"a missing map: exit 2 and one line ({p.returncode}: {p.stderr.strip()[:200]})")

t0 = time.time()
argv = [bench, "--no-build", "--n", str(N), "--vendors", args.vendor, "--mixed-at", "none",
        "--map", "grid:3x3", "--owners", str(OWNERS), "--domain-id", str(test_domain()),
        "--timeout", "100", "--set", "fleet.min_route_m=100", "--set", "fleet.max_route_m=200",
        "--out", str(out)]
try:
    p = run(argv, timeout=args.timeout)
    code, stderr = p.returncode, p.stderr
    print(p.stdout)
except subprocess.TimeoutExpired as e:
    code, stderr = None, f"still running after {args.timeout} s: killed, stopped {stop_pids(fleet_pids(run_dir))}"
print(stderr[-3000:])
f.check(code == 0, f"deploy/bench-scale exit code 0 (got {code}) in {time.time() - t0:.0f} s")
f.check("[1/1]" in stderr, "progress on stderr")

rows = list(csv.DictReader(open(out / "bench-scale.csv"))) if (out / "bench-scale.csv").exists() else []
f.check(len(rows) == 1, f"bench-scale.csv has one row ({len(rows)})")
r = rows[0] if rows else {}
empty = [k for k, v in r.items() if v in ("", None)]
f.check(r and not empty, f"every CSV column filled (empty: {empty})")


def num(key):
    try:
        return float(r.get(key))
    except (TypeError, ValueError):
        return None


f.check(r.get("status") == "ok" and r.get("vendor") == args.vendor and num("n") == N,
        f"row {r.get('vendor')} N={r.get('n')} status {r.get('status')}")
f.check(num("processes") == N + OWNERS + 1, f"processes {r.get('processes')} = {N} vehicles + {OWNERS} owner + observer")
f.check((num("pss_peak_mib") or 0) > 0 and (num("pss_per_process_mib") or 0) > 0,
        f"PSS peak {r.get('pss_peak_mib')} MiB, {r.get('pss_per_process_mib')} MiB per process")
f.check(num("pss_peak_mib") is not None and num("pss_peak_mib") < 2048, "PSS below 2 GiB for 10 processes")
f.check(num("observer_stall_max_s") is not None and 0 <= num("observer_stall_max_s") < 20,
        f"the observer's trace never stood still 20 s while vehicles ran ({r.get('observer_stall_max_s')} s)")
f.check((num("cpu_s") or 0) > 0 and 0 < (num("cpu_pct") or 0) <= 100,
        f"CPU {r.get('cpu_s')} s ({r.get('cpu_pct')} %)")
f.check((num("cpu_s_sampled") or 0) > 0 and num("cpu_s_sampled") <= (num("cpu_s") or 0) + 0.5,
        f"sampled CPU {r.get('cpu_s_sampled')} s does not exceed the waited-for total")
f.check((num("deliveries") or 0) > 0 and (num("deliveries_per_s") or 0) > 0,
        f"deliveries {r.get('deliveries')} ({r.get('deliveries_per_s')}/s)")


def within(key, lo, hi, lo_open=False):
    v = num(key)
    return v is not None and (lo < v if lo_open else lo <= v) and v <= hi


f.check(within("real_time_factor", 0, 1, lo_open=True) and within("control_deadline_miss_pct", 0, 100),
        f"RTF {r.get('real_time_factor')} (misses {r.get('control_deadline_miss_pct')} %)")
f.check(within("rtf_every_vehicle", 0, 1, lo_open=True) and within("miss_pct_every_vehicle", 0, 100),
        f"RTF over every vehicle {r.get('rtf_every_vehicle')} (misses {r.get('miss_pct_every_vehicle')} %)")
f.check((num("round_trips") or 0) > 0 and 0 < (num("round_trip_ms_median") or 0) <= (num("round_trip_ms_p99") or 0),
        f"{r.get('round_trips')} round trips, median {r.get('round_trip_ms_median')} <= p99 {r.get('round_trip_ms_p99')} ms")
f.check(num("collisions") == 0 and num("arrived") == num("agents") and (num("agents") or 0) > 0,
        f"collisions {r.get('collisions')}, arrived {r.get('arrived')}/{r.get('agents')}")
f.check((num("wall_time_s") or 0) > 0 and num("wall_time_s") <= (num("run_wall_s") or 0),
        f"wall {r.get('wall_time_s')} s within the run's {r.get('run_wall_s')} s")

md = (out / "bench-scale.md").read_text() if (out / "bench-scale.md").exists() else ""
md_rows = [l for l in md.splitlines() if l.startswith(f"| {N} |")]
f.check(len(md_rows) == 1 and "–" not in md_rows[0] and md_rows[0].count("|") == 16,
        f"bench-scale.md row with every cell filled: {md_rows}")
png = out / "bench-scale.png"
f.check(png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", "bench-scale.png written")
svg = out / "bench-scale.svg"
f.check(svg.exists() and "<svg" in svg.read_text()[:2000], "bench-scale.svg written")

left = [pid for pid in fleet_pids(run_dir) if alive(pid)]
f.check(fleet_pids(run_dir) and not left, f"no process left behind ({left})")
f.finish()
