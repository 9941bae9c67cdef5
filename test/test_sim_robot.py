"""sim_robot at topic level (a real process, its own DDS domain): clock, joint states, tracking, hold,
fuzzed input, ground truth, camera, reset, parameter validation."""
import math
import os
import re
import signal
import time

import numpy as np
import pytest

pytestmark = pytest.mark.ros

from builtin_interfaces.msg import Duration, Time  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PoseStamped, TwistStamped  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import CameraInfo, Image, JointState  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from peel_ros.core.arm.kinematics import JOINT_NAMES, fk, ik_derivatives, load_arm, nominal_q  # noqa: E402

from ros_harness import RosHarness  # noqa: E402

TOPIC = "/joint_trajectory_controller/joint_trajectory"
ARM = load_arm()
Q0 = nominal_q(ARM)


def t_of(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def to_time(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 10**9, nanosec=ns % 10**9)


def motion(t, A_deg=10.0, B_mm=2.0, f=5.0, ramp=0.2):
    """X(t), Theta(t) with a smooth sin^2 ramp, and the joint trajectory (q, qd) by ik_derivatives."""
    t = np.asarray(t, float)
    wp = 2 * math.pi * f
    r = np.where(t < ramp, np.sin(0.5 * math.pi * np.clip(t, 0, None) / ramp) ** 2, 1.0)
    rd = np.where(t < ramp, 0.5 * math.pi / ramp * np.sin(math.pi * np.clip(t, 0, None) / ramp), 0.0)
    rdd = np.where(t < ramp, 0.5 * (math.pi / ramp) ** 2 * np.cos(math.pi * np.clip(t, 0, None) / ramp), 0.0)
    s, c = np.sin(wp * t), np.cos(wp * t)
    sig = lambda a: (a * r * s, a * (rd * s + r * wp * c), a * (rdd * s + 2 * rd * wp * c - r * wp * wp * s))
    X, th = sig(B_mm * 1e-3), sig(-math.radians(A_deg))
    q, qd, _ = ik_derivatives(ARM, X[0], X[1], X[2], th[0], th[1], th[2])
    return q, qd


def traj_msg(stamp_s, tfs, q, qd=None, names=JOINT_NAMES):
    m = JointTrajectory()
    m.header.stamp = to_time(stamp_s)
    m.joint_names = list(names)
    for k, t in enumerate(tfs):
        p = JointTrajectoryPoint()
        p.positions = [float(x) for x in q[k]]
        if qd is not None:
            p.velocities = [float(x) for x in qd[k]]
        ns = int(round(t * 1e9))
        p.time_from_start = Duration(sec=ns // 10**9, nanosec=ns % 10**9)
        m.points.append(p)
    return m


class Sim:
    """A running sim_robot with collectors on its outputs."""

    def __init__(self, h: RosHarness, **params):
        self.h = h
        base = {"camera_enable": False, "object": "none", "real_time_factor": 1.0}
        base.update(params)
        self.proc = h.launch("sim_robot", params=base)
        self.clock = h.collect(Clock, "/clock", QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT))
        # 4 s of history: the rate test below counts what sim_robot published, so a test process that falls
        # behind for a moment (2 cores shared with the simulation and its publisher) must not drop any
        self.js = h.collect(JointState, "/joint_states", 2000)
        self.diag = h.collect(DiagnosticArray, "/diagnostics", 50)
        self.pub = h.publisher(JointTrajectory, TOPIC, 10)
        h.spin_until(lambda: len(self.js) > 10, 90.0, "/joint_states from sim_robot")  # first start compiles numba kernels
        h.wait_for_subscriber(self.pub, 10.0)

    def now(self) -> float:
        return t_of(self.js[-1][1].header.stamp)

    def spin_sim(self, seconds: float, timeout: float = 30.0) -> None:
        """Spin until the simulation time advanced by ``seconds``."""
        t_end = self.now() + seconds
        self.h.spin_until(lambda: self.now() >= t_end, timeout, f"sim time {t_end:.2f} s")

    def diag_value(self, status_name: str, key: str):
        for _, arr in reversed(self.diag):
            for st in arr.status:
                if st.name == status_name:
                    for kv in st.values:
                        if kv.key == key:
                            return kv.value
        return None


@pytest.fixture(scope="module")
def arm_sim():
    h = RosHarness()
    try:
        yield Sim(h)
    finally:
        h.close()


def test_clock_and_joint_states(arm_sim):
    s = arm_sim
    s.spin_sim(1.0)
    clk = np.array([t_of(m.clock) for _, m in s.clock])
    assert len(clk) > 50 and np.all(np.diff(clk) > 0) and clk[-1] - clk[0] > 0.9
    msgs = [m for _, m in s.js]
    assert all(list(m.name) == list(JOINT_NAMES) for m in msgs)
    assert all(len(m.position) == len(m.velocity) == len(m.effort) == 4 for m in msgs)
    st = np.array([t_of(m.header.stamp) for m in msgs])
    window = st >= st[-1] - 0.8
    rate = (window.sum() - 1) / (st[window][-1] - st[window][0])
    assert rate >= 499.0, rate
    # at rest at the nominal pose (hold with no trajectory)
    assert np.allclose(msgs[-1].position, Q0, atol=1e-6)


def test_tracks_a_commanded_trajectory_then_holds(arm_sim):
    s = arm_sim
    s.h.spin_for(0.05)  # take what is queued, so that "now" (the newest /joint_states) is current
    # stamped in the future: the whole reference is known to this test. The lead covers how far this test's
    # newest /joint_states can still be behind the simulation (this process' lag: tens of ms)
    t0 = s.now() + 0.6
    tfs = np.arange(0.0, 1.2, 0.005)
    q, qd = motion(tfs)
    s.pub.publish(traj_msg(t0, tfs, q, qd))
    s.spin_sim(2.4)  # 0.6 s after the last point: ~200 samples of the hold more than 0.2 s after it
    msgs = [m for _, m in s.js if t0 + 0.05 <= t_of(m.header.stamp) <= t0 + tfs[-1]]
    assert len(msgs) > 400
    ts = np.array([t_of(m.header.stamp) for m in msgs]) - t0
    qm = np.array([m.position for m in msgs])
    qr, _ = motion(ts)
    pm, Rm = fk(ARM, qm)
    pr, Rr = fk(ARM, qr)
    assert np.abs(pm - pr).max() < 3e-4  # plate position within 0.3 mm (B_p = 2 mm)
    theta_m, theta_r = np.arctan2(Rm[:, 2, 1], Rm[:, 2, 2]), np.arctan2(Rr[:, 2, 1], Rr[:, 2, 2])
    assert np.degrees(np.abs(theta_m - theta_r)).max() < 0.3  # of a 10 deg amplitude
    assert np.degrees(np.ptp(theta_m)) > 15.0  # it really moved
    # after the last point: hold it, at rest
    late = [m for _, m in s.js if t_of(m.header.stamp) > t0 + tfs[-1] + 0.2]
    st = np.array([t_of(m.header.stamp) for _, m in s.js])
    assert len(late) > 50, (len(late), "s of hold received:", st[-1] - t0 - tfs[-1], "longest gap s:", np.diff(st).max())
    qh = np.array([m.position for m in late])
    assert np.abs(qh - q[-1]).max() < 1e-4
    assert np.abs(np.array([m.velocity for m in late])).max() < 1e-3


def _bad_messages(now):
    q = np.tile(Q0, (3, 1))
    tfs = [0.1, 0.2, 0.3]
    out = []
    m = traj_msg(0.0, tfs, q)
    m.points[1].positions[3] = float("nan")
    out.append(("nan position", m))
    m = traj_msg(0.0, tfs, q, np.zeros((3, 4)))
    m.points[2].velocities[0] = float("inf")
    out.append(("inf velocity", m))
    out.append(("wrong names", traj_msg(0.0, tfs, q, names=("joint1", "joint2", "joint3", "jointX"))))
    m = traj_msg(0.0, tfs, q[:, :3], names=JOINT_NAMES[:3])
    out.append(("three joints", m))
    m = traj_msg(0.0, tfs, q)
    m.points[1].positions = [0.1, 0.2]
    out.append(("short point", m))
    out.append(("non-monotonic", traj_msg(0.0, [0.1, 0.3, 0.2], q)))
    out.append(("repeated time", traj_msg(0.0, [0.1, 0.1, 0.2], q)))
    far = q.copy()
    far[:, 3] = 3.0
    out.append(("beyond limits", traj_msg(0.0, tfs, far)))
    out.append(("fast", traj_msg(0.0, tfs, q, np.full((3, 4), 100.0))))
    out.append(("far past", traj_msg(max(now - 50.0, 1e-3), tfs, q)))
    out.append(("far future", traj_msg(now + 1000.0, tfs, q)))
    out.append(("empty", traj_msg(0.0, [], q[:0])))
    m = traj_msg(0.0, tfs, q)
    m.points[0].time_from_start = Duration(sec=-5, nanosec=0)
    out.append(("negative time", m))
    m = traj_msg(0.0, tfs, q)
    m.header.stamp = Time(sec=int(now) + 1, nanosec=1_500_000_000 - 1)
    out.append(("bad nanosec", m))
    return out


def test_fuzzed_trajectories_are_refused_and_the_last_command_held(arm_sim):
    s = arm_sim
    s.spin_sim(0.3)
    q_before = np.array(s.js[-1][1].position)
    rejected0 = int(s.diag_value("sim_robot: trajectory input", "rejected") or 0)
    bad = _bad_messages(s.now())
    for _, m in bad:
        s.pub.publish(m)
        s.h.spin_for(0.02)
    s.spin_sim(2.2)  # at least two diagnostics periods
    assert s.proc.alive(), s.proc.output()[-2000:]
    rejected = int(s.diag_value("sim_robot: trajectory input", "rejected"))
    assert rejected - rejected0 == len(bad), (rejected, rejected0, s.proc.output()[-3000:])
    recent = [m for _, m in s.js[-300:]]
    qs = np.array([m.position for m in recent])
    assert np.all(np.isfinite(qs)) and np.all(np.isfinite([m.velocity for m in recent]))
    assert np.abs(qs - q_before).max() < 1e-6  # held
    out = s.proc.output()
    assert "refused trajectory" in out
    assert out.count("refused trajectory") < len(bad)  # throttled
    # still accepting good input afterwards
    target = Q0.copy()
    target[3] = 0.2
    s.pub.publish(traj_msg(0.0, [0.3], target[None, :]))
    # reached, then held; waited for by position: a fixed 0.6 s of this process's view of sim time once ended with
    # joint 4 half-way (a full-suite run), the good trajectory's start seen later than the test expected
    s.h.spin_until(lambda: abs(s.js[-1][1].position[3] - 0.2) < 1e-4, 10.0, "joint 4 at the good trajectory's 0.2 rad")
    s.spin_sim(0.2)
    assert abs(s.js[-1][1].position[3] - 0.2) < 1e-4


def test_a_stalled_simulation_goes_on_at_real_time_without_a_burst(arm_sim):
    """sim_robot stopped for 0.4 s (SIGSTOP: the machine busy, the publisher blocked): after it resumes, its
    simulated time advances at real time from where it is; it does not catch up the 0.4 s in a burst of stamps
    faster than real time (a listener's keep-last queue would drop them, and no real arm does that)."""
    s = arm_sim
    s.spin_sim(0.3)
    overruns0 = int(s.diag_value("sim_robot: simulation", "overruns") or 0)
    s.h.spin_for(0.05)
    sim_stop = s.now()
    os.kill(s.proc.proc.pid, signal.SIGSTOP)
    try:
        time.sleep(0.4)
    finally:
        os.kill(s.proc.proc.pid, signal.SIGCONT)
    t_resume = time.monotonic()
    s.h.spin_for(1.0)
    sim_advance = s.now() - sim_stop
    wall = time.monotonic() - t_resume
    # paced at real time: no more simulated time than the wall time since the resume (plus the catch-up
    # allowance of 20 ms and a few ms of receipt lag); a catch-up would add the 0.4 s of the stop
    assert sim_advance <= wall + 0.08, (sim_advance, wall)
    assert sim_advance > 0.5 * wall, (sim_advance, wall)  # and it runs again
    s.spin_sim(1.1)  # a diagnostics period
    assert int(s.diag_value("sim_robot: simulation", "overruns")) > overruns0
    assert s.proc.alive()


def test_rejects_bad_parameters(ros):
    p = ros.launch("sim_robot", params={"object": "marshmallow", "camera_enable": False})
    deadline = time.monotonic() + 30
    while p.alive() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not p.alive() and p.returncode != 0
    assert "marshmallow" in p.output()


def test_ground_truth_camera_and_reset(ros):
    s = Sim(ros, object="cheese", camera_enable=True, camera_rate_hz=20.0, real_time_factor=1.0)
    pose = ros.collect(PoseStamped, "/peel/ground_truth/object_pose", 100)
    vel = ros.collect(TwistStamped, "/peel/ground_truth/object_velocity", 100)
    imgs = ros.collect(Image, "/camera/image_raw", 5)
    infos = ros.collect(CameraInfo, "/camera/camera_info", 5)
    # rotate the object: the paper's oscillation (12 deg, 3 mm, 12 Hz) for 1.5 s
    t0 = s.now() + 0.5  # ahead of what the simulation may already have reached (see the tracking test)
    tfs = np.arange(0.0, 1.5, 0.002)
    q, qd = motion(tfs, A_deg=12.0, B_mm=3.0, f=12.0, ramp=0.3)
    s.pub.publish(traj_msg(t0, tfs, q, qd))
    s.spin_sim(2.3, timeout=60.0)  # past the motion's end (t0 + 1.5 s): the reset below must not be shaken again
    assert pose and vel and imgs and infos
    assert all(m.header.frame_id == "plate" for _, m in pose[-5:]) and vel[-1][1].header.frame_id == "plate"
    yaw = [2 * math.atan2(m.pose.orientation.z, m.pose.orientation.w) for _, m in pose]
    assert all(map(math.isfinite, yaw))
    w = np.array([m.twist.angular.z for _, m in vel if t_of(m.header.stamp) > t0 + 0.8])
    assert np.all(np.isfinite(w)) and abs(np.mean(w)) > 0.5  # it rotates (rad/s)
    img, info = imgs[-1][1], infos[-1][1]
    assert img.encoding == "rgb8" and (img.width, img.height) == (info.width, info.height) == (320, 240)
    assert len(img.data) == img.step * img.height == 320 * 240 * 3
    assert info.k[0] > 0 and info.k[2] == pytest.approx((320 - 1) / 2)
    frame = np.frombuffer(bytes(img.data), np.uint8).reshape(240, 320, 3)
    assert frame.std() > 10  # not blank: plate, board and object
    assert s.diag_value("sim_robot: object", "phase") in ("sliding", "walking", "running")
    assert s.diag_value("sim_robot: object", "failure") is not None
    last = pose[-1][1].pose.position
    yaw_last = yaw[-1]
    res = ros.call(Trigger, "/sim_robot/reset", Trigger.Request(), timeout=10.0)
    assert res.success
    # the poses stamped from the reset's sim time on (a busy test process may still hold earlier ones)
    t_reset = float(re.search(r"at sim time ([0-9.]+) s", res.message).group(1))
    after = lambda: [m for _, m in pose if t_of(m.header.stamp) >= t_reset]
    ros.spin_until(lambda: len(after()) > 5, 20.0, "ground truth after reset")
    newest_after = after()[-1].pose
    p = newest_after.position
    yaw_after = 2 * math.atan2(newest_after.orientation.z, newest_after.orientation.w)
    assert math.hypot(p.x, p.y) < 2e-3 and abs(yaw_after) < math.radians(5)
    assert math.hypot(last.x, last.y) > 0 and abs(yaw_last) > 0.1  # it had moved before the reset
    assert s.proc.alive()
