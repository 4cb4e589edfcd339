#!/usr/bin/env python3
"""Where a running fleet's CPU goes, thread by thread (a measurement, not a test).

  tests/benchmark/thread_cpu.py --pids RUN/pids [--window 20] [--kind vehicle]

Reads the PID file deploy/fleet writes (one "pid name" per line), takes each process's threads
(/proc/PID/task/TID: CPU time from stat, time spent waiting for a CPU from schedstat, and
how often it blocked, the voluntary context switches of status) at the start and at the end
of the window, and prints a Markdown table per thread rank: the threads
of a process in the order they were made (rank 0 is the main thread, then the vendor's
threads as its participant made them; Fast DDS 2.9 and Cyclone 0.10 both leave them
unnamed or name them alike), summed over every process of the kind. A process or thread
that ends during the window is left out. Used in docs/PERFORMANCE.md to tell the control
loop's own CPU from the middleware's threads under load. The blocks per second are the
thread's wake-ups: on a virtual machine each costs more than most of the work it wakes for
(a context switch, and re-arming a timer when it slept with a timeout), so they say where
fewer wake-ups would pay.
"""
import argparse
import os
import sys
import time
from pathlib import Path

TICKS = os.sysconf("SC_CLK_TCK")


def thread_times(pid):
    """{tid: (name, cpu_s, wait_s, blocks)} of a process, or {} if it is gone."""
    out = {}
    try:
        tids = sorted(int(t) for t in os.listdir(f"/proc/{pid}/task"))
    except OSError:
        return out
    for tid in tids:
        try:
            stat = Path(f"/proc/{pid}/task/{tid}/stat").read_text()
            sched = Path(f"/proc/{pid}/task/{tid}/schedstat").read_text().split()
            status = Path(f"/proc/{pid}/task/{tid}/status").read_text()
        except OSError:
            continue
        name = stat[stat.index("(") + 1:stat.rindex(")")]
        fields = stat[stat.rindex(")") + 2:].split()
        cpu = (int(fields[11]) + int(fields[12])) / TICKS  # utime + stime
        blocks = int(status.split("\nvoluntary_ctxt_switches:")[1].split()[0])
        out[tid] = (name, cpu, int(sched[1]) / 1e9, blocks)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--pids", type=Path, required=True, help="the fleet's PID file (RUN/pids)")
    p.add_argument("--window", type=float, default=20.0, help="seconds between the two readings")
    p.add_argument("--kind", default="vehicle", help="processes whose name starts with this")
    args = p.parse_args()
    if not args.pids.is_file():
        sys.exit(f"thread_cpu: no PID file {args.pids}")
    procs = {}
    for line in args.pids.read_text().splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].isdigit() and parts[1].startswith(args.kind):
            procs[parts[1]] = int(parts[0])
    if not procs:
        sys.exit(f"thread_cpu: no process named {args.kind}* in {args.pids}")
    before = {name: thread_times(pid) for name, pid in procs.items()}
    t0 = time.monotonic()
    time.sleep(args.window)
    after = {name: thread_times(pid) for name, pid in procs.items()}
    wall = time.monotonic() - t0
    ranks = {}
    alive = 0
    for name, threads in after.items():
        if not threads or not before[name]:
            continue
        alive += 1
        for rank, tid in enumerate(sorted(threads)):
            if tid not in before[name]:
                continue
            label, cpu1, wait1, blocks1 = threads[tid]
            _, cpu0, wait0, blocks0 = before[name][tid]
            r = ranks.setdefault(rank, {"names": set(), "cpu": 0.0, "wait": 0.0, "blocks": 0, "n": 0})
            r["names"].add(label)
            r["cpu"] += cpu1 - cpu0
            r["wait"] += wait1 - wait0
            r["blocks"] += blocks1 - blocks0
            r["n"] += 1
    total = sum(r["cpu"] for r in ranks.values())
    print(f"{alive} {args.kind} processes alive over {wall:.1f} s: {total:.1f} CPU s "
          f"({100 * total / wall:.0f} % of a core)\n")
    print("| thread rank | names | threads | CPU s | share | waiting for a CPU s | blocks/s per thread |")
    print("|---|---|---|---|---|---|---|")
    for rank in sorted(ranks):
        r = ranks[rank]
        share = 100 * r["cpu"] / total if total > 0 else 0.0
        print(f"| {rank} | {', '.join(sorted(r['names']))} | {r['n']} | {r['cpu']:.1f} | {share:.0f} % | {r['wait']:.1f} | {r['blocks'] / wall / max(r['n'], 1):.1f} |")


if __name__ == "__main__":
    main()
