#!/usr/bin/env python3
"""Crashes (W7): a process of a running fleet is SIGKILLed.

  owner:   infrastructure-0 of two owners dies mid-run; the standby (fleet.standby_owners=1)
           takes its crossroads over within the stated bound (lease + takeover_s + one
           heartbeat), every agent still arrives, nothing collides. Before, the other owner,
           infrastructure-1, is stopped (SIGSTOP) for 18 s, past its lease: the standby takes
           its crossroads over too, and once let go on it gives them up (its claims lapsed,
           what it knew of them is stale) and claims none of them again while the standby
           holds them: no two owners.
  vehicle: an agent's process dies mid-trip; the observer reports it silent (liveliness lost),
           no car behind it on its movement drives into where it came to rest (braking from
           its last state) while the others still treat it as an obstacle,
           every other agent arrives, nothing collides. Before, another vehicle's process is
           stopped (SIGSTOP) for 18 s, longer than the participant lease (10 s), and let go
           on: its car's motion over the stall stays physical in sim time (it makes its
           emergency stop, no harder than a_max, rather than standing still at speed), it
           says so in its log, it rejoins the domain with a new participant, the observer
           hears it again within 6 s, and it arrives.

The fleet's processes are stopped by their recorded PIDs whatever happens."""
import argparse
import json
import math
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

from proc_util import REPO, Failures, alive, fleet_pids, footprint, overlap, stop_pids, test_domain

parser = argparse.ArgumentParser()
parser.add_argument("case", choices=["owner", "vehicle"])
parser.add_argument("--vendor", default="mixed")
parser.add_argument("--out", required=True)
parser.add_argument("--kill-after", type=float, default=20.0, help="wall s after the victim started")
parser.add_argument("--timeout", type=float, default=400.0)
args = parser.parse_args()
out = Path(args.out)
shutil.rmtree(out, ignore_errors=True)

LEASE_S = 2.0       # 4 heartbeat periods at infrastructure.heartbeat_hz 2
TAKEOVER_S = 1.0    # infrastructure.takeover_s
A_MAX = 2.0         # vehicle.a_max_mps2
LENGTH, WIDTH = 4.0, 1.8  # vehicle.length_m, vehicle.width_m
FORGET_S = 30.0     # vehicle/src/onboard.cpp kForgetAfterS: a silent car is an obstacle this long
SAME_LANE_HEADING = 0.9  # vehicle/src/onboard.cpp kSameLaneHeadingRad
victim = "infrastructure-0" if args.case == "owner" else "vehicle-1"
sets = ["map=grid:3x3", "fleet.vehicles=12", "fleet.departure_spacing_s=3.0",
        "fleet.min_route_m=250", "fleet.timeout_s=300", f"dds.vendor={args.vendor}",
        f"dds.domain_id={test_domain()}", "fleet.infrastructure=2"]
if args.case == "owner":
    sets.append("fleet.standby_owners=1")
argv = [str(REPO / "deploy" / "fleet"), "run", "--no-build", "--quiet", "--out", str(out)]
argv += [a for kv in sets for a in ("--set", kv)]

f = Failures()
t0 = time.time()
proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                        start_new_session=True)
killed_pid = None
# Stopped 12 s after it started (the fleet's sim time has begun), for 18 s.
STALLED, STALL_AT, STALL_S = ("vehicle-2" if args.case == "vehicle" else "infrastructure-1"), 12.0, 18.0
REHEARD_S = 6.0  # after the stall: a new participant's discovery (the old one's was never repaired)
stalled_pid, stall_seen, stall_began, stall_done = None, None, None, False
try:
    seen_at = None
    while proc.poll() is None and time.time() - t0 < args.timeout:
        if (seen_at is None or stall_seen is None) and (out / "pids").exists():
            for line in (out / "pids").read_text().splitlines():
                pid, name = line.split()
                if name == victim and seen_at is None:
                    seen_at, killed_pid = time.time(), int(pid)
                if name == STALLED and stall_seen is None:
                    stall_seen, stalled_pid = time.time(), int(pid)
        if stall_began is None and stall_seen is not None and time.time() - stall_seen >= STALL_AT:
            os.kill(stalled_pid, signal.SIGSTOP)
            stall_began = time.time()
            print(f"SIGSTOP {STALLED} (pid {stalled_pid}) for {STALL_S} s")
        if stall_began is not None and not stall_done and time.time() - stall_began >= STALL_S:
            os.kill(stalled_pid, signal.SIGCONT)
            stall_done = True
        if seen_at is not None and time.time() - seen_at >= args.kill_after and alive(killed_pid):
            os.kill(killed_pid, signal.SIGKILL)
            print(f"SIGKILL {victim} (pid {killed_pid}) {time.time() - t0:.1f} s after the start")
        if stall_done and killed_pid is not None and not alive(killed_pid):
            break
        time.sleep(0.2)
    output, _ = proc.communicate(timeout=max(1.0, args.timeout - (time.time() - t0)))
