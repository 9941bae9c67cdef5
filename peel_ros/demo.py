"""``make demo`` / ``python -m peel_ros.demo``: the whole graph for a few seconds of simulated time.

Starts sim_robot (cheese on the PyBullet arm, camera 320x240 @ 30 Hz), trajectory_generator (the paper's
motion: A_p 12 deg, B_p 3 mm, 12 Hz = omega_p/omega_n 2.4, ramped in) and vision as separate processes on
ROS_DOMAIN_ID (env, default 42) with LOCALHOST discovery and use_sim_time. sim_robot puts the object back
on the plate when the first trajectory arrives (``reset_object_on_start``), so the object's motion starts with
the arm's and the window below is measured from that instant; it waits for the other nodes to be discovered
before its first step (``wait_for_graph_s``) and never runs more than 0.15 s of simulated time past the latest
trajectory message (``trajectory_sync_s``; the generator streams one every 0.1 s), so a generator starved of
CPU slows the simulation down instead of letting the arm run out of trajectory. The demo averages omega_B
from vision (/peel/object_velocity) over the estimates stamped in the window [sim_time - window, sim_time] (seconds after the start of the
motion) and the ground truth at the same stamps, computed the way vision computes its estimate: vision's
omega_B at stamp t is the slope of a line fitted to its yaw over [t - omega_window_s, t] (config/vision.yaml),
so the ground truth at t is the slope of a line fitted to the simulator's yaw
(/peel/ground_truth/object_pose, 100 Hz) over the same interval. (The instantaneous ground truth
interpolated at the stamps is logged too; against vision's 1 s fit it differed by -5 % to +6 % in four
measured runs: the walk's own variation of omega_B.)
It stops everything and prints as its last line::

    omega_B: vision <v> deg/s, ground truth <t> deg/s

The default window, 1.0-1.35 s after the start of the motion, ends before the earliest time the model's
object was seen to leave the plate (a quarter of its tiles off the top face, sim_robot's "off_plate") at this
motion over 40 seeds: 1.68 s (``bench/bench_walk_off.py --seeds 40 --duration 3``; median 2.25 s for the 25 of
40 seeds that did within 3 s). The 2.4 motion walks the object about the plate chaotically. Vision runs with
``--vision-omega-window`` (0.5 s), so its estimates in the window fit [0.5 s, 1.35 s]: the rotation after the
0.5 s ramp and its spin-up, not the spin-up itself (an earlier window, 0.7-1.05 s, left vision without a
confident estimate in 4 of 20 runs: its line fit straddled the spin-up).

If the object is lost before the end of the window (sim_robot: off the plate, out of the camera's view,
turned over, diverged) the last line gives that reason (``omega_B: not measured: ...``); if vision gave too few
confident estimates it says ``vision n/a (<why>)``. Both exit with code 1.
"""
from __future__ import annotations

import argparse
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

BIN_DIR = Path(sys.executable).parent


def _log(msg: str) -> None:
    print(f"[demo] {msg}", file=sys.stderr, flush=True)


