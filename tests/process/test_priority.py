#!/usr/bin/env python3
"""deploy/fleet's lower priority for vehicles reaches the scheduler: a child started the way
deploy/fleet starts a vehicle (fleetlib.Fleet.start with a niceness) runs at that nice value,
and, where the kernel groups tasks by session (kernel.sched_autogroup_enabled=1), so does its
session's autogroup. Without the second, CFS shares the CPU equally between sessions and a
vehicle weighs as much as an owner (fleetlib.lower_priority says what was measured).

Prints what it checked; exit 0 when all held, 1 otherwise."""
import sys
import tempfile
from pathlib import Path

from proc_util import Failures
from fleetlib import Fleet

NICENESS = 7


def autogroups_on():
    try:
        return Path("/proc/sys/kernel/sched_autogroup_enabled").read_text().strip() == "1"
    except OSError:
        return False


def main():
    f = Failures()
    with tempfile.TemporaryDirectory(prefix="coopnav-priority-") as tmp:
        fleet = Fleet(Path(tmp))
        child = fleet.start("sleeper", ["sleep", "30"], niceness=NICENESS)
        plain = fleet.start("plain", ["sleep", "30"])
        try:
            def nice_of(p):
                # Field 19 of /proc/PID/stat, counted after the command name's closing ")".
                return int(Path(f"/proc/{p.pid}/stat").read_text().rsplit(")", 1)[1].split()[16])
            f.check(nice_of(child) == NICENESS, f"the child runs at nice {NICENESS} (got {nice_of(child)})")
            f.check(nice_of(plain) == 0, f"a child started without a niceness runs at nice 0 (got {nice_of(plain)})")
            if autogroups_on():
                group = Path(f"/proc/{child.pid}/autogroup").read_text().split()
                f.check(group[-1] == str(NICENESS),
                        f"its session's autogroup runs at nice {NICENESS} too ({' '.join(group)})")
                other = Path(f"/proc/{plain.pid}/autogroup").read_text().split()
                f.check(other[0] != group[0], f"each child is a session, an autogroup, of its own ({group[0]}, {other[0]})")
            else:
                print("  (kernel.sched_autogroup_enabled is not 1 here: no autogroup to check)")
        finally:
            fleet.stop(["sleeper", "plain"])  # by PID
    if f.items:
        print(f"FAILED: {len(f.items)} check(s)")
        return 1
    print("passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
