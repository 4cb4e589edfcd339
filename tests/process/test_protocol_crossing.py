#!/usr/bin/env python3
"""Coordination protocol with real processes (W4): two cars meeting at one crossroad are
ordered and never overlap in the region.

Scenario (pinned with fleet.trips, nothing drawn): grid:3x3:60 (60 m blocks, node r*3+c),
one owner, two agents, no dynamic obstacle, both departing at t=0. Vehicle 0 drives 3-4-5
(west to east), vehicle 1 drives 1-4-7 (south to north): the same distance to crossroad 4 at
the same top speed, so left alone they would be in it at the same time (checked below from
the free-flow model).

Checks, each from the run's own records:
  * the scenario: both routes as pinned, both pass crossroad 4 at one place, and their
    free-flow windows in it overlap (otherwise the test would prove nothing);
  * orders and ACKs: the owner of crossroad 4 sent orders naming each car and each car ACKed
    one of them (protocol.jsonl, the observer's record of the wire), each car logged that ACK
    (its log) and counted it (its result file), the owner counted both ACKs (its result file);
  * slots: the owner's slot table for crossroad 4 held both slots at once, ranks in entry
    order, each car exactly one slot, never moved; the two slots are disjoint in time, at
    least infrastructure.gap_s apart; each car counted its slot and one crossing, gave none up;
  * the region, from the trace of every state: a car is inside crossroad 4 while its
    footprint [s - L/2, s + L/2] on its own itinerary meets the crossroad pass [s_entry,
    s_exit] grown by MARGIN_M at both ends. That interval, announced in the car's route, is
    the region the protocol is about: the owner sizes slots for it (x1, x2 of the slot) and
    the car gates its entry on it; the crossroad's disc on the map is nowhere promised. The
    two occupancy intervals are disjoint, and each lies within the car's slot;
  * no collision: the observer counted none, and the footprints (L x W rectangles at the
    traced poses) never overlap on a 50 ms grid;
  * both arrive, the run is bounded in time and no process is left behind.

  test_protocol_crossing.py --vendor V --out DIR           run the fleet, then check DIR
  test_protocol_crossing.py --vendor V --out DIR --check   check an existing DIR only
  ... --fleet-arg=ARG ...                                   pass ARG on to deploy/fleet"""
import argparse
import bisect
import json
import math
import re
import shutil
import time
from pathlib import Path

from proc_util import Failures, alive, fleet_pids, footprint, overlap, run_fleet, test_domain

MAP = "grid:3x3:60"  # short blocks: ~15 s per run, the order still comes while driving
CROSSROAD = 4
TRIPS = ["3-4-5", "1-4-7"]
MARGIN_M = 0.5          # the region grown by this along each itinerary [m]
# Occupancy vs the car's own slot [s]: one state period. A traced state carries the position
# at the end of the control step it is stamped with the start of (50 ms ahead of its stamp).
SLOT_TOLERANCE_S = 0.1
MAX_TRACE_GAP_S = 0.35  # interpolation is trusted across at most this gap of the trace [s]

parser = argparse.ArgumentParser()
parser.add_argument("--vendor", required=True)
parser.add_argument("--out", required=True)
parser.add_argument("--check", action="store_true", help="check an existing output folder only")
parser.add_argument("--timeout", type=float, default=150.0)
parser.add_argument("--fleet-arg", action="append", default=[],
                    help="one more deploy/fleet argument (repeatable), e.g. to watch the checks fail "
                         "under a fault: --fleet-arg=--vehicle-set --fleet-arg=1:faults.drop=1.0")
args = parser.parse_args()
out = Path(args.out)
f = Failures()

if not args.check:
    shutil.rmtree(out, ignore_errors=True)
    sets = [f"dds.vendor={args.vendor}", f"dds.domain_id={test_domain()}", f"map={MAP}",
            "fleet.vehicles=2", "fleet.dynamic_ratio=0", "fleet.infrastructure=1",
            f"fleet.trips=[{', '.join(TRIPS)}]", "fleet.departure_spacing_s=0",
            "vehicle.max_trip_s=60", "fleet.timeout_s=100", "log.level=debug"]
    t0 = time.time()
    p = run_fleet(out, [x for kv in sets for x in ("--set", kv)] + args.fleet_arg, timeout=args.timeout)
    wall = time.time() - t0
    print(p.stdout)
    print(p.stderr[-3000:])
    f.check(p.returncode == 0, f"deploy/fleet exit code 0 (got {p.returncode}) in {wall:.1f} s wall")


def load(path):
    try:
        return json.loads((out / path).read_text())
    except (OSError, json.JSONDecodeError):
        return {}