except subprocess.TimeoutExpired:
    os.killpg(proc.pid, signal.SIGKILL)
    output = "deploy/fleet did not finish in time"
finally:
    if stall_began is not None and not stall_done:
        os.kill(stalled_pid, signal.SIGCONT)  # a stopped process does not act on SIGTERM
    left = stop_pids(fleet_pids(out))
print(output[-4000:])
f.check(killed_pid is not None and not alive(killed_pid), f"{victim} was killed")
f.check(not left, f"no process left behind ({left})")
summary = json.loads((out / "summary.json").read_text()) if (out / "summary.json").exists() else {}
f.check(bool(summary), "summary.json written")
if not summary:
    f.finish()
f.check(summary["collisions"] == 0, f"no collision ({summary['collisions']})")
f.check(not summary["timed_out"], "the fleet finished before fleet.timeout_s")
vehicles = {int(p.stem.split("-")[1]): json.loads(p.read_text()) for p in (out / "vehicles").glob("vehicle-*.json")}
agents = [v for v in vehicles.values() if v["kind"] == "agent"]
f.check(all(v["arrived"] for v in agents), f"every surviving agent arrived "
        f"({sum(v['arrived'] for v in agents)}/{len(agents)})")
protocol = [json.loads(l) for l in (out / "protocol.jsonl").read_text().splitlines()]
trace = [json.loads(l) for l in (out / "trace.jsonl").read_text().splitlines()]

if args.case == "owner":
    beats = [m for m in protocol if m["topic"] == "ownership"]
    share = {o: {c for m in beats if m["owner"] == o for c in m["crossroads"]} for o in (0, 1)}
    mine = share[0] | share[1]
    taken = {c for m in beats if m["owner"] == 2 for c in m["crossroads"]}
    f.check(bool(share[0]) and bool(share[1]) and mine == taken,
            f"the standby took over every crossroad of the killed and the stalled owner "
            f"({sorted(taken)} of {sorted(share[0])} + {sorted(share[1])})")
    f.check(summary.get("crossroads_taken_over") == len(mine),
            f"summary counts {summary.get('crossroads_taken_over')} crossroads taken over")
    bound = LEASE_S + TAKEOVER_S + 0.5 + 0.5  # + one heartbeat period + a control step's margin
    worst = 0.0
    for o, cs in share.items():
        for c in cs:
            # The standby's first claim after the owner's last before it fell silent.
            first_new = min((m["stamp_s"] for m in beats if m["owner"] == 2 and c in m["crossroads"]),
                            default=math.inf)
            last_old = max((m["stamp_s"] for m in beats if m["owner"] == o and c in m["crossroads"]
                            and m["stamp_s"] <= first_new), default=-math.inf)
            worst = max(worst, first_new - last_old)
    f.check(worst <= bound, f"no crossroad without an owner's heartbeat for longer than {bound} s "
            f"(worst gap {worst:.2f} s between its owner's last heartbeat and the standby's first)")
    # Owner 1 after its stall: its heartbeats stamped in the standby's time claim nothing.
    standby_from = min((m["stamp_s"] for m in beats if m["owner"] == 2 and m["crossroads"]), default=math.inf)
    reclaimed = sorted({c for m in beats if m["owner"] == 1 and m["stamp_s"] > standby_from
                        for c in m["crossroads"]})
    f.check(not reclaimed, f"the stalled owner claimed none of its crossroads again while the "
            f"standby held them ({reclaimed})")
    log1 = (out / "logs" / "infrastructure-1.log").read_text() if (out / "logs" / "infrastructure-1.log").exists() else ""
    f.check("rejoined the DDS domain with a new participant" in log1 and "gave up our" in log1,
            "the stalled owner rejoined and gave up its crossroads (its log says so)")
    after = [m for m in protocol if m["topic"] == "slots" and m["owner"] == 2 and m["slots"]]
    f.check(bool(after), f"the standby granted slots ({len(after)} slot tables)")
