#!/usr/bin/env python3
"""What a fleet's UDP traffic on loopback is made of (a benchmark tool, not a test).

  tests/benchmark/rtps_capture.py --seconds 10 [--out capture.pcap]   # capture, then sort
  tests/benchmark/rtps_capture.py --read capture.pcap                 # sort a capture

Capturing needs tcpdump and root (tcpdump is not a coopnav dependency: apt-get install
tcpdump); it takes the first 160 bytes of every datagram on `lo`, which hold the RTPS header
and the first submessages. Each RTPS datagram is sorted by its first submessage that names
an endpoint (DATA, DATA_FRAG, HEARTBEAT, ACKNACK, GAP, NACK_FRAG, HEARTBEAT_FRAG; the INFO_*
ones before it only set context) and by the writer it names:

  SPDP      participant announcements (entity 0x000100c2 / its reader 0x000100c7)
  SEDP      endpoint announcements (publications 0x000003c2, subscriptions 0x000004c2)
  WLP       the participant-message (liveliness) writer 0x000200c2
  builtin   any other builtin entity (type lookup, security, ...)
  user      an application writer

Prints one Markdown table: datagrams per (kind of writer, submessage), their share, and the
rate over the capture's span. With --acknacks it adds a second table on the ACKNACKs that user
readers send: how many (reader, writer) pairs send them, how many each pair sent in the
capture, the highest count field each pair carried, and the user entity ids they go to most.
Many ACKNACKs per pair in seconds means a reader repeats itself to a writer that does not
answer. The count field is the reader's own counter, which Fast DDS 2.9 keeps per reader over
all its writers (seen: +3 every 70 ms from a reader repeating itself to 3 writers), so a
high one says the reader is old or busy, not which writer it repeats itself to.
With --sedp it adds a table on the SEDP DATA submessages (endpoint announcements): publications
or subscriptions, an endpoint made or changed (serialized data) or removed (key only), and how
many repeat a (participant, writer, sequence number) already seen in the capture (resends).
Datagrams that are not RTPS (or are cut before a submessage) count as "other".

Written in plain Python on the pcap format (24-byte file header, 16-byte
record headers) because the only parser on the host would be tcpdump's text output, which
does not decode RTPS.
"""
import argparse
import collections
import os
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

SUBMESSAGES = {0x06: "ACKNACK", 0x07: "HEARTBEAT", 0x08: "GAP", 0x12: "NACK_FRAG",
               0x13: "HEARTBEAT_FRAG", 0x15: "DATA", 0x16: "DATA_FRAG"}
WRITERS = {0x000100c2: "SPDP", 0x000003c2: "SEDP", 0x000004c2: "SEDP", 0x000200c2: "WLP"}
READERS = {0x000100c7: "SPDP", 0x000003c7: "SEDP", 0x000004c7: "SEDP", 0x000200c7: "WLP"}
LINKTYPE_NULL, LINKTYPE_ETHERNET, LINKTYPE_LINUX_SLL, LINKTYPE_RAW = 0, 1, 113, 101


def payloads(path):
    """(timestamp s, UDP payload) of every IPv4 UDP datagram in a pcap file."""
    data = Path(path).read_bytes()
    if len(data) < 24:
        raise ValueError(f"{path}: not a pcap file (too short)")
    magic = data[:4]
    if magic in (b"\xd4\xc3\xb2\xa1", b"\x4d\x3c\xb2\xa1"):
        endian, nano = "<", magic == b"\x4d\x3c\xb2\xa1"
    elif magic in (b"\xa1\xb2\xc3\xd4", b"\xa1\xb2\x3c\x4d"):
        endian, nano = ">", magic == b"\xa1\xb2\x3c\x4d"
    else:
        raise ValueError(f"{path}: not a pcap file (magic {magic.hex()}; pcapng is not read: tcpdump -w writes pcap)")
    linktype = struct.unpack(endian + "I", data[20:24])[0]
    link_len = {LINKTYPE_NULL: 4, LINKTYPE_ETHERNET: 14, LINKTYPE_LINUX_SLL: 16, LINKTYPE_RAW: 0}.get(linktype)
    if link_len is None:
        raise ValueError(f"{path}: link type {linktype} is not read (capture on lo)")
    off = 24
    while off + 16 <= len(data):
        sec, frac, caplen, _ = struct.unpack(endian + "IIII", data[off:off + 16])
        frame = data[off + 16:off + 16 + caplen]
        off += 16 + caplen
        ip = frame[link_len:]
        if len(ip) < 20 or ip[0] >> 4 != 4 or ip[9] != 17:
            continue
        ihl = (ip[0] & 0x0F) * 4
        yield sec + frac / (1e9 if nano else 1e6), ip[ihl + 8:]


