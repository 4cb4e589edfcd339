#!/usr/bin/env python3
"""deploy/experiment: the study's sweep (MISSION.md "Evaluation", thesis Figures 6.3 and 6.4).

  deploy/experiment [--n 10,25,50,100,150,200,250] [--runs 10] [--map MAP] [--vendor V]
                    [--set KEY=VALUE]... [--config FILE]... [--seed BASE] [--time-scale auto|X]
                    [--out DIR] [--no-build]
  deploy/experiment --tables-only --out DIR

For each fleet size N and run r = 0..R-1 this runs one fleet (as `deploy/fleet run`, in
DIR/N<N>/run<r>) with fleet.vehicles=N and fleet.seed=BASE+r (the same R seeds for every N), the
configuration's dynamic-obstacle share (fleet.dynamic_ratio, default 25 %). After every run it
rewrites:

  DIR/results.csv   one row per run: N, run, seed, vendor, map, status, then every field of the
                    run's summary.json flattened (messages.<topic>.<counter>, exit codes as text)
  DIR/results.md    the study's nine features per N, mean +- standard deviation (min-max) over
                    the runs, and which summary field each feature is
  DIR/runs.json     the same rows unflattened (--tables-only rebuilds everything from it)

and once the sweep ends (or is interrupted), the plots:

  DIR/features.png/.svg       the features against N (Fig. 6.3 analogue)
  DIR/coordination.png/.svg   agents by coordination type per N (Fig. 6.4 analogue)

A run that fails (an agent not arrived, a collision, a timeout, a process that died) is kept
with its status; the averages use every finished run (status ok or failed:...), not the
interrupted ones. Ctrl-C stops the current fleet cleanly (deploy/fleet's handling) and writes
the tables for the runs finished so far.

Time: fleet.time_scale is min(1, 50/N) per N unless --time-scale X or --set fleet.time_scale=X
is given (2 cores cannot drive 100+ vehicle processes in real time); fleet.timeout_s is sized
from N, vehicle.max_trip_s (or the trip bound fleet.max_route_m) and the time scale unless
--set fleet.timeout_s is given. Both are
recorded per run (columns time_scale and timeout_s).

Exit status: 0 every run ok, 1 some run failed, 2 bad arguments/configuration, 130 interrupted.
"""
import argparse
import csv
import json
import math
import signal
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(REPO / "deploy" / "lib"))
import fleetlib  # noqa: E402

DEFAULT_N = [10, 25, 50, 100, 150, 200, 250]

# The study's nine features (MISSION.md "Evaluation") -> summary.json fields (deploy/lib/fleetlib.py).
FEATURES = [
    ("(1) possible conflicts", "possible_conflicts",
     "sum over the crossroad owners of their alarms: priority decisions in which two vehicles' "
     "earliest arrival windows (or one and a granted slot) overlap, widened by the priority gap"),
    ("(2) crossroad coordinations / agent", "crossroad_coordinations_per_agent",
     "mean over the agents of the crossroad coordinations each took part in"),
    ("(3) platoon coordinations / agent", "platoon_coordinations_per_agent",
     "mean over the agents of the platoons each joined"),
    ("(4) mean delay %", "mean_delay_pct",
     "mean over the arrived agents of 100 (trip - free flow) / free flow, free flow = alone at "
     "v_max on the same route (max_delay_pct is the largest)"),
    ("(5) crossroad coordination time, mean s", "mean_crossroad_coordination_s",
     "total time the agents spent in crossroad coordination / number of coordinations"),
    ("(5) crossroad coordination time, max s", "max_crossroad_coordination_s",
     "longest single crossroad coordination of any agent"),
    ("(6) agents with no coordination", "agents_no_coordination", "count of agents"),
    ("(7) agents with crossroad coordination only", "agents_crossroad_only", "count of agents"),
    ("(8) agents with platooning only", "agents_platoon_only", "count of agents"),
    ("(9) agents with both", "agents_both", "count of agents"),
]
TYPES = [("free", "agents_no_coordination"), ("crossing", "agents_crossroad_only"),
         ("platooning", "agents_platoon_only"), ("both", "agents_both")]
