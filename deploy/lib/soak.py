#!/usr/bin/env python3
"""deploy/soak: the promise under faults -- lost, late, duplicated or reordered messages may
make vehicles slower, never make them collide, and no agent is lost.

  deploy/soak [--vendors fastdds,cyclonedds,mixed] [--minutes 10] [--vehicles 60]
              [--map grid:4x4] [--drop 0.2] [--delay-ms 0,300] [--duplicate 0.05]
              [--reorder 0.05] [--topics all] [--no-baseline | --baseline-only]
              [--network loopback|netns] [--vehicle-namespaces 2] [--injection app|netem]
              [--set KEY=VALUE]... [--out DIR] [--no-build]

For each vendor (mixed = every other process on the other vendor) it runs the fleet twice
with the same seed, hence the same trips: once without faults (the baseline) and once with
faults. Departures are spread so that traffic lasts about --minutes of simulated time.

Where the faults are made (--injection):
  app    the middleware's fault injection (faults.*, on every topic by default: every
         reader of every process drops, delays, duplicates and reorders what it receives,
         seeded); any --network.
  netem  tc netem on the links between network namespaces (needs --network netns): the
         same knobs as loss, delay (MIN,MAX -> mean +- jitter, uniform), duplicate and
         reorder on every packet that crosses namespaces, discovery and DDS's own repairs
         included. Needs a kernel with sch_netem; deploy/soak says so when it has none.

--network netns (root, iproute2) splits each fleet across namespaces that deploy/soak makes
and removes: owners and observer in one, the vehicles round-robin in --vehicle-namespaces
others, each joined by a veth to a bridge (deploy/lib/netns.py). DDS then runs over UDP
between namespaces, not over the host's loopback.

Prints one Markdown table (also DIR/soak.md, and DIR/soak.json with every summary):
collisions, arrivals, mean delay and its increase over the baseline, what the injection did,
and with namespaces the packets that crossed them and what netem dropped. Exit status 0 only
if every run had no collision and every agent arrived; 2 for bad arguments or a host that
cannot make the namespaces or netem asked for.
"""
import argparse
import contextlib
import json
import signal
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(REPO / "deploy" / "lib"))
import fleetlib  # noqa: E402
import netns  # noqa: E402

VENDORS = ("fastdds", "cyclonedds", "mixed")
FAULT_COUNTERS = ("sent", "delivered", "dropped", "delayed", "duplicated", "reordered", "invalid")


