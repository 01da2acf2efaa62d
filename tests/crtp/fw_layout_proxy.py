#!/usr/bin/env python3
"""A UDP relay between cfsim-crtp and a Crazyflie stand-in that decodes every packet the host
sends as the firmware reads it, with its own decoder: the layouts below are the firmware's packed
structs (bitcraze/crazyflie-firmware 2a18fc29), written out as struct formats, not cfsim's codec.

  fw_layout_proxy.py LISTEN_PORT TARGET_PORT OUT.jsonl MAX_SECONDS

One JSON line per datagram: {"dir": "up"|"down", "t": s, "port", "ch", "len", "kind", ...fields}.
A packet the firmware would read differently from what its length says (a wrong size for its
command) is written with "kind": "bad" and the reason. Ends after MAX_SECONDS, or 3 s after the
host's generic stop."""
import json
import select
import socket
import struct
import sys
import time

# crtp_commander_high_level.c: the command byte, then the packed struct of that command
HL = {
    3: ("stop", "<B", ["group_mask"]),  # struct data_stop
    7: ("takeoff_2", "<Bff?f", ["group_mask", "height", "yaw", "use_current_yaw", "duration"]),
    8: ("land_2", "<Bff?f", ["group_mask", "height", "yaw", "use_current_yaw", "duration"]),
    12: ("go_to_2", "<BBBfffff",  # struct data_go_to_2
         ["group_mask", "relative", "linear", "x", "y", "z", "yaw", "duration"]),
}


def decode_up(port, ch, data):
    if port == 8 and ch == 0:  # high-level commander
        if not data or data[0] not in HL:
            return {"kind": "bad", "why": "high-level command %s not one cfsim-crtp may send"
                    % (data[0] if data else None)}
        name, fmt, fields = HL[data[0]]
        if len(data) - 1 != struct.calcsize(fmt):
            return {"kind": "bad", "why": "%s: %d bytes after the command, the firmware's struct "
                    "has %d" % (name, len(data) - 1, struct.calcsize(fmt))}
        return dict(kind=name, **dict(zip(fields, struct.unpack(fmt, data[1:]))))
    if port == 6 and ch == 0:  # crtp_localization_service.h: struct CrtpExtPosition
        if len(data) != 12:
            return {"kind": "bad", "why": "external position of %d bytes" % len(data)}
        return dict(kind="ext_position", **dict(zip("xyz", struct.unpack("<fff", data))))
    if port == 6 and ch == 1:  # genericLocHandle: the type byte, then its struct
        if data[:1] != b"\x08":
            return {"kind": "bad", "why": "localization generic type %s not one cfsim-crtp may "
                    "send" % (data[0] if data else None)}
        if len(data) - 1 != 28:  # crtp_localization_service.h: struct CrtpExtPose
            return {"kind": "bad", "why": "external pose of %d bytes after the type, the "
                    "firmware's struct has 28" % (len(data) - 1)}
        return dict(kind="ext_pose", **dict(zip(["x", "y", "z", "qx", "qy", "qz", "qw"],
                                                struct.unpack("<7f", data[1:]))))
    if port == 2 and ch == 2:  # param_logic.c paramWriteProcess: [id u16, value of its type]
        if len(data) < 3:
            return {"kind": "bad", "why": "param write of %d bytes" % len(data)}
        return {"kind": "param_write", "id": struct.unpack("<H", data[:2])[0],
                "value": list(data[2:])}
    if port == 3 and ch == 0:  # crtp_commander_rpyt.c: struct CommanderCrtpLegacyValues
        if len(data) != 14:
            return {"kind": "bad", "why": "legacy setpoint of %d bytes" % len(data)}
        r, p, y, thrust = struct.unpack("<fffH", data)
        return {"kind": "rpyt", "roll": r, "pitch": p, "yaw": y, "thrust": thrust}
    if port == 7 and ch == 0 and data[:1] == b"\x00":  # crtp_commander_generic.c: stopType
        return {"kind": "stop_setpoint"}
    return {"kind": "other"}


def decode_down(port, ch, data):
    if port == 2 and ch == 2:  # the firmware's answer to a write: the request back
        return {"kind": "param_written", "id": struct.unpack("<H", data[:2])[0] if len(data) >= 2
                else None, "value": list(data[2:])}
    if port == 2 and ch == 0 and data[:1] == b"\x02" and len(data) > 4:  # TOC item v2
        group, name = data[4:].split(b"\x00")[:2]
        return {"kind": "param_item", "id": struct.unpack("<H", data[1:3])[0], "type": data[3],
                "name": group.decode() + "." + name.decode()}
    if port == 8:  # crtpCommanderHighLevelTask: p.data[3] = ret; p.size = 4
        if len(data) != 4:
            return {"kind": "bad", "why": "high-level answer of %d bytes" % len(data)}
        return {"kind": "hl_answer", "cmd": data[0], "result": data[3]}
    return {"kind": "other"}


def main():
    listen, target, out_path, max_s = (int(sys.argv[1]), int(sys.argv[2]), sys.argv[3],
                                       float(sys.argv[4]))
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", listen))
    device = ("127.0.0.1", target)
    host = None
    t0 = time.monotonic()
    stop_seen = None
    with open(out_path, "w") as out:
        while True:
            now = time.monotonic()
            if now - t0 > max_s or (stop_seen is not None and now - stop_seen > 3.0):
                break
            ready, _, _ = select.select([sock], [], [], 0.1)
            if not ready:
                continue
            data, addr = sock.recvfrom(64)
            if not data:
                continue
            port, ch = data[0] >> 4, data[0] & 3
            if addr == device:
                rec = dict(dir="down", **decode_down(port, ch, data[1:]))
                if host is not None:
                    sock.sendto(data, host)
            else:
                host = addr
                rec = dict(dir="up", **decode_up(port, ch, data[1:]))
                if rec["kind"] == "stop_setpoint" and stop_seen is None:
                    stop_seen = now
                sock.sendto(data, device)
            if rec["kind"] != "other":
                rec.update(t=round(now - t0, 4), port=port, ch=ch, len=len(data) - 1)
                out.write(json.dumps(rec) + "\n")
                out.flush()


if __name__ == "__main__":
    main()
