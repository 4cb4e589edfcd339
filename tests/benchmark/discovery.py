#!/usr/bin/env python3
"""Discovery at fleet scale (a benchmark, not a test): one crossroad owner and M observers,
each its own participant, on one vendor; reports how long until every observer has matched
the owner's latched heartbeat (discovery + endpoint matching + transient-local delivery).

  tests/benchmark/discovery.py --vendor fastdds --observers 104 [--range 400] [--timeout 120]
                               [--hold 20] [--fastdds-xml FILE] [--cyclonedds-xml FILE]

--hold S then keeps the participants up for S seconds and adds the UDP datagrams sent
per second over that window (/proc/net/snmp: what discovery and the owner's heartbeat cost
once everything is matched; run it on an otherwise idle machine). --fastdds-xml replaces
deploy/dds/fastdds.xml (its maxInitialPeersRange still set by --range) and --cyclonedds-xml
deploy/dds/cyclonedds.xml (its MaxAutoParticipantIndex likewise), for A/B runs of discovery
settings. --range sets the participant-index range of the vendor XML (deploy/dds/*.xml ships 400;
deploy/fleet sizes it to the fleet). Prints one Markdown table row. Processes are stopped
by PID, whatever happens."""
import argparse
import os
import signal
import subprocess
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("COOPNAV_BUILD_DIR", REPO / "build")) / "bin"

p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
p.add_argument("--vendor", choices=["fastdds", "cyclonedds"], required=True)
p.add_argument("--observers", type=int, default=104)
p.add_argument("--range", type=int, default=400)
p.add_argument("--timeout", type=float, default=120.0)
p.add_argument("--domain", type=int, default=60 + os.getpid() % 40)
p.add_argument("--hold", type=float, default=0.0)
p.add_argument("--fastdds-xml", type=Path, default=REPO / "deploy/dds/fastdds.xml")
p.add_argument("--cyclonedds-xml", type=Path, default=REPO / "deploy/dds/cyclonedds.xml")
args = p.parse_args()


def udp_datagrams_sent():
    """UDP OutDatagrams of this network namespace, where every participant of the run is."""
    lines = [l.split() for l in Path("/proc/net/snmp").read_text().splitlines() if l.startswith("Udp:")]
    return int(lines[1][lines[0].index("OutDatagrams")])


tmp = Path(tempfile.mkdtemp(prefix="coopnav-discovery-"))
fast = args.fastdds_xml.read_text().replace(
    "<maxInitialPeersRange>400<", f"<maxInitialPeersRange>{args.range}<")
cyc = args.cyclonedds_xml.read_text().replace(
    "<MaxAutoParticipantIndex>400<", f"<MaxAutoParticipantIndex>{args.range}<")
(tmp / "fastdds.xml").write_text(fast)
(tmp / "cyclonedds.xml").write_text(cyc)
common = ["--set", f"dds.vendor={args.vendor}", "--set", f"dds.domain_id={args.domain}",
          "--set", f"dds.fastdds_profiles={tmp / 'fastdds.xml'}",
          "--set", f"dds.cyclonedds_uri=file://{tmp / 'cyclonedds.xml'}", "--set", "observer.trace=false"]
procs = []
logs = []
try:
    procs.append(subprocess.Popen([str(BIN / "coopnav-infrastructure")] + common,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    t0 = time.monotonic()
    for i in range(args.observers):
        log = tmp / f"observer-{i}.log"
        logs.append(log)
        with open(log, "w") as f:
            procs.append(subprocess.Popen([str(BIN / "coopnav-observer")] + common, stdout=f,
                                          stderr=subprocess.STDOUT))
        time.sleep(0.05)
    t_started = time.monotonic()
    matched = {}
    while len(matched) < len(logs) and time.monotonic() - t_started < args.timeout:
        for log in logs:
            if log not in matched and "announces" in log.read_text(errors="replace"):
                matched[log] = time.monotonic() - t_started
        time.sleep(0.2)
    times = sorted(matched.values())
    med = times[len(times) // 2] if times else float("nan")
    row = (f"| {args.vendor} | {args.observers + 1} | {args.range} | {len(matched)}/{len(logs)} | "
           f"{med:.1f} | {times[-1] if times else float('nan'):.1f} | {t_started - t0:.1f} |")
    if args.hold > 0:
        sent0, t_hold = udp_datagrams_sent(), time.monotonic()
        time.sleep(args.hold)
        row += f" {(udp_datagrams_sent() - sent0) / (time.monotonic() - t_hold):.0f} |"
    print(row)
finally:
    for pr in procs:
        if pr.poll() is None:
            pr.send_signal(signal.SIGTERM)
    deadline = time.monotonic() + 10
    for pr in procs:
        try:
            pr.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            pr.kill()
            pr.wait()
