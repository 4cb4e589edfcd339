#!/usr/bin/env python3
"""deploy/fleet: run a coopnav fleet, every vehicle and infrastructure owner its own process.

  deploy/fleet run [--config FILE]... [--set KEY=VALUE]... [--out DIR] [--no-build]
  deploy/fleet view DIR [--port P] [--no-open]

Installs missing Debian packages and builds what is stale (unless --no-build), then starts
the observer, fleet.infrastructure crossroad owners and fleet.vehicles vehicles as separate
OS processes sharing one simulation clock, waits until every vehicle has ended (or
fleet.timeout_s), stops everything by PID, and writes DIR/summary.json, DIR/logs/*.log and
the per-process results. Prints a summary table. Exit status: 0 when every agent arrived
and there was no collision, 1 otherwise, 2 for bad configuration.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(REPO / "deploy" / "lib"))
import fleetlib  # noqa: E402
import viewer  # noqa: E402


def main():
    parser = argparse.ArgumentParser(
        prog="deploy/fleet", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run one fleet and print its summary")
    run.add_argument("--config", action="append", default=[], metavar="FILE",
                     help="YAML file over the defaults (repeatable, applied in order)")
    run.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="sets",
                     help="override one key (repeatable); see docs/CONFIG.md")
    run.add_argument("--vehicle-set", action="append", default=[], metavar="ID:KEY=VALUE",
                     dest="vehicle_sets",
                     help="override one key for vehicle ID only (repeatable), e.g. a car that "
                          "never hears orders: 3:faults.drop=1.0 3:faults.topics=[order]")
    run.add_argument("--out", metavar="DIR", help="output folder (default runs/fleet-<time>)")
    run.add_argument("--no-build", action="store_true",
                     help="do not install packages or build first (deploy/fleet does both by default)")
    run.add_argument("--quiet", action="store_true", help="no progress lines while it runs")
    view = sub.add_parser(
        "view", help="replay a run in the browser (serves it on 127.0.0.1)",
        description="Serve the replay viewer for the run folder DIR on 127.0.0.1 and print its "
                    "address: the map, the owners' crossroads, every vehicle's footprint coloured by "
                    "state, a time slider, play/pause/speed; a click on a car shows its state and "
                    "current order and slot. Writes DIR/map.geojson first if it is missing (with "
                    "coopnav-map from the build folder). Runs until Ctrl-C or SIGTERM.")
    view.add_argument("dir", metavar="DIR", help="a run folder written by deploy/fleet run --out DIR")
    view.add_argument("--port", type=int, default=0, help="TCP port (default 0: any free port)")
    view.add_argument("--no-open", action="store_true",
                      help="do not open a browser (it is only tried where there is a display)")
    args = parser.parse_args()
    if args.command == "view":
        sys.exit(viewer.serve(REPO, fleetlib.build_dir(REPO), args.dir, port=args.port,
                              open_browser=not args.no_open))
    if args.command == "run":
        out = Path(args.out) if args.out else REPO / "runs" / time.strftime("fleet-%Y%m%d-%H%M%S")
        summary = fleetlib.run_fleet(REPO, args.config, args.sets, out, quiet=args.quiet,
                                     vehicle_sets=args.vehicle_sets)
        fleetlib.print_table(summary, out)
        sys.exit(0 if summary["success"] else 1)


if __name__ == "__main__":
    try:
        main()
    except (fleetlib.ConfigError, viewer.ViewerError) as e:
        print(f"deploy/fleet: {e}", file=sys.stderr)
        sys.exit(2)
