#!/usr/bin/env python3
"""A 10 deg roll step through CRTP into cfsim-fakecf (cf2firmware), against the distributed
lockstep run of the same model (cfsim-launch firmware/roll_step: the plant, IMU, estimator and
controller services and the trajectory client's position loop as separate processes).

    step_response.py --fakecf BIN --launch BIN --export BIN

Twice: as a legacy RPYT setpoint (thrust 38000) and as a generic z-distance setpoint (z held at
0.5 m), each streamed at 100 Hz, 0.5 s level then 1 s at roll 10 deg; the lockstep run flies the
same setpoints (fw_trajectory shape roll_step, step_thrust 38000 or 0). stabilizer.roll is
logged every 10 ms; the lockstep run's estimate (the Attitude topic) is sampled every 10 ms from
its step. The fakecf's rise time (10 % to 90 % of the step) and overshoot must be the lockstep
run's within 40 ms + 25 % and 1.5 deg + 25 %: the real-time run adds the link's and the log
period's 10 ms quantisation, not a different attitude loop. A fakecf that does not follow (the old
6x slow pacing gave a 0.7 s rise) or flies other gains is far outside. (The legacy packet's yaw is
a rate, held at 0; the lockstep run holds yaw 0 absolute: the roll step does not move it.)
"""
import argparse
import csv
import os
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

STEP_DEG = 10.0
STEP_AT_S = 0.5  # in the lockstep run (firmware/roll_step's fw_trajectory.step_time)
THRUST = 38000


def crtp(port, ch, payload):
    return bytes([(port << 4) | 0x0C | ch]) + payload


def rise_and_overshoot(samples):
    """samples: [(t since the step, roll)] -> (rise s, overshoot deg) or None."""
    t10 = next((t for t, r in samples if r >= 0.1 * STEP_DEG), None)
    t90 = next((t for t, r in samples if r >= 0.9 * STEP_DEG), None)
    if t10 is None or t90 is None:
        return None
    return t90 - t10, max(r for _, r in samples) - STEP_DEG


def reference(launch, export, mode):
    """The lockstep run's roll every 10 ms from its step: [(t since the step, roll)]."""
    with tempfile.TemporaryDirectory(prefix='cfsim-step-') as tmp:
        run = os.path.join(tmp, 'run')
        thrust = str(THRUST) if mode == 'legacy' else '0'
        subprocess.run([launch, 'firmware/roll_step', '--out', run,
                        '--set', 'fw_trajectory.step_thrust=' + thrust],
                       capture_output=True, text=True, timeout=120, check=True)
        out = os.path.join(tmp, 'attitude.csv')
        subprocess.run([export, run, '--topic', 'attitude', '--csv', out],
                       capture_output=True, text=True, timeout=60, check=True)
        with open(out) as f:
            rows = [(float(r['time_s']), float(r['roll_deg'])) for r in csv.DictReader(f)]
    samples = []
    for k in range(101):  # the latest estimate at each 10 ms from the step
        t = STEP_AT_S + 0.01 * k
        before = [roll for ts, roll in rows if ts <= t + 1e-9]
        samples.append((0.01 * k, before[-1]))
    return samples


