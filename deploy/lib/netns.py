"""A fleet split across Linux network namespaces (W7 "network-level faults").

The infrastructure owners and the observer run in one namespace, the vehicles round-robin in
one or more others. Every namespace has one veth `eth0` into a bridge that lives in a switch
namespace of its own, so DDS between namespaces is real UDP over an Ethernet link, not the
host's loopback. `tc netem` on each `eth0` (egress) puts loss, delay, duplicates and
reordering on every packet that crosses namespaces once; traffic inside a namespace stays on
its own `lo`. Nothing touches the host's interfaces.

Needs root and iproute2 (`ip`, `tc`). The namespaces are named coopnav-<driver pid>-<role>;
`delete()` removes them, and every new split first removes those of drivers that are gone
(a driver that was SIGKILLed cannot clean up after itself).
"""
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

from fleetlib import pid_alive

PREFIX = "coopnav-"
SUBNET = "10.213.0"  # private to the namespaces: it never reaches the host's routing table


class NetnsError(Exception):
    """The namespaces cannot be made here (not root, no iproute2, a kernel without them)."""


def _run(argv, check=True):
    p = subprocess.run(argv, capture_output=True, text=True)
    if check and p.returncode != 0:
        raise NetnsError(f"{' '.join(argv)}: {p.stderr.strip() or p.returncode}")
    return p


def _ip(*args, check=True):
    return _run(["ip", *args], check)


def _tc(ns, *args, check=True):
    return _run(["tc", "-n", ns, *args], check)


def _missing_rights_or_tools():
    if os.geteuid() != 0:
        return "network namespaces need root"
    for tool in ("ip", "tc"):
        if shutil.which(tool) is None:
            return f"'{tool}' (iproute2) is not installed"
    return None


def unavailable_reason(netem=False):
    """Why a split (with `netem`, a split under tc netem) cannot be made on this host, or None.
    Probed by making a namespace with a veth and a bridge (a container may refuse them even
    to root) and putting netem on its lo: some kernels, this project's development VMs' among
    them, are built without sch_netem."""
    missing = _missing_rights_or_tools()
    if missing:
        return missing
    ns = f"{PREFIX}{os.getpid()}-probe"
    try:
        _ip("netns", "add", ns)
        _ip("-n", ns, "link", "add", "br0", "type", "bridge")
        _ip("-n", ns, "link", "add", "eth0", "type", "veth", "peer", "name", "port0")
        _ip("-n", ns, "link", "set", "port0", "master", "br0")
        if netem:
            p = _tc(ns, "qdisc", "add", "dev", "lo", "root", "netem", "delay", "1ms", check=False)
            if p.returncode != 0:
                return f"tc netem is unavailable on this kernel ({os.uname().release}): {p.stderr.strip()}"
        return None
    except NetnsError as e:
        return f"cannot make network namespaces here: {e}"
    finally:
        _ip("netns", "del", ns, check=False)


def netem_args(drop, delay_ms, duplicate, reorder):
    """tc netem arguments for the soak's fault knobs. Delay MIN,MAX becomes netem's
    mean +- jitter, which netem draws uniformly when no distribution is named; netem's
    reorder sends that share of packets at once, ahead of the delayed ones."""
    lo, hi = delay_ms
    # A queue long enough for 300 ms of a fleet's traffic: netem's default of 1000 packets
    # would add tail drops of its own on top of the configured loss.
    args = ["limit", "100000", "loss", f"{100.0 * drop:g}%"]
    if hi > 0:
        args += ["delay", f"{(lo + hi) / 2.0:g}ms", f"{(hi - lo) / 2.0:g}ms"]
    if duplicate > 0:
        args += ["duplicate", f"{100.0 * duplicate:g}%"]
    if reorder > 0 and hi > 0:
        args += ["reorder", f"{100.0 * reorder:g}%"]
    return args


def remove_stale():
    """Delete the namespaces of coopnav drivers that no longer run. Returns their names."""
    p = _ip("-j", "netns", "list", check=False)
    names = [n["name"] for n in json.loads(p.stdout or "[]")] if p.returncode == 0 else []
    stale = []
    for name in names:
        m = re.fullmatch(rf"{PREFIX}(\d+)-.+", name)
        if m and not pid_alive(int(m.group(1))):
            _ip("netns", "del", name, check=False)
            stale.append(name)
    return stale