COLOURS = {"free": "#9e9e9e", "crossing": "#1f77b4", "platooning": "#2ca02c", "both": "#ff7f0e"}
LEAD = ["n", "run", "seed", "vendor", "map", "status", "time_scale", "timeout_s", "run_wall_s",
        "fleet_dir"]


def parse_n(text):
    try:
        ns = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"--n {text}: expected comma-separated integers")
    if not ns or any(n < 1 for n in ns):
        raise argparse.ArgumentTypeError(f"--n {text}: expected positive integers")
    return ns


def set_keys(sets):
    return {s.split("=", 1)[0].strip() for s in sets}


def auto_time_scale(n):
    return round(min(1.0, 50.0 / n), 2)


def auto_timeout_s(cfg, n, time_scale):
    """Wall seconds after sim time 0 (fleet.timeout_s counts from there): the departures of all
    N vehicles, then the longest a trip may take: vehicle.max_trip_s (after which a vehicle
    gives up by itself), or three times the trip bound fleet.max_route_m at top speed when that
    is shorter. The vehicles' own give-up, not this timeout, ends a run with a stuck car."""
    trip = cfg["vehicle.max_trip_s"]
    if cfg["fleet.max_route_m"] > 0:
        trip = min(trip, 3.0 * cfg["fleet.max_route_m"] / cfg["vehicle.v_max_mps"])
    sim = n * cfg["fleet.departure_spacing_s"] + trip
    return math.ceil(30.0 + sim / time_scale)


def status_of(summary):
    if summary.get("interrupted"):
        return "interrupted"
    if summary.get("success"):
        return "ok"
    why = []
    if summary.get("timed_out"):
        why.append("timed_out")
    if summary.get("collisions") is None:
        why.append("no_observer_result")
    elif summary.get("collisions"):
        why.append("collisions")
    if summary.get("arrived", 0) < summary.get("agents", 0):
        why.append("not_all_arrived")
    if summary.get("missing_results"):
        why.append("missing_results")
    if summary.get("exit_codes"):
        why.append("nonzero_exits")
    return "failed:" + "+".join(why or ["unknown"])


def flatten(summary):
    flat = {}
    for key, value in summary.items():
        if key == "messages":
            for topic in sorted(value):
                for counter in sorted(value[topic]):
                    flat[f"messages.{topic}.{counter}"] = value[topic][counter]
        elif key == "exit_codes":
            flat[key] = ";".join(f"{k}={v}" for k, v in sorted(value.items()))
        elif isinstance(value, list):
            flat[key] = ";".join(str(v) for v in value)
        elif value is None:
            flat[key] = ""
        else:
            flat[key] = value
    return flat


def write_csv(rows, path):
    columns = list(LEAD)
    for row in rows:
        for key in flatten(row.get("summary", {})):
            if key not in columns:
                columns.append(key)
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, restval="")
        w.writeheader()
        for row in rows:
            flat = flatten(row.get("summary", {}))
            flat.update({k: row.get(k, "") for k in LEAD})
            w.writerow(flat)
    tmp.replace(path)


def finished(row):
    return row["status"] == "ok" or row["status"].startswith("failed:")


def stats(values):
    values = [v for v in values if v is not None]
    if not values:
        return None
    return {"mean": statistics.mean(values), "std": statistics.stdev(values) if len(values) > 1 else 0.0,
            "min": min(values), "max": max(values), "count": len(values)}


def fmt(st, digits=2):
    if st is None:
        return "n/a"
    text = f"{st['mean']:.{digits}f} ± {st['std']:.{digits}f}"
    if st["count"] > 1:
        text += f" ({st['min']:.{digits}f}–{st['max']:.{digits}f})"
    return text