def fly(fakecf, mode):
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(('127.0.0.1', 0))
    port = probe.getsockname()[1]
    probe.close()
    # in the air at 0.5 m, as the reference hovers (fakecf's default is resting on the floor)
    proc = subprocess.Popen([fakecf, '--listen', 'udp://127.0.0.1:%d' % port, '--linger-s', '0.2',
                             '--set', 'fw_motor.floor=0'],
                            stderr=subprocess.PIPE, text=True)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    samples = []
    try:
        deadline = time.monotonic() + 20
        while 'listening on' not in proc.stderr.readline():
            if time.monotonic() > deadline or proc.poll() is not None:
                raise RuntimeError('cfsim-fakecf did not start')
        time.sleep(0.5)
        sock.connect(('127.0.0.1', port))
        sock.settimeout(0.002)
        roll_id = None
        sock.send(crtp(5, 0, bytes([2, 0, 0])))  # log TOC item 0: stabilizer.roll
        t_end = time.monotonic() + 5
        while roll_id is None and time.monotonic() < t_end:
            try:
                b = sock.recv(64)
            except socket.timeout:
                continue
            if b[0] >> 4 == 5 and b[0] & 3 == 0 and b[1] == 2 and b[5:].startswith(b'stabilizer\0roll\0'):
                roll_id = b[2] | (b[3] << 8)
        if roll_id is None:
            raise RuntimeError('no stabilizer.roll in the log TOC')
        sock.send(crtp(5, 1, bytes([6, 1, 7, roll_id & 0xFF, roll_id >> 8])))
        sock.send(crtp(5, 1, bytes([3, 1, 1])))  # 10 ms

        def setpoint(roll):
            if mode == 'legacy':
                return crtp(3, 0, struct.pack('<fffH', roll, 0.0, 0.0, THRUST))
            return crtp(7, 0, bytes([9]) + struct.pack('<ffff', roll, 0.0, 0.0, 0.5))

        if mode == 'legacy':
            sock.send(crtp(3, 0, struct.pack('<fffH', 0, 0, 0, 0)))  # unlock
        t0 = time.monotonic()
        step_wall = t0 + 0.5  # (the host's; the response is timed on the device's clock)
        next_send = t0
        arrivals = []
        while time.monotonic() < t0 + 1.5:
            now = time.monotonic()
            if now >= next_send:
                sock.send(setpoint(STEP_DEG if now >= step_wall else 0.0))
                next_send += 0.01
            try:
                b = sock.recv(64)
            except socket.timeout:
                continue
            if b[0] >> 4 == 5 and b[0] & 3 == 2 and b[1] == 1 and len(b) >= 9:
                ts = (b[2] | (b[3] << 8) | (b[4] << 16)) / 1000.0
                arrivals.append((time.monotonic(), ts, struct.unpack_from('<f', b, 5)[0]))
        sock.send(crtp(7, 0, bytes([0])))
        # on the device's clock: before the step the roll is ~0, so the 10 % and 90 % crossings
        # are the step's whatever the link's delay
        samples = [(ts, r) for _, ts, r in arrivals]
    finally:
        sock.close()
        if proc.poll() is None:
            try:
                proc.wait(3)
            except subprocess.TimeoutExpired:
                proc.send_signal(signal.SIGTERM)
                proc.wait(5)
    return samples


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--fakecf', required=True)
    ap.add_argument('--launch', required=True)
    ap.add_argument('--export', required=True)
    a = ap.parse_args()
    bad = []
    for mode in ('legacy', 'zdistance'):
        ref = rise_and_overshoot(reference(a.launch, a.export, mode))
        got = rise_and_overshoot(fly(a.fakecf, mode))
        if ref is None:
            bad.append('%s: the lockstep run never reached 90 %% of the step' % mode)
            continue
        print('%-9s lockstep:  rise %.3f s, overshoot %+.2f deg' % (mode, ref[0], ref[1]))
        if got is None:
            bad.append('%s: the fakecf never reached 90 %% of the step' % mode)
            continue
        print('%-9s fakecf:    rise %.3f s, overshoot %+.2f deg' % (mode, got[0], got[1]))
        if abs(got[0] - ref[0]) > 0.04 + 0.25 * ref[0]:
            bad.append('%s: rise %.3f s, the lockstep run gives %.3f s' % (mode, got[0], ref[0]))
        if abs(got[1] - ref[1]) > 1.5 + 0.25 * abs(ref[1]):
            bad.append('%s: overshoot %.2f deg, the lockstep run gives %.2f' % (mode, got[1], ref[1]))
    if bad:
        print('FAIL: ' + '; '.join(bad))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
