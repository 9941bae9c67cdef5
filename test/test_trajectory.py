"""Trajectory maths (core.arm.trajectory): plate path through FK, ramps, limits, stop, JTC chunk semantics."""
import copy
import math

import numpy as np
import pytest

from peel_ros.core.arm.jtc import InvalidTrajectory, JointLimits, JointTrajectoryFollower, check_trajectory
from peel_ros.core.arm.kinematics import JOINT_NAMES, fk, load_arm, nominal_q, plate_xtheta
from peel_ros.core.arm.trajectory import (LimitError, MotionPlan, Oscillation, check_oscillation, hold_chunk,
                                      make_chunk)

ARM = load_arm()
DEG = math.pi / 180
RATE = 1000.0


def jtc(**kw):
    """The JTC core of sim_robot (peel_ros.core.arm.jtc) at the nominal pose."""
    return JointTrajectoryFollower(JointLimits.from_arm(ARM), nominal_q(ARM), 1.0 / RATE, **kw)


def send(f, ch, now):
    """Hand a Chunk to the follower as the message arrives at ``now`` (stamp = ch.start_s); must be accepted."""
    reason = f.submit(ch.joint_names, list(zip(ch.time_from_start, ch.positions, ch.velocities, ch.accelerations)),
                      ch.start_s, now)
    assert reason is None, reason


def follow(f, t):
    """The follower's (unfiltered) JTC reference q, qd, qdd at the times t."""
    return tuple(np.array(x) for x in zip(*(f.reference_at(float(ti)) for ti in t)))


def osc(A=12.0, B=3.0, f=12.0, ramp=0.3, dur=0.0):
    return Oscillation.from_params(A, B, f, ramp, dur)


def steps(a):
    return np.abs(np.diff(a, axis=0)).max(axis=0)


def test_commanded_trajectory_reproduces_eqs_10_11_through_fk():
    o = osc(dur=2.0)
    plan = MotionPlan(ARM, rate_hz=RATE)
    t0 = plan.start(0.0, o)
    t = plan.grid(0.0, 2.0)
    q, qd, qdd = plan.sample(t)
    X, th = plate_xtheta(ARM, q)
    pos, R = fk(ARM, q)
    np.testing.assert_allclose(pos[:, 0] - 0.95, X, atol=1e-12)
    full = (t > t0 + o.ramp_s) & (t < t0 + o.duration_s - o.ramp_s)
    w = o.omega_rad_s
    np.testing.assert_allclose(th[full], -o.amplitude_rad * np.sin(w * (t[full] - t0)), atol=1e-9)
    np.testing.assert_allclose(X[full], o.linear_amplitude_m * np.sin(w * (t[full] - t0)), atol=1e-9)
    # during the ramps the shape is the same sinusoid scaled by an envelope in [0, 1]
    env = -th / o.amplitude_rad
    np.testing.assert_allclose(X / o.linear_amplitude_m, env, atol=1e-9)
    assert np.max(np.abs(th)) <= o.amplitude_rad + 1e-12
    # the plate turns about world x only: its normal is (0, -sin Theta, cos Theta)
    np.testing.assert_allclose(R[:, 1, 2], -np.sin(th), atol=1e-12)


def test_velocities_and_accelerations_are_consistent_with_positions():
    plan = MotionPlan(ARM, rate_hz=RATE)
    plan.start(0.0, osc(dur=1.0))
    dt = 1e-5
    t = np.arange(0.0, 1.0, dt)
    q, qd, qdd = plan.sample(t)
    s = slice(3, -3)
    np.testing.assert_allclose(qd[s], np.gradient(q, dt, axis=0)[s], atol=1e-4 * np.abs(qd).max())
    np.testing.assert_allclose(qdd[s], np.gradient(qd, dt, axis=0)[s], atol=1e-3 * np.abs(qdd).max())


