"""Cost of one BulletWorld control step (1 ms) by configuration, and where the time goes.

    .venv/bin/python bench/bench_sim_robot.py [--seconds 1.0]
    .venv/bin/python bench/bench_sim_robot.py --profile [--seconds 2] [--width 320 --height 240]

Runs the paper's motion (12 deg, 3 mm, 12 Hz) through the JTC core. The default mode prints ms per control
step and the real-time factor for: arm alone, arm + sheet, arm + sheet + camera frames every 33 steps
(320x240 and 640x480; the fast renderer, then TinyRenderer). ``--profile`` runs arm + sheet + camera (30 Hz) + ground truth (100 Hz) + joint
states (500 Hz) the way sim_robot does, times each part with wrappers (perf_counter, ~0.3 us per call of
overhead) and prints the table of ms per 1 ms control step; with ``--ros`` it also builds and publishes the
messages (no subscriber) on a domain of its own.
"""
import argparse
import collections
import math
import os
import sys
import time

import numpy as np

from peel_ros.core.arm.kinematics import JOINT_NAMES, ik_derivatives  # noqa: E402
from peel_ros.core.physics.params import load_object  # noqa: E402
from peel_ros.core.vision.camera import CameraConfig  # noqa: E402
from peel_ros.sim.world import BulletWorld  # noqa: E402


def points(arm, T, ramp=0.3):
    t = np.arange(0.0, T, 0.005)
    r = np.where(t < ramp, np.sin(0.5 * math.pi * t / ramp) ** 2, 1.0)
    rd = np.where(t < ramp, 0.5 * math.pi / ramp * np.sin(math.pi * t / ramp), 0.0)
    rdd = np.where(t < ramp, 0.5 * (math.pi / ramp) ** 2 * np.cos(math.pi * t / ramp), 0.0)
    wp = 24 * math.pi
    s, c = np.sin(wp * t), np.cos(wp * t)
    sig = lambda a: (a * r * s, a * (rd * s + r * wp * c), a * (rdd * s + 2 * rd * wp * c - r * wp * wp * s))
    X, th = sig(3e-3), sig(-math.radians(12))
    q, qd, _ = ik_derivatives(arm, X[0], X[1], X[2], th[0], th[1], th[2])
    return [(float(x), q[k].tolist(), qd[k].tolist()) for k, x in enumerate(t)]


def measure(name, obj, camera, seconds, renderer="fast"):
    from dataclasses import replace

    from peel_ros.sim.world import load_world_config

    w = BulletWorld(obj=obj, camera=camera, cfg=replace(load_world_config(), renderer=renderer))
    w.submit_trajectory(list(JOINT_NAMES), points(w.arm, seconds + 0.2), 0.0)
    if camera is not None:
        w.render()  # scene assets
    w.run(0.05)  # warm-up (numba kernels loaded)
    n = int(round(seconds / w.dt))
    t0 = time.perf_counter()
    for k in range(n):
        w.step()
        if camera is not None and k % 33 == 0:
            w.render()
    el = time.perf_counter() - t0
    err = np.abs(w.tracking_error()).max()
    w.close()
    print(f"{name:38s} {el / n * 1e3:6.3f} ms/step   real-time factor {seconds / el:5.2f}   "
          f"|tracking error| {err:.1e} rad")
    return el / n


# ---- profile --------------------------------------------------------------------------------------------

class Timers:
    def __init__(self):
        self.t = collections.defaultdict(float)
        self.n = collections.Counter()
        self.stack = []

    def wrap(self, owner, attr, key):
        """Replace owner.attr by a timed wrapper (exclusive of nested timed calls)."""
        if not hasattr(owner, attr):
            return
        f = getattr(owner, attr)
        timers = self

        def timed(*a, **kw):
            t0 = time.perf_counter()
            timers.stack.append(0.0)
            try:
                return f(*a, **kw)
            finally:
                el = time.perf_counter() - t0
                inner = timers.stack.pop()
                timers.t[key] += el - inner
                timers.n[key] += 1
                if timers.stack:
                    timers.stack[-1] += el
        setattr(owner, attr, timed)


