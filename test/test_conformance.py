"""peel conformance: PASS against sim_robot; a driver that lags is caught (phase error = its delay)."""
import collections
import json
import math
import subprocess

import numpy as np
import pytest

pytest.importorskip("rclpy")
from sensor_msgs.msg import JointState  # noqa: E402
from trajectory_msgs.msg import JointTrajectory  # noqa: E402

from peel_ros.cli.conformance import arrivals_on_clock, fit_sinusoid  # noqa: E402
from peel_ros.core.arm.jtc import JointLimits, JointTrajectoryFollower  # noqa: E402
from peel_ros.core.arm.kinematics import JOINT_NAMES, load_arm, nominal_q  # noqa: E402
from peel_ros.nodes.common import trajectory_arrays  # noqa: E402
from ros_harness import BIN_DIR  # noqa: E402

pytestmark = pytest.mark.ros


def test_fit_sinusoid_recovers_amplitude_and_phase():
    t = np.linspace(0, 2, 1001)
    a, ph, r = fit_sinusoid(t, 0.3 + 0.02 * np.sin(5 * t + 0.4), 5.0)
    assert abs(a - 0.02) < 1e-12 and abs(ph - 0.4) < 1e-10 and r < 1e-12


def test_arrivals_outside_the_clock_span_get_no_simulated_time():
    """A burst of /joint_states that arrives before the first /clock has no simulated arrival time (it was
    clamped to the first /clock once, and a latency of 0.3 s was reported for a sim that was 2 ms behind)."""
    clock = [(1000.0, 5.0e6), (2000.0, 10.0e6), (3000.0, 15.0e6)]
    sim = arrivals_on_clock([500.0, 1000.0, 1500.0, 3000.0, 3500.0], clock)
    assert np.isnan(sim[0]) and np.isnan(sim[4])
    assert np.allclose(sim[1:4], [5.0e6, 7.5e6, 15.0e6])


def run_conformance(ros, *extra, timeout=90):
    proc = subprocess.Popen([str(BIN_DIR / "peel"), "conformance", "--json", "--duration-s", "3", *extra],
                            env=ros.env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ros.spin_until(lambda: proc.poll() is not None, timeout, "peel conformance to finish")
    out, err = proc.communicate()
    assert out.strip(), err[-2000:]
    return proc.returncode, json.loads(out)


def test_passes_against_sim_robot(ros):
    sim = ros.launch("sim_robot", params={"object": "none", "camera_enable": False})
    code, rep = run_conformance(ros)
    failed = [k for k, v in rep["checks"].items() if not v]
    assert code == 0 and rep["pass"], (failed, rep["joint_states"], rep["latency_ms"], rep["joints"],
                                       rep["final_error_rad"])
    assert rep["motion"]["sim_time"] is True
    assert rep["joint_states"]["rate_hz"] >= 495
    for name in JOINT_NAMES:
        assert rep["joints"][name]["amplitude_error"] < 0.05
    assert abs(rep["joints"]["joint4"]["commanded_amplitude_rad"] - np.radians(2.0)) < 1e-4
    assert sim.alive()


def test_a_lagging_driver_fails_with_its_delay_measured(ros):
    """Fake driver in this process: JTC semantics, /joint_states at 500 Hz delayed by 25 ms."""
    arm = load_arm()
    # sim_robot's JTC core; a JTC puts no bound on how far the stamp is from now
    follower = JointTrajectoryFollower(JointLimits.from_arm(arm), nominal_q(arm), 0.002,
                                       max_stamp_offset_s=math.inf)
    lag_s = 0.025
    buf = collections.deque()
    pub = ros.publisher(JointState, "/joint_states", 100)
    clock = ros.node.get_clock()

    def on_traj(msg):
        stamp_ns, tfs, pos, vel, acc = trajectory_arrays(msg)
        none = [[]] * len(tfs)
        points = list(zip(tfs, pos, none if vel is None else vel, none if acc is None else acc))
        reason = follower.submit(JOINT_NAMES, points, stamp_ns * 1e-9, clock.now().nanoseconds * 1e-9)
        assert reason is None, reason

    def tick():
        # the arm's state lag_s ago, interpolated in time: a delay by sample count would wander with the
        # timer's jitter on a loaded machine and blur the amplitude the check measures
        now = clock.now()
        t = now.nanoseconds * 1e-9
        q, qd = follower.desired(t)
        buf.append((t, q, qd))
        t_d = t - lag_s
        while len(buf) > 2 and buf[1][0] <= t_d:
            buf.popleft()
        (t0, q0, v0), (t1, q1, v1) = buf[0], buf[1] if len(buf) > 1 else buf[0]
        a = 0.0 if t1 <= t0 else min(max((t_d - t0) / (t1 - t0), 0.0), 1.0)
        q, qd = q0 + a * (q1 - q0), v0 + a * (v1 - v0)
        m = JointState(name=list(JOINT_NAMES), position=q.tolist(), velocity=qd.tolist())
        m.header.stamp = now.to_msg()
        pub.publish(m)

    ros.node.create_subscription(JointTrajectory, "/joint_trajectory_controller/joint_trajectory", on_traj, 10)
    ros.node.create_timer(0.002, tick)
    code, rep = run_conformance(ros, "--sim-time", "off")
    assert code == 1 and not rep["pass"]
    assert rep["checks"]["phase"] is False
    d = rep["joints"]["joint4"]["delay_ms"]
    assert 15.0 < d < 40.0, d          # ~ the 25 ms lag (the timer's own latency adds a little)
    assert rep["joints"]["joint4"]["amplitude_error"] < 0.05