def test_ramps_are_continuous_and_motion_starts_and_ends_at_rest():
    o = osc(A=20, f=10, ramp=0.25, dur=1.0)
    plan = MotionPlan(ARM, rate_hz=RATE)
    plan.start(0.0, o)
    dt = 1e-4
    t = np.arange(-0.1, 1.2, dt)
    q, qd, qdd = plan.sample(t)
    # bounded differences at a fine step = no jumps in q, qd (and qdd) anywhere, ramps included
    assert np.all(steps(q) <= ARM.velocity_limits * dt * 1.01)
    assert np.all(steps(qd) <= ARM.acceleration_limits * dt * 1.01)
    assert np.all(steps(qdd) < 0.05 * np.abs(qdd).max(axis=0) + 1e-9)
    for k in (0, -1):
        np.testing.assert_allclose(q[k], nominal_q(ARM), atol=1e-12)
        np.testing.assert_allclose(qd[k], 0.0, atol=1e-12)
    # and the ramp really ramps: the first quarter period is small, the middle is full
    th = q[:, 3]
    assert np.abs(th[t < 0.05]).max() < 0.05 * o.amplitude_rad
    assert np.abs(th[(t > 0.4) & (t < 0.6)]).max() > 0.99 * o.amplitude_rad


@pytest.mark.parametrize("t_stop", [0.05, 0.17, 0.5, 1.23456])
def test_stop_ramps_down_smoothly_to_rest_at_nominal(t_stop):
    o = osc(ramp=0.3)
    plan = MotionPlan(ARM, rate_hz=RATE)
    plan.start(0.0, o)
    before = copy.deepcopy(plan)
    t_rest = plan.stop(t_stop)
    assert t_stop < t_rest <= t_stop + 8 * o.ramp_s
    dt = 1e-4
    t = np.arange(0.0, t_rest + 0.2, dt)
    q, qd, qdd = plan.sample(t)
    # unchanged before the stop
    tb = t[t < t_stop]
    np.testing.assert_allclose(plan.sample(tb)[0], before.sample(tb)[0], atol=1e-12)
    assert np.all(steps(q) <= ARM.velocity_limits * dt * 1.01)
    assert np.all(steps(qd) <= ARM.acceleration_limits * dt * 1.01)
    after = t >= t_rest
    np.testing.assert_allclose(q[after], np.tile(nominal_q(ARM), (after.sum(), 1)), atol=1e-12)
    np.testing.assert_allclose(qd[after], 0.0, atol=1e-12)
    assert plan.state(t_rest + 0.01) == "idle"
    assert plan.state((t_stop + t_rest) / 2) == "ramp_out"
    # the amplitude only decreases to zero after the stop (up to the Hermite's small continuation)
    th = np.abs(q[(t > t_stop + 0.5 * o.ramp_s) & (t < t_rest), 3])
    assert th.max() <= o.amplitude_rad


def test_limits_refused_with_joint_quantity_value_and_limit():
    with pytest.raises(LimitError, match=r"joint4 velocity .* exceeds the limit 35 rad/s"):
        check_oscillation(ARM, osc(A=24, B=0, f=25))
    with pytest.raises(LimitError, match=r"joint[12] velocity"):
        check_oscillation(ARM, osc(A=1, B=10, f=25))
    with pytest.raises(LimitError, match=r"joint4 acceleration .* 6000"):
        check_oscillation(ARM, osc(A=6, B=0, f=40))
    with pytest.raises(LimitError, match=r"joint4 position"):
        check_oscillation(ARM, osc(A=88, B=0, f=0.2, ramp=1.0))
    # a fast ramp is what breaks the limit: the envelope's derivatives are in the check
    check_oscillation(ARM, osc(A=10, B=0, f=20, ramp=0.5))
    with pytest.raises(LimitError, match="joint4 (velocity|acceleration)"):
        check_oscillation(ARM, osc(A=10, B=0, f=20, ramp=0.01))
    plan = MotionPlan(ARM, rate_hz=RATE)
    with pytest.raises(LimitError):
        plan.start(0.0, osc(A=24, f=25))
    assert plan.segments == []          # a refused start changes nothing


