#!/usr/bin/env python3
"""cfsim bench: speed figures of this machine, measured in one run (README "Speed").

  ./cfsim bench [--out FILE] [--quick]

Measures the real-time factor (simulated seconds per wall second, stepping only) of
paper/lemniscate distributed with window 1 and with the default window, fused in one process,
the DDS floor (ddsperf ping-pong on the same loopback configuration) and how many one-way
latencies a physics step costs, the swarms swarm/4, swarm/16, swarm/64 distributed, and per
service the peak RSS and the CPU time per simulated second. Writes JSON (default
out/bench.json) and prints a table with the machine it ran on. Ratios between figures of one
run are what to compare; absolute times drift on shared machines."""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time


def machine():
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cores": os.cpu_count(), "cpu": model, "kernel": os.uname().release}


def run(bin_dir, out_dir, scenario, *args):
    """One run through the launcher; returns its summary and per-process costs."""
    cmd = [os.path.join(bin_dir, "cfsim-launch"), scenario, "--out", out_dir, *args]
    res = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         timeout=900)
    if res.returncode != 0:
        sys.exit(f"cfsim bench: {' '.join(cmd)} failed:\n{res.stderr}")
    with open(os.path.join(out_dir, "summary.json")) as f:
        summary = json.load(f)
    procs = []
    path = os.path.join(out_dir, "processes.json")
    if os.path.exists(path):
        with open(path) as f:
            procs = json.load(f)
    return summary, procs


def ddsperf_floor(src_dir, work):
    """Round trip of ddsperf ping-pong on the loopback configuration the launcher uses."""
    with open(os.path.join(src_dir, "qos", "loopback.xml.in")) as f:
        xml = f.read().replace("@TAG@", f"cfsim-bench-{os.getpid()}-{time.time_ns()}")
        xml = xml.replace("@WHC_HIGH_INIT@", "32 kB")  # the launcher's size for one vehicle
    cfg = os.path.join(work, "cyclonedds.xml")
    with open(cfg, "w") as f:
        f.write(xml)
    env = dict(os.environ, CYCLONEDDS_URI="file://" + cfg)
    pong = subprocess.Popen(["ddsperf", "-D", "6", "pong"], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        out = subprocess.run(["ddsperf", "-D", "4", "ping"], env=env, capture_output=True,
                             text=True, timeout=30).stdout
    finally:
        pong.kill()
        pong.wait()
    medians = [float(m) for m in re.findall(r" 50% ([0-9.]+)us", out)]
    if not medians:
        return None
    medians.sort()
    return medians[len(medians) // 2]


def reset_times(src, work, resets=40):
    """Wall time of a reset through libcfsim-client: from the request to the new episode's first
    observation, every participant quiesced, flushed and rebuilt (measured, not asserted)."""
    sys.path.insert(0, os.path.join(src, "clients", "client", "python"))
    from cfsim_client import Env
    times = []
    with Env("policy/hover", run_dir=os.path.join(work, "episodes"),
             sets=["run.record=1"]) as env:
        obs, info = env.reset()
        for k in range(resets):
            for _ in range(3):
                obs, done, info = env.step([0.0, 0.0, 0.0, 36000.0])
            t0 = time.perf_counter()
            env.reset(seed=k + 2)
            times.append(1e3 * (time.perf_counter() - t0))
    times.sort()
    return {"resets": resets, "participants": 6, "median_ms": times[len(times) // 2],
            "max_ms": times[-1], "all_ms": times}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="out/bench.json")
    ap.add_argument("--bin", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", "..", "build", "bin"))
    ap.add_argument("--quick", action="store_true", help="skip swarm/64")
    ap.add_argument("--repeat", type=int, default=3, help="runs per figure (median is kept)")
    a = ap.parse_args()
    src = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
    work = tempfile.mkdtemp(prefix="cfsim-bench.")
    result = {"machine": machine(), "load_average_start": os.getloadavg()[0], "runs": {}}

    def record(label, scenario, *args):
        # the median of a few runs: single runs on a shared machine scatter widely
        runs = []
        for k in range(a.repeat):
            out = os.path.join(work, label.replace("/", "-").replace(" ", "_") + f".{k}")
            runs.append(run(a.bin, out, scenario, *args))
        runs.sort(key=lambda r: r[0]["real_time_factor"])
        summary, procs = runs[len(runs) // 2]
        result["runs"][label] = {
            "scenario": scenario, "args": list(args), "mode": summary["mode"], "repeats": a.repeat,
            "rtf_all": [r[0]["real_time_factor"] for r in runs],
            "window_ticks": summary["window_ticks"], "sim_time_s": summary["sim_time_s"],
            "wall_time_s": summary["wall_time_s"], "real_time_factor": summary["real_time_factor"],
            "processes": {p["name"]: {"max_rss_kb": p["max_rss_kb"],
                                      "cpu_s_per_sim_s": (p["user_s"] + p["sys_s"]) /
                                      summary["sim_time_s"]} for p in procs},
        }
        return summary

    record("lemniscate distributed window 1", "paper/lemniscate", "--window", "1")
    dflt = record("lemniscate distributed default window", "paper/lemniscate")
    record("lemniscate fused", "paper/lemniscate", "--fused")
    record("lemniscate fused no log", "paper/lemniscate", "--fused", "--set", "run.record=0")
    record("lemniscate distributed no log", "paper/lemniscate", "--set", "run.record=0")
    for n in (4, 16) + (() if a.quick else (64,)):
        record(f"swarm/{n} distributed", f"swarm/{n}")

    rtt_us = ddsperf_floor(src, work)
    steps = dflt["ticks"] / (dflt["base_rate_hz"] / 240)
    step_us = 1e6 * dflt["wall_time_s"] / steps
    result["dds_floor"] = {
        "ping_pong_rtt_median_us": rtt_us,
        "one_way_latency_us": rtt_us / 2 if rtt_us else None,
        "physics_step_wall_us": step_us,
        "one_way_latencies_per_physics_step": step_us / (rtt_us / 2) if rtt_us else None,
    }

    result["episode_reset"] = reset_times(src, work)

    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    with open(a.out, "w") as f:
        json.dump(result, f, indent=2)

    m = result["machine"]
    print(f"machine: {m['cores']} cores, {m['cpu']}, Linux {m['kernel']}, load average "
          f"{os.getloadavg()[0]:.1f} at the end")
    print(f"{'run':42s} {'RTF':>9s} {'wall s':>8s}")
    for label, r in result["runs"].items():
        print(f"{label:42s} {r['real_time_factor']:9.1f} {r['wall_time_s']:8.3f}")
    fl = result["dds_floor"]
    if rtt_us:
        print(f"DDS floor: ping-pong round trip {rtt_us:.1f} us (median); one physics step costs "
              f"{step_us:.1f} us = {fl['one_way_latencies_per_physics_step']:.1f} one-way latencies")
    else:
        print("DDS floor: ddsperf gave no figure")
    print("per service (lemniscate, default window): peak RSS, CPU s per simulated s")
    for name, p in result["runs"]["lemniscate distributed default window"]["processes"].items():
        print(f"  {name:12s} {p['max_rss_kb'] / 1024:7.1f} MiB {p['cpu_s_per_sim_s']:8.4f}")
    er = result["episode_reset"]
    print(f"episode reset (policy/hover, all {er['participants']} participants, loopback): "
          f"median {er['median_ms']:.2f} ms, max {er['max_ms']:.2f} ms over {er['resets']} resets")
    print(f"written: {a.out}")


if __name__ == "__main__":
    main()