INFO_DST = 0x0E


SEDP_WRITERS = {0x000003c2: "publications", 0x000004c2: "subscriptions"}


def classify(udp, acknack=None, sedp=None):
    """(kind of writer, submessage) of one datagram's payload. A user ACKNACK's (source
    prefix, reader, destination prefix, writer, count field) goes to the list `acknack`, an
    SEDP DATA's (source prefix, writer, sequence number, has data) to the list `sedp`."""
    if len(udp) < 20 or udp[:4] != b"RTPS":
        return "other", "-"
    off = 20
    dst = b""
    while off + 4 <= len(udp):
        sid, flags = udp[off], udp[off + 1]
        length = struct.unpack("<H" if flags & 1 else ">H", udp[off + 2:off + 4])[0]
        body = udp[off + 4:]
        if sid == INFO_DST:
            dst = body[:12]
        name = SUBMESSAGES.get(sid)
        if name:
            ids = body[4:12] if name in ("DATA", "DATA_FRAG") else body[0:8]
            if len(ids) < 8:
                return "cut", name
            reader, writer = struct.unpack(">II", ids)
            if sedp is not None and name == "DATA" and writer in SEDP_WRITERS and len(body) >= 20:
                e = "<" if flags & 1 else ">"
                high, low = struct.unpack(e + "iI", body[12:20])
                sedp.append((udp[8:20], writer, (high << 32) | low, bool(flags & 0x04)))
            if writer in WRITERS:
                return WRITERS[writer], name
            if reader in READERS:
                return READERS[reader], name
            builtin = (writer & 0xC0) == 0xC0 or (reader & 0xC0) == 0xC0
            if not builtin and name == "ACKNACK" and acknack is not None:
                acknack.append((udp[8:20], reader, dst, writer, acknack_count(body, flags)))
            return ("builtin" if builtin else "user"), name
        if length == 0:
            break
        off += 4 + length
    return "cut", "-"