def test_paper_motions_fit_the_limits():
    check_oscillation(ARM, Oscillation(12 * DEG, 3e-3, 24 * math.pi, 0.5))      # Fig. 9-10
    check_oscillation(ARM, Oscillation(24 * DEG, 2e-3, 14 * math.pi, 0.5))      # Fig. 4
    check_oscillation(ARM, Oscillation(24 * DEG, 3e-3, 24 * math.pi, 0.5))
    check_oscillation(ARM, Oscillation(12 * DEG, 3e-3, 50 * math.pi, 0.5))      # w_p/w_n = 5, small A_p


def test_start_away_from_nominal_moves_there_first():
    q_off = nominal_q(ARM) + np.array([0.2, -0.1, -0.1, 0.3])
    plan = MotionPlan(ARM, q_rest=q_off, rate_hz=RATE)
    t0 = plan.start(0.0, osc(dur=1.0), q_current=q_off)
    assert t0 >= 0.5
    assert plan.state(0.1) == "moving"
    t = np.arange(0.0, t0 + 1.0, 1e-4)
    q, qd, _ = plan.sample(t)
    np.testing.assert_allclose(q[0], q_off)
    assert np.all(steps(q) <= ARM.velocity_limits * 1e-4 * 1.01)
    np.testing.assert_allclose(plan.sample([t0])[0][0], nominal_q(ARM), atol=1e-12)


def check_jtc_chunk(ch, final_expected=None):
    """The JTC rules every message must satisfy."""
    assert tuple(ch.joint_names) == JOINT_NAMES
    assert len(ch) >= 1
    tfs = ch.time_from_start
    assert tfs[0] >= 0 and np.all(np.diff(tfs) > 0)
    for a in (ch.positions, ch.velocities, ch.accelerations):
        assert a.shape == (len(ch), 4) and np.all(np.isfinite(a))
    np.testing.assert_allclose(ch.velocities[-1], 0.0, atol=1e-12)   # every chunk ends at rest
    if final_expected is not None:
        assert ch.final == final_expected
    check_trajectory(ch.joint_names, tfs, ch.positions, ch.velocities, ch.accelerations)


def test_chunks_follow_jtc_semantics_and_cover_the_plan():
    o = osc(dur=1.0)
    plan = MotionPlan(ARM, rate_hz=RATE)
    plan.start(0.0, o)
    chunks = []
    t = 0.0
    while True:
        ch = make_chunk(plan, t, 0.3)
        if ch is None:
            break
        chunks.append((t, ch))
        t += 0.1
    assert 9 <= len(chunks) <= 11 and chunks[-1][1].final and not chunks[0][1].final
    for t, ch in chunks:
        check_jtc_chunk(ch)
        assert abs(ch.start_s - t) < 1.0 / RATE + 1e-12
        dt = np.diff(ch.time_from_start[ch.time_from_start <= 0.3])
        assert np.all(dt <= 1.0 / 500 + 1e-12)            # >= 500 Hz over the lookahead
        main = ch.time_from_start <= 0.3
        qp, _, _ = plan.sample(ch.start_s + ch.time_from_start[main])
        np.testing.assert_allclose(ch.positions[main], qp, atol=1e-12)
    last = chunks[-1][1]
    assert abs(last.start_s + last.time_from_start[-1] - plan.t_end) < 1e-9
    np.testing.assert_allclose(last.positions[-1], nominal_q(ARM), atol=1e-12)
    # at rest: no message at all (a JTC discards an empty one)
    assert make_chunk(plan, plan.t_end + 0.05, 0.3) is None
    check_jtc_chunk(hold_chunk(nominal_q(ARM)), True)


