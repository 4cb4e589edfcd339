"""deploy/fleet view: serve the replay viewer (deploy/viewer/) and one run folder on 127.0.0.1.

The page asks for /api/replay.json, which this module builds once from the run folder:
config.json, summary.json, trace.jsonl decimated to at most MAX_HZ states a second per
vehicle (lower, down to 1 Hz, beyond MAX_STATES states in all; state changes and each
vehicle's last state are always kept) in columns, and
protocol.jsonl reduced to what the viewer shows per vehicle (orders, ACKs, slots, releases,
route edges; speed profiles dropped). The map is DIR/map.geojson, written by coopnav-map
when it is missing. The run folder's own files are served read-only under /run/.
"""
import json
import os
import posixpath
import signal
import subprocess
import sys
import threading
import urllib.parse
from functools import partial
from http.server import SimpleHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

MAX_HZ = 10.0
# Beyond this many states in all, the rate is lowered further (never below 1 Hz) so that the
# page stays responsive on big runs: ~25 MB of JSON.
MAX_STATES = 600_000
GEOJSON = "map.geojson"
# Static obstacles do not exist in the scenario yet; a run folder may carry a list of boxes
# (x, y, theta, length_m, width_m, in the map's local metres) in this file and they are drawn.
STATIC_OBSTACLES = "static_obstacles.json"
OSM_SUFFIXES = (".osm", ".osm.gz", ".osm.bz2", ".osm.pbf", ".pbf")


class ViewerError(Exception):
    """A folder that cannot be viewed, or a map that cannot be exported: one line for the user."""


def check_run_dir(run_dir):
    d = Path(run_dir)
    if not d.is_dir():
        raise ViewerError(f"{d}: no such folder")
    if not (d / "config.json").is_file():
        raise ViewerError(f"{d}: not a run folder (no config.json; make one with deploy/fleet run --out DIR)")
    if not (d / "trace.jsonl").is_file():
        raise ViewerError(f"{d}: no trace.jsonl (was the run made with observer.trace=false?)")
    try:
        return json.loads((d / "config.json").read_text())
    except (OSError, ValueError) as e:
        raise ViewerError(f"{d}/config.json: unreadable ({e})")


def is_osm(map_spec):
    return str(map_spec).lower().endswith(OSM_SUFFIXES)


def ensure_geojson(build_dir, run_dir, cfg, repo):
    """DIR/map.geojson, exported from the run's map by coopnav-map if missing."""
    out = Path(run_dir) / GEOJSON
    if out.is_file() and out.stat().st_size > 0:
        return out
    spec = str(cfg.get("map", ""))
    if not spec:
        raise ViewerError(f"{run_dir}/config.json has no map key")
    if not spec.startswith("grid:") and not Path(spec).exists():
        # A relative path was relative to where deploy/fleet ran; try the repository too.
        if (Path(repo) / spec).exists():
            spec = str(Path(repo) / spec)
        else:
            raise ViewerError(f"map {spec} (from {run_dir}/config.json) not found")
    tool = Path(build_dir) / "bin" / "coopnav-map"
    if not tool.exists():
        raise ViewerError(f"{tool} not found: build first (deploy/fleet run builds), or put {GEOJSON} in {run_dir}")
    tmp = out.with_suffix(".geojson.tmp")
    p = subprocess.run([str(tool), "export", spec, "--geojson", str(tmp)], capture_output=True, text=True)
    if p.returncode != 0:
        tmp.unlink(missing_ok=True)
        last = (p.stderr.strip().splitlines() or ["no output"])[-1]
        raise ViewerError(f"coopnav-map export {spec} failed: {last}")
    tmp.replace(out)
    return out


