"""trajectory_generator at topic level: a real process, chunks checked through FK, ~/stop, parameters, fuzzing."""
import math

import numpy as np
import pytest

pytest.importorskip("rclpy")
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402
from trajectory_msgs.msg import JointTrajectory  # noqa: E402

from peel_ros.core.arm.kinematics import JOINT_NAMES, load_arm, nominal_q, plate_xtheta  # noqa: E402
from peel_ros.nodes.common import trajectory_arrays  # noqa: E402

pytestmark = pytest.mark.ros
ARM = load_arm()
DEG = math.pi / 180
TOPIC = "/joint_trajectory_controller/joint_trajectory"
NODE = "/trajectory_generator"
A, B, F = 10.0, 2.0, 8.0


def node_status(diags):
    """(key -> value, level) of the node's latest /diagnostics status; ({}, None) before the first."""
    for _, d in reversed(diags):
        for st in d.status:
            if st.name.endswith("trajectory_generator"):
                return {v.key: v.value for v in st.values}, st.level
    return {}, None


def accepted_joint_states(diags) -> int:
    return int(node_status(diags)[0].get("joint_states_accepted", 0))


def start_node(ros, **params):
    p = dict(use_sim_time=False, amplitude_deg=A, linear_amplitude_mm=B, frequency_hz=F, ramp_s=0.2,
             diagnostics_period_s=0.1)
    p.update(params)
    proc = ros.launch("trajectory_generator", params=p)
    msgs = ros.collect(JointTrajectory, TOPIC)
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    js = ros.publisher(JointState, "/joint_states")
    state = {"q": nominal_q(ARM), "bad": None}

    def publish():
        m = JointState()
        m.header.stamp = ros.node.get_clock().now().to_msg()
        m.name = list(JOINT_NAMES)
        m.position = [float(v) for v in state["q"]]
        m.velocity = [0.0] * 4
        js.publish(m)
        if state["bad"] is not None:
            js.publish(state["bad"]())

    ros.node.create_timer(0.01, publish)
    ros.wait_for_subscriber(js, 15.0)
    # our side seeing the node's subscription does not mean its side has matched our publisher yet (discovery
    # is per endpoint, and slow on a loaded machine): wait until the node says it has accepted /joint_states
    ros.spin_until(lambda: accepted_joint_states(diags) > 0, 15.0, "the node accepting /joint_states")
    return proc, msgs, state


def arrays(msg):
    stamp_ns, tfs, pos, vel, acc = trajectory_arrays(msg)   # raises on anything a JTC would reject
    assert list(msg.joint_names) == list(JOINT_NAMES)
    assert vel is not None and acc is not None
    return stamp_ns, tfs, pos, vel, acc


def check_content(msgs, A_rad, B_m):
    """Every message: JTC-valid, ends at rest, >= 500 Hz; the plate path is eqs. 10-11 times an envelope."""
    for _, m in msgs:
        stamp_ns, tfs, pos, vel, acc = arrays(m)
        np.testing.assert_allclose(vel[-1], 0.0, atol=1e-9)
        head = tfs <= 0.3
        assert np.all(np.diff(tfs[head]) <= 1 / 500 + 1e-9)
        X, th = plate_xtheta(ARM, pos)
        np.testing.assert_allclose(X / B_m, -th / A_rad, atol=1e-7)
        assert np.abs(th).max() <= A_rad * (1 + 1e-9)
        np.testing.assert_allclose(pos[:, 2], -(pos[:, 0] + pos[:, 1]), atol=1e-12)


def test_start_stream_and_stop(ros):
    proc, msgs, _ = start_node(ros)
    r = ros.call(Trigger, f"{NODE}/start", Trigger.Request(), timeout=15.0)
    assert r.success, r.message
    ros.spin_until(lambda: len(msgs) >= 8, 5.0, "8 trajectory messages")
    now = ros.now_ns()
    check_content(msgs, A * DEG, B * 1e-3)
    stamps = np.array([arrays(m)[0] for _, m in msgs])
    assert np.all(np.diff(stamps) > 0)
    assert abs(stamps[-1] - now) < 0.5e9                      # stamped with the current time
    # the motion reached full amplitude at the commanded frequency
    _, tfs, pos, _, _ = arrays(msgs[-1][1])
    th = pos[tfs <= 0.3, 3]
    assert np.abs(th).max() > 0.95 * A * DEG
    n_before = len(msgs)
    r = ros.call(Trigger, f"{NODE}/stop", Trigger.Request())
    t_response = ros.now_ns()
    assert r.success and "stopping" in r.message
    ros.spin_for(0.8)
    # a regular chunk may be stamped while the stop request waits for the node's executor: the stop's message is
    # the first one sent after the stop was handled. The service answers after sending it, so it is stamped
    # before the response arrives; every chunk after it ramps down too.
    cand = [(t, m) for t, m in msgs[n_before:] if arrays(m)[0] <= t_response]
    after = cand[-1:] + [(t, m) for t, m in msgs[n_before:] if arrays(m)[0] > t_response]
    assert after, "no message after ~/stop"
    stop_msg = after[0][1]
    _, tfs, pos, vel, _ = arrays(stop_msg)
    # the stop message ramps down within ramp_s (+ a grid step) to the nominal pose at rest
    assert tfs[-1] <= 0.2 + 0.01
    np.testing.assert_allclose(pos[-1], nominal_q(ARM), atol=1e-9)
    assert np.abs(pos[tfs > 0.15, 3]).max() < 0.2 * A * DEG
    check_content(after, A * DEG, B * 1e-3)
    n_done = len(msgs)
    ros.spin_for(0.4)
    assert len(msgs) == n_done, "messages keep coming after the arm is at rest"
    r = ros.call(Trigger, f"{NODE}/stop", Trigger.Request())
    assert r.success and "rest" in r.message
    assert proc.alive()