def load_lines(path):
    try:
        return [json.loads(l) for l in (out / path).read_text().splitlines() if l.strip()]
    except (OSError, json.JSONDecodeError):
        return []


cfg = load("config.json")
summary = load("summary.json")
owners = cfg.get("fleet.infrastructure", 1)
OWNER = CROSSROAD % owners if owners > 1 else 0  # scenario::crossroad_owner
owner = load(f"infrastructure/infrastructure-{OWNER}.json")
cars = {v: load(f"vehicles/vehicle-{v}.json") for v in (0, 1)}
protocol = load_lines("protocol.jsonl")
trace = load_lines("trace.jsonl")
f.check(bool(cfg and summary and owner and all(cars.values())), "config, summary, owner and vehicle results written")
f.check(bool(protocol) and bool(trace), f"protocol.jsonl ({len(protocol)} messages) and trace.jsonl ({len(trace)} states)")
gap_s = cfg.get("infrastructure.gap_s", 0.5)
width_m = cfg.get("vehicle.width_m", 1.8)


def on_topic(topic, **match):
    return [m for m in protocol if m["topic"] == topic and all(m.get(k) == v for k, v in match.items())]


# --- the scenario -------------------------------------------------------------------------
routes = {m["vehicle"]: m for m in on_topic("route")}
samples = {v: sorted(([r["t"], r["s"], r["x"], r["y"], r["theta"]] for r in trace if r["id"] == v))
           for v in (0, 1)}
region = {}  # vehicle -> (s_entry, s_exit, length)
for v in (0, 1):
    r = routes.get(v, {})
    want = [int(n) for n in TRIPS[v].split("-")]
    f.check(r.get("nodes") == want and r.get("kind") == "agent",
            f"vehicle {v} is an agent on the pinned route {TRIPS[v]} (announced {r.get('nodes')})")
    here = [s for s in r.get("stretches", []) if s["crossroad"] == CROSSROAD]
    f.check(len(here) == 1, f"vehicle {v}'s route passes crossroad {CROSSROAD} once ({len(here)})")
    f.check(len(samples[v]) > 50, f"vehicle {v}: {len(samples[v])} states in the trace")
    if here and r:
        region[v] = (here[0]["s_entry_m"], here[0]["s_exit_m"], r["vehicle_length_m"])


def interpolate(rows, t):
    """(s, x, y, theta) at time t, linear between the traced states around it."""
    i = bisect.bisect_left([row[0] for row in rows], t)
    if i <= 0:
        return rows[0][1:]
    if i >= len(rows):
        return rows[-1][1:]
    a, b = rows[i - 1], rows[i]
    w = (t - a[0]) / (b[0] - a[0]) if b[0] > a[0] else 0.0
    dth = math.atan2(math.sin(b[4] - a[4]), math.cos(b[4] - a[4]))
    return (a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2]), a[3] + w * (b[3] - a[3]), a[4] + w * dth)


def first_time(rows, value, threshold):
    """First time value(row) reaches threshold, interpolated; None if it never does."""
    for a, b in zip(rows, rows[1:]):
        if value(a) < threshold <= value(b):
            return a[0] + (threshold - value(a)) / (value(b) - value(a)) * (b[0] - a[0])
    if rows and value(rows[0]) >= threshold:
        return rows[0][0]
    return None


def free_flow_s(d_m, v_max, a_max):
    """Time to cover d from rest at full acceleration up to v_max (priority::fastest_travel)."""
    d_acc = v_max * v_max / (2.0 * a_max)
    return math.sqrt(2.0 * max(0.0, d_m) / a_max) if d_m <= d_acc else v_max / a_max + (d_m - d_acc) / v_max


if len(region) == 2 and all(len(samples[v]) > 1 for v in (0, 1)):
    # One place: both pass the crossroad where the other does (middle of each pass, in x, y).
    mids = []
    for v in (0, 1):
        s_in, s_out, _ = region[v]
        mid = (s_in + s_out) / 2.0
        t_mid = first_time(samples[v], lambda row: row[1], mid)
        mids.append(interpolate(samples[v], t_mid)[1:3] if t_mid is not None else None)
    d = math.dist(*mids) if all(mids) else math.inf
    size = min(region[v][1] - region[v][0] for v in (0, 1))
    f.check(d < size, f"both cars pass crossroad {CROSSROAD} at one spot (region middles {d:.1f} m apart, "
                      f"the region is {size:.1f} m long)")
    # Left alone (free flow from their departures) they would be in the region together. The
    # start is the car's own announced profile: the trace may begin late (a state lost, or
    # heard only once discovery completed).
    windows = []
    for v in (0, 1):
        s_in, s_out, length = region[v]
        r = routes[v]
        if not r.get("speed_profile"):
            continue
        s0 = r["speed_profile"][0][1]
        dep = max(cars[v].get("departure_s", 0.0), r["speed_profile"][0][0])
        windows.append((dep + free_flow_s(s_in - MARGIN_M - length / 2 - s0, r["v_max_mps"], r["a_max_mps2"]),
                        dep + free_flow_s(s_out + MARGIN_M + length / 2 - s0, r["v_max_mps"], r["a_max_mps2"])))
    f.check(len(windows) == 2, "both routes were recorded with their announced speed profiles")
    if len(windows) == 2:
        both = min(w[1] for w in windows) - max(w[0] for w in windows)
        f.check(both > 0.5, f"uncoordinated, they would share the region for {both:.2f} s (free-flow windows "
                            f"{windows[0][0]:.2f}-{windows[0][1]:.2f} s and {windows[1][0]:.2f}-{windows[1][1]:.2f} s)")