def decimate_trace(path, max_hz=MAX_HZ):
    """trace.jsonl as columns per vehicle, at most max_hz states a second each."""
    min_dt = 0.95 / max_hz
    states = []  # state names, in order of first appearance
    state_index = {}
    per = {}  # id -> dict of columns
    pending = {}  # id -> last state seen but not kept (so the last one can be kept)
    lines = 0
    with open(path) as f:
        for line in f:
            try:
                r = json.loads(line)
            except ValueError:
                continue  # a line cut short by a stopped observer
            lines += 1
            vid = r["id"]
            st = r.get("state", "?")
            if st not in state_index:
                state_index[st] = len(states)
                states.append(st)
            si = state_index[st]
            v = per.get(vid)
            if v is None:
                v = per[vid] = {"kind": r.get("kind", "agent"), "t": [], "x": [], "y": [], "th": [],
                                "v": [], "st": [], "s": [], "cr": []}
            if v["t"] and r["t"] - v["t"][-1] < min_dt and si == v["st"][-1]:
                pending[vid] = r
                continue
            pending.pop(vid, None)
            _append(v, r, si)
    for vid, r in pending.items():
        _append(per[vid], r, state_index[r.get("state", "?")])
    for v in per.values():
        # States arrive in order per writer, but be safe: sort by time.
        if any(b < a for a, b in zip(v["t"], v["t"][1:])):
            order = sorted(range(len(v["t"])), key=v["t"].__getitem__)
            for k in ("t", "x", "y", "th", "v", "st", "s", "cr"):
                v[k] = [v[k][i] for i in order]
    kept = sum(len(v["t"]) for v in per.values())
    hz = max_hz
    while kept > MAX_STATES and hz > 1.0:
        hz = max(1.0, hz * MAX_STATES / kept * 0.9)
        for v in per.values():
            _thin(v, 0.95 / hz)
        kept = sum(len(v["t"]) for v in per.values())
    return {"states": states, "vehicles": {str(k): per[k] for k in sorted(per)},
            "lines": lines, "kept": kept, "max_hz": round(hz, 2)}


def _thin(v, min_dt):
    """Keep the samples at least min_dt apart, every state change and the last one."""
    keep = []
    for i in range(len(v["t"])):
        if (not keep or i == len(v["t"]) - 1 or v["st"][i] != v["st"][keep[-1]]
                or v["t"][i] - v["t"][keep[-1]] >= min_dt):
            keep.append(i)
    for k in ("t", "x", "y", "th", "v", "st", "s", "cr"):
        v[k] = [v[k][i] for i in keep]


def _append(v, r, si):
    v["t"].append(round(r["t"], 3))
    v["x"].append(round(r["x"], 2))
    v["y"].append(round(r["y"], 2))
    v["th"].append(round(r.get("theta", 0.0), 3))
    v["v"].append(round(r.get("v", 0.0), 2))
    v["st"].append(si)
    v["s"].append(round(r.get("s", 0.0), 1))
    v["cr"].append(r.get("crossroad", -1))


def protocol_events(path):
    """protocol.jsonl reduced to per-vehicle events, each list in time order."""
    ev = {}

    def add(vid, e):
        ev.setdefault(str(vid), []).append(e)

    if not path.is_file():
        return ev
    with open(path) as f:
        for line in f:
            try:
                r = json.loads(line)
            except ValueError:
                continue
            t = round(r.get("t", 0.0), 3)
            topic = r.get("topic")
            if topic == "order":
                vs = r.get("vehicles", [])
                for i, vid in enumerate(vs):
                    add(vid, {"t": t, "k": "order", "cr": r["crossroad"], "owner": r["owner"],
                              "seq": r["order_seq"], "pos": i, "of": len(vs)})
            elif topic == "slots":
                for s in r.get("slots", []):
                    add(s["vehicle"], {"t": t, "k": "slot", "cr": r["crossroad"], "owner": r["owner"],
                                       "seq": r["order_seq"], "rank": s["rank"],
                                       "entry": round(s["t_entry_s"], 2), "exit": round(s["t_exit_s"], 2),
                                       "dyn": bool(s.get("dynamic_obstacle", False))})
            elif topic == "ack":
                add(r["vehicle"], {"t": t, "k": "ack", "cr": r["crossroad"], "seq": r["order_seq"],
                                   "ok": bool(r.get("accepted", True))})
            elif topic == "release":
                add(r["vehicle"], {"t": t, "k": "release", "cr": r["crossroad"], "seq": r["order_seq"]})
            elif topic == "route":
                add(r["vehicle"], {"t": t, "k": "route", "seq": r.get("route_seq", 0),
                                   "edges": r.get("edges", [])})
    for lst in ev.values():
        lst.sort(key=lambda e: e["t"])
    return ev


def read_json(path, default):
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return default


