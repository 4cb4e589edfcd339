#!/usr/bin/env python3
"""deploy/bench-scale: how far one machine carries a fleet in which every vehicle is its own
process with its own DDS participant (issue W8). For each vendor and each N it runs one fleet
(`deploy/fleet run --no-build`, Krems by default, 25 % dynamic obstacles, fleet.infrastructure
owners) after the other, samples the memory of the fleet's processes while it runs, and
reports per run:

  N, vendor (with the Fast DDS discovery the fleet used: server or multicast), status,
  processes, real-time factor (and control deadline misses), coordination round trip (order
  sent -> last ACK: median of the owners' medians, and the largest owner p99; sim time, the
  last ACK stamped when it arrives), deliveries per second (every topic, every reader),
  PSS peak (sum over the fleet, sampled every --sample-s), CPU seconds (user + system of the
  fleet and its driver) and CPU % of the machine's cores, collisions, arrivals, wall time;
  in the CSV also observer_stall_max_s, the longest time the observer's trace did not grow
  while vehicles ran (past 20 s its threads' stacks go to OUT/VENDOR-nN-sS/observer-stacks.txt,
  with gdb if installed).

Writes OUT/bench-scale.md (Markdown table), OUT/bench-scale.csv, OUT/bench-scale.png and .svg
(real-time factor and PSS against N per vendor; needs python3-matplotlib) and keeps each run's
folder (OUT/VENDOR-nN-sS: summary.json, logs, per-process results, and
bench-processes.json: CPU and PSS per kind of process). Progress goes to stderr.
A run that failed, timed out or was stopped is still a row, with its status (a run cut by
fleet.timeout_s keeps its figures: on Krems some lanes only have long routes, and one slow
dynamic obstacle can outlast the others). After a run of a vendor reaches less than half its
time scale, or leaves no summary, its larger N are skipped (rows "skipped") unless --keep-going.

--search: instead of one run at --time-scale, search --search-scales for the highest
fleet.time_scale whose control deadline misses stay below 1 % (up from --time-scale while
under 1 %, down while not); every run is a row, and the table ends with the scale found.

Exit status: 0 when every run succeeded (all agents arrived, no collision), 1 otherwise, 2 for
bad arguments."""
import argparse
import csv
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
sys.path.insert(0, str(REPO / "deploy" / "lib"))
import fleetlib  # noqa: E402

VENDORS = ("fastdds", "cyclonedds", "mixed")
MISS_LIMIT_PCT = 1.0
SKIP_BELOW_RTF = 0.5  # larger N of a vendor are skipped after a run below this share of its scale