def _die_with_parent() -> None:
    """In the child, before exec: a SIGTERM when the demo process dies, however it dies (Linux prctl), so a
    killed demo never leaves its nodes running."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _param_args(params: dict) -> list[str]:
    out = ["--ros-args"]
    for k, v in params.items():
        if isinstance(v, bool):
            v = "true" if v else "false"
        out += ["-p", f"{k}:={v}"]
    return out


class Child:
    def __init__(self, exe: str, params: dict, env: dict, logdir: Path) -> None:
        path = BIN_DIR / exe
        if not path.exists():
            raise FileNotFoundError(f"{path} not found: install the package into this venv (make setup)")
        self.name = exe
        self.logfile = logdir / f"{exe}.log"
        self._fh = open(self.logfile, "w")
        self.proc = subprocess.Popen([str(path)] + _param_args(params), env=env, stdout=self._fh,
                                     stderr=subprocess.STDOUT, start_new_session=True,
                                     preexec_fn=_die_with_parent)

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, grace_s: float = 10.0) -> int | None:
        if self.alive():
            try:
                os.killpg(self.proc.pid, signal.SIGINT)
                self.proc.wait(timeout=grace_s)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=5.0)
            except ProcessLookupError:
                pass
        self._fh.close()
        return self.proc.returncode

    def tail(self, n: int = 15) -> str:
        try:
            return "\n".join(self.logfile.read_text(errors="replace").splitlines()[-n:])
        except OSError:
            return ""


def run(args) -> int:
    domain = os.environ.get("ROS_DOMAIN_ID", "42") or "42"
    os.environ["ROS_DOMAIN_ID"] = domain
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    logdir = Path(args.log_dir) if args.log_dir else Path(tempfile.mkdtemp(prefix="peel_demo_"))
    logdir.mkdir(parents=True, exist_ok=True)
    import yaml

    from peel_ros.config import config_dir
    from peel_ros.core.vision.config import load_vision

    from peel_ros.config import ConfigError

    vcfg = yaml.safe_load((config_dir() / "vision.yaml").read_text())
    vcfg["omega_window_s"] = float(args.vision_omega_window)
    vision_yaml = logdir / "vision.yaml"
    vision_yaml.write_text(yaml.safe_dump(vcfg, sort_keys=False))
    try:
        W = load_vision(vision_yaml).omega_window_s  # validated like the node will
    except (ConfigError, ValueError) as e:
        print(f"demo: error: --vision-omega-window: {e}", file=sys.stderr)
        return 2
    if not (0 < args.window < args.sim_time):
        print(f"demo: error: --window must be in (0, --sim-time), got {args.window}", file=sys.stderr)
        return 2

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    _log(f"ROS_DOMAIN_ID={domain}, logs in {logdir}")
    children: list[Child] = []
    wall0 = time.monotonic()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(domain))
    node = rclpy.create_node("peel_demo", context=context)
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=context)
    ex.add_node(node)
    data = {"vision": [], "truth": [], "yaw": [], "clock": 0.0, "start": None, "lost": None, "vision_diag": ""}

    def stamp(m) -> float:
        return m.header.stamp.sec + m.header.stamp.nanosec * 1e-9

    node.create_subscription(TwistStamped, "/peel/object_velocity",
                             lambda m: data["vision"].append((stamp(m), m.twist.angular.z)), 50)
    node.create_subscription(TwistStamped, "/peel/ground_truth/object_velocity",
                             lambda m: data["truth"].append((stamp(m), m.twist.angular.z)), 50)
    node.create_subscription(PoseStamped, "/peel/ground_truth/object_pose", lambda m: data["yaw"].append(
        (stamp(m), 2.0 * math.atan2(m.pose.orientation.z, m.pose.orientation.w))), 50)

    def on_diag(m) -> None:
        for st in m.status:
            if st.name == "sim_robot: object" and st.level == b"\x02" and data["lost"] is None:
                data["lost"] = (data["clock"], st.message)
            elif st.name.startswith("vision") and st.level != b"\x00":
                data["vision_diag"] = st.message

    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 20)
    node.create_subscription(Clock, "/clock", lambda m: data.__setitem__(
        "clock", m.clock.sec + m.clock.nanosec * 1e-9), QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT))
    from trajectory_msgs.msg import JointTrajectory

    def on_traj(_raw) -> None:  # the motion starts with the first trajectory (sim time of its arrival)
        if data["start"] is None:
            data["start"] = data["clock"]

    node.create_subscription(JointTrajectory, "/joint_trajectory_controller/joint_trajectory", on_traj, 10, raw=True)
    t_end = math.inf
    code = 0
    try:
        children.append(Child("vision", {"use_sim_time": True, "object": args.object,
                                         "vision_config": str(vision_yaml)}, env, logdir))
        children.append(Child("trajectory_generator", {
            "use_sim_time": True, "autostart": True, "amplitude_deg": args.amplitude_deg,
            "linear_amplitude_mm": args.linear_amplitude_mm, "frequency_hz": args.frequency_hz,
            "ramp_s": args.ramp_s}, env, logdir))
        # start the simulation once this node has discovered vision's and the generator's publishers (it then
        # waits for its own subscribers, wait_for_graph_s): nothing depends on how fast discovery is
        t_disc = time.monotonic()
        while time.monotonic() - t_disc < 30.0 and not (
                node.count_publishers("/peel/object_velocity") > 0
                and node.count_publishers("/joint_trajectory_controller/joint_trajectory") > 0):
            ex.spin_once(timeout_sec=0.05)
        children.append(Child("sim_robot", {
            "object": args.object, "camera_enable": True, "camera_rate_hz": 30.0, "camera_width": 320,
            "camera_height": 240, "real_time_factor": args.real_time_factor, "seed": args.seed,
            "reset_object_on_start": True, "wait_for_graph_s": 30.0, "trajectory_sync_s": 0.15}, env, logdir))
        _log(f"started sim_robot, trajectory_generator, vision; running {args.sim_time:g} s of simulated time "
             f"from the start of the motion")
        last_report = -1.0
        while data["clock"] < t_end:
            ex.spin_once(timeout_sec=0.05)
            if data["start"] is not None and t_end == math.inf:
                t_end = data["start"] + float(args.sim_time)
                _log(f"motion started at sim time {data['start']:.2f} s")
            dead = [c for c in children if not c.alive()]
            if dead:
                c = dead[0]
                raise RuntimeError(f"{c.name} exited (code {c.proc.returncode}):\n{c.tail()}")
            if time.monotonic() - wall0 > args.timeout:
                raise RuntimeError(f"simulated time reached only {data['clock']:.2f} s of {t_end:g} s in "
                                   f"{args.timeout:g} s wall time")
            if data["lost"] is not None and data["start"] is not None:
                break  # the object is gone: nothing more to measure
            if data["clock"] - last_report >= 1.0:
                last_report = math.floor(data["clock"])
                _log(f"sim time {data['clock']:.1f} s (wall {time.monotonic() - wall0:.0f} s)")
        # let in-flight estimates for the window arrive
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
    except RuntimeError as e:
        _log(f"error: {e}")
        code = 1
    finally:
        for c in reversed(children):
            rc = c.stop()
            if rc not in (0, None, -signal.SIGINT):
                _log(f"{c.name} exited with code {rc} (log: {c.logfile})")
        ex.shutdown(timeout_sec=1.0)
        node.destroy_node()
        rclpy.try_shutdown(context=context)

    w0 = t_end - float(args.window)
    import numpy as np

    vis = [(t, w) for t, w in data["vision"] if w0 <= t <= t_end and math.isfinite(w)]
    tru = sorted((t, w) for t, w in data["truth"] if math.isfinite(w))
    yaw = sorted(data["yaw"])
    v = g = None
    nv = 0
    if vis and len(yaw) >= 10:
        ty = np.array([t for t, _ in yaw])
        yy = np.unwrap(np.array([a for _, a in yaw]))
        vv, gg, gi = [], [], []
        for t, w in vis:
            sel = (ty >= t - W - 1e-6) & (ty <= t + 1e-6)
            if sel.sum() >= 0.8 * W * 100 and ty[sel][0] <= t - 0.9 * W:  # ground truth covers the fit interval
                vv.append(w)
                gg.append(np.polyfit(ty[sel], yy[sel], 1)[0])
                if len(tru) >= 2:
                    gi.append(np.interp(t, [a for a, _ in tru], [b for _, b in tru]))
        nv = len(vv)
        if nv:
            v, g = math.degrees(float(np.mean(vv))), math.degrees(float(np.mean(gg)))
            if gi:
                _log(f"instantaneous ground truth interpolated at the same stamps: "
                     f"{math.degrees(float(np.mean(gi))):.1f} deg/s")
    _log(f"window [{w0:g}, {t_end:g}] s of simulated time: {nv} vision estimates compared with the ground truth "
         f"at their stamps (yaw fits over {W:g} s; {len(yaw)} ground-truth poses in all); "
         f"wall time {time.monotonic() - wall0:.0f} s")
    min_vision = max(3, int(0.2 * args.window * 30.0))  # at least 20 % of the frames in the window
    lost = data["lost"]
    if lost is not None and (data["start"] is None or lost[0] <= t_end + 0.05):
        print(f"omega_B: not measured: sim_robot lost the object ({lost[1]})", flush=True)
        return 1
    if v is None or nv < min_vision:
        why = data["vision_diag"] or "no confident estimate"
        gw = [w for t, w in tru if w0 <= t <= t_end]
        gs = f"{math.degrees(float(np.mean(gw))):.1f} deg/s" if gw else "n/a"
        print(f"omega_B: vision n/a ({nv} confident estimates in the window; vision: {why}), ground truth {gs}",
              flush=True)
        return 1
    print(f"omega_B: vision {v:.1f} deg/s, ground truth {g:.1f} deg/s", flush=True)
    return code


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m peel_ros.demo", description=__doc__.split("\n\n")[0])
    ap.add_argument("--sim-time", type=float, default=1.35,
                    help="simulated seconds to run from the start of the motion (default 1.35)")
    ap.add_argument("--window", type=float, default=0.35, help="average over the last this many seconds (0.35)")
    ap.add_argument("--vision-omega-window", type=float, default=0.5,
                    help="vision's omega_window_s (s) for this run (default 0.5; config/vision.yaml has 1.0)")
    ap.add_argument("--seed", type=int, default=0, help="sim_robot's seed of the object's initial perturbation")
    ap.add_argument("--object", default="cheese", help="cheese, pancake, rigid or a YAML path")
    ap.add_argument("--amplitude-deg", type=float, default=12.0, help="A_p (deg)")
    ap.add_argument("--linear-amplitude-mm", type=float, default=3.0, help="B_p (mm)")
    ap.add_argument("--frequency-hz", type=float, default=12.0, help="omega_p / 2 pi (Hz)")
    ap.add_argument("--ramp-s", type=float, default=0.5, help="amplitude ramp-in (s)")
    ap.add_argument("--real-time-factor", type=float, default=1.0, help="cap of the simulation speed (0 = none)")
    ap.add_argument("--timeout", type=float, default=170.0, help="give up after this many wall seconds")
    ap.add_argument("--log-dir", default="", help="where the nodes' logs go (default: a temp dir)")
    args = ap.parse_args(argv)

    def _terminate(*_):  # a TERM (e.g. from a timeout) stops the nodes through run()'s cleanup, like Ctrl-C
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, _terminate)
    return run(args)


if __name__ == "__main__":
    raise SystemExit(main())
