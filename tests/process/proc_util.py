"""Helpers of the process tests: where things are, bounded runs, PID-based cleanup."""
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "deploy" / "lib"))
from fleetlib import stop_pids, pid_alive as alive  # noqa: E402,F401  (as deploy/fleet does)
BUILD = Path(os.environ.get("COOPNAV_BUILD_DIR", REPO / "build"))
BIN = BUILD / "bin"
EXECUTABLES = ["coopnav-vehicle", "coopnav-infrastructure", "coopnav-observer", "coopnav-config",
               "coopnav-map", "coopnav-discovery-server"]


_claimed_domain = None


def test_domain():
    """A DDS domain of our own, so tests running side by side never hear each other: one of
    100, 104, .., 228 claimed with an exclusive file lock held until this process exits (the
    same pool as unique_domain_id() of the C++ tests, which says why 4 apart)."""
    global _claimed_domain
    if _claimed_domain is None:
        import fcntl
        for k in range(33):
            dom = 100 + 4 * ((os.getpid() + k) % 33)
            f = open(f"/tmp/coopnav-test-domain-{dom}.lock", "a+")
            try:
                fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                f.close()
                continue
            _claimed_domain = (dom, f)  # keep the file open: it holds the lock
            break
        else:
            _claimed_domain = (100 + 4 * (os.getpid() % 33), None)
    return _claimed_domain[0]


def run(argv, timeout=60, env=None):
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})


def fleet_pids(out):
    """The PIDs deploy/fleet recorded in OUT/pids (one "PID NAME" a line)."""
    path = Path(out) / "pids"
    if not path.exists():
        return []
    return [int(line.split()[0]) for line in path.read_text().splitlines() if line.strip()]


def run_fleet(out, args, timeout):
    """deploy/fleet run --no-build --quiet --out OUT ARGS, bounded by `timeout`. If it has to be
    killed, the fleet's own children (started in sessions of their own, so the kill does not
    reach them) are stopped by the PIDs it recorded; returncode is then None."""
    argv = [str(REPO / "deploy" / "fleet"), "run", "--no-build", "--quiet", "--out", str(out)] + list(args)
    try:
        return run(argv, timeout=timeout)
    except subprocess.TimeoutExpired as e:
        stopped = stop_pids(fleet_pids(out))
        text = lambda b: b.decode(errors="replace") if isinstance(b, bytes) else (b or "")
        return subprocess.CompletedProcess(
            argv, None, text(e.stdout),
            text(e.stderr) + f"\ndeploy/fleet still running after {timeout} s: killed, stopped {stopped}")


class Failures:
    def __init__(self):
        self.items = []

    def check(self, ok, what):
        print(("  ok    " if ok else "  FAIL  ") + what)
        if not ok:
            self.items.append(what)

    def finish(self):
        if self.items:
            print(f"{len(self.items)} check(s) failed")
            sys.exit(1)
        print("all checks passed")


def stop(proc, grace=5.0):
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(timeout=grace)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


def footprint(x, y, theta, length, width):
    """Corners of a vehicle's footprint centred at (x, y), as the observer places it."""
    c, s = math.cos(theta), math.sin(theta)
    return [(x + c * dx - s * dy, y + s * dx + c * dy)
            for dx, dy in ((length / 2, width / 2), (-length / 2, width / 2), (-length / 2, -width / 2),
                           (length / 2, -width / 2))]


def overlap(p, q):
    """Separating axis test of two convex quadrilaterals."""
    for poly in (p, q):
        for i in range(4):
            (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % 4]
            ax, ay = y2 - y1, x1 - x2
            pa = [ax * x + ay * y for x, y in p]
            qa = [ax * x + ay * y for x, y in q]
            if max(pa) < min(qa) or max(qa) < min(pa):
                return False
    return True