# --- orders and ACKs ------------------------------------------------------------------------
orders = on_topic("order", crossroad=CROSSROAD)
f.check(bool(orders) and all(o["owner"] == OWNER for o in orders),
        f"{len(orders)} orders for crossroad {CROSSROAD}, all from its owner {OWNER}")
for v in (0, 1):
    named = {o["order_seq"] for o in orders if v in o["vehicles"]}
    acks = on_topic("ack", vehicle=v, crossroad=CROSSROAD)
    acked = {a["order_seq"] for a in acks if a["owner"] == OWNER and a["accepted"]}
    f.check(bool(named), f"vehicle {v} was named in orders {sorted(named)}")
    f.check(bool(acked) and acked <= named and len(acked) == len(acks),
            f"vehicle {v} ACKed orders {sorted(acked)} of owner {OWNER} (and nothing else: {len(acks)} ACKs)")
    log = (out / "logs" / f"vehicle-{v}.log")
    logged = {int(m.group(1)) for m in re.finditer(rf"order (\d+) of crossroad {CROSSROAD} from owner {OWNER}: ACK",
                                                    log.read_text(errors="replace") if log.exists() else "")}
    f.check(logged == acked and bool(logged), f"vehicle {v}'s log shows the same ACKs {sorted(logged)}")
    c = cars[v]
    f.check(c.get("orders", 0) >= 1 and c.get("acks") == c.get("orders") and c.get("crossroads_ordered") == 1,
            f"vehicle {v} counted {c.get('orders')} orders, {c.get('acks')} ACKs, "
            f"{c.get('crossroads_ordered')} crossroad ordered (of {c.get('crossroads_on_route')} on its route)")
f.check(owner.get("orders", 0) >= 1 and owner.get("acks", 0) >= 2,
        f"the owner counted {owner.get('orders')} orders and {owner.get('acks')} ACKs "
        f"({owner.get('ack_timeouts')} ACK timeouts, {owner.get('rejected')} rejected, "
        f"{owner.get('late_acks')} late)")
f.check(owner.get("conflicts", 0) >= 1, f"the owner decided a conflict ({owner.get('conflicts')} decisions with two or more)")

# --- slots ----------------------------------------------------------------------------------
tables = [m for m in on_topic("slots", crossroad=CROSSROAD) if m["owner"] == OWNER]
slot = {}
for v in (0, 1):
    seen = {(s["t_entry_s"], s["t_exit_s"], s["x1_m"], s["x2_m"]) for m in tables for s in m["slots"] if s["vehicle"] == v}
    f.check(len(seen) == 1, f"vehicle {v} got one slot at crossroad {CROSSROAD}, never moved ({sorted(seen)})")
    if seen:
        slot[v] = min(seen)
        if v in region:
            f.check(abs(slot[v][2] - region[v][0]) < 1e-6 and abs(slot[v][3] - region[v][1]) < 1e-6,
                    f"  ... for the region it announced: x1, x2 = {slot[v][2]:.2f}, {slot[v][3]:.2f} m")
    c = cars[v]
    f.check(c.get("slots", 0) >= 1 and c.get("crossings") == 1 and c.get("slots_given_up") == 0,
            f"vehicle {v} received {c.get('slots')} slot(s), crossed {c.get('crossings')} time(s) with one, "
            f"gave {c.get('slots_given_up')} up")
    f.check(c.get("crossroad_coordinations") == 1,
            f"vehicle {v} counts crossroad {CROSSROAD} as coordinated with the other ({c.get('crossroad_coordinations')})")
together = [m for m in tables if {s["vehicle"] for s in m["slots"]} >= {0, 1}]
f.check(bool(together), f"the owner's slot table held both slots at once ({len(together)} of {len(tables)} tables)")
f.check(all([s["rank"] for s in sorted(m["slots"], key=lambda s: s["t_entry_s"])] == list(range(len(m["slots"])))
            for m in tables), "every slot table ranks its slots in entry order")
