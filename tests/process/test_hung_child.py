#!/usr/bin/env python3
"""deploy/fleet stops a child that ignores SIGTERM (a hung process) with SIGKILL after the grace
period, and first writes its threads' stacks to logs/NAME-stacks.txt with gdb: the only clue a
hang leaves (fleetlib.Fleet.take_stacks). A child that stops on SIGTERM leaves no stacks file.
Without gdb the stacks part reports SKIPPED (exit 77) once the kill itself has been checked.

Prints what it checked; exit 0 when all held, 1 otherwise."""
import shutil
import sys
import tempfile
import time
from pathlib import Path

from proc_util import Failures
from fleetlib import STOP_GRACE_S, Fleet


def main():
    f = Failures()
    with tempfile.TemporaryDirectory(prefix="coopnav-hung-") as tmp:
        fleet = Fleet(Path(tmp))
        ready = Path(tmp) / "trap-set"
        hung = fleet.start("hung", ["bash", "-c", f"trap '' TERM; touch {ready}; while true; do sleep 0.1; done"])
        polite = fleet.start("polite", ["sleep", "60"])
        try:
            deadline = time.monotonic() + 20.0
            while not ready.exists() and time.monotonic() < deadline:
                time.sleep(0.05)  # SIGTERM before the trap would end it
            fleet.stop_all()
        finally:
            for p in (hung, polite):
                if p.poll() is None:
                    p.kill()  # by PID
                    p.wait()
        logs = Path(tmp) / "logs"
        f.check(hung.returncode == -9, f"the child that ignores SIGTERM is SIGKILLed (exit {hung.returncode})")
        f.check(polite.returncode == -15, f"the other stops on SIGTERM (exit {polite.returncode})")
        f.check(not (logs / "polite-stacks.txt").exists(), "no stacks for the child that stopped")
        if shutil.which("gdb") is None:
            f.finish()
            print(f"SKIPPED: gdb is not installed, so no stacks to check (the kill after {STOP_GRACE_S:.0f} s was checked)")
            return 77
        stacks = logs / "hung-stacks.txt"
        text = stacks.read_text() if stacks.exists() else ""
        f.check("#0 " in text, f"the hung child's stacks are in {stacks.name} ({len(text)} bytes)")
    f.finish()
    return 0


if __name__ == "__main__":
    sys.exit(main())
