#!/usr/bin/env python3
"""The replay viewer in Debian's headless chromium: a short fleet is recorded, `deploy/fleet
view` serves it, and the page (DOM after its scripts ran, read from #status) must show every
lane of the map's GeoJSON, every vehicle at a time when all are on the road, and cars that
move between two slider times (?t=). A screenshot is kept in OUT/viewer.png. Bad folders give
a one-line error and exit 2; SIGTERM stops the server with exit 0.

Without chromium the test fails where CI is set (deploy/install-deps.sh installs it) and is
SKIPPED (exit 77) elsewhere. Everything started is stopped by PID (process group for chromium,
which forks helpers), also on failure."""
import argparse
import html.parser
import json
import os
import shutil
import signal
import struct
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

from proc_util import REPO, Failures, fleet_pids, run, run_fleet, stop, stop_pids, test_domain

parser = argparse.ArgumentParser()
parser.add_argument("--out", required=True)
parser.add_argument("--vehicles", type=int, default=6)
parser.add_argument("--timeout", type=float, default=200.0, help="bound of the fleet run, wall s")
args = parser.parse_args()

chromium = next((shutil.which(c) for c in ("chromium", "chromium-browser") if shutil.which(c)), None)
if chromium is None:
    if os.environ.get("CI"):
        print("FAIL: chromium not found (CI is set; deploy/install-deps.sh installs Debian's chromium)")
        sys.exit(1)
    print("[  SKIPPED ] chromium not found (apt-get install chromium, or deploy/install-deps.sh)")
    sys.exit(77)

out = Path(args.out)
shutil.rmtree(out, ignore_errors=True)
out.mkdir(parents=True)
rundir = out / "run"
FLEET = str(REPO / "deploy" / "fleet")
f = Failures()
t_test = time.time()


def expected_on_road(trace, t):
    """What the viewer draws at t (viewer.js vehicleAt): the latest state at or before t is not
    'end' and, if it is a vehicle's last state, is at most 1 s old."""
    n = 0
    for states in trace.values():
        before = [s for s in states if s["t"] <= t]
        if not before:
            continue
        last = before[-1]
        if last["state"] == "end" or (last is states[-1] and t - last["t"] > 1.0):
            continue
        n += 1
    return n


class Status(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.attrs = None

    def handle_starttag(self, tag, attrs):
        d = dict(attrs)
        if d.get("id") == "status":
            self.attrs = d


def chromium_run(extra, url, timeout=90, budget_ms=15000):
    """One headless chromium, in a session of its own so that its helpers die with it."""
    profile = out / "chromium-profile"
    argv = [chromium, "--headless", "--disable-gpu", "--no-sandbox", "--no-first-run",
            "--disable-dev-shm-usage", f"--user-data-dir={profile}", f"--virtual-time-budget={budget_ms}",
            "--hide-scrollbars"] + extra + [url]
    p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        so, se = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        so, se = "", f"chromium still running after {timeout} s: killed"
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)  # its own process group: the browser and its helpers
        except ProcessLookupError:
            pass
        p.wait()
    return p.returncode, so, se


def dom_status(url, budget_ms=15000):
    """#status's attributes and the whole DOM after the page's scripts ran."""
    rc, so, se = chromium_run(["--dump-dom"], url, budget_ms=budget_ms)
    s = Status()
    s.feed(so)
    if s.attrs is None:
        print(f"chromium rc {rc}; stderr tail:\n{se[-1500:]}")
    return s.attrs or {}, so