def log(msg):
    print(f"bench-scale: {msg}", file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------------------------
# /proc sampling: the fleet's processes are the driver's children, each in a session of its own;
# their PIDs are in OUT/pids as soon as they start.

def fleet_pids(out):
    return list(fleet_names(out))


def fleet_names(out):
    """{pid: name} from OUT/pids ("PID NAME" a line, e.g. "1234 vehicle-7")."""
    try:
        text = (Path(out) / "pids").read_text()
    except OSError:
        return {}
    names = {}
    for line in text.splitlines():
        parts = line.split()
        if parts:
            names[int(parts[0])] = parts[1] if len(parts) > 1 else "?"
    return names


def kind(name):
    return name.rsplit("-", 1)[0] if name[-1:].isdigit() else name  # vehicle-7 -> vehicle


def pss_kib(pid):
    """Proportional set size of PID in KiB (shared pages split among their users), or None."""
    try:
        with open(f"/proc/{pid}/smaps_rollup") as f:
            for line in f:
                if line.startswith("Pss:"):
                    return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        pass
    return None


def cpu_ticks(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return int(fields[11]) + int(fields[12])  # utime, stime
    except (OSError, ValueError, IndexError):
        return None


class Sampler:
    def __init__(self, out):
        self.out = out
        self.peak_kib = 0
        self.peak_processes = 0
        self.samples = 0
        self.cpu_last = {}  # pid -> last utime+stime seen (ticks)
        self.pss_max = {}  # pid -> largest PSS seen (KiB)
        self.names = {}

    def sample(self):
        total = 0
        alive = 0
        self.names = fleet_names(self.out)
        for pid in self.names:
            if not fleetlib.is_coopnav(pid):
                continue
            kib = pss_kib(pid)
            ticks = cpu_ticks(pid)
            if kib is None:
                continue
            total += kib
            alive += 1
            self.pss_max[pid] = max(kib, self.pss_max.get(pid, 0))
            if ticks is not None:
                self.cpu_last[pid] = ticks
        self.samples += 1
        if total > self.peak_kib:
            self.peak_kib = total
            self.peak_processes = alive

    def cpu_s_sampled(self):
        return sum(self.cpu_last.values()) / os.sysconf("SC_CLK_TCK")

    def by_kind(self):
        """Per kind of process (vehicle, infrastructure, observer): count, CPU seconds seen
        (up to the last sample) total and largest, PSS peak per process mean and largest."""
        hz = os.sysconf("SC_CLK_TCK")
        out = {}
        for pid, name in self.names.items():
            k = out.setdefault(kind(name), {"processes": 0, "cpu_s": 0.0, "cpu_s_max": 0.0,
                                            "pss_mib_sum": 0.0, "pss_mib_max": 0.0})
            cpu = self.cpu_last.get(pid, 0) / hz
            pss = self.pss_max.get(pid, 0) / 1024.0
            k["processes"] += 1
            k["cpu_s"] += cpu
            k["cpu_s_max"] = max(k["cpu_s_max"], cpu)
            k["pss_mib_sum"] += pss
            k["pss_mib_max"] = max(k["pss_mib_max"], pss)
        for k in out.values():
            k["pss_mib_mean"] = round(k.pop("pss_mib_sum") / max(1, k["processes"]), 2)
            k["cpu_s"] = round(k["cpu_s"], 1)
            k["cpu_s_max"] = round(k["cpu_s_max"], 1)
            k["pss_mib_max"] = round(k["pss_mib_max"], 2)
        return out


# ---------------------------------------------------------------------------------------------
# Pinned binaries: a build that relinks while the bench runs (minutes to hours) would give the
# runs different programs, or a half-written one ("Permission denied" at start: measured).

PINNED = ("coopnav-vehicle", "coopnav-infrastructure", "coopnav-observer", "coopnav-discovery-server",
          "coopnav-config")


def pin_binaries(out, attempts=6, wait_s=20.0):
    """Copies the fleet's executables into OUT/build/bin once, checks that each runs
    (--help), and points deploy/fleet there (COOPNAV_BUILD_DIR). Returns their mtimes."""
    src = fleetlib.build_dir(REPO) / "bin"
    dst = Path(out) / "build" / "bin"
    dst.mkdir(parents=True, exist_ok=True)
    for attempt in range(attempts):
        try:
            stamps = {}
            for name in PINNED:
                tmp = dst / f".{name}.tmp"
                shutil.copy2(src / name, tmp)
                os.replace(tmp, dst / name)
                stamps[name] = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime((src / name).stat().st_mtime))
                subprocess.run([str(dst / name), "--help"], capture_output=True, timeout=30, check=True)
            os.environ["COOPNAV_BUILD_DIR"] = str(dst.parent)
            return stamps
        except (OSError, subprocess.SubprocessError) as e:
            log(f"copying the executables from {src} failed ({e}); retrying in {wait_s:.0f} s (a relink?)")
            time.sleep(wait_s)
    raise SystemExit(f"deploy/bench-scale: could not copy working executables from {src}")


# ---------------------------------------------------------------------------------------------
# One run

def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def rtf_every_vehicle(s, out, scale, rate_hz):
    """time_scale x (1 - missed / expected control ticks) over every vehicle, arrived or not.

    The summary's real_time_factor divides the misses of every vehicle by the ticks of the
    arrived ones between departure and arrival, so a fleet where most cars never arrive gets
    a meaningless (even negative) figure. Here a vehicle's ticks run from sim time 0 (deploy/
    fleet starts every process before the epoch) to its arrival, or to the end of the run for
    one that was stopped; a process that started after the epoch is counted from 0 too, which
    makes this slightly optimistic for fleets whose start-up overran."""
    vehicles = fleetlib.read_json_files(out / "vehicles")
    if not vehicles or "epoch_unix_s" not in s:
        return None, None
    end_s = (s["stopped_unix_s"] - s["epoch_unix_s"]) * scale
    missed = sum(v.get("control_ticks_missed", 0) for v in vehicles)
    expected = sum(max(1.0, v["arrival_s"] if v["arrived"] else end_s) * rate_hz for v in vehicles)
    miss = min(1.0, missed / expected)
    return round(scale * (1.0 - miss), 3), round(100.0 * miss, 2)


class ObserverWatch:
    """The observer's trace (OUT/trace.jsonl) grows while any vehicle runs: it records every
    state it hears. One whose trace stopped growing has stood still, and an observer that hangs
    makes "0 collisions" cover only the time before (session 23: one never logged again after
    t = 49 s of a 100-vehicle run). stall_max_s is the longest such time seen; past stall_s the
    observer's threads' stacks are taken once with gdb, if installed, into
    OUT/observer-stacks.txt: what it waits on."""

    def __init__(self, out, stall_s=20.0):
        self.out = Path(out)
        self.stall_s = stall_s
        self.size = -1
        self.since = time.time()
        self.stall_max_s = 0.0
        self.stacks_taken = False

    def check(self, names):
        now = time.time()
        trace = self.out / "trace.jsonl"
        size = trace.stat().st_size if trace.exists() else -1
        observer = [pid for pid, name in names.items() if name == "observer" and fleetlib.is_coopnav(pid)]
        vehicles = any(kind(name) == "vehicle" and fleetlib.is_coopnav(pid) for pid, name in names.items())
        # An empty trace: sim time 0 has not come yet (nothing is recorded before it).
        if size != self.size or size <= 0 or not observer or not vehicles:
            self.size, self.since = size, now
            return
        stalled = now - self.since
        self.stall_max_s = max(self.stall_max_s, stalled)
        if stalled < self.stall_s or self.stacks_taken:
            return
        self.stacks_taken = True
        path = self.out / "observer-stacks.txt"
        if fleetlib.write_stacks(observer[0], path):
            log(f"  the observer's trace has not grown for {stalled:.0f} s while vehicles run: its "
                f"threads' stacks are in {path}")
        else:
            log(f"  the observer's trace has not grown for {stalled:.0f} s while vehicles run; "
                "gdb is not installed, so no stacks")


def run_one(args, vendor, n, scale, out):
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    sets = [f"map={args.map}", f"fleet.vehicles={n}", f"fleet.infrastructure={args.owners}",
            f"dds.vendor={vendor}", f"fleet.time_scale={scale}", f"fleet.timeout_s={args.timeout}",
            f"fleet.max_route_m={args.max_route_m}"]
    if args.domain_id is not None:
        sets.append(f"dds.domain_id={args.domain_id}")
    sets += args.sets  # last: the caller's --set wins
    cmd = [str(REPO / "deploy" / "fleet"), "run", "--no-build", "--quiet", "--out", str(out)]
    for s in sets:
        cmd += ["--set", s]
    # The driver's own bound is fleet.timeout_s (wall, from sim time 0); this one only catches
    # a driver that hangs: start-up allowance, stop grace, settle time and margin on top.
    hard_limit = fleetlib.start_allowance_s(fleetlib.effective_config(REPO, [], sets)) + args.timeout + 60.0 + 0.1 * n
    row = {"n": n, "vendor": vendor, "time_scale": scale, "status": "", "out_dir": str(out),
           "load_1min_before": round(os.getloadavg()[0], 2)}
    sampler = Sampler(out)
    watch = ObserverWatch(out)
    cpu0 = children_cpu_s()
    t0 = time.time()
    killed = False
    with open(out / "bench-driver.log", "w") as driver_log:
        p = subprocess.Popen(cmd, stdout=driver_log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        try:
            while True:
                try:
                    p.wait(timeout=args.sample_s)
                    break
                except subprocess.TimeoutExpired:
                    pass
                sampler.sample()
                watch.check(sampler.names)
                if time.time() - t0 > hard_limit:
                    killed = True
                    log(f"  driver still running after {hard_limit:.0f} s: stopping it")
                    p.send_signal(signal.SIGTERM)  # deploy/fleet stops its fleet and summarises
                    try:
                        p.wait(timeout=40)
                    except subprocess.TimeoutExpired:
                        p.kill()
                        p.wait()
                    break
        except KeyboardInterrupt:
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(timeout=40)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
            fleetlib.stop_pids(fleet_pids(out))
            raise
    fleetlib.stop_pids(fleet_pids(out))  # normally none is left: deploy/fleet stops them by PID
    run_wall = time.time() - t0
    # RUSAGE_CHILDREN: every descendant that was waited for (deploy/fleet waits for each of
    # its processes), so this is the fleet's whole CPU, the python driver included.
    cpu_s = children_cpu_s() - cpu0
    row["load_1min_after"] = round(os.getloadavg()[0], 2)
    row["exit_code"] = p.returncode
    row["run_wall_s"] = round(run_wall, 1)
    row["cpu_s"] = round(cpu_s, 1)
    row["cpu_s_sampled"] = round(sampler.cpu_s_sampled(), 1)
    row["cpu_pct"] = round(100.0 * cpu_s / (run_wall * (os.cpu_count() or 1)), 1) if run_wall > 0 else None
    row["pss_peak_mib"] = round(sampler.peak_kib / 1024.0, 1) if sampler.peak_kib else None
    row["pss_per_process_mib"] = (round(sampler.peak_kib / 1024.0 / sampler.peak_processes, 2)
                                  if sampler.peak_processes else None)
    row["pss_samples"] = sampler.samples
    row["observer_stall_max_s"] = round(watch.stall_max_s, 1)
    # Which kind of process the CPU and memory went to (sampled: CPU up to the last sample).
    (out / "bench-processes.json").write_text(json.dumps(sampler.by_kind(), indent=2) + "\n")
    summary_path = out / "summary.json"
    if not summary_path.exists():
        row["status"] = "killed, no summary" if killed else f"no summary (exit {p.returncode})"
        return row
    s = json.loads(summary_path.read_text())
    owners = fleetlib.read_json_files(out / "infrastructure")
    p99 = [o["round_trip_s_p99"] for o in owners if o.get("round_trips") and o.get("round_trip_s_p99") is not None]
    delivered = sum(m.get("delivered", 0) for m in s["messages"].values())
    sent = sum(m.get("sent", 0) for m in s["messages"].values())
    wall = s["wall_time_s"]
    if s["success"]:
        status = "ok"
    elif s["timed_out"]:
        status = "timed out"
    elif s["interrupted"]:
        status = "stopped" if killed else "interrupted"
    else:
        status = "failed"
    cfg = json.loads((out / "config.json").read_text())
    rtf_all, miss_all = rtf_every_vehicle(s, out, scale, cfg["vehicle.control_rate_hz"])
    row.update({
        "rtf_every_vehicle": rtf_all,
        "miss_pct_every_vehicle": miss_all,
        "status": status,
        "processes": s["processes_started"],
        "agents": s["agents"],
        "dynamic_obstacles": s["dynamic_obstacles"],
        "arrived": s["arrived"],
        "missing_results": s["missing_results"],
        "collisions": s["collisions"],
        "real_time_factor": s["real_time_factor"],
        "control_deadline_miss_pct": s["control_deadline_miss_pct"],
        "round_trips": sum(o.get("round_trips", 0) for o in owners),
        "round_trip_ms_median": (round(1000.0 * s["order_ack_round_trip_s_median"], 1)
                                 if s["order_ack_round_trip_s_median"] is not None else None),
        "round_trip_ms_p99": round(1000.0 * max(p99), 1) if p99 else None,
        "ack_timeouts": s["ack_timeouts"],
        "fastdds_discovery": s.get("fastdds_discovery", "none"),
        "messages_sent": sent,
        "deliveries": delivered,
        "deliveries_per_s": round(delivered / wall) if wall > 0 else None,
        "sim_time_s": s["sim_time_s"],
        "wall_time_s": wall,
        "exit_codes_nonzero": len(s["exit_codes"]),
    })
    return row


# ---------------------------------------------------------------------------------------------
# Output

CSV_FIELDS = ["n", "vendor", "time_scale", "status", "processes", "agents", "dynamic_obstacles",
              "arrived", "missing_results", "collisions", "real_time_factor",
              "control_deadline_miss_pct", "rtf_every_vehicle", "miss_pct_every_vehicle", "round_trips", "round_trip_ms_median",
              "round_trip_ms_p99", "ack_timeouts", "fastdds_discovery", "messages_sent", "deliveries",
              "deliveries_per_s", "pss_peak_mib", "pss_per_process_mib", "pss_samples", "observer_stall_max_s", "cpu_s",
              "cpu_s_sampled", "cpu_pct", "sim_time_s", "wall_time_s", "run_wall_s",
              "exit_code", "exit_codes_nonzero", "load_1min_before", "load_1min_after", "out_dir"]


def fmt(v, none="–"):
    return none if v is None or v == "" else str(v)


def md_row(r):
    def pair(a, b):
        return f"{fmt(r.get(a))} ({fmt(r.get(b))})"
    arrived = f"{fmt(r.get('arrived'))}/{fmt(r.get('agents'))}" if r.get("agents") is not None else "–"
    return ("| " + " | ".join([
        str(r["n"]), r["vendor"] + (f" ({r['fastdds_discovery']})" if r.get("fastdds_discovery", "none") != "none" else ""),
        fmt(r.get("time_scale")), r["status"], fmt(r.get("processes")),
        pair("real_time_factor", "control_deadline_miss_pct"),
        pair("rtf_every_vehicle", "miss_pct_every_vehicle"),
        f"{fmt(r.get('round_trip_ms_median'))} / {fmt(r.get('round_trip_ms_p99'))}",
        fmt(r.get("deliveries_per_s")),
        pair("pss_peak_mib", "pss_per_process_mib"),
        f"{fmt(r.get('cpu_s'))} ({fmt(r.get('cpu_pct'))} %)",
        fmt(r.get("collisions")), arrived, fmt(r.get("wall_time_s")),
        f"{fmt(r.get('load_1min_before'))} / {fmt(r.get('load_1min_after'))}",
    ]) + " |")


MD_HEADER = ("| N | vendor | time scale | status | processes | RTF (deadline miss %) "
             "| RTF every vehicle (miss %) "
             "| round trip median / p99 ms (sim) | deliveries/s | PSS peak MiB (per process) "
             "| CPU s (% of {cores} cores) | collisions | arrived | wall s | load 1 min before / after |\n"
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def write_outputs(args, rows, best, started, with_plot=False):
    """The table and CSV after every run (a bench cut short keeps them); the plot only at the
    end: matplotlib costs seconds of CPU that the next fleet's start-up would feel."""
    out = Path(args.out)
    with open(out / "bench-scale.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip() or "unknown"
    lines = [
        "# deploy/bench-scale",
        "",
        f"- started {time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(started))}, commit {commit}, "
        f"{os.cpu_count()} cores, load average at the end {' / '.join(f'{x:.2f}' for x in os.getloadavg())}",
        f"- map {args.map}, {args.owners} infrastructure processes, fleet.max_route_m {args.max_route_m}, "
        f"fleet.timeout_s {args.timeout}" + (f", --set {' '.join(args.sets)}" if args.sets else ""),
        "- executables copied once from the build (built " +
        ", ".join(f"{k} {v}" for k, v in getattr(args, "binaries", {}).items()) + ")",
        "- processes = vehicles + owners + observer (+ the discovery server under Fast DDS discovery server); RTF = the summary's real_time_factor, time_scale x "
        "(1 - control deadline misses of every vehicle / ticks of the arrived ones, departure to arrival); "
        "RTF every vehicle = the same over every vehicle's ticks from sim time 0 to its arrival or the run's end "
        "(meaningful when many cars never arrive); "
        "round trip = order sent -> last ACK at the owner, median of the owners' medians / largest "
        "owner p99, in sim time, the last ACK stamped when it woke the owner (before session 35 at the owners' next 20 Hz tick, so a multiple of 50 ms); deliveries/s = samples delivered to "
        "readers, every topic, / wall time; PSS = peak of the fleet's summed PSS (sampled every "
        f"{args.sample_s} s); CPU = user + system of the fleet and its driver over the whole run "
        "(start-up included).",
        "",
        MD_HEADER.format(cores=os.cpu_count()),
    ]
    lines += [md_row(r) for r in rows]
    if best:
        lines += ["", f"Highest fleet.time_scale with control deadline misses < {MISS_LIMIT_PCT} % "
                      "(searched over " + ", ".join(str(s) for s in args.search_scales) + "):", "",
                  "| N | vendor | time scale |", "|---|---|---|"]
        lines += [f"| {n} | {v} | {fmt(s, 'none')} |" for (v, n), s in sorted(best.items(), key=lambda x: (x[0][1], x[0][0]))]
    (out / "bench-scale.md").write_text("\n".join(lines) + "\n")
    if with_plot:
        plot(out, rows)


def plot(out, rows):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        log("matplotlib not found (Debian: python3-matplotlib, see deploy/install-deps.sh): no plot")
        return False
    fig, (ax_rtf, ax_pss) = plt.subplots(1, 2, figsize=(10, 4))
    for vendor in VENDORS:
        # RTF over every vehicle (the summary's goes negative when most cars never arrive);
        # at several scales (--search) the plot shows each N's highest.
        by_n = {}
        for r in rows:
            if r["vendor"] != vendor or r.get("rtf_every_vehicle") is None:
                continue
            if r["n"] not in by_n or r["rtf_every_vehicle"] > by_n[r["n"]]["rtf_every_vehicle"]:
                by_n[r["n"]] = r
        pts = sorted(by_n.items())
        if not pts:
            continue
        marker = "s" if vendor == "mixed" else "o"
        ax_rtf.plot([n for n, _ in pts], [r["rtf_every_vehicle"] for _, r in pts], marker=marker, label=vendor)
        pss = [(n, r["pss_peak_mib"]) for n, r in pts if r.get("pss_peak_mib")]
        if pss:
            ax_pss.plot([n for n, _ in pss], [m for _, m in pss], marker=marker, label=vendor)
    ax_rtf.axhline(1.0, color="grey", linewidth=0.8, linestyle="--")
    ax_rtf.set_xlabel("vehicles (processes)")
    ax_rtf.set_ylabel("real-time factor (every vehicle's ticks)")
    ax_rtf.set_ylim(bottom=0)
    ax_rtf.set_title("Real-time factor")
    ax_pss.set_xlabel("vehicles (processes)")
    ax_pss.set_ylabel("PSS total, peak (MiB)")
    ax_pss.set_ylim(bottom=0)
    ax_pss.set_title("Memory of the fleet")
    for ax in (ax_rtf, ax_pss):
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend()
    fig.suptitle(f"coopnav deploy/bench-scale ({os.cpu_count()} cores)")
    fig.tight_layout()
    fig.savefig(out / "bench-scale.png", dpi=100)
    fig.savefig(out / "bench-scale.svg")
    plt.close(fig)
    return True


# ---------------------------------------------------------------------------------------------

def int_list(text):
    try:
        values = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text}: expected comma-separated integers")
    if any(v <= 0 for v in values):
        raise argparse.ArgumentTypeError(f"{text}: every N must be positive")
    return values


def float_list(text):
    try:
        values = sorted({float(x) for x in text.split(",") if x.strip()})
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text}: expected comma-separated numbers")
    if not values or any(v <= 0 for v in values):
        raise argparse.ArgumentTypeError(f"{text}: time scales must be positive")
    return values


def vendor_list(text):
    values = [x.strip() for x in text.split(",") if x.strip()]
    bad = [v for v in values if v not in VENDORS]
    if bad or not values:
        raise argparse.ArgumentTypeError(f"{text}: vendors are {', '.join(VENDORS)}")
    return values


def parse_args():
    p = argparse.ArgumentParser(prog="deploy/bench-scale", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--n", type=int_list, default=[50, 100, 150, 200, 250], metavar="N,N,...",
                   help="fleet sizes, vehicles (default 50,100,150,200,250)")
    p.add_argument("--vendors", type=vendor_list, default=["fastdds", "cyclonedds"], metavar="V,V",
                   help="fastdds, cyclonedds, mixed (default fastdds,cyclonedds)")
    p.add_argument("--mixed-at", type=lambda t: [] if t in ("", "none") else int_list(t), default=[100],
                   metavar="N,N", help="also a mixed-vendor fleet at these N (default 100; 'none': no mixed run)")
    p.add_argument("--map", default=str((REPO / ".." / "shared" / "maps" / "krems.osm").resolve()),
                   help="OSM file or grid:RxC (default ../shared/maps/krems.osm beside the checkout)")
    p.add_argument("--owners", type=int, default=2, help="fleet.infrastructure (default 2)")
    p.add_argument("--time-scale", type=float, default=1.0, help="fleet.time_scale (default 1)")
    p.add_argument("--search", action="store_true",
                   help=f"search --search-scales for the highest scale with deadline misses < {MISS_LIMIT_PCT} %%")
    p.add_argument("--search-scales", type=float_list, default=[0.25, 0.5, 1.0, 2.0], metavar="S,S,...",
                   help="scales --search may try (default 0.25,0.5,1,2)")
    p.add_argument("--max-route-m", type=float, default=800.0,
                   help="fleet.max_route_m: bounds each trip and so each run (default 800)")
    p.add_argument("--timeout", type=float, default=300.0,
                   help="fleet.timeout_s per run, wall seconds (default 300)")
    p.add_argument("--domain-id", type=int, help="dds.domain_id of every run (default: the configuration's)")
    p.add_argument("--sample-s", type=float, default=2.0, help="memory sampling period (default 2 s)")
    p.add_argument("--set", action="append", default=[], dest="sets", metavar="KEY=VALUE",
                   help="passed to every run's deploy/fleet (repeatable; wins over the options above)")
    p.add_argument("--out", default=None, help="output folder (default runs/bench-scale-<time>)")
    p.add_argument("--keep-going", action="store_true",
                   help="run larger N of a vendor even after one of its runs fell below half its time scale")
    p.add_argument("--no-build", action="store_true",
                   help="do not install packages or build first (the shell wrapper does both by default)")
    args = p.parse_args()
    if not args.map.startswith("grid:"):
        if not Path(args.map).exists():
            p.exit(2, f"deploy/bench-scale: map {args.map} not found (it is expected in ../shared/maps "
                      f"beside the checkout; pass --map FILE.osm or --map grid:4x4)\n")
        args.map = str(Path(args.map).resolve())
    if args.out is None:
        args.out = str(REPO / "runs" / time.strftime("bench-scale-%Y%m%d-%H%M%S"))
    try:
        # Every run's configuration, checked once before the first starts.
        fleetlib.effective_config(REPO, [], [f"map={args.map}", f"fleet.infrastructure={args.owners}",
                                             f"fleet.time_scale={args.time_scale}",
                                             f"fleet.max_route_m={args.max_route_m}",
                                             f"fleet.timeout_s={args.timeout}"] +
                                  ([f"dds.domain_id={args.domain_id}"] if args.domain_id is not None else []) +
                                  args.sets)
    except fleetlib.ConfigError as e:
        p.exit(2, f"deploy/bench-scale: {e}\n")
    return args


def plan(args):
    runs = [(n, v) for n in sorted(set(args.n)) for v in args.vendors]
    runs += [(n, "mixed") for n in sorted(set(args.mixed_at)) if (n, "mixed") not in runs]
    return sorted(runs, key=lambda x: (x[0], VENDORS.index(x[1])))


def summary_line(r):
    return (f"{r['status']} in {r.get('run_wall_s')} s: RTF {fmt(r.get('real_time_factor'))} "
            f"(misses {fmt(r.get('control_deadline_miss_pct'))} %), arrived {fmt(r.get('arrived'))}/"
            f"{fmt(r.get('agents'))}, collisions {fmt(r.get('collisions'))}, PSS {fmt(r.get('pss_peak_mib'))} MiB, "
            f"CPU {fmt(r.get('cpu_s'))} s, {fmt(r.get('deliveries_per_s'))} deliveries/s")


def main():
    args = parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    started = time.time()
    runs = plan(args)
    rows, best = [], {}
    args.binaries = pin_binaries(out)
    timed_out_at = {}
    log(f"{len(runs)} fleet sizes x vendors, map {args.map}, output {out}")
    try:
        for i, (n, vendor) in enumerate(runs, 1):
            if vendor in timed_out_at and not args.keep_going:
                why = f"N={timed_out_at[vendor]} fell below RTF {SKIP_BELOW_RTF} or left no summary"
                rows.append({"n": n, "vendor": vendor, "time_scale": args.time_scale, "status": f"skipped ({why})"})
                log(f"[{i}/{len(runs)}] {vendor} N={n}: skipped, {why}")
                continue
            scales = args.search_scales if args.search else [args.time_scale]
            # --search starts at the scale nearest --time-scale, then goes up or down.
            k = min(range(len(scales)), key=lambda j: abs(scales[j] - args.time_scale))
            direction = 0
            found = None
            while 0 <= k < len(scales):
                scale = scales[k]
                log(f"[{i}/{len(runs)}] {vendor} N={n} time_scale {scale} ...")
                r = run_one(args, vendor, n, scale, out / f"{vendor}-n{n}-s{scale:g}")
                rows.append(r)
                write_outputs(args, rows, best, started)
                log(f"[{i}/{len(runs)}] {vendor} N={n} time_scale {scale}: {summary_line(r)}")
                # A run cut by fleet.timeout_s still has its figures (Krems has lanes from
                # which every route is long: one slow dynamic obstacle can outlast the rest);
                # only a run that fell far behind real time, or left nothing, stops the vendor.
                if r.get("real_time_factor") is None or r["real_time_factor"] < SKIP_BELOW_RTF * scale:
                    timed_out_at.setdefault(vendor, n)
                if not args.search:
                    break
                good = (r["status"] == "ok" and r.get("control_deadline_miss_pct") is not None
                        and r["control_deadline_miss_pct"] < MISS_LIMIT_PCT)
                if good:
                    found = scale if found is None else max(found, scale)
                step = 1 if good else -1
                if direction and step != direction:
                    break  # turned: the boundary is between this scale and the last
                direction = step
                k += step
            if args.search:
                best[(vendor, n)] = found
                write_outputs(args, rows, best, started)
    except KeyboardInterrupt:
        log("interrupted: the table holds the runs so far")
        write_outputs(args, rows, best, started, with_plot=True)
        sys.exit(130)
    write_outputs(args, rows, best, started, with_plot=True)
    log(f"wrote {out}/bench-scale.md, bench-scale.csv, bench-scale.png/.svg")
    print((out / "bench-scale.md").read_text())
    sys.exit(0 if all(r["status"] == "ok" for r in rows) else 1)


if __name__ == "__main__":
    main()
