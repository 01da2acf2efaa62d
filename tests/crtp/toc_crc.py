#!/usr/bin/env python3
"""The TOC CRCs of a golden trace recomputed as the firmware computes them, from the TOC the
trace's Crazyflie served (its own decoder and zlib's CRC-32, not cfsim's code).

  toc_crc.py TRACE

log.c (logInit) and param_logic.c (paramLogicInit) chain a CRC-32 over every entry of their
linker-built table, group markers included: crc = crc32(crc as 4 little-endian bytes, the entry's
type byte, its name), where a group starts with an entry of type GROUP | START named after the
group and ends with one of type GROUP named "stop_<group>" (LOG_GROUP_STOP, PARAM_GROUP_STOP).
The param TOC item carries the entry's whole type byte (param_logic.c sends params[ptr].type);
the log item only its low nibble (logGetType), so the LOG_CORE flag (0x20) of each log variable
is taken from LOG_CORE_VARS below, read off the firmware's sources (LOG_ADD_CORE). The replay
test (crtp.replay_connect_log_param) checks that today's fakecf serves these same items and
CRCs byte for byte, so this also holds for today's fakecf."""
import struct
import sys
import zlib

# bitcraze/crazyflie-firmware 2a18fc29: the LOG_ADD_CORE variables of the groups fakecf serves
LOG_CORE_VARS = {
    "stateEstimate": {"x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "roll", "pitch", "yaw",
                      "qx", "qy", "qz", "qw"},
    "gyro": {"x", "y", "z"},
    "acc": {"x", "y", "z"},
    "motor": {"m1", "m2", "m3", "m4"},
    "pm": {"vbat", "state", "batteryLevel"},
    "ctrltarget": {"x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az", "roll", "pitch", "yaw",
                   "thrust"},
    "locSrv": {"x", "y", "z", "qx", "qy", "qz", "qw"},
}
LOG_CORE, GROUP, START = 0x20, 0x80, 0x01


def chain(entries):
    """The firmware's hash of a table of (group, name, type byte) in TOC order."""
    crc = 0

    def step(crc, type_byte, name):
        return zlib.crc32(struct.pack("<IB", crc, type_byte) + name.encode()) & 0xFFFFFFFF

    group = None
    for g, name, t in entries:
        if g != group:
            if group is not None:
                crc = step(crc, GROUP, "stop_" + group)
            crc = step(crc, GROUP | START, g)
            group = g
        crc = step(crc, t, name)
    if group is not None:
        crc = step(crc, GROUP, "stop_" + group)
    return crc


def served_toc(lines, header):
    """(CRC of the info reply, {id: (group, name, type byte)}) of port 2 or 5, channel 0."""
    crc, items = None, {}
    for line in lines:
        if line.startswith("#"):
            continue
        _, direction, hexdata = line.split()
        b = bytes.fromhex(hexdata)
        if direction != "<" or b[0] & 0xF3 != header:
            continue
        data = b[1:]
        if data[:1] == b"\x03" and len(data) >= 7:  # TOC info v2: [3, count u16, crc u32, ...]
            crc = struct.unpack_from("<I", data, 3)[0]
        elif data[:1] == b"\x02" and len(data) > 4:  # item v2: [2, id u16, type, group\0name\0]
            ident, t = struct.unpack_from("<HB", data, 1)
            group, name = data[4:].split(b"\x00")[:2]
            items[ident] = (group.decode(), name.decode(), t)
    return crc, items


def main():
    lines = open(sys.argv[1]).read().splitlines()
    problems = []
    for what, header in (("log", 0x50), ("param", 0x20)):
        crc, items = served_toc(lines, header)
        if crc is None or not items or sorted(items) != list(range(len(items))):
            problems.append("%s: the trace has no complete TOC (info %s, %d items)" % (
                what, crc, len(items)))
            continue
        entries = [items[i] for i in range(len(items))]
        if what == "log":
            entries = [(g, n, t | (LOG_CORE if n in LOG_CORE_VARS.get(g, ()) else 0))
                       for g, n, t in entries]
        want = chain(entries)
        print("%s TOC: %d entries, CRC served 0x%08x, the firmware's hash of them 0x%08x" % (
            what, len(entries), crc, want))
        if want != crc:
            problems.append("%s TOC CRC 0x%08x is not the firmware's hash 0x%08x" % (
                what, crc, want))
    for p in problems:
        print("PROBLEM:", p)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
