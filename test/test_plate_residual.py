"""The object stage driven by a measured plate that is not a sinusoid: the kernel's residual mode, the residual
taken from measured joints (its phase put in the simulation's time, its derivatives), and which runs get it."""
import math
from dataclasses import replace

import numpy as np
import pytest

from peel_ros.core.gap import effects as E
from peel_ros.core.gap.bags import RunData, plate_residual
from peel_ros.core.gap.config import GapConfig
from peel_ros.core.gap.fit import SimTask, object_plates, residual_driven
from peel_ros.core.physics import sheet_kernel as K
from peel_ros.core.physics.params import PlateMotion, PlateResidual, SimConfig, load_object
from peel_ros.core.physics.sheet import sinusoid_vector
from peel_ros.core.physics.simulation import simulate

W = 2.2 * 10 * math.pi
A = math.radians(10.0)


def _plate(fn, t, *args):
    out = [np.zeros(3), np.zeros((3, 3)), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3)]
    fn(t, *args, *out)
    return out


def test_the_kernel_adds_a_residual_table_to_the_sinusoid_between_its_rows():
    m = PlateMotion(amplitude_deg=10.0, linear_amplitude_mm=3.0, omega_p_rad_s=W, ramp_s=0.2)
    sp = sinusoid_vector(m, x_phase_deg=4.0)
    dt, w3, a3 = 1e-3, 7 * W, 2e-3
    ts = np.arange(0.0, 0.8, dt)
    rows = np.column_stack([a3 * np.sin(w3 * ts), a3 * w3 * np.cos(w3 * ts), -a3 * w3 ** 2 * np.sin(w3 * ts),
                            1e-5 * ts, 1e-5 + 0 * ts, 0 * ts])
    sp2 = sp.copy()
    sp2[K.S_RES_DT] = dt
    for t in (0.31, 0.4567, 0.7003):
        pp0, R0, v0, w0, ap0, al0 = _plate(K.sinusoid_plate, t, sp)
        pp, R, v, wv, ap, al = _plate(K.residual_plate, t, sp2, rows)
        th0 = math.atan2(R0[2, 1], R0[1, 1])
        th = math.atan2(R[2, 1], R[1, 1])
        k = int(t / dt)
        f = t / dt - k
        lin = lambda c: (1 - f) * rows[k, c] + f * rows[k + 1, c]
        assert th - th0 == pytest.approx(lin(0), abs=1e-12)
        assert wv[0] - w0[0] == pytest.approx(lin(1), abs=1e-9)
        assert al[0] - al0[0] == pytest.approx(lin(2), abs=1e-6)
        assert pp[0] - pp0[0] == pytest.approx(lin(3), abs=1e-15)
        assert v[0] - v0[0] == pytest.approx(1e-5, abs=1e-12)
        assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
        # the interpolated residual is the motion it sampled (a 7th harmonic, 1 kHz rows)
        assert th - th0 == pytest.approx(a3 * math.sin(w3 * t), abs=0.03 * a3)
    # outside the rows the plate is the sinusoid
    assert np.array_equal(_plate(K.residual_plate, 0.9, sp2, rows)[1], _plate(K.sinusoid_plate, 0.9, sp)[1])


def test_a_zero_residual_leaves_the_simulation_as_it_was_and_a_shake_changes_it():
    obj = load_object("cheese")
    sim = SimConfig(duration_s=0.5, settle_s=0.3, seed=2, stop_on_failure=False)
    m = PlateMotion(amplitude_deg=10.0, linear_amplitude_mm=3.0, omega_p_rad_s=W, ramp_s=0.2)
    base = simulate(obj, m, sim, seed=2, record=True)
    ts = np.arange(0.0, 0.6, 2e-3)
    zero = simulate(obj, m, sim, seed=2, record=True, plate_residual=PlateResidual(2e-3, tuple((0.0,) * 6 for _ in ts)))
    assert np.allclose(base.samples["yaw"], zero.samples["yaw"], rtol=0, atol=1e-9)   # rounding of the rotation only
    w = 2 * math.pi * 120.0   # a 120 Hz ringing of 0.5 mrad: 0.3 x the fundamental's angular acceleration
    shake = tuple((5e-4 * math.sin(w * t), 5e-4 * w * math.cos(w * t), -5e-4 * w * w * math.sin(w * t), 0, 0, 0)
                  for t in ts)
    shaken = simulate(obj, m, sim, seed=2, record=True, plate_residual=PlateResidual(2e-3, shake))
    assert not np.allclose(base.samples["yaw"], shaken.samples["yaw"], atol=1e-3)


def test_a_sheet_without_the_residual_mode_is_refused_by_name():
    obj = load_object("cheese")
    sim = SimConfig(duration_s=0.1, settle_s=0.05, stop_on_failure=False)

    class NoResidual:
        _last_pose = None

        def __init__(self, *a, **k):
            pass

    with pytest.raises(ValueError, match="plate_residual"):
        simulate(obj, PlateMotion(), sim, sheet_factory=NoResidual,
                 plate_residual=PlateResidual(1e-3, ((0.0,) * 6, (0.0,) * 6)))