def per_n(rows):
    """{N: [summaries of the finished runs]} in N order, plus every N that has any row."""
    out = {}
    for row in rows:
        out.setdefault(row["n"], [])
        if finished(row):
            out[row["n"]].append(row["summary"])
    return dict(sorted(out.items()))


def type_shares(summary):
    agents = summary.get("agents") or 0
    return {name: (100.0 * summary[field] / agents if agents else None) for name, field in TYPES}


def write_markdown(rows, meta, path):
    groups = per_n(rows)
    lines = ["# coopnav experiment", ""]
    lines.append(f"Map `{meta['map']}`, vendor `{meta['vendor']}`, {meta['runs']} run(s) per N, "
                 f"seeds {meta['seed']}..{meta['seed'] + meta['runs'] - 1} (run r uses seed {meta['seed']} + r, "
                 f"the same for every N), dynamic-obstacle share {meta['dynamic_ratio']:.0%}. "
                 f"Extra settings: {', '.join(f'`{s}`' for s in meta['sets']) or 'none'}.")
    lines.append("")
    lines.append("Cells: mean ± standard deviation (min–max) over the finished runs of that N "
                 "(status ok or failed; interrupted runs are left out). Every run, failed or not, "
                 "is a row of results.csv.")
    lines.append("")
    lines.append("## Runs")
    lines.append("")
    lines.append("| N | runs finished (ok / failed) | interrupted or error | agents + dynamic | "
                 "agents arrived | collisions (total) | time scale | real-time factor | wall s per run |")
    lines.append("|---|---|---|---|---|---|---|---|---|")
    for n, summaries in groups.items():
        mine = [r for r in rows if r["n"] == n]
        ok = sum(1 for r in mine if r["status"] == "ok")
        failed = sum(1 for r in mine if r["status"].startswith("failed:"))
        other = len(mine) - ok - failed
        agents = summaries[0]["agents"] if summaries else "?"
        dyn = summaries[0]["dynamic_obstacles"] if summaries else "?"
        arrived = sum(s["arrived"] for s in summaries)
        total_agents = sum(s["agents"] for s in summaries)
        collisions = sum(s["collisions"] or 0 for s in summaries)
        scales = sorted({r["time_scale"] for r in mine})
        lines.append(f"| {n} | {ok + failed} ({ok} / {failed}) | {other} | {agents} + {dyn} | "
                     f"{arrived}/{total_agents} | {collisions} | {', '.join(str(x) for x in scales)} | "
                     f"{fmt(stats([s['real_time_factor'] for s in summaries]))} | "
                     f"{fmt(stats([r['run_wall_s'] for r in mine if finished(r)]), 0)} |")
    failed_rows = [r for r in rows if r["status"] != "ok"]
    if failed_rows:
        lines.append("")
        lines.append("Runs not ok: " + "; ".join(f"N={r['n']} run {r['run']} (seed {r['seed']}): {r['status']}"
                                                for r in failed_rows) + ".")
    lines.append("")
    lines.append("## The nine features")
    lines.append("")
    ns = list(groups)
    lines.append("| feature | " + " | ".join(f"N = {n}" for n in ns) + " |")
    lines.append("|---" * (len(ns) + 1) + "|")
    for name, field, _ in FEATURES:
        digits = 0 if field == "possible_conflicts" else 1 if field.startswith("agents_") else 2
        cells = [fmt(stats([s.get(field) for s in groups[n]]), digits) for n in ns]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("## Agents by coordination type, % of the agents (Fig. 6.4 analogue)")
    lines.append("")
    lines.append("| N | " + " | ".join(name for name, _ in TYPES) + " | max delay % |")
    lines.append("|---" * (len(TYPES) + 2) + "|")
    for n, summaries in groups.items():
        shares = [type_shares(s) for s in summaries]
        cells = [fmt(stats([sh[name] for sh in shares]), 1) for name, _ in TYPES]
        cells.append(fmt(stats([s.get("max_delay_pct") for s in summaries]), 1))
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("## Which summary field each feature is")
    lines.append("")
    lines.append("| feature | summary.json / results.csv column | definition |")
    lines.append("|---|---|---|")
    for name, field, what in FEATURES:
        lines.append(f"| {name} | `{field}` | {what} |")
    lines.append("")
    lines.append("All nine features are measured. Differences from the study: feature (4) is over "
                 "the agents that arrived only (a run where some did not is marked failed); the "
                 "study's possible conflicts (1) are counted here as the owners' alarms, once per "
                 "priority decision with an overlap, not once per vehicle pair; this project runs "
                 "all three layers (the study only the CDL), so platooning (3, 8, 9) is nonzero.")
    lines.append("")
    lines.append("Plots: features.png / features.svg (features against N, error bars = standard "
                 "deviation), coordination.png / coordination.svg (agents by coordination type).")
    tmp = path.with_suffix(".md.tmp")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)


