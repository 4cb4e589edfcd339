#!/usr/bin/env python3
"""deploy/compare-sumo: the demand of one coopnav run driven by SUMO, side by side.

  deploy/compare-sumo RUN_DIR [--out DIR] [--same-routes] [--step-length S]

RUN_DIR is a deploy/fleet (or deploy/experiment N<n>/run<r>) folder on an OpenStreetMap map.
This converts the same OSM file with netconvert (passenger roads, highway=service opened to
cars as coopnav drives it, otherwise netconvert's defaults, so SUMO's default junction
control: priority / right-before-left / traffic lights where OSM tags them) and gives SUMO the
same vehicles: for each one the origin and destination crossroads of its coopnav route and
the crossroads at the far ends of its first and last lanes (TG nodes carry their OSM node
ids, which netconvert keeps as junction ids: trips fromJunction / viaJunctions / toJunction
with --junction-taz), its coopnav departure time, top speed (dynamic obstacles are slower)
and acceleration. Then it runs SUMO and prints a Markdown table: coopnav's and SUMO's
arrivals and mean % delay, SUMO's delay being timeLoss / (duration - timeLoss) from
tripinfo, coopnav's (trip - free flow) / free flow. Between the first and the last lane SUMO
picks its own fastest route unless --same-routes.

Needs Debian's sumo and sumo-tools (SUMO_HOME=/usr/share/sumo). Without them it prints
"SKIPPED" and exits 0. Works on a run that is still going (only the vehicles that have
departed, departure times from their announced routes). A grid:RxC run has no OSM file:
the comparison needs an OSM map (exit 0 with SKIPPED too).

Writes DIR (default RUN_DIR/sumo): net.net.xml, trips.rou.xml, tripinfo.xml, sumo.log,
comparison.md, comparison.json. Exit status: 0 compared or skipped, 2 bad input, 3 SUMO failed.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(REPO / "deploy" / "lib"))
import fleetlib  # noqa: E402

SUMO_HOME = os.environ.get("SUMO_HOME", "/usr/share/sumo")


def skip(why):
    print(f"[  SKIPPED ] deploy/compare-sumo: {why}")
    sys.exit(0)


def fail(why, code=2):
    print(f"deploy/compare-sumo: {why}", file=sys.stderr)
    sys.exit(code)


def read_jsonl(path):
    out = []
    if Path(path).exists():
        for line in Path(path).read_text(errors="replace").splitlines():
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                pass  # a line being written by a running observer
    return out


def coopnav_demand(run_dir):
    """[{id, kind, depart_s, v_max, from_node, to_node, route_m, result}] from the run's
    announced routes (protocol.jsonl) and per-vehicle results (vehicles/*.json)."""
    routes = {}
    for m in read_jsonl(run_dir / "protocol.jsonl"):
        if m.get("topic") == "route" and m["vehicle"] not in routes:
            routes[m["vehicle"]] = m  # the first announcement: the trip as drawn
    results = {v["vehicle_id"]: v for v in fleetlib.read_json_files(run_dir / "vehicles")}
    demand = []
    for vid, r in sorted(routes.items()):
        res = results.get(vid)
        depart = res["departure_s"] if res else (r["speed_profile"][0][0] if r["speed_profile"] else r["t"])
        demand.append({"id": vid, "kind": r["kind"], "depart_s": max(0.0, depart),
                       "v_max": r["v_max_mps"], "a_max": r["a_max_mps2"], "length": r["vehicle_length_m"],
                       "from_node": r["nodes"][0], "to_node": r["nodes"][-1], "nodes": r["nodes"],
                       "route_m": r["length_m"],
                       "result": res})
    return demand


def tg_nodes(map_path, out):
    """TG node id -> OSM node id, from `coopnav-map export --geojson`."""
    tool = fleetlib.build_dir(REPO) / "bin" / "coopnav-map"
    if not tool.exists():
        fail(f"{tool} not found: build first")
    geo = out / "map.geojson"
    p = subprocess.run([str(tool), "export", map_path, "--geojson", str(geo)], capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"coopnav-map export {map_path}: {p.stderr.strip()}")
    g = json.loads(geo.read_text())
    return {f["properties"]["id"]: f["properties"]["osm_id"] for f in g["features"]
            if f["properties"].get("kind") in ("crossroad", "dead_end")}


def via_nodes(nodes, same_routes):
    """TG nodes SUMO must pass between the origin and the destination. A coopnav trip goes from
    the start of one lane to the end of another, not from node to node: its second and
    next-to-last nodes keep SUMO on the same first and last lanes (a trip that ends on the far
    lane of the street it started on drives out and back in coopnav, not 0 m in SUMO); with
    --same-routes every crossroad of the route."""
    inner = nodes[1:-1]
    if not same_routes and len(inner) > 2:
        inner = [inner[0], inner[-1]]
    return inner


def delay_pct(trip_s, free_s):
    return 100.0 * (trip_s - free_s) / free_s if free_s > 0 else None


def largest(values):
    values = [v for v in values if v is not None]
    return round(max(values), 2) if values else None


def mean(values):
    values = [v for v in values if v is not None]
    return round(statistics.mean(values), 2) if values else None


def main():
    parser = argparse.ArgumentParser(prog="deploy/compare-sumo", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run_dir", metavar="RUN_DIR", help="a deploy/fleet output folder")
    parser.add_argument("--out", metavar="DIR", help="SUMO's files (default RUN_DIR/sumo)")
    parser.add_argument("--same-routes", action="store_true",
                        help="make SUMO drive each coopnav route (its crossroads as viaJunctions), "
                             "not its own fastest route between the same origin and destination")
    parser.add_argument("--step-length", type=float, default=0.1,
                        help="SUMO's step [s] (default 0.1, the coopnav control period order)")
    args = parser.parse_args()

    run_dir = Path(args.run_dir).resolve()
    cfg_file = run_dir / "config.json"
    if not cfg_file.exists():
        fail(f"{run_dir}: no config.json (not a deploy/fleet run folder)")
    cfg = json.loads(cfg_file.read_text())
    map_path = cfg["map"]
    if map_path.startswith("grid:"):
        skip(f"the run is on the built-in city {map_path}, which has no OSM file; the comparison "
             "needs an OSM map (deploy/fleet run --set map=FILE.osm)")
    if not Path(map_path).exists():
        fail(f"the run's map {map_path} is not there")
    missing = [t for t in ("netconvert", "sumo") if not shutil.which(t)]
    if missing or not (Path(SUMO_HOME) / "tools" / "sumolib").is_dir():
        skip(f"SUMO not installed ({', '.join(missing) or 'sumolib'} missing): "
             "apt-get install sumo sumo-tools")
    sys.path.insert(0, str(Path(SUMO_HOME) / "tools"))
    import sumolib  # noqa: E402

    out = Path(args.out).resolve() if args.out else run_dir / "sumo"
    out.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "SUMO_HOME": SUMO_HOME}
    demand = coopnav_demand(run_dir)
    if not demand:
        fail(f"{run_dir}/protocol.jsonl has no route announcements (observer.trace off, or nobody departed yet)")
    osm_of = tg_nodes(map_path, out)

    net_file = out / "net.net.xml"
    # coopnav drives highway=service (not parking aisles, which netconvert drops too); SUMO's
    # OSM type map keeps it for delivery vehicles only: let passenger cars use it as well.
    types_file = out / "service-for-cars.typ.xml"
    types_file.write_text('<types>\n  <type id="highway.service" numLanes="1" speed="5.56" priority="1" '
                          'oneway="false" allow="passenger delivery pedestrian bicycle"/>\n</types>\n')
    p = subprocess.run(["netconvert", "--osm-files", map_path,
                        "--type-files", f"{SUMO_HOME}/data/typemap/osmNetconvert.typ.xml,{types_file}",
                        "--keep-edges.by-vclass", "passenger", "-o", str(net_file)],
                       capture_output=True, text=True, env=env)
    (out / "netconvert.log").write_text(p.stdout + p.stderr)
    if p.returncode != 0:
        fail(f"netconvert failed (see {out}/netconvert.log)", 3)
    net = sumolib.net.readNet(str(net_file))

    unmapped = []
    root = ET.Element("routes")
    types = {}
    trips = []
    for d in demand:
        a, b = str(osm_of.get(d["from_node"], "")), str(osm_of.get(d["to_node"], ""))
        if not all(net.hasNode(str(osm_of.get(n, ""))) for n in
                   [d["from_node"], d["to_node"]] + via_nodes(d["nodes"], args.same_routes)):
            unmapped.append(d["id"])
            continue
        key = (round(d["v_max"], 3), d["a_max"], d["length"])
        if key not in types:
            types[key] = f"t{len(types)}"
            ET.SubElement(root, "vType", id=types[key], vClass="passenger", maxSpeed=f"{key[0]}",
                          accel=f"{key[1]}", decel=f"{key[1]}", length=f"{key[2]}", sigma="0",
                          speedFactor="1", speedDev="0")
        trips.append((d["depart_s"], d, a, b, types[key]))
    for depart, d, a, b, t in sorted(trips, key=lambda x: (x[0], x[1]["id"])):
        attrs = {}
        via = via_nodes(d["nodes"], args.same_routes)
        if via:
            attrs["viaJunctions"] = " ".join(str(osm_of[n]) for n in via)
        ET.SubElement(root, "trip", id=f"{d['kind']}-{d['id']}", type=t, depart=f"{depart:.2f}",
                      fromJunction=a, toJunction=b, departLane="best", departSpeed="0", **attrs)
    ET.indent(root)
    trips_file = out / "trips.rou.xml"
    ET.ElementTree(root).write(trips_file, encoding="unicode")

    tripinfo = out / "tripinfo.xml"
    stats_file = out / "statistics.xml"
    cmd = ["sumo", "-n", str(net_file), "-r", str(trips_file), "--junction-taz",
           "--step-length", str(args.step_length), "--tripinfo-output", str(tripinfo),
           "--statistic-output", str(stats_file), "--no-step-log", "--ignore-route-errors",
           "--seed", str(cfg["fleet.seed"])]
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    (out / "sumo.log").write_text(" ".join(cmd) + "\n" + p.stdout + p.stderr)
    if p.returncode != 0:
        fail(f"sumo failed (exit {p.returncode}, see {out}/sumo.log)", 3)

    infos = {t.get("id"): t for t in ET.parse(tripinfo).getroot().iter("tripinfo")}
    teleports = None
    if stats_file.exists():
        tp = ET.parse(stats_file).getroot().find("teleports")
        teleports = int(tp.get("total")) if tp is not None else None

    def sumo_side(kind):
        ids = [f"{d['kind']}-{d['id']}" for _, d, _, _, _ in trips if d["kind"] == kind]
        arrived = [infos[i] for i in ids if i in infos]
        delays = [delay_pct(float(t.get("duration")), float(t.get("duration")) - float(t.get("timeLoss")))
                  for t in arrived]
        return {"vehicles": len(ids), "arrived": len(arrived), "mean_delay_pct": mean(delays),
                "max_delay_pct": largest(delays),
                "mean_trip_s": mean([float(t.get("duration")) for t in arrived]),
                "mean_route_m": mean([float(t.get("routeLength")) for t in arrived])}

    compared = {d["id"] for _, d, _, _, _ in trips}

    def coopnav_side(kind):
        mine = [d for d in demand if d["kind"] == kind and d["id"] in compared]
        arrived = [d["result"] for d in mine if d["result"] and d["result"]["arrived"]]
        delays = [delay_pct(v["trip_s"], v["free_flow_s"]) for v in arrived]
        return {"vehicles": len(mine), "arrived": len(arrived), "mean_delay_pct": mean(delays),
                "max_delay_pct": largest(delays),
                "mean_trip_s": mean([v["trip_s"] for v in arrived]),
                "mean_route_m": mean([d["route_m"] for d in mine if d["result"] and d["result"]["arrived"]])}

    # Trips whose SUMO route is more than 10 % longer or shorter than coopnav's (a turn SUMO's
    # net does not allow, e.g. an OSM turn restriction coopnav ignores, makes it detour).
    detours = []
    for _, d, _, _, _ in trips:
        t = infos.get(f"{d['kind']}-{d['id']}")
        if t is not None and d["route_m"] > 0 and abs(float(t.get("routeLength")) / d["route_m"] - 1.0) > 0.1:
            detours.append(d["id"])

    summary_file = run_dir / "summary.json"
    summary = json.loads(summary_file.read_text()) if summary_file.exists() else {}
    result = {"run_dir": str(run_dir), "map": map_path, "seed": cfg["fleet.seed"],
              "vehicles_in_run": cfg["fleet.vehicles"], "vehicles_compared": len(trips),
              "unmapped": unmapped, "route_length_off_10pct": detours, "step_length_s": args.step_length, "same_routes": args.same_routes, "teleports": teleports,
              "coopnav": {k: coopnav_side(k) for k in ("agent", "dynamic")},
              "sumo": {k: sumo_side(k) for k in ("agent", "dynamic")},
              "coopnav_collisions": summary.get("collisions")}
    (out / "comparison.json").write_text(json.dumps(result, indent=2) + "\n")

    c, s = result["coopnav"], result["sumo"]
    rows = [
        ("agents arrived", f"{c['agent']['arrived']}/{c['agent']['vehicles']}",
         f"{s['agent']['arrived']}/{s['agent']['vehicles']}"),
        ("dynamic obstacles arrived", f"{c['dynamic']['arrived']}/{c['dynamic']['vehicles']}",
         f"{s['dynamic']['arrived']}/{s['dynamic']['vehicles']}"),
        ("mean % delay, agents", c["agent"]["mean_delay_pct"], s["agent"]["mean_delay_pct"]),
        ("max % delay, agents", c["agent"]["max_delay_pct"], s["agent"]["max_delay_pct"]),
        ("mean % delay, dynamic obstacles", c["dynamic"]["mean_delay_pct"], s["dynamic"]["mean_delay_pct"]),
        ("mean trip s, agents", c["agent"]["mean_trip_s"], s["agent"]["mean_trip_s"]),
        ("mean route m, agents", c["agent"]["mean_route_m"], s["agent"]["mean_route_m"]),
        ("collisions / teleports", f"{result['coopnav_collisions']} collisions",
         f"{teleports} teleports"),
    ]
    lines = [f"Same demand: {len(trips)} of the run's {cfg['fleet.vehicles']} vehicles "
             f"(seed {cfg['fleet.seed']}, {Path(map_path).name}); SUMO step {args.step_length} s, "
             f"default junction control, "
             f"{'the coopnav routes' if args.same_routes else 'its own routes between the same first and last lanes'}.", "",
             "| | coopnav | SUMO |", "|---|---|---|"]
    na = lambda v: "n/a" if v is None else v
    lines += [f"| {name} | {na(a)} | {na(b)} |" for name, a, b in rows]
    still = [d["id"] for d in demand if d["result"] is None]
    if still:
        lines += ["", f"coopnav still running or without a result file: vehicles {still} (counted as not arrived)"]
    if detours:
        lines += ["", f"SUMO route length more than 10 % off coopnav's for {len(detours)} of {len(trips)} "
                      f"vehicles: {detours}"]
    if unmapped:
        lines += ["", f"Left out (a crossroad of the trip is not a SUMO junction): vehicles {unmapped}"]
    (out / "comparison.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"\n(SUMO files in {out})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except fleetlib.ConfigError as e:
        fail(str(e))
