"""Real-time factor of the running graph: sim_robot (cheese, camera 30 Hz), trajectory_generator (the paper's
motion: 12 deg, 3 mm, 12 Hz, 0.5 s ramp) and vision, three processes, sim_robot uncapped
(real_time_factor:=0.0), measured on /clock over ``--seconds`` of wall time after a warm-up.

    .venv/bin/python bench/bench_graph_rtf.py [--seconds 15] [--sizes 320x240,640x480] [--cap 0.0]

The 2.4 motion walks the object off the plate after a few seconds: whenever sim_robot reports it lost (ERROR
in /diagnostics), the bench calls /sim_robot/reset, so the measured load is the object on the plate.
Prints, per image size: simulated seconds per wall second, the CPU share of each node process over the
window, the vision estimates received, and the machine's load average (the machine may be shared).
Own ROS_DOMAIN_ID (test/ros_harness.allocate_domain_id), LOCALHOST discovery.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "test"))

from ros_harness import allocate_domain_id, release_domain_id  # noqa: E402


def graph_params(width: int, height: int, cap: float, seed: int = 0, sync_s: float = 0.0) -> dict:
    motion = {"amplitude_deg": 12.0, "linear_amplitude_mm": 3.0, "frequency_hz": 12.0, "ramp_s": 0.5}
    return {
        "vision": {"use_sim_time": True, "object": "cheese"},
        "trajectory_generator": dict(use_sim_time=True, autostart=True, **motion),
        "sim_robot": {"object": "cheese", "camera_enable": True, "camera_rate_hz": 30.0, "camera_width": width,
                      "camera_height": height, "real_time_factor": cap, "seed": seed, "trajectory_sync_s": sync_s},
    }


class Graph:
    """The three node processes on a domain of their own, and an in-process rclpy node listening."""

    def __init__(self, params: dict, logdir: Path, extra_topics=()):
        import psutil
        import rclpy
        from geometry_msgs.msg import TwistStamped
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rosgraph_msgs.msg import Clock

        from peel_ros.demo import Child

        self.domain = allocate_domain_id()
        env = dict(os.environ, ROS_DOMAIN_ID=str(self.domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
                   PYTHONUNBUFFERED="1")
        env.pop("ROS_LOCALHOST_ONLY", None)
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=self.domain)
        self.node = rclpy.create_node("bench_graph", context=self.ctx)
        from rclpy.executors import SingleThreadedExecutor

        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.clock = 0.0
        self.n_vision = 0
        self.node.create_subscription(Clock, "/clock", self._on_clock,
                                      QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
        self.node.create_subscription(TwistStamped, "/peel/object_velocity", self._on_vision, 50)
        from diagnostic_msgs.msg import DiagnosticArray
        from std_srvs.srv import Trigger

        self.lost = False
        self.lost_events = 0
        self.resets = 0
        self._reset_future = None
        self._reset_cli = self.node.create_client(Trigger, "/sim_robot/reset")
        self._trigger = Trigger
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, 20)
        for msg_type, topic, cb in extra_topics:
            self.node.create_subscription(msg_type, topic, cb, 1000)
        self.children = [Child(name, p, env, logdir) for name, p in params.items()]
        self.procs = {c.name: psutil.Process(c.proc.pid) for c in self.children}

    def _on_clock(self, m) -> None:
        self.clock = m.clock.sec + m.clock.nanosec * 1e-9

    def _on_vision(self, m) -> None:
        self.n_vision += 1

    def _on_diag(self, m) -> None:
        for s in m.status:
            if s.name == "sim_robot: object":
                lost = s.level == b"\x02"
                if lost and not self.lost:
                    self.lost_events += 1
                self.lost = lost

    def _auto_reset(self) -> None:
        """Put the object back (/sim_robot/reset) when sim_robot reports it lost."""
        if self.lost and self._reset_future is None and self._reset_cli.service_is_ready():
            self._reset_future = self._reset_cli.call_async(self._trigger.Request())
        if self._reset_future is not None and self._reset_future.done():
            self.resets += 1
            self._reset_future = None
            self.lost = False

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.ex.spin_once(timeout_sec=0.02)
            self._auto_reset()
            for c in self.children:
                if not c.alive():
                    raise RuntimeError(f"{c.name} exited (code {c.proc.returncode}):\n{c.tail()}")

    def cpu_times(self) -> dict:
        out = {}
        for name, p in self.procs.items():
            try:
                t = p.cpu_times()
                out[name] = t.user + t.system + sum(
                    (c.cpu_times().user + c.cpu_times().system) for c in p.children(recursive=True))
            except Exception:
                out[name] = float("nan")
        return out

    def close(self) -> None:
        for c in reversed(self.children):
            c.stop()
        self.ex.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        import rclpy

        rclpy.try_shutdown(context=self.ctx)
        release_domain_id(self.domain)


def measure(width: int, height: int, seconds: float, cap: float, warmup: float) -> dict:
    logdir = Path(tempfile.mkdtemp(prefix=f"peel_rtf_{width}x{height}_"))
    g = Graph(graph_params(width, height, cap), logdir)
    try:
        t0 = time.monotonic()
        while g.clock < 1.0:  # started, motion about to run
            g.spin_for(0.1)
            if time.monotonic() - t0 > 120:
                raise RuntimeError(f"no /clock past 1 s within 120 s (logs: {logdir})")
        g.spin_for(warmup)
        c0, w0, cpu0, nv0 = g.clock, time.monotonic(), g.cpu_times(), g.n_vision
        load0 = os.getloadavg()[0]
        g.spin_for(seconds)
        c1, w1, cpu1, nv1 = g.clock, time.monotonic(), g.cpu_times(), g.n_vision
        load1 = os.getloadavg()[0]
    finally:
        g.close()
    wall = w1 - w0
    return {"size": f"{width}x{height}", "rtf": (c1 - c0) / wall, "sim_s": c1 - c0, "wall_s": wall,
            "cpu": {k: (cpu1[k] - cpu0[k]) / wall for k in cpu0}, "vision_per_sim_s": (nv1 - nv0) / max(c1 - c0, 1e-9),
            "load": (load0, load1), "logs": str(logdir), "resets": g.resets}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=15.0, help="wall seconds measured per size (15)")
    ap.add_argument("--warmup", type=float, default=3.0, help="wall seconds after /clock passes 1 s (3)")
    ap.add_argument("--sizes", default="320x240,640x480", help="image sizes, comma separated")
    ap.add_argument("--cap", type=float, default=0.0, help="sim_robot real_time_factor (0 = uncapped)")
    a = ap.parse_args()
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)")
    rows = []
    for s in a.sizes.split(","):
        w, h = (int(v) for v in s.lower().split("x"))
        r = measure(w, h, a.seconds, a.cap, a.warmup)
        rows.append(r)
        cpu = ", ".join(f"{k} {100 * v:.0f} %" for k, v in r["cpu"].items())
        print(f"{r['size']:>8s}: real-time factor {r['rtf']:.2f} ({r['sim_s']:.2f} s simulated in {r['wall_s']:.1f} s "
              f"wall, cap {a.cap:g}); CPU {cpu}; vision estimates {r['vision_per_sim_s']:.1f} per sim s; "
              f"load average {r['load'][0]:.2f} -> {r['load'][1]:.2f}; object put back {r['resets']} times",
              flush=True)
    print("| image | real-time factor | sim_robot CPU | sim s per sim_robot CPU s | vision CPU | trajectory_generator CPU "
          "| vision estimates per sim s |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        c = r["cpu"]
        print(f"| {r['size']} | {r['rtf']:.2f} | {100 * c['sim_robot']:.0f} % | {r['rtf'] / c['sim_robot']:.2f} | "
              f"{100 * c['vision']:.0f} % | "
              f"{100 * c['trajectory_generator']:.0f} % | {r['vision_per_sim_s']:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