# A fleet where fewer of its agents arrived than this [%] is drawn as collapsed in the plots.
COLLAPSED_ARRIVED_PCT = 50.0


def write_plots(rows, meta, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = {n: s for n, s in per_n(rows).items() if s}
    if not groups:
        return []
    ns = list(groups)

    def series(field):
        st = [stats([s.get(field) for s in groups[n]]) for n in ns]
        return ([x["mean"] if x else math.nan for x in st], [x["std"] if x else 0.0 for x in st])

    title = f"{Path(meta['map']).name if not meta['map'].startswith('grid:') else meta['map']}, " \
            f"{meta['vendor']}, {meta['runs']} run(s) per N"
    # Where most agents did not arrive (a collapsed fleet) the features describe the few that
    # did, not the coordination: such N are shaded, and say so.
    arrived = [statistics.mean(100.0 * s["arrived"] / s["agents"] for s in groups[n] if s["agents"]) for n in ns]
    collapsed = [n for n, a in zip(ns, arrived) if a < COLLAPSED_ARRIVED_PCT]
    pad = max(1.0, 0.07 * (max(ns) - min(ns)))

    def shade(ax):
        for n in collapsed:
            ax.axvspan(n - pad / 2, n + pad / 2, color="0.85", zorder=0)

    fig, axes = plt.subplots(2, 3, figsize=(14, 8.5))
    panels = [
        ("(1) possible conflicts", [("possible_conflicts", "alarms per run")], "count"),
        ("(2), (3) coordinations per agent", [("crossroad_coordinations_per_agent", "crossroad"),
                                             ("platoon_coordinations_per_agent", "platoon")], "per agent"),
        ("(4) delay vs free flow", [("mean_delay_pct", "mean"), ("max_delay_pct", "max")], "%"),
        ("(5) time in crossroad coordination", [("mean_crossroad_coordination_s", "mean"),
                                               ("max_crossroad_coordination_s", "max")], "s"),
    ]
    for ax, (name, fields, unit) in zip(axes.flat, panels):
        for field, label in fields:
            mean, std = series(field)
            ax.errorbar(ns, mean, yerr=std, marker="o", capsize=4, label=label)
        ax.set_title(name)
        ax.set_xlabel("vehicles N")
        ax.set_ylabel(unit)
        ax.grid(True, alpha=0.3)
        ax.set_ylim(bottom=0)
        if len(fields) > 1:
            ax.legend()
    ax = axes.flat[4]
    for name, field in TYPES:
        st = [stats([type_shares(s)[name] for s in groups[n]]) for n in ns]
        ax.errorbar(ns, [x["mean"] for x in st], yerr=[x["std"] for x in st], marker="o", capsize=4,
                    label=name, color=COLOURS[name])
    ax.set_title("(6)-(9) agents by coordination type")
    ax.set_xlabel("vehicles N")
    ax.set_ylabel("% of the agents")
    ax.set_ylim(0, 100)
    ax.grid(True, alpha=0.3)
    ax.legend()
    ax = axes.flat[5]
    rtf = [statistics.mean(s["real_time_factor"] for s in groups[n]) for n in ns]
    collisions = [sum(s["collisions"] or 0 for s in groups[n]) for n in ns]
    ax.plot(ns, arrived, marker="o", markersize=11, markerfacecolor="none", linewidth=2.5,
            label="agents arrived %")
    ax.plot(ns, [100.0 * r for r in rtf], marker="s", linestyle="--", label="real-time factor x 100")
    ax.set_ylim(0, 110)
    for n, c in zip(ns, collisions):
        ax.annotate(f"{c}", (n, 4), ha="center", fontsize=8, color="red" if c else "0.3")
    ax.set_title("run health (numbers at the bottom: collisions, all runs)", fontsize=10)
    ax.set_xlabel("vehicles N")
    ax.set_ylabel("%")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="center left")
    for a in axes.flat:
        a.set_xticks(ns)
        a.set_xlim(min(ns) - pad, max(ns) + pad)
        shade(a)
    note = (f"\nshaded: N where under {COLLAPSED_ARRIVED_PCT:.0f} % of the agents arrived (the features "
            "there cover only those that did)") if collapsed else ""
    fig.suptitle(f"coopnav: the study's features against the fleet size ({title}){note}")
    fig.tight_layout()
    files = []
    for ext in ("png", "svg"):
        p = out / f"features.{ext}"
        fig.savefig(p, dpi=110)
        files.append(p)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(max(6.0, 1.2 * len(ns) + 3), 5))
    x = list(range(len(ns)))
    bottom = [0.0] * len(ns)
    for name, _ in TYPES:
        share = [statistics.mean(type_shares(s)[name] for s in groups[n] if s["agents"]) for n in ns]
        bars = ax.bar(x, share, bottom=bottom, label=name, color=COLOURS[name], width=0.6,
                      hatch=["//" if n in collapsed else "" for n in ns])
        for b, v, base in zip(bars, share, bottom):
            if v >= 4.0:
                ax.text(b.get_x() + b.get_width() / 2, base + v / 2, f"{v:.0f}%", ha="center",
                        va="center", fontsize=8)
        bottom = [b + v for b, v in zip(bottom, share)]
    ax.set_xticks(x)
    ax.set_xticklabels([f"{n}\n({groups[n][0]['agents']} agents)" + ("\ncollapsed" if n in collapsed else "")
                        for n in ns])
    ax.set_xlabel(f"vehicles N ({100 * (1 - meta['dynamic_ratio']):.0f} % agents, the rest dynamic obstacles)")
    ax.set_ylabel("% of the agents (mean over runs)")
    ax.set_ylim(0, 100)
    ax.set_title(f"Agents by coordination type ({title})", fontsize=10)
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    for ext in ("png", "svg"):
        p = out / f"coordination.{ext}"
        fig.savefig(p, dpi=110)
        files.append(p)
    plt.close(fig)
    return files