def test_parameters_validated_and_changed_smoothly(ros):
    proc, msgs, _ = start_node(ros, autostart=True)
    ros.spin_until(lambda: len(msgs) >= 3, 15.0, "autostart messages")
    # each set is validated with the other current values (SetParameters is not atomic)
    res = ros.set_parameters(NODE, {"amplitude_deg": 40.0, "frequency_hz": 30.0})
    assert not res[0].successful and "A_p = 40 deg" in res[0].reason and "joint4 velocity" in res[0].reason
    assert not res[1].successful and "f = 30 Hz" in res[1].reason and "exceeds" in res[1].reason
    res = ros.set_parameters(NODE, {"amplitude_deg": 99.0})
    assert not res[0].successful
    res = ros.set_parameters(NODE, {"lookahead_s": 0.05})       # < chunk_s
    assert not res[0].successful and "chunk_s" in res[0].reason
    assert ros.get_parameters(NODE, ["amplitude_deg"])["amplitude_deg"] == A
    ros.spin_for(0.3)
    assert proc.alive()
    n = len(msgs)
    res = ros.set_parameters(NODE, {"amplitude_deg": 5.0})
    assert res[0].successful, res[0].reason

    def settled():   # the latest chunk is the new motion's once the ramps are through (a loaded machine
        _, tfs, pos, _, _ = arrays(msgs[-1][1])   # stretches the wall time they take)
        return np.abs(plate_xtheta(ARM, pos[tfs <= 0.3])[1]).max() <= 5 * DEG + 1e-9
    ros.spin_for(0.9)
    ros.spin_until(settled, 10.0, "the 5 deg motion after the ramps")
    assert proc.alive()
    # transition: each message is valid; the old motion ramps out, the new one (5 deg) ramps in
    for _, m in msgs[n:]:
        _, tfs, pos, vel, _ = arrays(m)
        np.testing.assert_allclose(vel[-1], 0.0, atol=1e-9)
    _, tfs, pos, _, _ = arrays(msgs[-1][1])
    X, th = plate_xtheta(ARM, pos[tfs <= 0.3])
    assert 0.9 * 5 * DEG < np.abs(th).max() <= 5 * DEG + 1e-9
    np.testing.assert_allclose(X / (B * 1e-3), -th / (5 * DEG), atol=1e-7)


def test_bad_joint_states_are_rejected_and_the_node_lives(ros):
    proc, msgs, state = start_node(ros, require_joint_states=True, diagnostics_period_s=0.2)
    diags = ros.collect(DiagnosticArray, "/diagnostics")
    bad = iter([])

    def make_bad():
        nonlocal bad
        try:
            return next(bad)
        except StopIteration:
            bad = iter(bad_messages())
            return next(bad)

    def bad_messages():
        m1 = JointState(name=list(JOINT_NAMES), position=[float("nan")] * 4)
        m2 = JointState(name=["a", "b", "c", "d"], position=[0.0] * 4)
        m3 = JointState(name=list(JOINT_NAMES), position=[0.0] * 3)
        m4 = JointState(name=["joint1", "joint1", "joint3", "joint4"], position=[0.0] * 4)
        m5 = JointState(name=list(JOINT_NAMES), position=[0.0] * 4, velocity=[float("inf")] * 4)
        return [m1, m2, m3, m4, m5]

    state["bad"] = make_bad
    r = ros.call(Trigger, f"{NODE}/start", Trigger.Request(), timeout=15.0)
    assert r.success, r.message
    ros.spin_until(lambda: len(msgs) >= 6, 5.0, "trajectory messages while fuzzing")
    assert proc.alive()
    check_content(msgs, A * DEG, B * 1e-3)

    def bad_count():
        kv, level = node_status(diags)
        return int(kv.get("bad_joint_states", 0)), level

    ros.spin_until(lambda: bad_count()[0] > 10, 5.0, "diagnostics counting bad /joint_states")
    assert bad_count()[1] == b"\x01"
    kv = {v.key: v.value for v in diags[-1][1].status[0].values}
    assert float(kv["joint4_velocity_margin"]) > 0 and float(kv["commanded_rate_hz"]) >= 500
    assert proc.alive()


def test_start_refused_without_joint_states(ros):
    proc = ros.launch("trajectory_generator", params={"use_sim_time": False})
    msgs = ros.collect(JointTrajectory, TOPIC)
    r = ros.call(Trigger, f"{NODE}/start", Trigger.Request(), timeout=15.0)
    assert not r.success and "joint_states" in r.message
    ros.spin_for(0.3)
    assert msgs == [] and proc.alive()
