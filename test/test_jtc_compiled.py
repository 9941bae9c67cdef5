"""The follower's compiled hot path gives the numbers of its array form: the quintic segment against
trajectory.hermite5, the safety filter against a NumPy statement of the same law (limits hit on purpose)."""
import numpy as np
import pytest

from peel_ros.core.arm.jtc import JointLimits, SafetyFilter, _hermite5_at
from peel_ros.core.arm.kinematics import load_arm, nominal_q
from peel_ros.core.arm.trajectory import hermite5


def test_compiled_quintic_equals_hermite5():
    rng = np.random.default_rng(3)
    for _ in range(500):
        y0 = [rng.normal(size=4) for _ in range(3)]
        y1 = [rng.normal(size=4) for _ in range(3)]
        t0 = rng.uniform()
        t1 = t0 + rng.uniform(1e-4, 1.0)
        t = rng.uniform(t0 - 0.1, t1 + 0.1)  # outside the segment too: clipped
        for a, b in zip(hermite5(t, t0, t1, y0, y1), _hermite5_at(t, t0, t1, *y0, *y1)):
            np.testing.assert_array_equal(np.asarray(a).reshape(-1), b)


def _numpy_safety(sf, q_des, v_des):
    """The safety law written with arrays (the form the compiled step replaced)."""
    dt = sf.dt
    q_des = np.clip(q_des, sf.lo, sf.hi)
    v_des = np.clip(v_des, -sf.vmax, sf.vmax)
    e = q_des - sf.q
    v_db = e / dt
    ok = (np.abs(v_db - sf.v) <= sf.amax * dt * (1 + 1e-9)) & (np.abs(v_db) <= sf.vmax * (1 + 1e-9))
    a_ff = (v_des - sf.v_des_prev) / dt
    a = np.clip(sf.kp * (e - sf.v * dt) + sf.kd * (v_des - sf.v) + a_ff, -sf.amax, sf.amax)
    v_pd = np.clip(sf.v + a * dt, -sf.vmax, sf.vmax)
    q_pd = np.clip(sf.q + v_pd * dt, sf.lo, sf.hi)
    return np.where(ok, q_des, q_pd), np.where(ok, v_db, v_pd), np.where(ok, v_des, v_pd), v_des, ~ok


def test_compiled_safety_filter_equals_its_array_form_and_refuses_non_finite():
    arm = load_arm()
    lim = JointLimits.from_arm(arm)
    sf = SafetyFilter(lim, 1e-3, nominal_q(arm))
    rng = np.random.default_rng(5)
    limited = 0
    for k in range(3000):
        # mostly small moves, sometimes jumps and references beyond the position/velocity limits
        scale = 0.5 if k % 50 == 0 else 1e-3
        q_des = sf.q + rng.normal(size=4) * scale
        v_des = rng.normal(size=4) * (10.0 if k % 37 == 0 else 0.5)
        exp_q, exp_v, exp_cmd, exp_vdes, exp_lim = _numpy_safety(sf, q_des, v_des)
        q, v_cmd = sf.step(q_des, v_des)
        np.testing.assert_array_equal(q, exp_q)
        np.testing.assert_array_equal(v_cmd, exp_cmd)
        np.testing.assert_array_equal(sf.v, exp_v)
        np.testing.assert_array_equal(sf.v_des_prev, exp_vdes)
        np.testing.assert_array_equal(sf.limited, exp_lim)
        limited += int(exp_lim.any())
    assert limited > 50  # the limited branch was exercised
    state = (sf.q.copy(), sf.v.copy())
    with pytest.raises(FloatingPointError):
        sf.step(np.array([np.nan, 0, 0, 0]), np.zeros(4))
    np.testing.assert_array_equal(sf.q, state[0])  # nothing written
    np.testing.assert_array_equal(sf.v, state[1])