def profile(seconds, width, height, ros, renderer="fast"):
    import pybullet as pb

    import peel_ros.core.physics.sheet as S
    import peel_ros.sim.world as W

    from peel_ros.sim.world import load_world_config
    from dataclasses import replace

    cam = CameraConfig(width=width, height=height, rate_hz=30.0)
    w = BulletWorld(obj=load_object("cheese"), camera=cam, cfg=replace(load_world_config(), renderer=renderer))
    w.submit_trajectory(list(JOINT_NAMES), points(w.arm, seconds + 0.5), 0.0)
    w.render()
    w.run(0.1)
    T = Timers()

    class PB:  # a timed view of the pybullet module as world.py sees it
        def __getattr__(self, name):
            return getattr(pb, name)
    pbv = PB()
    for name, key in (("stepSimulation", "arm: stepSimulation"),
                      ("setJointMotorControlArray", "arm: motors + external force"),
                      ("applyExternalForce", "arm: motors + external force"),
                      ("applyExternalTorque", "arm: motors + external force"),
                      ("getLinkState", "plate state (getLinkState + PlateState)"),
                      ("getJointStates", "joint states read (500 Hz)")):
        setattr(pbv, name, getattr(pb, name))
        T.wrap(pbv, name, key)
    W.pb = pbv
    T.wrap(w, "plate_state", "plate state (getLinkState + PlateState)")
    T.wrap(w.follower, "sample", "JTC follower sample")
    T.wrap(S.K, "run_substeps", "sheet: kernel (run_substeps)")
    T.wrap(S, "plate_trajectory", "sheet: plate_trajectory (Python)")
    T.wrap(w.sheet, "step_plate", "sheet: step_plate rest (Python)")
    for a in ("plate_reaction", "phase_flags", "check_failure"):
        T.wrap(w.sheet, a, "sheet: reaction/flags/failure check")
    T.wrap(w, "object_pose", "ground truth: Kabsch pose (100 Hz)")
    T.wrap(w, "object_omega_b", "ground truth: omega_B (100 Hz)")
    T.wrap(w.sheet, "tiles_in_plate", "ground truth: tiles_in_plate z (100 Hz)")
    T.wrap(w, "render", "camera: rest of render()")
    T.wrap(w, "camera_snapshot", "camera: snapshot of the poses")
    if w._scene is not None:  # TinyRenderer (renderer: tiny)
        for a in ("set_plate_pose", "set_tile_poses"):
            T.wrap(w._scene, a, "camera: scene pose updates")
        T.wrap(w._scene, "render", "camera: rasterise + image conversion")
    else:
        T.wrap(w._fast, "render", "camera: rasterise (FastPlateRenderer)")
    T.wrap(w, "step", "world.step rest (Python glue)")
    pubs = None
    if ros:
        pubs = _ros_publishers()
    n_js, n_gt, n_cam = 2, 10, 33
    n = int(round(seconds / w.dt))
    t0 = time.perf_counter()
    for k in range(n):
        w.step()
        s = w.steps
        if s % n_js == 0:
            q, qd, eff = w.joint_state()
            if pubs:
                _timed_publish(T, pubs, "js", (s, q, qd, eff))
        if s % n_gt == 0:
            pose, om = w.object_pose(), w.object_omega_b()
            z = float(np.mean(w.sheet.tiles_in_plate()[:, 2]))
            if pubs:
                _timed_publish(T, pubs, "gt", (s, pose, om, z))
        if s % n_cam == 0:
            img = w.render()
            if pubs:
                _timed_publish(T, pubs, "img", (s, img))
        if pubs and s % 5 == 0:
            _timed_publish(T, pubs, "clock", (s,))
    el = time.perf_counter() - t0
    W.pb = pb
    print(f"profile: {seconds:g} s of simulated time, cheese, camera {width}x{height} @ 30 Hz ({renderer}), ground truth "
          f"100 Hz, joint states 500 Hz{', ROS messages published' if ros else ''}")
    print("| part | ms per 1 ms control step | share |")
    print("|---|---|---|")
    tot = el / n * 1e3
    acc = 0.0
    for key, v in sorted(T.t.items(), key=lambda kv: -kv[1]):
        ms = v / n * 1e3
        acc += ms
        print(f"| {key} | {ms:.3f} | {100 * ms / tot:.0f} % |")
    print(f"| loop overhead (unattributed) | {tot - acc:.3f} | {100 * (tot - acc) / tot:.0f} % |")
    print(f"| **total** | **{tot:.3f}** | real-time factor {1.0 / tot:.2f} |")
    w.close()