def parse_args(argv=None):
    p = argparse.ArgumentParser(prog="deploy/soak", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--vendors", default=",".join(VENDORS),
                   help="comma-separated, from fastdds, cyclonedds, mixed (default: all three)")
    p.add_argument("--minutes", type=float, default=10.0,
                   help="simulated minutes of traffic per run (departures spread over 3/4 of it)")
    p.add_argument("--vehicles", type=int, default=60, help="fleet.vehicles per run")
    p.add_argument("--map", default="grid:4x4", help="grid:RxC or an OSM file")
    p.add_argument("--drop", type=float, default=0.2, help="share of messages lost (faults.drop; with netem, of packets)")
    p.add_argument("--delay-ms", default="0,300", help="lateness MIN,MAX wall ms (faults.delay_ms; with netem, per packet)")
    p.add_argument("--duplicate", type=float, default=0.05, help="share duplicated (faults.duplicate; with netem, of packets)")
    p.add_argument("--reorder", type=float, default=0.05, help="share reordered (faults.reorder; with netem, of packets sent ahead of the delayed)")
    p.add_argument("--topics", default="all",
                   help="comma-separated topic short names the faults apply to (default all)")
    runs = p.add_mutually_exclusive_group()
    runs.add_argument("--no-baseline", action="store_true",
                      help="only the faulted runs (no delay increase is reported)")
    runs.add_argument("--baseline-only", action="store_true",
                      help="only the runs without faults (e.g. to check a --network alone)")
    p.add_argument("--network", choices=("loopback", "netns"), default="loopback",
                   help="loopback: every process on the host's lo (default); netns: split across "
                        "network namespaces joined by veth (root)")
    p.add_argument("--vehicle-namespaces", type=int, default=2,
                   help="with --network netns: namespaces the vehicles are spread over (default 2)")
    p.add_argument("--injection", choices=("app", "netem"), default="app",
                   help="app: the middleware's fault injection (default); netem: tc netem on the "
                        "namespaces' links (needs --network netns)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                   help="any other key, for every run (docs/CONFIG.md)")
    p.add_argument("--out", help="output folder (default runs/soak-<time>)")
    p.add_argument("--no-build", action="store_true", help="do not install packages or build first")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    args = p.parse_args(argv)
    args.vendors = [v.strip() for v in args.vendors.split(",") if v.strip()]
    bad = [v for v in args.vendors if v not in VENDORS]
    if bad or not args.vendors:
        p.error(f"--vendors: unknown {bad or 'empty list'}; choose from {', '.join(VENDORS)}")
    if args.minutes <= 0 or args.vehicles < 1:
        p.error("--minutes must be > 0 and --vehicles >= 1")
    try:
        lo, hi = (float(x) for x in args.delay_ms.split(","))
    except ValueError:
        p.error(f"--delay-ms {args.delay_ms}: expected MIN,MAX")
    args.delay = (lo, hi)
    if args.injection == "netem" and args.network != "netns":
        p.error("--injection netem needs --network netns")
    if args.vehicle_namespaces < 1:
        p.error("--vehicle-namespaces must be >= 1")
    return args


def host_check(args):
    """Refuse, before any run, a --network or --injection this host cannot give."""
    if args.network != "netns":
        return
    needs_netem = args.injection == "netem" and not args.baseline_only
    reason = netns.unavailable_reason(netem=needs_netem)
    if reason:
        raise fleetlib.ConfigError(f"--network netns{' --injection netem' if needs_netem else ''}: {reason}")


def network_of(args, faulted):
    """The namespaces of one run (made on entry, removed on exit), or none."""
    if args.network != "netns":
        return contextlib.nullcontext()
    netem = netns.netem_args(args.drop, args.delay, args.duplicate, args.reorder) \
        if faulted and args.injection == "netem" else None
    return netns.NetworkSplit(args.vehicle_namespaces, netem=netem)


def fleet_sets(args, faulted):
    """The keys of one run: the traffic shape, then the faults (or none)."""
    traffic_s = 60.0 * args.minutes
    sets = [f"map={args.map}", f"fleet.vehicles={args.vehicles}",
            f"fleet.departure_spacing_s={0.75 * traffic_s / args.vehicles:.3f}"]
    sets += args.sets
    # Room for the slowest trips after the last departure, in wall time (sim / time_scale).
    scale = fleetlib.effective_config(REPO, [], args.sets)["fleet.time_scale"]
    sets.append(f"fleet.timeout_s={(traffic_s * 1.5 + 300.0) / scale:.0f}")
    if faulted and args.injection == "app":
        topics = "[]" if args.topics == "all" else "[" + args.topics + "]"
        sets += [f"faults.drop={args.drop}", f"faults.delay_ms=[{args.delay[0]},{args.delay[1]}]",
                 f"faults.duplicate={args.duplicate}", f"faults.reorder={args.reorder}",
                 f"faults.topics={topics}"]
    return sets


def fault_totals(summary):
    totals = dict.fromkeys(FAULT_COUNTERS, 0)
    for counters in summary.get("messages", {}).values():
        for k in FAULT_COUNTERS:
            totals[k] += counters.get(k, 0)
    return totals


def network_cells(s):
    """Packets that crossed namespaces (sent over every eth0) and those netem dropped."""
    spaces = s.get("network", {}).get("namespaces", {})
    if not spaces:
        return "-", "-"
    sent = sum(x.get("tx_packets") or 0 for x in spaces.values())
    drops = [x.get("netem_dropped") for x in spaces.values() if "netem_dropped" in x]
    return str(sent), (str(sum(d or 0 for d in drops)) if drops else "-")


def row(vendor, label, s, base):
    t = fault_totals(s)
    crossed, netem_dropped = network_cells(s)
    delay = s.get("mean_delay_pct")
    increase = "" if base is None or delay is None or base.get("mean_delay_pct") is None \
        else f"{delay - base['mean_delay_pct']:+.1f}"
    return (f"| {vendor} | {label} | {'OK' if s['success'] else 'FAILED'} | "
            f"{s['arrived']}/{s['agents']} | {s['collisions']} | {delay} | {increase} | "
            f"{s['real_time_factor']} | {s['sim_time_s']:.0f} | {t['sent']} | {t['delivered']} | "
            f"{t['dropped']} | {t['delayed']} | {t['duplicated']} | {t['reordered']} | "
            f"{s.get('orders_rejected', 0)} / {s.get('slot_tables_rejected', 0)} / {s.get('owner_rejected', 0)} | "
            f"{s['ack_timeouts']} | {s['slots_given_up']} | {crossed} | {netem_dropped} |")


HEADER = ("| vendor | run | result | arrived | collisions | mean delay % | delay +pp | RTF | sim s | "
          "sent | delivered | dropped | delayed | duplicated | reordered | "
          "rejected orders / slot tables / at owners | ACK timeouts | slots given back | "
          "packets between namespaces | netem dropped |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def main(argv=None):
    args = parse_args(argv)
    host_check(args)
    # SIGTERM outside a run (between runs, while namespaces are made) unwinds through the
    # `with` below, so the namespaces go too; during a run fleetlib stops the fleet first.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    out = Path(args.out) if args.out else REPO / "runs" / time.strftime("soak-%Y%m%d-%H%M%S")
    out.mkdir(parents=True, exist_ok=True)
    kinds = (True,) if args.no_baseline else (False,) if args.baseline_only else (False, True)
    plan = [(v, faulted) for v in args.vendors for faulted in kinds]
    results, rows, ok = {}, [], True
    t0 = time.time()
    for i, (vendor, faulted) in enumerate(plan):
        label = "faults" if faulted else "baseline"
        if not args.quiet:
            print(f"soak: run {i + 1}/{len(plan)}: {vendor} {label} (elapsed {time.time() - t0:.0f} s)",
                  file=sys.stderr, flush=True)
        folder = out / f"{vendor}-{label}"
        try:
            with network_of(args, faulted) as network:
                s = fleetlib.run_fleet(REPO, [], fleet_sets(args, faulted) + [f"dds.vendor={vendor}"],
                                       folder, quiet=True, network=network)
        except netns.NetnsError as e:
            raise fleetlib.ConfigError(f"--network netns: {e}")
        results[f"{vendor}-{label}"] = s
        if s.get("interrupted"):
            print("soak: interrupted", file=sys.stderr)
            ok = False
            break
        ok = ok and s["success"]
        base = results.get(f"{vendor}-baseline") if faulted else None
        rows.append(row(vendor, label, s, base))
        if not args.quiet:
            print(f"soak: {vendor} {label}: {'OK' if s['success'] else 'FAILED'}, "
                  f"arrived {s['arrived']}/{s['agents']}, collisions {s['collisions']}", file=sys.stderr)
    faults = (f"drop {args.drop}, delay {args.delay[0]:g}-{args.delay[1]:g} ms, duplicate {args.duplicate}, "
              f"reorder {args.reorder}, " +
              (f"topics {args.topics}, in the middleware" if args.injection == "app" else
               f"by tc netem ({' '.join(netns.netem_args(args.drop, args.delay, args.duplicate, args.reorder))})"))
    network = ("loopback" if args.network == "loopback" else
               f"{args.vehicle_namespaces + 1} network namespaces (owners and observer; vehicles "
               f"round-robin in {args.vehicle_namespaces}) joined by veth to a bridge")
    text = (f"coopnav soak: {'OK' if ok else 'FAILED'}  ({out})\n"
            f"{args.vehicles} vehicles on {args.map}, about {args.minutes:g} simulated minutes of "
            f"traffic per run; network: {network}; faults: {faults}\n\n{HEADER}\n" + "\n".join(rows) + "\n")
    print(text)
    (out / "soak.md").write_text(text)
    (out / "soak.json").write_text(json.dumps({"ok": ok, "faults": faults, "network": network, "runs": results},
                                              indent=2) + "\n")
    return 0 if ok else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except fleetlib.ConfigError as e:
        print(f"deploy/soak: {e}", file=sys.stderr)
        sys.exit(2)