def test_the_measured_residual_is_put_in_the_simulations_time_with_its_derivatives():
    """A measured Theta whose fundamental lags the simulated one by phi, with a 9th harmonic on top: the residual
    in the simulation's time is that harmonic shifted by phi / w, and its 2nd derivative -(9 w)^2 times it."""
    t_ref, phi = 10.0, 0.7
    t = t_ref + np.arange(-0.05, 1.7, 2e-3)
    tau = t - t_ref
    h, wh = 3e-4, 9 * W
    theta = -A * np.sin(W * tau - phi) + h * np.sin(wh * tau + 0.3) + np.random.default_rng(0).normal(0, 1e-5, len(t))
    x = 3e-3 * np.sin(W * tau - phi)
    c_th = -A * np.exp(-1j * phi)       # a + Im(c e^{i w tau}) = -A sin(w tau - phi)
    c_x = 3e-3 * np.exp(-1j * phi)
    res = plate_residual(t, theta, x, W, t_ref, (0.0, c_th), (0.0, c_x), 0.2, 0.5, 1.4, 150.0)
    rows = np.array(res.rows)
    ts = np.arange(len(rows)) * res.dt_s
    late = (ts > 0.55) & (ts < 1.35)
    # simulated Theta = -A sin(w t) = measured at tau = t + phi / w  (mod one period)
    shift = (phi / W)
    T = 2 * math.pi / W
    shift = (-(shift) + T / 2) % T - T / 2     # the delay the function puts in: t_sim = tau + delay
    want = h * np.sin(wh * (ts - shift) + 0.3)
    rms = lambda a: float(np.sqrt(np.mean(a ** 2)))
    # the 99 Hz harmonic passes the 150 Hz low-pass at 0.98; 1e-5 rad of noise stays below it
    assert rms(rows[late, 0] - want[late]) < 0.06 * rms(want[late])
    assert rms(rows[late, 2] + wh ** 2 * want[late]) < 0.1 * wh ** 2 * rms(want[late])
    # one sample of phase error would be 2 pi 99 Hz 2 ms = 1.2 rad: the shift is right, not merely near
    assert rms(rows[late, 0] - h * np.sin(wh * (ts[late] - shift - 2e-3) + 0.3)) > 0.5 * rms(want[late])
    assert np.all(rows[:, 3:] == 0.0)                      # X's residual is not used (encoder noise)
    assert np.all(rows[ts < 0.2, 0] == 0.0)                # nothing before the ramp's end
    # the fundamental itself is not in the residual
    assert np.sqrt(np.mean(rows[late, 0] ** 2)) < 1.1 * h / math.sqrt(2)


def _run(harm, resid):
    return RunData("b", 0, 0.0, 0.2, W, 10.0, 3.0, 1.0, np.ones(4, complex), np.ones(4, complex), np.zeros(4), 500,
                   (9.9, 3.0, 0.0), (10.0, 3.0, 0.0), 0.0, np.zeros((1, 4)), np.zeros((0, 2)), None, harm, resid)


def test_only_a_run_whose_plate_is_shaken_beyond_the_encoders_noise_is_driven_by_its_residual():
    cfg = GapConfig()
    res = PlateResidual(2e-3, ((0.0,) * 6, (1e-4, 0, 0, 0, 0, 0)))
    quiet, shaken = _run(0.15, res), _run(0.6, res)
    assert not residual_driven(quiet, cfg) and residual_driven(shaken, cfg)
    assert not residual_driven(_run(float("nan"), res), cfg) and not residual_driven(_run(0.6, None), cfg)
    assert not residual_driven(shaken, replace(cfg, drive_plate_residual_above=0.0))
    pq, ps = object_plates([quiet, shaken], cfg)
    assert pq.residual is None and ps.residual == res
    # the same run without it (the plate floor's other simulation): the measured sinusoid, as before
    assert object_plates([quiet, shaken], cfg, residual=False)[1] == replace(ps, residual=None)
    # the residual enters the simulation's key; a plate effect keeps it
    mk = lambda p: SimTask(0, None, W, 0.2, p, E.SheetEffects(), 0, (), cfg).key
    assert mk(ps) != mk(replace(ps, residual=None))
    assert E.apply_plate_effect("compliance", 0.1, ps, W, cfg).residual == res
    assert not ps.close_to(replace(ps, residual=None), 0.01, 1.0)


def test_the_plate_off_the_bar_axes_is_measured_from_the_joints():
    """The bar's yaw and the plate's motion across the bar, which eqs. (10)-(11) do not have: zero for joints that
    follow the inverse kinematics, the yaw a joint's own wobble puts in, the lateral motion the forward kinematics
    (kinematics.fk, the plate frame's position) gives."""
    from peel_ros.core.arm.kinematics import fk, ik, load_arm
    from peel_ros.core.gap.bags import fit_sinusoid, plate_off_axes

    arm = load_arm(None)
    t = np.arange(0.0, 2.0, 1e-3)
    q = ik(arm, 3e-3 * np.sin(W * t), -math.radians(10.0) * np.sin(W * t))
    yaw, lateral = plate_off_axes(arm, t, q, W, 0.0)
    assert yaw < 1e-9 and lateral < 1e-9
    dq = 0.004 * np.sin(W * t + 0.7)                        # joint 1 wobbles; joints 2-3 do not follow
    q1 = q.copy()
    q1[:, 0] += dq
    yaw, lateral = plate_off_axes(arm, t, q1, W, 0.0)
    assert yaw == pytest.approx(math.degrees(0.004), rel=1e-3)
    want = abs(fit_sinusoid(t, fk(arm, q1)[0][:, 1], W, 0.0)[2]) * 1e3
    assert lateral == pytest.approx(want, rel=1e-6) and lateral > 1.0
