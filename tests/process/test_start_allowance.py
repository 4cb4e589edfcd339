#!/usr/bin/env python3
"""deploy/fleet's clock: sim time 0 comes fleet.start_allowance_s after the first process
starts (sized from N when 0, growing with N^2: discovery is all-to-all), and fleet.timeout_s
counts from sim time 0, so that a long allowance does not eat the run's time."""
import argparse
import json
import shutil
import sys
import time
from pathlib import Path

from proc_util import REPO, Failures, run_fleet, test_domain
import fleetlib  # noqa: E402  (proc_util puts deploy/lib on the path)


def config(*sets):
    return fleetlib.effective_config(REPO, [], list(sets))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", required=True, help="folder for the run (emptied first)")
    args = ap.parse_args()
    f = Failures()

    sized = {n: fleetlib.start_allowance_s(config(f"fleet.vehicles={n}", "dds.vendor=fastdds"))
             for n in (6, 20, 100, 250)}
    print(f"allowance sized from N (Fast DDS): {sized}")
    f.check(sized[6] < 4.0 and sized[20] < 8.0, "small fleets start within a few seconds")
    # Discovery's work grows with N^2; from 100 to 250 vehicles the allowance must grow faster than N.
    f.check(sized[250] / sized[100] > 250 / 100, "the allowance grows faster than N")
    f.check(fleetlib.start_allowance_s(config("fleet.vehicles=250", "fleet.start_allowance_s=7.5")) == 7.5,
            "a set fleet.start_allowance_s is taken as it is")
    # Since its heartbeats every 500 ms (session 35) Cyclone discovers 100 participants in 17 s,
    # not 90 s: the allowance measured for Fast DDS does for it (session 36). A fleet of both
    # vendors still needs N^2 / 100 (109 s at N = 100).
    cyclone = {n: fleetlib.start_allowance_s(config(f"fleet.vehicles={n}", "dds.vendor=cyclonedds"))
               for n in (20, 100)}
    f.check(cyclone == {20: sized[20], 100: sized[100]},
            f"a Cyclone DDS fleet gets Fast DDS's allowance ({cyclone})")
    small = fleetlib.start_allowance_s(config("fleet.vehicles=20", "dds.vendor=mixed"))
    mixed = fleetlib.start_allowance_s(config("fleet.vehicles=100", "dds.vendor=mixed"))
    f.check(small < 9.0 and mixed > 1.15 * sized[100],
            f"a fleet of both vendors gets longer for discovery: {small:.1f} s at N = 20, {mixed:.1f} s at N = 100")
    secure = fleetlib.start_allowance_s(config("fleet.vehicles=6", "security.enabled=true"))
    f.check(secure > sized[6], "secure participants get time for their handshakes")

    # A run whose timeout is shorter than its allowance: before, the timeout counted from the
    # first start and would have cut the run before sim time 0.
    out = Path(args.out)
    shutil.rmtree(out, ignore_errors=True)
    allowance, timeout = 6.0, 4.0
    t0 = time.time()
    p = run_fleet(out, ["--set", "map=grid:3x3", "--set", "fleet.vehicles=2",
                        "--set", f"dds.domain_id={test_domain()}",
                        "--set", f"fleet.start_allowance_s={allowance}",
                        "--set", f"fleet.timeout_s={timeout}"], timeout=90)
    wall = time.time() - t0
    summary_path = out / "summary.json"
    f.check(summary_path.exists(), f"the run left a summary (exit {p.returncode}, {wall:.1f} s)")
    if summary_path.exists():
        s = json.loads(summary_path.read_text())
        lead = s["epoch_unix_s"] - s["started_unix_s"]
        f.check(abs(lead - allowance) < 1.0, f"sim time 0 came {lead:.2f} s after the start ({allowance} s set)")
        ran = s["stopped_unix_s"] - s["epoch_unix_s"]
        f.check(s["timed_out"] and timeout - 0.5 < ran < timeout + 12.0,
                f"the timeout counted from sim time 0: stopped {ran:.1f} s after it, timed out {s['timed_out']}")
    if f.items:
        print(p.stdout[-2000:], p.stderr[-2000:])
    f.finish()


if __name__ == "__main__":
    main()