def build_replay(run_dir, cfg):
    d = Path(run_dir)
    return {
        "name": d.resolve().name,
        "config": cfg,
        "summary": read_json(d / "summary.json", {}),
        "osm": is_osm(cfg.get("map", "")),
        "map_url": f"/run/{GEOJSON}",
        "trace": decimate_trace(d / "trace.jsonl"),
        "events": protocol_events(d / "protocol.jsonl"),
        "static_obstacles": read_json(d / STATIC_OBSTACLES, []),
    }


class Handler(SimpleHTTPRequestHandler):
    """/ -> deploy/viewer/, /run/... -> the run folder, /api/replay.json -> build_replay."""

    def __init__(self, *args, viewer_dir, run_dir, replay, **kw):
        self.viewer_dir = viewer_dir
        self.run_dir = run_dir
        self.replay = replay
        super().__init__(*args, directory=str(viewer_dir), **kw)

    def translate_path(self, path):
        clean = path.split("?", 1)[0].split("#", 1)[0]
        norm = posixpath.normpath(urllib.parse.unquote(clean))
        if norm == "/run/security" or norm.startswith("/run/security/"):
            # The run's DDS Security keys (security.enabled) are never served.
            return str(Path(self.run_dir) / "security" / "not-served" / "x")
        if clean.startswith("/run/"):
            base, rest = self.run_dir, clean[len("/run"):]
        else:
            base, rest = self.viewer_dir, clean
        old, self.directory = self.directory, str(base)
        try:
            return super().translate_path(rest)
        finally:
            self.directory = old

    def do_GET(self):
        if self.path.split("?", 1)[0] == "/api/replay.json":
            body = self.replay()
            self.send_response(200)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)
            return
        super().do_GET()

    def end_headers(self):
        self.send_header("Cache-Control", "no-store")
        super().end_headers()

    def log_message(self, fmt, *args):
        pass  # quiet: the URL line is what the user needs


def serve(repo, build_dir, run_dir, port=0, open_browser=False):
    """Serve until SIGINT/SIGTERM; returns the exit status."""
    run_dir = Path(run_dir).resolve()
    cfg = check_run_dir(run_dir)
    ensure_geojson(build_dir, run_dir, cfg, repo)
    viewer_dir = Path(repo) / "deploy" / "viewer"
    if not (viewer_dir / "index.html").is_file():
        raise ViewerError(f"{viewer_dir}/index.html not found")

    cache = {}
    lock = threading.Lock()

    def replay():
        with lock:
            if "body" not in cache:
                cache["body"] = json.dumps(build_replay(run_dir, cfg), separators=(",", ":")).encode()
            return cache["body"]

    handler = partial(Handler, viewer_dir=viewer_dir, run_dir=run_dir, replay=replay)
    try:
        server = ThreadingHTTPServer(("127.0.0.1", port), handler)
    except OSError as e:
        raise ViewerError(f"cannot listen on 127.0.0.1:{port}: {e.strerror}")
    server.daemon_threads = True
    url = f"http://127.0.0.1:{server.server_address[1]}/"
    # Build the replay in the background so that a first page load does not wait for all of it.
    threading.Thread(target=replay, daemon=True).start()
    stop = threading.Event()
    old = {s: signal.signal(s, lambda *_: stop.set()) for s in (signal.SIGINT, signal.SIGTERM)}
    thread = threading.Thread(target=server.serve_forever, kwargs={"poll_interval": 0.2}, daemon=True)
    thread.start()
    print(f"viewer: {url}   (run {run_dir}; Ctrl-C stops)", flush=True)
    if open_browser:
        if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
            import webbrowser
            webbrowser.open(url)
        else:
            print("viewer: no display here; open the address above in a browser", flush=True)
    try:
        while not stop.wait(0.5):
            pass
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)
        for s, h in old.items():
            signal.signal(s, h)
    print("viewer: stopped", flush=True)
    return 0


def _main_for_tests():  # pragma: no cover - python3 deploy/lib/viewer.py DIR prints the replay sizes
    cfg = check_run_dir(sys.argv[1])
    r = build_replay(sys.argv[1], cfg)
    print(json.dumps({"vehicles": len(r["trace"]["vehicles"]), "lines": r["trace"]["lines"],
                      "kept": r["trace"]["kept"], "event_vehicles": len(r["events"])}))


if __name__ == "__main__":
    _main_for_tests()