else:
    obs = json.loads((out / "observer.json").read_text())
    f.check(1 in obs.get("vehicles_went_silent", []), f"the observer saw vehicle 1 fall silent "
            f"({obs.get('vehicles_went_silent')})")
    f.check(1 not in vehicles, "the killed vehicle wrote no result")
    f.check(summary["missing_results"] == 1 and not summary["success"],
            "the summary reports the lost vehicle (missing result, run not a success)")
    last = max((s for s in trace if s["id"] == 1), key=lambda s: s["t"], default=None)
    f.check(last is not None and last["state"] != "end", "vehicle 1 was on the road when killed")

    if last is not None:
        # A car whose process dies brakes to a stop from its last state (its emergency stop,
        # at vehicle.a_max_mps2): the others credit exactly that braking distance to the car
        # ahead, so its resting pose is the obstacle they must keep clear of.
        rest = dict(last)
        ahead = last["v"] ** 2 / (2.0 * A_MAX)
        rest["x"] += ahead * math.cos(last["theta"])
        rest["y"] += ahead * math.sin(last["theta"])
        wreck = footprint(rest["x"], rest["y"], rest["theta"], LENGTH, WIDTH)
        window = FORGET_S - 5.0
        # What the vehicles guarantee: the cars behind it on its movement (heading within
        # the same-lane tolerance, kSameLaneHeadingRad) keep clear of its resting pose, and
        # nobody enters a box it may stand in. A car already committed to a crossing movement
        # through the box when it died does not stop for it: that needs the range sensor (W5).
        same_movement = lambda s: abs(math.remainder(s["theta"] - last["theta"], math.tau)) <= SAME_LANE_HEADING
        hits = {s["id"] for s in trace if s["id"] != 1 and last["t"] < s["t"] <= last["t"] + window
                and same_movement(s) and overlap(footprint(s["x"], s["y"], s["theta"], LENGTH, WIDTH), wreck)}
        f.check(not hits, f"no car behind it on its movement drove into vehicle 1's resting pose "
                f"({ahead:.1f} m on from its last state) in the {window:.0f} s after it fell silent ({sorted(hits)})")
        crossing = {s["id"] for s in trace if s["id"] != 1 and last["t"] < s["t"] <= last["t"] + window
                    and not same_movement(s) and overlap(footprint(s["x"], s["y"], s["theta"], LENGTH, WIDTH), wreck)}
        if crossing:
            print(f"  note  crossing traffic already committed drove through the resting pose: {sorted(crossing)} "
                  "(not guaranteed without the range sensor, W5)")

    # The stalled vehicle: its longest silence in the trace is the stall, and what it did over
    # it must be physics (before, its car stood still in sim time while it said 9.5 m/s, and
    # the car behind ran into it: a Krems run of 2026-12-18). Braking at a_max from its last
    # state is the least it can have moved (2 m for the step between that state and the stall).
    V_MAX = 10.0  # vehicle.v_max_mps
    mine = sorted((s for s in trace if s["id"] == 2), key=lambda s: s["t"])
    gaps = [(b["t"] - a["t"], a, b) for a, b in zip(mine, mine[1:])]
    if mine and mine[-1]["state"] != "end":  # never heard again: silent to the end of the trace
        gaps.append((max(s["t"] for s in trace) - mine[-1]["t"], mine[-1], None))
    gap, before, after = max(gaps, key=lambda g: g[0], default=(0.0, None, None))
    f.check(STALL_S - 1.0 <= gap <= STALL_S + REHEARD_S,
            f"vehicle 2 fell silent while stopped and was heard again within {REHEARD_S:.0f} s "
            f"({gap:.2f} s without a state, stopped {STALL_S:.0f} s)")
    f.check(vehicles.get(2, {}).get("arrived", False), "the stalled vehicle arrived")
    log = (out / "logs" / f"{STALLED}.log").read_text() if (out / "logs" / f"{STALLED}.log").exists() else ""
    f.check("the control loop stalled" in log, "the stalled vehicle logged its stall")
    f.check("rejoined the DDS domain with a new participant" in log,
            "the stalled vehicle rejoined the domain (its peers had dropped its participant)")
    if before is not None and after is not None and before["v"] > 1.0:
        moved = after["s"] - before["s"]
        v0 = before["v"]
        braking = min(gap, v0 / A_MAX)  # it stands once stopped
        least = v0 * braking - 0.5 * A_MAX * braking * braking - 2.0
        f.check(least <= moved <= V_MAX * gap + 1.0,
                f"over its {gap:.2f} s stall at {v0:.1f} m/s it moved {moved:.1f} m "
                f"(physics: {least:.1f} to {V_MAX * gap + 1.0:.1f} m)")
    else:
        print(f"  note  vehicle 2 was at {before['v'] if before else '-'} m/s when stopped: "
              "its displacement over the stall says nothing")
print(f"{time.time() - t0:.0f} s")
f.finish()