def acknack_count(body, flags):
    """The count field of an ACKNACK body (after reader, writer and the sequence-number set:
    base 8 bytes, numBits 4, then numBits/32 bitmap words), or None when the snap cut it."""
    e = "<" if flags & 1 else ">"
    if len(body) < 20:
        return None
    num_bits = struct.unpack(e + "I", body[16:20])[0]
    at = 20 + 4 * ((num_bits + 31) // 32)
    if len(body) < at + 4:
        return None
    return struct.unpack(e + "i", body[at:at + 4])[0]


def percentiles(values):
    v = sorted(values)
    return [v[min(len(v) - 1, int(q * len(v)))] for q in (0.5, 0.9, 0.99)] + [v[-1]]


def acknack_report(acknacks):
    if not acknacks:
        print("\nno user ACKNACK in the capture")
        return
    per_pair = collections.Counter(a[:4] for a in acknacks)
    last_count = {}
    for a in acknacks:
        if a[4] is not None:
            last_count[a[:4]] = max(a[4], last_count.get(a[:4], 0))
    to_writer = collections.Counter(a[3] for a in acknacks)
    print()
    print(f"user ACKNACKs: {len(acknacks)} from {len(per_pair)} (reader, writer) pairs, "
          f"{len({a[0] for a in acknacks})} sending participants")
    print()
    print("| per pair | median | p90 | p99 | max |")
    print("|---|---|---|---|---|")
    print("| ACKNACKs in the capture | " + " | ".join(map(str, percentiles(per_pair.values()))) + " |")
    if last_count:
        print("| count field (highest seen) | " + " | ".join(map(str, percentiles(last_count.values()))) + " |")
    print()
    print("| writer entity | ACKNACKs | share |")
    print("|---|---|---|")
    for eid, c in to_writer.most_common(6):
        print(f"| 0x{eid:08x} | {c} | {100.0 * c / len(acknacks):.1f} % |")


def sedp_report(announcements, span):
    if not announcements:
        print("\nno SEDP DATA in the capture")
        return
    seen = set()
    rows = collections.Counter()
    for prefix, writer, sn, has_data in announcements:
        repeat = (prefix, writer, sn) in seen
        seen.add((prefix, writer, sn))
        rows[(SEDP_WRITERS[writer], "made or changed" if has_data else "removed", repeat)] += 1
    print()
    print(f"SEDP DATA: {len(announcements)} from {len({a[0] for a in announcements})} participants")
    print()
    print("| endpoints | announcement | resent | submessages | per s |")
    print("|---|---|---|---|---|")
    for (kind, what, repeat), c in sorted(rows.items()):
        rate = f"{c / span:.1f}" if span > 0 else "-"
        print(f"| {kind} | {what} | {'yes' if repeat else 'no'} | {c} | {rate} |")


def report(path, acknacks=False, sedp=False):
    counts = collections.Counter()
    first = last = None
    found = [] if acknacks else None
    announced = [] if sedp else None
    for t, udp in payloads(path):
        first = t if first is None else first
        last = t
        counts[classify(udp, found, announced)] += 1
    total = sum(counts.values())
    span = (last - first) if total > 1 else 0.0
    print(f"{path}: {total} UDP datagrams over {span:.1f} s"
          + (f" ({total / span:.0f}/s)" if span > 0 else ""))
    print()
    print("| writer | submessage | datagrams | share | per s |")
    print("|---|---|---|---|---|")
    for (kind, sub), c in counts.most_common():
        rate = f"{c / span:.0f}" if span > 0 else "-"
        print(f"| {kind} | {sub} | {c} | {100.0 * c / total:.1f} % | {rate} |")
    if acknacks:
        acknack_report(found)
    if sedp:
        sedp_report(announced, span)
    return 0 if total else 1


def capture(seconds, out):
    if os.geteuid() != 0:
        sys.exit("rtps_capture: capturing needs root (tcpdump on lo)")
    try:
        p = subprocess.Popen(["tcpdump", "-i", "lo", "-s", "160", "-w", str(out), "-U", "udp"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    except FileNotFoundError:
        sys.exit("rtps_capture: tcpdump not found (apt-get install tcpdump; it is not a coopnav dependency)")
    try:
        p.wait(timeout=seconds)
        sys.exit(f"rtps_capture: tcpdump exited early: {p.stderr.read().strip()}")
    except subprocess.TimeoutExpired:
        p.terminate()
        _, err = p.communicate(timeout=10)
    # tcpdump's own count of what the kernel dropped before it could read.
    print(" ".join(l for l in err.splitlines() if "dropped" in l or "captured" in l), file=sys.stderr)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--read", help="sort this pcap file instead of capturing")
    ap.add_argument("--seconds", type=float, default=10.0, help="capture length (default 10)")
    ap.add_argument("--out", help="keep the capture here (default: a temporary file)")
    ap.add_argument("--acknacks", action="store_true",
                    help="add the table of user readers' ACKNACKs per (reader, writer) pair")
    ap.add_argument("--sedp", action="store_true",
                    help="add the table of SEDP endpoint announcements (made, removed, resent)")
    args = ap.parse_args()
    if args.read:
        try:
            return report(args.read, args.acknacks, args.sedp)
        except (OSError, ValueError) as e:
            sys.exit(f"rtps_capture: {e}")
    if args.seconds <= 0:
        ap.error("--seconds must be > 0")
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="rtps-capture-")) / "capture.pcap"
    capture(args.seconds, out)
    print(f"capture kept in {out}", file=sys.stderr)
    return report(out, args.acknacks, args.sedp)


if __name__ == "__main__":
    sys.exit(main())
