#!/usr/bin/env python3
"""Hostile wire input (W7): coopnav-hostile-peer joins a running fleet's domain and sends, five
times a second, orders and "everybody may go now" slot tables from an owner id that owns
nothing, that id's heartbeat claiming every crossroad, impossible slots in the real owners'
names, replays of owner 0's first heartbeat and an absurd far-away vehicle. The fleet must not
care: every agent arrives, nothing collides, no process fails, and the vehicles and the owner
counted what they refused. The peer is stopped by its PID."""
import argparse
import json
import shutil
import subprocess
import time
from pathlib import Path

from proc_util import BIN, Failures, run_fleet, stop, test_domain

parser = argparse.ArgumentParser()
parser.add_argument("--vendor", default="fastdds")
parser.add_argument("--out", required=True)
args = parser.parse_args()
out = Path(args.out)
shutil.rmtree(out, ignore_errors=True)
out.mkdir(parents=True)
domain = test_domain()
common = ["--set", f"dds.vendor={args.vendor}", "--set", f"dds.domain_id={domain}"]

f = Failures()
t0 = time.time()
log = open(out / "hostile-peer.log", "w")
peer = subprocess.Popen([str(BIN / "coopnav-hostile-peer"), "--crossroads", "64", "--vehicles", "16"] + common,
                        stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
try:
    p = run_fleet(out / "fleet", ["--set", "map=grid:3x3", "--set", "fleet.vehicles=10",
                                  "--set", "fleet.departure_spacing_s=2.0", "--set", "fleet.timeout_s=240"] + common,
                  timeout=300)
finally:
    peer_alive = peer.poll() is None
    stop(peer)
    log.close()
print(p.stdout[-3000:])
print(p.stderr[-2000:])
f.check(peer_alive, "the hostile peer ran for the whole fleet run")
f.check(p.returncode == 0, f"deploy/fleet exit code 0 (got {p.returncode}) in {time.time() - t0:.0f} s")
s = json.loads((out / "fleet" / "summary.json").read_text()) if (out / "fleet" / "summary.json").exists() else {}
f.check(bool(s), "summary.json written")
if s:
    f.check(s["collisions"] == 0, f"no collision ({s['collisions']})")
    f.check(s["arrived"] == s["agents"], f"every agent arrived ({s['arrived']}/{s['agents']})")
    f.check(not s["exit_codes"], f"no process failed ({s['exit_codes']})")
    f.check(s["orders_rejected"] > 0, f"orders of the foreign owner rejected ({s['orders_rejected']})")
    f.check(s["slot_tables_rejected"] > 0, f"foreign or impossible slot tables rejected ({s['slot_tables_rejected']})")
    f.check(s["heartbeats_rejected"] > 0, f"the foreign owner's heartbeats rejected ({s['heartbeats_rejected']})")
    # A higher id wins a contested crossroad: a foreign id counted as an owner took every
    # crossroad from the real one (CI of 2026-12-22: 9 given up, 0/7 arrived).
    f.check(s["owner_heartbeats_rejected"] > 0 and s["crossroads_given_up"] == 0,
            f"the real owner ignored them too ({s['owner_heartbeats_rejected']} rejected, "
            f"{s['crossroads_given_up']} crossroads given up)")
    f.check(s["orders"] > 0 and s["acks"] > 0, f"the real owner's orders were answered ({s['orders']} / {s['acks']})")
f.finish()