class NetworkSplit:
    """The namespaces of one run: `infra` (owners and observer), `veh0`..`veh<m-1>` (the
    vehicles, round-robin) and `sw` (the bridge)."""

    def __init__(self, vehicle_namespaces=2, netem=None):
        if vehicle_namespaces < 1:
            raise NetnsError("vehicle namespaces must be >= 1")
        self.tag = f"{PREFIX}{os.getpid()}"
        self.switch = f"{self.tag}-sw"
        self.roles = ["infra"] + [f"veh{j}" for j in range(vehicle_namespaces)]
        self.address = {role: f"{SUBNET}.{i + 1}" for i, role in enumerate(self.roles)}
        self.netem = list(netem) if netem else []
        self.made = []

    def ns(self, role):
        return f"{self.tag}-{role}"

    def role_of(self, process_name):
        """deploy/fleet's process names: observer, infrastructure-J, vehicle-I."""
        if process_name.startswith("vehicle-"):
            i = int(process_name.split("-", 1)[1])
            return f"veh{i % (len(self.roles) - 1)}"
        return "infra"

    def exec_prefix(self, process_name):
        """`ip netns exec` execs the command in place: the child's PID is the coopnav process's."""
        return ["ip", "netns", "exec", self.ns(self.role_of(process_name))]

    def create(self):
        # Not the full probe of unavailable_reason(): callers ran it once before their runs, and
        # a failing `ip` below names its cause anyway.
        reason = _missing_rights_or_tools()
        if reason:
            raise NetnsError(reason)
        remove_stale()
        try:
            self._add(self.switch)
            _ip("-n", self.switch, "link", "add", "br0", "type", "bridge")
            _ip("-n", self.switch, "link", "set", "br0", "up")
            for j, role in enumerate(self.roles):
                ns = self.ns(role)
                self._add(ns)
                # One veth per namespace: eth0 inside, port<j> on the switch's bridge.
                _ip("link", "add", "eth0", "netns", ns, "type", "veth",
                    "peer", "name", f"port{j}", "netns", self.switch)
                _ip("-n", self.switch, "link", "set", f"port{j}", "master", "br0", "up")
                _ip("-n", ns, "addr", "add", f"{self.address[role]}/24", "dev", "eth0")
                _ip("-n", ns, "link", "set", "eth0", "up")
                _ip("-n", ns, "link", "set", "lo", "up")
                # Fast DDS also announces itself by multicast (SPDP, 239.255.0.1): without a
                # route for it sendto fails in a namespace that has no default route.
                _ip("-n", ns, "route", "add", "224.0.0.0/4", "dev", "eth0")
                if self.netem:
                    _tc(ns, "qdisc", "add", "dev", "eth0", "root", "netem", *self.netem)
        except BaseException:
            self.delete()
            raise
        return self

    def _add(self, ns):
        _ip("netns", "add", ns)
        self.made.append(ns)

    def delete(self):
        for ns in reversed(self.made):
            _ip("netns", "del", ns, check=False)
        self.made = []

    def __enter__(self):
        return self.create()

    def __exit__(self, *exc):
        self.delete()
        return False

    def vendor_files(self, cyclone_text, fast_text, folder):
        """{role: (cyclone xml path, fast xml path)}: the sized loopback files of deploy/dds/
        with the namespace's own address as the interface and every namespace as a peer
        (unicast discovery, as on loopback: the bridge would carry multicast, but one
        discovery path for loopback and namespaces keeps mixed fleets matching the same way)."""
        cyclone_if = '<NetworkInterface address="127.0.0.1"/>'
        cyclone_peer = '<Peer address="127.0.0.1"/>'
        fast_if = "<address>127.0.0.1</address>\n        </interfaceWhiteList>"
        fast_peer = "<locator>\n              <udpv4><address>127.0.0.1</address></udpv4>\n            </locator>"
        for shipped, text, name in ((cyclone_if, cyclone_text, "cyclonedds.xml"),
                                    (cyclone_peer, cyclone_text, "cyclonedds.xml"),
                                    (fast_if, fast_text, "fastdds.xml"), (fast_peer, fast_text, "fastdds.xml")):
            if shipped not in text:
                raise NetnsError(f"deploy/dds/{name} changed: '{shipped.splitlines()[0]}' not found")
        peers = list(self.address.values())
        files = {}
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        for role, addr in self.address.items():
            cyc = cyclone_text.replace(cyclone_if, f'<NetworkInterface address="{addr}"/>').replace(
                cyclone_peer, "\n        ".join(f'<Peer address="{a}"/>' for a in peers))
            fast = fast_text.replace(fast_if, fast_if.replace("127.0.0.1", addr)).replace(
                fast_peer, "\n            ".join(fast_peer.replace("127.0.0.1", a) for a in peers))
            cpath, fpath = folder / f"{role}.cyclonedds.xml", folder / f"{role}.fastdds.xml"
            cpath.write_text(cyc)
            fpath.write_text(fast)
            files[role] = (cpath, fpath)
        return files

    def stats(self):
        """What crossed the namespaces: per namespace the packets and bytes eth0 sent and
        received, and what netem dropped (`tc -s`)."""
        out = {"namespaces": {}, "netem": " ".join(self.netem) or None}
        for role in self.roles:
            ns = self.ns(role)
            p = _ip("-n", ns, "-s", "-j", "link", "show", "eth0", check=False)
            link = json.loads(p.stdout)[0] if p.returncode == 0 and p.stdout.strip() else {}
            st = link.get("stats64", link.get("stats", {}))
            row = {"address": self.address[role],
                   "tx_packets": st.get("tx", {}).get("packets"), "tx_bytes": st.get("tx", {}).get("bytes"),
                   "rx_packets": st.get("rx", {}).get("packets"), "rx_bytes": st.get("rx", {}).get("bytes")}
            if self.netem:
                q = _tc(ns, "-s", "-j", "qdisc", "show", "dev", "eth0", check=False)
                qd = [x for x in json.loads(q.stdout or "[]") if x.get("kind") == "netem"] if q.returncode == 0 else []
                row["netem_sent_packets"] = qd[0].get("packets") if qd else None
                row["netem_dropped"] = qd[0].get("drops") if qd else None
            out["namespaces"][role] = row
        return out
