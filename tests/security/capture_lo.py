#!/usr/bin/env python3
"""Record every packet on the loopback interface (raw, concatenated) until SIGTERM or a
timeout, for the --secure tests: what plain DDS carries in the clear (type names, the run id of
the Start message) must not be on the wire when discovery and data are encrypted.

  capture_lo.py --ready FILE --out RAW [--timeout S]
creates FILE once it captures; on SIGTERM writes "packets N" to stdout. Exit 0; 3 when the
kernel refuses a packet socket (the reason on stderr)."""
import argparse
import select
import signal
import socket
import sys
import time

ETH_P_ALL = 0x0003


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ready", required=True, help="file created once capturing")
    ap.add_argument("--out", required=True, help="the packets, concatenated")
    ap.add_argument("--timeout", type=float, default=60.0, help="stop after this many seconds")
    args = ap.parse_args()
    try:
        sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
        sock.bind(("lo", 0))
    except OSError as e:
        print(f"capture_lo: no packet socket on lo: {e}", file=sys.stderr)
        return 3
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    packets = 0
    with open(args.out, "wb") as out:
        with open(args.ready, "w"):
            pass
        deadline = time.monotonic() + args.timeout
        while time.monotonic() < deadline and not stop:
            ready, _, _ = select.select([sock], [], [], 0.05)
            if ready:
                out.write(sock.recv(65536))
                packets += 1
    print(f"packets {packets}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