def _ros_publishers():
    sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "test"))
    from ros_harness import allocate_domain_id
    import rclpy
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import Image, JointState

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=allocate_domain_id())
    node = rclpy.create_node("bench_sim_robot", context=ctx)
    return {"node": node, "js": node.create_publisher(JointState, "/joint_states", 50),
            "clock": node.create_publisher(Clock, "/clock", 10),
            "pose": node.create_publisher(PoseStamped, "/peel/ground_truth/object_pose", 10),
            "vel": node.create_publisher(TwistStamped, "/peel/ground_truth/object_velocity", 10),
            "img": node.create_publisher(Image, "/camera/image_raw", 5),
            "types": (JointState, Clock, PoseStamped, TwistStamped, Image)}


def _timed_publish(T, pubs, kind, args):
    from peel_ros.nodes.common import float_to_stamp as _stamp

    JointState, Clock, PoseStamped, TwistStamped, Image = pubs["types"]
    t0 = time.perf_counter()
    st = _stamp(args[0] * 1e-3)
    if kind == "js":
        m = JointState()
        m.header.stamp = st
        m.name = list(JOINT_NAMES)
        m.position, m.velocity, m.effort = args[1].tolist(), args[2].tolist(), args[3].tolist()
        pubs["js"].publish(m)
        key = "publish: /joint_states (500 Hz)"
    elif kind == "clock":
        pubs["clock"].publish(Clock(clock=st))
        key = "publish: /clock (200 Hz)"
    elif kind == "gt":
        ps = PoseStamped()
        ps.header.stamp = st
        ps.pose.position.x, ps.pose.position.y = float(args[1][0]), float(args[1][1])
        pubs["pose"].publish(ps)
        tw = TwistStamped()
        tw.header = ps.header
        tw.twist.angular.z = float(args[2])
        pubs["vel"].publish(tw)
        key = "publish: ground truth (100 Hz)"
    else:
        img = args[1]
        m = Image()
        m.header.stamp = st
        m.height, m.width = img.shape[0], img.shape[1]
        m.encoding = "rgb8"
        m.step = img.shape[1] * 3
        m.data = img.tobytes()
        pubs["img"].publish(m)
        key = "publish: image (30 Hz)"
    T.t[key] += time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=1.0)
    ap.add_argument("--profile", action="store_true", help="time each part of a control step (see the docstring)")
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--height", type=int, default=240)
    ap.add_argument("--ros", action="store_true", help="with --profile: also build and publish the messages")
    ap.add_argument("--renderer", default="fast", choices=("fast", "tiny"), help="with --profile: the camera renderer")
    a = ap.parse_args()
    if a.profile:
        profile(a.seconds, a.width, a.height, a.ros, a.renderer)
        return
    cheese = load_object("cheese")
    base = measure("arm only", None, None, a.seconds)
    sheet = measure("arm + sheet (cheese)", cheese, None, a.seconds)
    cam = measure("arm + sheet + camera 320x240 @30Hz", cheese, CameraConfig(width=320, height=240), a.seconds)
    cam6 = measure("arm + sheet + camera 640x480 @30Hz", cheese, CameraConfig(width=640, height=480), a.seconds)
    tiny = measure("same, TinyRenderer 320x240", cheese, CameraConfig(width=320, height=240), a.seconds, "tiny")
    tiny6 = measure("same, TinyRenderer 640x480", cheese, CameraConfig(width=640, height=480), a.seconds, "tiny")
    print(f"ratios: sheet/arm {sheet / base:.1f}x; the camera adds to arm+sheet {(cam - sheet) / sheet * 100:.0f} % "
          f"(320x240), {(cam6 - sheet) / sheet * 100:.0f} % (640x480); with TinyRenderer "
          f"{(tiny - sheet) / sheet * 100:.0f} % and {(tiny6 - sheet) / sheet * 100:.0f} %")


if __name__ == "__main__":
    main()
