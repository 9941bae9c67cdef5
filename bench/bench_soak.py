"""Soak of the running graph: sim_robot (cheese, camera 320x240 @ 30 Hz, default real-time cap 1.0),
trajectory_generator (the paper's 12 Hz motion) and vision for ``--minutes`` of wall time.

    nice -n -5 .venv/bin/python bench/bench_soak.py [--minutes 10] [--warmup 60]

Samples every node process's RSS (psutil) every 5 s, counts /joint_states (distinct stamps) against 500 Hz of
simulated time, and reads sim_robot's /diagnostics for refused trajectories. The 2.4 motion walks the object
off the plate after a few seconds: whenever sim_robot reports the object lost, the bench calls
/sim_robot/reset, so vision and the ground truth keep working throughout. Prints, and checks: RSS growth of
every node < 5 % from the first 30 s after the warm-up to the last 30 s; /joint_states within 1 % of 500 Hz
of simulated time; no trajectory refused. Exit code 0 when all hold.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from bench_graph_rtf import Graph, graph_params  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--warmup", type=float, default=60.0, help="wall seconds before the RSS baseline (60)")
    ap.add_argument("--cap", type=float, default=1.0, help="sim_robot real_time_factor (default cap 1.0)")
    ap.add_argument("--sync", type=float, default=0.0,
                    help="sim_robot trajectory_sync_s (default 0 = off, sim_robot's default; make demo uses 0.15)")
    a = ap.parse_args()
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import JointState

    st = {"js": set(), "rejected": 0, "accepted": 0, "last_reason": "", "published": None}

    def on_js(m) -> None:
        st["js"].add(m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec)

    def on_diag(m) -> None:
        for s in m.status:
            kv = {v.key: v.value for v in s.values}
            if s.name == "sim_robot: simulation":
                st["published"] = (float(kv.get("sim_time_s", 0.0)), int(kv.get("joint_states", 0)))
            if s.name == "sim_robot: trajectory input":
                st["rejected"] = int(kv.get("rejected", 0))
                st["accepted"] = int(kv.get("accepted", 0))
                if kv.get("last_rejection"):
                    st["last_reason"] = kv["last_rejection"]

    logdir = Path(tempfile.mkdtemp(prefix="peel_soak_"))
    g = Graph(graph_params(320, 240, a.cap, sync_s=a.sync), logdir,
              extra_topics=[(JointState, "/joint_states", on_js), (DiagnosticArray, "/diagnostics", on_diag)])
    pub0 = None
    print(f"soak: {a.minutes:g} min wall, warm-up {a.warmup:g} s, cap {a.cap:g}, trajectory_sync_s {a.sync:g}; logs in {logdir}; load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)", flush=True)
    rss = {name: [] for name in g.procs}
    resets = 0
    try:
        t0 = time.monotonic()
        while g.clock < 0.5:
            g.spin_for(0.1)
            if time.monotonic() - t0 > 120:
                raise RuntimeError(f"no /clock within 120 s (logs: {logdir})")
        g.spin_for(2.0)
        procs = dict(g.procs)  # and sim_robot's publisher process
        for c in g.procs["sim_robot"].children(recursive=True):
            if "sim_robot_io" in " ".join(c.cmdline()):
                procs["sim_robot_publisher"] = c
                rss["sim_robot_publisher"] = []
        t_start = time.monotonic()
        sim_start = g.clock
        pub0 = st["published"]
        js_mark = None
        next_sample = t_start
        while time.monotonic() - t_start < a.minutes * 60:
            g.spin_for(0.2)
            now = time.monotonic()
            resets = g.resets
            if js_mark is None and now - t_start >= a.warmup:
                js_mark = (g.clock, len(st["js"]))
            if now >= next_sample:
                next_sample += 5.0
                for name, p in procs.items():
                    try:
                        rss[name].append((now - t_start, p.memory_info().rss))
                    except Exception:
                        rss[name].append((now - t_start, float("nan")))
                el = now - t_start
                if int(el) % 60 < 5:
                    print(f"  {el / 60:4.1f} min: sim time {g.clock:7.1f} s, joint states {len(st['js'])}, "
                          f"refused {st['rejected']}, object resets {resets}, RSS " + ", ".join(
                              f"{n} {v[-1][1] / 2**20:.0f} MiB" for n, v in rss.items()), flush=True)
        sim_end = g.clock
        wall = time.monotonic() - t_start
        js_stamps = sorted(st["js"])
    finally:
        g.close()
    # joint states over the whole run, in simulated time (distinct stamps)
    lo, hi = int(sim_start * 1e9), int(sim_end * 1e9)
    n_js = sum(1 for s in js_stamps if lo < s <= hi)
    rate = n_js / max(sim_end - sim_start, 1e-9)
    ok_rate = abs(rate - 500.0) <= 5.0
    print(f"wall {wall:.0f} s, simulated {sim_end - sim_start:.1f} s (real-time factor {(sim_end - sim_start) / wall:.3f}); "
          f"load average now {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    pub1 = st["published"]
    if pub0 and pub1 and pub1[0] > pub0[0]:
        prate = (pub1[1] - pub0[1]) / (pub1[0] - pub0[0])
        print(f"/joint_states published by sim_robot (its /diagnostics count): {prate:.2f} Hz of simulated time")
    print(f"/joint_states received: {n_js} distinct stamps over {sim_end - sim_start:.1f} s of simulated time = {rate:.2f} Hz "
          f"(target 500 +- 1 %): {'PASS' if ok_rate else 'FAIL'}")
    ok_rss = True
    print("| node | RSS after warm-up (MiB) | RSS at the end (MiB) | growth |")
    print("|---|---|---|---|")
    for name, samples in rss.items():
        base = [v for t, v in samples if a.warmup <= t < a.warmup + 30]
        end = [v for t, v in samples if t >= wall - 30]
        if not base or not end:
            print(f"| {name} | - | - | run too short |")
            ok_rss = False
            continue
        b, e = sum(base) / len(base), sum(end) / len(end)
        growth = (e - b) / b
        ok_rss &= growth < 0.05
        print(f"| {name} | {b / 2**20:.1f} | {e / 2**20:.1f} | {100 * growth:+.2f} % |")
    print(f"RSS growth < 5 % for every node: {'PASS' if ok_rss else 'FAIL'}")
    ok_traj = st["rejected"] == 0
    print(f"trajectories: {st['accepted']} accepted, {st['rejected']} refused"
          f"{' (last: ' + st['last_reason'] + ')' if st['rejected'] else ''}: {'PASS' if ok_traj else 'FAIL'}")
    print(f"object lost {g.lost_events} times, put back {g.resets} times (/sim_robot/reset)")
    return 0 if (ok_rate and ok_rss and ok_traj) else 1


if __name__ == "__main__":
    raise SystemExit(main())