f.check(owner.get("slots", 0) >= 2, f"the owner counted {owner.get('slots')} slots granted")
if len(slot) == 2:
    first, second = sorted((0, 1), key=lambda v: slot[v][0])
    a, b = slot[first], slot[second]
    f.check(a[0] < a[1] and b[0] < b[1] and a[1] <= b[0],
            f"slots ordered and disjoint: vehicle {first} {a[0]:.2f}-{a[1]:.2f} s, then vehicle {second} "
            f"{b[0]:.2f}-{b[1]:.2f} s")
    f.check(b[0] - a[1] >= gap_s - 1e-6, f"  ... {b[0] - a[1]:.2f} s apart (infrastructure.gap_s {gap_s})")

# --- the region, from the trace -------------------------------------------------------------
inside = {}
for v in region:
    s_in, s_out, length = region[v]
    rows = samples[v]
    t_in = first_time(rows, lambda row: row[1] + length / 2, s_in - MARGIN_M)
    t_out = first_time(rows, lambda row: row[1] - length / 2, s_out + MARGIN_M)
    f.check(t_in is not None and t_out is not None and rows[0][1] + length / 2 < s_in - MARGIN_M,
            f"vehicle {v} was traced before, into and out of crossroad {CROSSROAD}")
    if t_in is None or t_out is None:
        continue
    inside[v] = (t_in, t_out)
    gaps = [b[0] - a[0] for a, b in zip(rows, rows[1:]) if b[0] >= t_in - 1.0 and a[0] <= t_out + 1.0]
    f.check(gaps and max(gaps) <= MAX_TRACE_GAP_S,
            f"  ... densely: largest gap between its states there {max(gaps, default=math.inf):.2f} s")
    if v in slot:
        # The slot itself is sized for the bare region (no margin): compare with that.
        t_in0 = first_time(rows, lambda row: row[1] + length / 2, s_in)
        t_out0 = first_time(rows, lambda row: row[1] - length / 2, s_out)
        f.check(t_in0 >= slot[v][0] - SLOT_TOLERANCE_S and t_out0 <= slot[v][1] + SLOT_TOLERANCE_S,
                f"  ... inside {t_in0:.2f}-{t_out0:.2f} s, within its slot {slot[v][0]:.2f}-{slot[v][1]:.2f} s")
if len(inside) == 2:
    first, second = sorted((0, 1), key=lambda v: inside[v][0])
    clear = inside[second][0] - inside[first][1]
    f.check(clear > 0.0, f"never inside together (region + {MARGIN_M} m): vehicle {first} "
                         f"{inside[first][0]:.2f}-{inside[first][1]:.2f} s, vehicle {second} "
                         f"{inside[second][0]:.2f}-{inside[second][1]:.2f} s, {clear:.2f} s apart")
    if len(slot) == 2:
        f.check(first == min((0, 1), key=lambda v: slot[v][0]), "  ... in the order of their slots")


# --- no collision -----------------------------------------------------------------------------
f.check(summary.get("collisions") == 0, f"the observer saw no collision ({summary.get('collisions')})")
if len(region) == 2 and all(samples.values()):
    t_from = max(samples[0][0][0], samples[1][0][0])
    t_to = min(samples[0][-1][0], samples[1][-1][0])
    hits, closest, steps = [], math.inf, 0
    t = t_from
    while t <= t_to:
        poses = [interpolate(samples[v], t) for v in (0, 1)]
        closest = min(closest, math.dist(poses[0][1:3], poses[1][1:3]))
        if overlap(*(footprint(p[1], p[2], p[3], region[v][2], width_m) for v, p in zip((0, 1), poses))):
            hits.append(round(t, 2))
        t += 0.05
        steps += 1
    f.check(steps > 100 and not hits, f"footprints never overlap over {steps} instants "
                                      f"(closest centres {closest:.1f} m; overlaps at {hits[:5]})")

# --- both arrive, nothing left behind -----------------------------------------------------------
for v in (0, 1):
    c = cars[v]
    f.check(c.get("arrived") is True and c.get("outcome") == "arrived",
            f"vehicle {v} arrived ({c.get('outcome')}, trip {c.get('trip_s', -1):.1f} s, "
            f"free flow {c.get('free_flow_s', -1):.1f} s, stopped {c.get('stopped_time_s', -1):.1f} s)")
f.check(summary.get("arrived") == 2 and summary.get("success") is True,
        f"the fleet summary: {summary.get('arrived')}/2 arrived, success {summary.get('success')}")
left = [pid for pid in fleet_pids(out) if alive(pid)]
f.check(len(fleet_pids(out)) == 4 and not left, f"4 processes recorded, none left behind ({left})")
f.finish()