def write_all(rows, meta, out):
    (out / "runs.json").write_text(json.dumps({"meta": meta, "rows": rows}, indent=1) + "\n")
    write_csv(rows, out / "results.csv")
    write_markdown(rows, meta, out / "results.md")


def estimate_left(rows, todo, scale_for):
    """Wall seconds for the runs still to do: the mean of the finished runs of the same N, else
    of all finished runs rescaled by their time scale (a run lasts about as long as its longest
    trip, which depends on the map more than on N)."""
    walls = {}
    for r in rows:
        if r.get("run_wall_s"):
            walls.setdefault(r["n"], []).append((r["run_wall_s"], r["time_scale"]))
    if not walls:
        return 0.0
    every = [w * ts for ws in walls.values() for w, ts in ws]
    total = 0.0
    for n, _ in todo:
        if n in walls:
            total += statistics.mean(w for w, _ in walls[n])
        else:
            total += statistics.mean(every) / scale_for(n)
    return total


def hms(s):
    s = int(max(0, s))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"


def main():
    parser = argparse.ArgumentParser(prog="deploy/experiment", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=parse_n, default=DEFAULT_N, metavar="N1,N2,...",
                        help=f"fleet sizes (default {','.join(map(str, DEFAULT_N))})")
    parser.add_argument("--runs", type=int, default=10, metavar="R", help="runs per N (default 10)")
    parser.add_argument("--map", help="map: grid:RxC or an OSM file (default: the configuration's)")
    parser.add_argument("--vendor", choices=["fastdds", "cyclonedds", "mixed"],
                        help="DDS vendor (default: the configuration's)")
    parser.add_argument("--config", action="append", default=[], metavar="FILE",
                        help="YAML file over the defaults (repeatable), as deploy/fleet")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                        help="override one key for every run (repeatable), as deploy/fleet")
    parser.add_argument("--seed", type=int, default=1, metavar="BASE",
                        help="run r of every N uses fleet.seed=BASE+r (default 1)")
    parser.add_argument("--time-scale", default="auto", metavar="auto|X",
                        help="fleet.time_scale: auto = min(1, 50/N), or a number for every N")
    parser.add_argument("--out", metavar="DIR", help="output folder (default runs/experiment-<time>)")
    parser.add_argument("--no-build", action="store_true",
                        help="do not install packages or build first")
    parser.add_argument("--tables-only", action="store_true",
                        help="run nothing: rewrite the tables and plots of --out DIR from its runs.json")
    args = parser.parse_args()

    if args.tables_only:
        if not args.out or not (Path(args.out) / "runs.json").exists():
            parser.error("--tables-only needs --out DIR with a runs.json")
        out = Path(args.out)
        data = json.loads((out / "runs.json").read_text())
        write_all(data["rows"], data["meta"], out)
        for f in write_plots(data["rows"], data["meta"], out):
            print(f"wrote {f}", file=sys.stderr)
        print((out / "results.md").read_text())
        return 0

    if args.runs < 1:
        parser.error("--runs must be at least 1")
    keys = set_keys(args.sets)
    for reserved in ("fleet.vehicles", "fleet.seed"):
        if reserved in keys:
            parser.error(f"--set {reserved}: the sweep sets it (use --n / --seed)")
    user_scale = None
    if args.time_scale != "auto":
        try:
            user_scale = float(args.time_scale)
        except ValueError:
            parser.error(f"--time-scale {args.time_scale}: expected auto or a number")
    if "fleet.time_scale" in keys and user_scale is not None:
        parser.error("give the time scale once: --time-scale or --set fleet.time_scale")
    sets = list(args.sets)
    if args.map:
        sets.append(f"map={args.map}")
    if args.vendor:
        sets.append(f"dds.vendor={args.vendor}")
    out = Path(args.out) if args.out else REPO / "runs" / time.strftime("experiment-%Y%m%d-%H%M%S")
    out = out.resolve()

    # Validate once before anything starts (bad map, bad key): exit 2 as deploy/fleet.
    base_cfg = fleetlib.effective_config(REPO, args.config, sets + [f"fleet.vehicles={max(args.n)}"])
    if not base_cfg["map"].startswith("grid:") and not Path(base_cfg["map"]).exists():
        raise fleetlib.ConfigError(f"map {base_cfg['map']}: file not found")
    out.mkdir(parents=True, exist_ok=True)
    meta = {"map": base_cfg["map"], "vendor": base_cfg["dds.vendor"], "runs": args.runs,
            "seed": args.seed, "n": args.n, "sets": args.sets, "configs": args.config,
            "dynamic_ratio": base_cfg["fleet.dynamic_ratio"], "time_scale": args.time_scale,
            "started": time.strftime("%Y-%m-%d %H:%M:%S")}
    plan = [(n, r) for n in args.n for r in range(args.runs)]
    rows = []
    stop = []

    def on_signal(signum, _frame):
        stop.append(signum)
        print("\ndeploy/experiment: stopping after the current run (tables are written)", file=sys.stderr)

    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, on_signal)
    t0 = time.time()

    def planned_scale(m):
        if "fleet.time_scale" in keys:
            return base_cfg["fleet.time_scale"]
        return user_scale if user_scale is not None else auto_time_scale(m)

    print(f"deploy/experiment: {len(plan)} runs ({', '.join(map(str, args.n))} vehicles x {args.runs}) "
          f"on {meta['map']}, {meta['vendor']}, into {out}", file=sys.stderr, flush=True)
    config_error = []
    for k, (n, r) in enumerate(plan):
        if stop or config_error:
            break
        seed = args.seed + r
        run_sets = sets + [f"fleet.vehicles={n}", f"fleet.seed={seed}"]
        scale = user_scale
        if "fleet.time_scale" not in keys:
            scale = scale if scale is not None else auto_time_scale(n)
            run_sets.append(f"fleet.time_scale={scale}")
        cfg = fleetlib.effective_config(REPO, args.config, run_sets)
        scale = cfg["fleet.time_scale"]
        if "fleet.timeout_s" not in keys:
            run_sets.append(f"fleet.timeout_s={auto_timeout_s(cfg, n, scale)}")
            cfg["fleet.timeout_s"] = auto_timeout_s(cfg, n, scale)
        fleet_dir = out / f"N{n}" / f"run{r}"
        row = {"n": n, "run": r, "seed": seed, "vendor": cfg["dds.vendor"], "map": cfg["map"],
               "status": "error", "time_scale": scale, "timeout_s": cfg["fleet.timeout_s"],
               "run_wall_s": None, "fleet_dir": str(fleet_dir.relative_to(out))}
        print(f"[{k + 1}/{len(plan)}] N={n} run {r} seed {seed} time scale {scale} "
              f"timeout {cfg['fleet.timeout_s']:.0f} s ...", file=sys.stderr, flush=True)
        t_run = time.time()
        try:
            summary = fleetlib.run_fleet(REPO, args.config, run_sets, fleet_dir, quiet=True)
            row["summary"] = summary
            row["status"] = status_of(summary)
            if summary.get("interrupted"):
                stop.append(signal.SIGINT)
        except fleetlib.ConfigError as e:
            # The same configuration would fail every further run: record it and stop (exit 2).
            row["status"] = f"error:config: {e}"
            config_error.append(str(e))
        except Exception as e:  # a broken result file must not lose the sweep
            row["status"] = f"error:{type(e).__name__}: {e}"
        row["run_wall_s"] = round(time.time() - t_run, 1)
        rows.append(row)
        write_all(rows, meta, out)
        elapsed = time.time() - t0
        left = estimate_left(rows, plan[k + 1:], planned_scale)
        s = row.get("summary", {})
        detail = (f"arrived {s.get('arrived')}/{s.get('agents')}, collisions {s.get('collisions')}, "
                  f"delay {s.get('mean_delay_pct')} %") if s else ""
        print(f"[{k + 1}/{len(plan)}] N={n} run {r}: {row['status']} {detail} in {row['run_wall_s']:.0f} s; "
              f"elapsed {hms(elapsed)}, about {hms(left)} left", file=sys.stderr, flush=True)
    try:
        files = write_plots(rows, meta, out)
    except ImportError as e:
        files = []
        print(f"deploy/experiment: no plots ({e}); install python3-matplotlib (deploy/install-deps.sh)",
              file=sys.stderr)
    print((out / "results.md").read_text())
    print(f"wrote {out / 'results.csv'}, {out / 'results.md'}" +
          "".join(f", {f.name}" for f in files), file=sys.stderr)
    if config_error:
        print(f"deploy/experiment: {config_error[0]} (stopped after {len(rows)} of {len(plan)} runs)",
              file=sys.stderr)
        return 2
    if stop:
        print(f"deploy/experiment: interrupted after {len(rows)} of {len(plan)} runs", file=sys.stderr)
        return 130
    return 0 if all(r["status"] == "ok" for r in rows) else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except fleetlib.ConfigError as e:
        print(f"deploy/experiment: {e}", file=sys.stderr)
        sys.exit(2)
