"""Helpers of the process tests: where things are, bounded runs, PID-based cleanup."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("COOPNAV_BUILD_DIR", REPO / "build"))
BIN = BUILD / "bin"
EXECUTABLES = ["coopnav-vehicle", "coopnav-infrastructure", "coopnav-observer", "coopnav-config",
               "coopnav-map"]


def test_domain():
    # A domain of our own, so tests running side by side never hear each other.
    return 150 + os.getpid() % 80


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # A zombie is not alive: its parent just has not reaped it yet.
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


def run(argv, timeout=60, env=None):
    return subprocess.run(argv, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})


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