viewer = None
try:
    # 1. A short recorded run.
    t0 = time.time()
    p = run_fleet(rundir, ["--set", "map=grid:3x3", "--set", f"fleet.vehicles={args.vehicles}",
                           "--set", f"dds.domain_id={test_domain()}", "--set", "fleet.timeout_s=150",
                           "--set", "fleet.min_route_m=200", "--set", "fleet.max_route_m=350",
                           "--set", "fleet.infrastructure=2"],
                  timeout=args.timeout)
    print(p.stdout[-2000:])
    print(p.stderr[-2000:])
    f.check(p.returncode in (0, 1), f"deploy/fleet run finished (exit {p.returncode}) in {time.time() - t0:.0f} s")
    trace = {}
    if (rundir / "trace.jsonl").exists():
        for line in (rundir / "trace.jsonl").read_text().splitlines():
            try:
                r = json.loads(line)
            except ValueError:
                continue
            trace.setdefault(r["id"], []).append(r)
    for states in trace.values():
        states.sort(key=lambda s: s["t"])
    f.check(len(trace) == args.vehicles, f"trace.jsonl has {len(trace)}/{args.vehicles} vehicles")
    if not trace:
        f.finish()

    # Two slider times while every vehicle is on the road.
    first = max(s[0]["t"] for s in trace.values())
    ends = [next((x["t"] for x in s if x["state"] == "end"), s[-1]["t"]) for s in trace.values()]
    last = min(ends)
    f.check(last - first > 2.0, f"all {len(trace)} vehicles are on the road together from "
                                f"t={first:.1f} to t={last:.1f} s")
    t1 = round(first + 0.3 * (last - first), 1)
    t2 = round(min(t1 + 5.0, first + 0.9 * (last - first)), 1)
    n1 = expected_on_road(trace, t1)
    f.check(n1 == args.vehicles, f"at t={t1} the trace has {n1} vehicles on the road")

    # 2. Bad folders: one line on stderr, exit 2.
    for bad in (out / "no-such-folder", rundir / "logs"):
        q = run([FLEET, "view", str(bad), "--no-open"], timeout=30)
        lines = q.stderr.strip().splitlines()
        f.check(q.returncode == 2 and len(lines) == 1 and "deploy/fleet:" in lines[0],
                f"view {bad.name}: exit {q.returncode}, {lines}")

    # 3. The server.
    viewer = subprocess.Popen([FLEET, "view", str(rundir), "--no-open"], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True)
    url_line = []
    reader = threading.Thread(target=lambda: url_line.append(viewer.stdout.readline()), daemon=True)
    reader.start()
    reader.join(timeout=60)
    url = url_line[0].split()[1] if url_line and url_line[0].startswith("viewer: http://127.0.0.1:") else None
    f.check(url is not None, f"deploy/fleet view printed its address: {url_line[:1]}")
    if url is None:
        f.finish()
    geo = json.loads((rundir / "map.geojson").read_text())
    lanes = sum(1 for x in geo["features"] if x["properties"]["kind"] == "lane")
    crossroads = sum(1 for x in geo["features"] if x["properties"]["kind"] == "crossroad")
    f.check(lanes > 0, f"map.geojson written with {lanes} lanes, {crossroads} crossroads")
    with urllib.request.urlopen(url + "api/replay.json", timeout=60) as r:
        replay = json.loads(r.read())
    f.check(len(replay["trace"]["vehicles"]) == args.vehicles,
            f"/api/replay.json: {len(replay['trace']['vehicles'])} vehicles, "
            f"{replay['trace']['kept']} of {replay['trace']['lines']} states kept")

    # 4. The page in chromium, at two slider times.
    t_chrome = time.time()
    a, _ = dom_status(f"{url}?t={t1}")
    # The second time with a car selected, as a click would: its panel names its latest order.
    sel = min(trace)
    b, dom_b = dom_status(f"{url}?t={t2}&select={sel}")
    f.check(a.get("data-ready") == "1", f"page loaded its data (ready={a.get('data-ready')}, "
                                        f"error={a.get('data-error')})")
    f.check(a.get("data-roads") == str(lanes), f"{a.get('data-roads')} roads drawn, {lanes} in the GeoJSON")
    f.check(a.get("data-crossroads") == str(crossroads),
            f"{a.get('data-crossroads')} crossroads drawn, {crossroads} in the GeoJSON")
    f.check(a.get("data-owners") == "2", f"crossroads of {a.get('data-owners')} owners drawn (2 in the run)")
    f.check(a.get("data-vehicles") == str(n1), f"at t={t1}: {a.get('data-vehicles')} vehicles drawn, expected {n1}")
    f.check(a.get("data-t") == f"{t1:.2f}" and b.get("data-t") == f"{t2:.2f}",
            f"slider times {a.get('data-t')} and {b.get('data-t')} (asked {t1}, {t2})")
    pa = json.loads(a.get("data-positions", "{}"))
    pb = json.loads(b.get("data-positions", "{}"))
    moved = [k for k in pa if k in pb and
             ((pa[k][0] - pb[k][0]) ** 2 + (pa[k][1] - pb[k][1]) ** 2) ** 0.5 > 1.0]
    f.check(len(moved) >= len(pa) // 2 and moved,
            f"moving the slider {t1} -> {t2} s moves {len(moved)} of {len(pa)} cars by more than 1 m")
    orders = [json.loads(l) for l in (rundir / "protocol.jsonl").read_text().splitlines()
              if '"topic":"order"' in l]
    mine = [o for o in orders if sel in o["vehicles"] and o["t"] <= t2]
    want = f"#{mine[-1]['order_seq']} at crossroad {mine[-1]['crossroad']}" if mine else "none yet"
    f.check(b.get("data-selected") == str(sel) and f">vehicle {sel} <" in dom_b and want in dom_b,
            f"car {sel} selected at t={t2}: its panel shows its latest order ({want})")
    # Play at x4 for 4 s of the browser's virtual time: the clock moves on.
    c, _ = dom_status(f"{url}?t={t1}&play=1&speed=4", budget_ms=4000)
    tc = float(c.get("data-t", "nan"))
    f.check(tc > t1 + 2.0, f"playing x4 from t={t1} reached t={c.get('data-t')}")
    # Drawn positions are the trace's (same frame as the map): compare one car with its state.
    if pa:
        k = sorted(pa)[0]
        near = min(trace[int(k)], key=lambda s: abs(s["t"] - t1))
        d = ((near["x"] - pa[k][0]) ** 2 + (near["y"] - pa[k][1]) ** 2) ** 0.5
        f.check(d < 2.0, f"car {k} drawn at {pa[k]}, trace has ({near['x']:.1f}, {near['y']:.1f}) near t={t1}")

    # 5. The screenshot, with a car selected (its info panel and route).
    shot = out / "viewer.png"
    rc, so, se = chromium_run([f"--screenshot={shot}", "--window-size=1400,900"], f"{url}?t={t1}&select=0")
    ok = shot.exists() and shot.stat().st_size > 20000
    size = (0, 0)
    if shot.exists():
        head = shot.read_bytes()[:24]
        if head[:8] == b"\x89PNG\r\n\x1a\n":
            size = struct.unpack(">II", head[16:24])
    f.check(ok and size == (1400, 900), f"screenshot {shot} ({shot.stat().st_size if shot.exists() else 0} bytes, "
                                        f"{size[0]}x{size[1]})")
    print(f"  chromium: 4 page loads in {time.time() - t_chrome:.0f} s")

    # 6. SIGTERM stops the server cleanly.
    viewer.send_signal(signal.SIGTERM)
    try:
        rc = viewer.wait(timeout=10)
    except subprocess.TimeoutExpired:
        rc = None
    f.check(rc == 0, f"deploy/fleet view exits 0 on SIGTERM (got {rc})")
finally:
    if viewer is not None:
        stop(viewer)
    stop_pids(fleet_pids(rundir))
    shutil.rmtree(out / "chromium-profile", ignore_errors=True)
print(f"  test took {time.time() - t_test:.0f} s")
f.finish()