def test_safety_tail_brings_the_arm_to_rest_if_the_sender_dies():
    plan = MotionPlan(ARM, rate_hz=RATE)
    plan.start(0.0, osc())
    f = jtc()
    first = make_chunk(plan, 0.0, 0.7, stop_tail=False)
    send(f, first, 0.0)
    ch = make_chunk(plan, 0.6, 0.3)
    assert ch.time_from_start[-1] > 0.3 + 0.25
    send(f, ch, 0.6)
    t = np.arange(0.6, 0.6 + ch.time_from_start[-1] + 0.1, 1e-4)
    q, qd, _ = follow(f, t)
    assert np.all(steps(q) <= ARM.velocity_limits * 1e-4 * 1.05)
    np.testing.assert_allclose(q[-1], nominal_q(ARM), atol=1e-9)
    np.testing.assert_allclose(qd[-1], 0.0, atol=1e-9)


def test_streamed_chunks_through_a_jtc_reproduce_the_plan_and_a_change_is_smooth():
    plan = MotionPlan(ARM, rate_hz=RATE)
    plan.start(0.0, osc(A=12, f=12))
    f = jtc()
    lead, T = 0.002, 0.1
    ts, qs, qds = [], [], []
    t = 0.0
    while t < 2.0:
        if abs(t - 0.8) < 1e-9:
            plan.change(t + lead, osc(A=6, B=1, f=20))
        ch = make_chunk(plan, t + lead, 0.3)
        if ch is not None:
            send(f, ch, t)
        tt = np.arange(t, t + T, 2e-4)
        a, b, _ = follow(f, tt)
        ts.append(tt), qs.append(a), qds.append(b)
        t = round(t + T, 9)
    t, q, qd = np.concatenate(ts), np.concatenate(qs), np.concatenate(qds)
    qp, qdp, _ = plan.sample(t)
    np.testing.assert_allclose(q, qp, atol=1e-6)
    np.testing.assert_allclose(qd, qdp, atol=1e-3)
    assert np.all(steps(q) <= ARM.velocity_limits * 2e-4 * 1.05)
    assert np.all(steps(qd) <= ARM.acceleration_limits * 2e-4 * 1.05)
    X, th = plate_xtheta(ARM, q)
    late = t > 1.9
    assert 0.9 * 6 * DEG < np.abs(th[late]).max() <= 6 * DEG + 1e-6     # the new motion is running


def test_check_trajectory_rejects_what_a_jtc_rejects():
    z = np.zeros((2, 4))
    with pytest.raises(InvalidTrajectory, match="empty"):
        check_trajectory(JOINT_NAMES, [], [])
    with pytest.raises(InvalidTrajectory, match="strictly increasing"):
        check_trajectory(JOINT_NAMES, [0.1, 0.1], z)
    with pytest.raises(InvalidTrajectory, match="exactly"):
        check_trajectory(("joint1", "joint2", "joint3"), [0.1, 0.2], z[:, :3])
    with pytest.raises(InvalidTrajectory, match="NaN"):
        check_trajectory(JOINT_NAMES, [0.1, 0.2], np.full((2, 4), np.nan))
    with pytest.raises(InvalidTrajectory, match="4 values"):
        check_trajectory(JOINT_NAMES, [0.1, 0.2], z, velocities=[[0.0], [0.0]])
    tfs, pos, vel, acc = check_trajectory(("joint4", "joint3", "joint2", "joint1"), [0.0, 0.5],
                                          [[4, 3, 2, 1], [4, 3, 2, 1]])
    np.testing.assert_array_equal(pos[0], [1, 2, 3, 4])
    assert vel is None and acc is None
    f = jtc(max_stamp_offset_s=math.inf)   # a JTC has no bound on the stamp: only the end in the past counts
    reason = f.submit(JOINT_NAMES, [(0.0, np.zeros(4), []), (1.0, np.zeros(4), [])], 5.0, 10.0)
    assert reason is not None and "past" in reason, reason
