#!/usr/bin/env python3
"""Two flights on one cfsim-fakecf process (--flights 2), each by its own host connection (a new
UDP socket, so a new source port, as cflib reconnecting), each a high-level take-off from the
floor to 0.5 m, a hover and a landing:

    flights.py --fakecf BIN

Checks, per connection: the link's source request answered; the log TOC's item 'stateEstimate.z';
a 10 ms log block of it; z starts on the floor (0), reaches 0.5 m within 5 cm after the
take-off, and the landing ends the flight ("flight over (landed)"). Across them: the param
written in the first (hlCommander.vland) reads back in the second (the Crazyflie stayed
powered), log timestamps run on, and the process ends by itself after the second flight.
The fakecf is stopped by its PID whatever happens."""
import argparse
import signal
import socket
import struct
import subprocess
import sys
import threading
import time


def crtp(port, ch, payload):
    return bytes([(port << 4) | 0x0C | ch]) + payload


class Link:
    def __init__(self, port):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.connect(('127.0.0.1', port))
        self.sock.settimeout(0.01)

    def ask(self, port, ch, payload, match, timeout=3.0):
        """Sends until a reply for which match(bytes) is true comes (every 0.1 s)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.sock.send(crtp(port, ch, payload))
            t = time.monotonic() + 0.1
            while time.monotonic() < t:
                try:
                    b = self.sock.recv(64)
                except socket.timeout:
                    continue
                if match(b):
                    return b
        raise RuntimeError('no answer to port %d channel %d %s' % (port, ch, payload.hex()))

    def drain_log(self, seconds, out):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                b = self.sock.recv(64)
            except socket.timeout:
                continue
            if b[0] >> 4 == 5 and b[0] & 3 == 2 and b[1] == 1 and len(b) == 9:
                out.append((b[2] | b[3] << 8 | b[4] << 16, struct.unpack('<f', b[5:9])[0]))

    def close(self):
        self.sock.close()


def find(link, port, name):
    """Id of "group.name" in the log (5) or param (2) TOC v2."""
    info = link.ask(port, 0, bytes([3]), lambda b: b[0] >> 4 == port and b[0] & 3 == 0 and b[1] == 3)
    count = info[2] | info[3] << 8
    group, var = name.split('.')
    for i in range(count):
        item = link.ask(port, 0, bytes([2, i & 0xFF, i >> 8]),
                        lambda b: b[0] >> 4 == port and b[0] & 3 == 0 and b[1] == 2 and
                        (b[2] | b[3] << 8) == i)
        g, n = item[5:].split(b'\0')[:2]
        if (g.decode(), n.decode()) == (group, var):
            return i
    raise RuntimeError('%s not in the TOC of port %d' % (name, port))


def flight(link, lines, number, problems, vland=None):
    src = link.ask(15, 1, bytes([0]), lambda b: b[0] >> 4 == 15 and b[0] & 3 == 1)
    if not src[1:].startswith(b'Bitcraze Crazyflie'):
        problems.append('flight %d: link source %r' % (number, src[1:]))
    z_id = find(link, 5, 'stateEstimate.z')
    link.ask(5, 1, bytes([5]), lambda b: b[0] >> 4 == 5 and b[1] == 5)  # reset
    link.ask(5, 1, bytes([6, 1, 7, z_id & 0xFF, z_id >> 8]), lambda b: b[0] >> 4 == 5 and b[1] == 6)
    link.ask(5, 1, bytes([3, 1, 1]), lambda b: b[0] >> 4 == 5 and b[1] == 3)  # every 10 ms
    vland_id = find(link, 2, 'hlCommander.vland')
    if vland is None:  # first connection: write it
        r = link.ask(2, 2, struct.pack('<Hf', vland_id, 0.3),
                     lambda b: b[0] >> 4 == 2 and b[0] & 3 == 2)
    else:  # second: it is still what the first wrote
        r = link.ask(2, 1, struct.pack('<H', vland_id), lambda b: b[0] >> 4 == 2 and b[0] & 3 == 1)
        got = struct.unpack('<f', r[4:8])[0]
        if abs(got - vland) > 1e-6:
            problems.append('flight %d: hlCommander.vland reads %g, the first wrote %g' % (number, got, vland))
    samples = []
    link.drain_log(0.3, samples)
    ground = [z for _, z in samples]
    # take-off 2 (group 0, 0.5 m, yaw 0, current yaw, 1 s), hover, land 2 (0 m, 1 s)
    link.ask(8, 0, struct.pack('<BBff?f', 7, 0, 0.5, 0.0, True, 1.0), lambda b: b[0] >> 4 == 8)
    link.drain_log(2.0, samples)
    hover = [z for _, z in samples[-20:]]
    link.ask(8, 0, struct.pack('<BBff?f', 8, 0, 0.0, 0.0, True, 1.0), lambda b: b[0] >> 4 == 8)
    link.drain_log(1.5, samples)
    end = time.monotonic() + 5
    while not any('flight over (landed)' in l and '(flight %d)' % number in l for l in lines):
        if time.monotonic() > end:
            problems.append('flight %d: no "flight over (landed)"' % number)
            break
        time.sleep(0.05)
    print('flight %d: z on the ground %s, hovering %.3f..%.3f m, %d samples, timestamps %d..%d ms' % (
        number, ['%.3f' % z for z in ground[:3]], min(hover or [0]), max(hover or [0]), len(samples),
        samples[0][0] if samples else 0, samples[-1][0] if samples else 0))
    if not ground or max(abs(z) for z in ground) > 1e-3:
        problems.append('flight %d: not resting on the floor before the take-off: %s' % (number, ground[:5]))
    if not hover or max(abs(z - 0.5) for z in hover) > 0.05:
        problems.append('flight %d: not hovering at 0.5 m after the take-off' % number)
    return samples


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--fakecf', required=True)
    a = ap.parse_args()
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(('127.0.0.1', 0))
    port = probe.getsockname()[1]
    probe.close()
    proc = subprocess.Popen([a.fakecf, '--listen', 'udp://127.0.0.1:%d' % port, '--flights', '2',
                             '--max-seconds', '30'], stderr=subprocess.PIPE, text=True)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(iter(proc.stderr.readline, '')), daemon=True)
    reader.start()
    problems = []
    try:
        end = time.monotonic() + 20
        while not any('listening on' in l for l in lines):
            if time.monotonic() > end or proc.poll() is not None:
                raise RuntimeError('cfsim-fakecf did not start')
            time.sleep(0.05)
        first = Link(port)
        s1 = flight(first, lines, 1, problems)
        first.close()
        second = Link(port)  # a new socket: another source port, as a reconnecting host
        s2 = flight(second, lines, 2, problems, vland=0.3)
        second.close()
        if s1 and s2 and s2[0][0] <= s1[-1][0]:
            problems.append('log timestamps started again (%d after %d ms)' % (s2[0][0], s1[-1][0]))
        try:
            rc = proc.wait(timeout=5)
            if rc != 0:
                problems.append('cfsim-fakecf exited %d after the second flight' % rc)
        except subprocess.TimeoutExpired:
            problems.append('cfsim-fakecf did not end after its second flight')
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
    sys.stdout.write(''.join(lines))
    for p in problems:
        print('PROBLEM:', p)
    print('FAIL' if problems else 'PASS: two flights on one process, the device powered between them')
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
