"""Gap diagnosis effect families: the servo family's fit and identifiability, the discrete-time ActuationFilter
against its frequency response, effects.yaml checks, ``peel simulate --effects``, and one small blind case (a
second-order servo with a delay applied in the time domain, plus a camera latency) whose effects.yaml reproduces
the report's held-out end-to-end gap."""
from __future__ import annotations

import json
import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from peel_ros.config import ConfigError
from peel_ros.core.gap import bags as B
from peel_ros.core.gap import servo as SV
from peel_ros.core.gap.config import load_gap_config
from peel_ros.core.gap.effects_file import effects_to_dict, load_effects, parse_effects
from peel_ros.core.arm.kinematics import ik, load_arm, nominal_q, plate_xtheta

ARM = load_arm()
CFG = replace(load_gap_config(), sim_duration_s=1.0, settle_s=0.4, seeds=2, bootstrap=60)
WN = CFG.omega_n_rad_s
TRUE = SV.ServoModel("second_order+delay", 0.012, ((14.0, 0.5), (14.0, 0.5), (14.0, 0.5), (11.0, 0.45)))


def _noisy_H(model, omegas, sig=0.004, seed=0):
    rng = np.random.default_rng(seed)
    H = np.array([model.H(w) for w in omegas])
    return H + sig * (rng.normal(size=H.shape) + 1j * rng.normal(size=H.shape)), np.full(H.shape, sig)


def test_servo_fit_recovers_second_order_and_delay():
    om = np.array([1.5, 1.8, 2.1, 2.4, 2.7]) * WN
    H, sig = _noisy_H(TRUE, om)
    r = SV.fit_servo("second_order+delay", om, H, sig, np.ones(4, bool))
    m = r["model"]
    assert m.delay_s == pytest.approx(0.012, abs=0.002)
    for j, (f, z) in enumerate(TRUE.joints):
        assert m.joints[j][0] == pytest.approx(f, rel=0.05) and m.joints[j][1] == pytest.approx(z, rel=0.1)
        ok, _ = SV.identifiable("f_n_hz", m.joints[j][0], r["se"][("f_n_hz", j)])
        assert ok
    # the delay-only and first-order ends cannot reach the scatter (chi2 per residual >> 1)
    for form in ("delay", "first_order"):
        f = SV.fit_servo(form, om, H, sig, np.ones(4, bool))
        assert f["chi2"] / f["n_res"] > 20 * r["chi2"] / r["n_res"]


@pytest.mark.parametrize("form", SV.FORMS)
def test_servo_fit_residual_is_the_models_transfer_function(form):
    """Started at the parameters that wrote the data (ServoModel.H itself, one joint at rest), every form's fit
    stays there with chi2 ~ 0: the fit's residual (all runs at once) is the model's H, joint by joint."""
    om = np.array([1.5, 1.9, 2.3, 2.7]) * WN
    moving = np.array([False, True, True, True])
    # the rate limit below the joints' commanded peak speeds (amps x omega: 1.4-3.3 and 7-16 rad/s)
    per = {"delay": (), "first_order": (0.011,), "lead_lag": (0.012, 0.02), "second_order": (14.0, 0.5),
           "rate_limit": (0.004, 1.5), "feedforward": (14.0, 0.9, -0.6)}
    amps = np.array([[0.0, 0.02, 0.01, 0.17 - 0.01 * i] for i in range(len(om))])
    kind = SV.servo_kind(form)
    joints = tuple(None if not mv else tuple(v * (1 + 0.1 * j) * (5 if j == 3 and k == 1 and kind == "rate_limit"
                                                                   else 1) for k, v in enumerate(per[kind])) or None
                   for j, mv in enumerate(moving))
    true = SV.ServoModel(form, 0.012 if SV.has_delay(form) else 0.0, joints)
    H = np.array([true.H(w, a) for w, a in zip(om, amps)])
    H[:, 0] = 0.3 + 0.1j   # a joint at rest is not fitted: its ratio must not enter
    r = SV.fit_servo(form, om, H, np.full(H.shape, 0.004), moving, start=true.vector(moving), amps=amps)
    assert r["chi2"] < 1e-12
    assert np.allclose(r["model"].vector(moving), true.vector(moving), rtol=1e-6, atol=1e-9)


def test_camera_grid_fit_is_the_grids_least_cost_point():
    """The camera delay's grid fit (evaluated in blocks) returns the point a plain loop over the same grid finds."""
    from peel_ros.core.gap import effects as E

    rng = np.random.default_rng(11)
    om = np.array([1.6, 2.0, 2.4, 2.8]) * WN
    C_ref = np.exp(1j * rng.uniform(0, 2 * np.pi, (4, 2))) * 0.8
    C_obs = C_ref * np.exp(-1j * om[:, None] * 0.0371) * 0.93 + 0.05 * rng.normal(size=(4, 2))
    w = rng.uniform(0.5, 2.0, (4, 2))
    f = E.fit_camera(om, C_obs, C_ref, w, jitter=True)

    def cost(d, s):
        return float(np.sum(w * np.abs(C_obs - C_ref * np.exp(-1j * om[:, None] * d)
                                       * np.exp(-0.5 * (om[:, None] * s) ** 2)) ** 2))

    d0, s0 = float(f), f.sigma
    fine_d = np.linspace(d0 - 2.5e-4, d0 + 2.5e-4, 21)
    fine_s = np.linspace(max(0.0, s0 - E.JITTER_MAX_S / 40), s0 + E.JITTER_MAX_S / 40, 9)
    assert cost(d0, s0) <= min(cost(d, s) for d in fine_d for s in fine_s) + 1e-15
    ds = np.linspace(E.CAMERA_OFFSET_MIN_S, 0.15, int(round((0.15 - E.CAMERA_OFFSET_MIN_S) / 2.5e-4)) + 1)
    coarse = min((cost(d, s), d, s) for d in ds for s in np.linspace(0.0, E.JITTER_MAX_S, 41))
    assert abs(coarse[1] - d0) <= 2.5e-4 + 1e-12 and cost(d0, s0) <= coarse[0]


def _family(H, sig, om, c_cmd=None):
    """The actuation family fitted to joint ratios H (runs, 4) with their SE (the runs' commanded joint amplitudes
    c_cmd (runs, 4), the same in every run if not given): (family, runs, act_z)."""
    from peel_ros.core.gap.fit import _actuation_family
    R = len(om)
    c_cmd = np.tile([0.0076, 0.015, 0.0076, 0.17], (R, 1)) if c_cmd is None else c_cmd
    nan = float("nan")
    runs = [SimpleNamespace(c_cmd=np.asarray(c), plate_harmonic_accel=nan, amplitude_deg=10.0, linear_amplitude_mm=3.0,
                            plate_theta_offset_deg=nan, plate_yaw_deg=nan, plate_lateral_mm=nan, label=f"b#{k}")
            for k, c in enumerate(c_cmd)]
    boots = [np.random.default_rng(k).integers(0, R, R) for k in range(20)]
    act_z = lambda i, Hp: np.concatenate([((H[i] - Hp) / sig[i]).real, ((H[i] - Hp) / sig[i]).imag])
    return _actuation_family(runs, om, H, sig, boots, CFG, act_z), runs, act_z


def _off(runs, cfg):
    """Each run's plate_off_model, as the diagnosis passes it to the stage verdicts."""
    from peel_ros.core.gap.fit import plate_off_model
    return [plate_off_model(r, cfg) for r in runs]


def test_family_choice_and_unidentifiable_at_one_frequency():
    from peel_ros.core.gap.fit import _servo_parameters

    def fam(om, model, seed):
        return _family(*_noisy_H(model, om, seed=seed), om)[0]

    om = np.array([1.5, 1.8, 2.1, 2.4, 2.7]) * WN
    f = fam(om, TRUE, 1)
    assert f["chosen"] == "second_order+delay"
    f = fam(om, SV.ServoModel("delay", 0.02, (None,) * 4), 2)
    assert f["chosen"] == "delay"   # the richer forms fit as well but do not beat it held out
    # five runs at one frequency: the damping ratio cannot be told from the natural frequency
    f = fam(np.full(5, 2.0 * WN), TRUE, 3)
    p = _servo_parameters(f, "second_order+delay")
    assert not p["f_n_joint4"]["identifiable"] and p["f_n_joint4"]["value"] is None
    assert "one frequency" in p["damping_ratio_joint4"]["note"]
    assert not f["forms"]["second_order"]["fitted"]


def test_actuation_filter_matches_its_frequency_response():
    """The discrete-time filter (time domain, 1 kHz) against the analytic H of the same model."""
    dt = 1e-3
    for model in (TRUE, SV.ServoModel("first_order", 0.0, ((0.01,), (0.02,), (0.0,), (0.03,))),
                  SV.ServoModel("delay", 0.0237, (None,) * 4),
                  SV.ServoModel("lead_lag+delay", 0.004, ((0.004, 0.006), (0.02, 0.01), (0.01, 0.01), (0.003, 0.0))),
                  # the limits bite at 2 omega_n (amplitude 1 rad): the describing function, not a linear H
                  SV.ServoModel("rate_limit+delay", 0.003, ((0.004, 0.5 * WN), (0.01, 5 * WN), None, (0.002, WN))),
                  # a feed-forward short of the load (gain down, phase ahead) and one past it (kappa > 1: a zero in
                  # the right half-plane)
                  SV.ServoModel("feedforward+delay", 0.002, ((9.0, 1.0, -0.8), (20.0, 0.6, 1.6), None, (6.0, 0.3, 0.4)))):
        for w in (0.5 * WN, 2.0 * WN):
            f = SV.ActuationFilter(model, dt, np.full(4, 0.3))
            t = np.arange(0, 3.0, dt)
            u = 0.3 + np.sin(w * t)[:, None] * np.ones(4)
            y = np.array([f.step(ui) for ui in u])
            T = 2 * math.pi / w
            m = t >= t[-1] - 4 * T   # a whole number of periods after the transient
            e = np.exp(-1j * w * t[m])
            for j in range(4):
                h = np.mean((y[m, j] - 0.3) * e) / np.mean((u[m, j] - 0.3) * e)
                Hw = model.H(w, np.ones(4))
                assert abs(h - Hw[j]) < 0.01 + 0.02 * abs(Hw[j]), (model.form, w, j)


def _rate_limited_ratio(w, A, tau, vmax, delay=0.0):
    """The ratio of a rate-limited first-order loop, q' = clip((A sin(w (t - delay)) - q) / tau, -vmax, vmax),
    integrated by scipy (not the family's table): its fundamental over 4 periods after 12."""
    from scipy.integrate import solve_ivp

    T = 2 * math.pi / w
    f = lambda t, q: [min(max((A * math.sin(w * (t - delay)) - q[0]) / tau, -vmax), vmax)]
    t = np.linspace(12 * T, 16 * T, 801)[:-1]
    q = solve_ivp(f, (0.0, 16 * T), [0.0], t_eval=t, rtol=1e-9, atol=1e-12, max_step=T / 200).y[0]
    return 2j * np.mean(q * np.exp(-1j * w * t)) / A


def test_rate_limit_describing_function_against_an_integration_and_the_ideal_limiter():
    # an independent integration at speeds below, at and far beyond the limit (joint 4's scale: A 0.14-0.2 rad)
    for w, A, tau, vmax in ((60.0, 0.17, 0.004, 12.0), (80.0, 0.17, 0.004, 8.0), (80.0, 0.2, 0.015, 4.0),
                            (50.0, 0.14, 0.002, 2.0), (70.0, 0.05, 0.003, 6.0)):
        assert abs(SV.rate_limit_H(w, A, tau, vmax) - _rate_limited_ratio(w, A, tau, vmax)) < 0.01, (w, A, tau, vmax)
    # the ideal rate limiter (tau -> 0) saturated throughout: a triangle wave, N = 4 rho / pi at -acos(pi rho / 2)
    for rho in (0.08, 0.2, 0.35):
        n = SV.rate_limit_H(1.0, 1.0, 1e-3, rho)
        assert abs(n) == pytest.approx(4 * rho / math.pi, rel=0.02)
        assert np.angle(n) == pytest.approx(-math.acos(math.pi * rho / 2), abs=0.02)
    # below the limit it is the first-order loop; the table's step halved moves it by < 1e-3
    assert SV.rate_limit_H(60.0, 0.1, 0.01, 20.0) == pytest.approx(1 / (1 + 0.6j))
    rho, th = np.array([0.1, 0.4, 0.7, 0.95]), np.array([0.05, 0.3, 1.0, 4.0])
    assert np.max(np.abs(SV.rate_limit_orbit(rho, th, steps=768) - SV.rate_limit_orbit(rho, th))) < 1e-3


def test_family_names_a_rate_limit_from_runs_at_different_speeds():
    """Ratios of a rate-limited servo with a delay integrated elsewhere, at five runs of different omega_p and A_p:
    the family picks the rate-limited form and its limit, which no linear form reaches; a limit no run reaches is
    a lower bound only."""
    from peel_ros.core.gap.fit import _servo_parameters

    om = np.array([1.6, 1.9, 2.2, 2.5, 2.8]) * WN
    a4 = np.radians([12.0, 8.0, 11.0, 9.0, 10.0])
    c_cmd = np.array([[0.0076, 0.015, 0.0076, 0.17]]) * (a4 / 0.17)[:, None]
    peak = np.median(c_cmd * om[:, None], axis=0)
    # joints 2 and 4 limited below their median peak speed (both bite in most runs), joints 1 and 3 never
    vmax, tau = np.array([10.0, 0.7, 10.0, 0.7]) * peak, (0.004, 0.006, 0.004, 0.003)
    H = np.array([[_rate_limited_ratio(om[i], c_cmd[i, j], tau[j], vmax[j], delay=0.01) for j in range(4)]
                  for i in range(5)])
    rng = np.random.default_rng(5)
    sig = np.full(H.shape, 0.004)
    H = H + 0.004 * (rng.normal(size=H.shape) + 1j * rng.normal(size=H.shape))
    fam, _, _ = _family(H, sig, om, c_cmd)
    assert fam["chosen"] == "rate_limit+delay"
    m = fam["forms"]["rate_limit+delay"]
    assert m["ms"] < 3.0   # held out, to the scatter
    assert all(fam["forms"][f]["ms"] > 10 * m["ms"] for f in SV.FORMS if not f.startswith("rate_limit"))
    p = _servo_parameters(fam, "rate_limit+delay")
    assert p["delay"]["value"] == pytest.approx(10.0, abs=1.0)
    assert p["v_max_joint4"]["value"] == pytest.approx(vmax[3], rel=0.05) and p["v_max_joint4"]["unit"] == "rad/s"
    assert p["v_max_joint2"]["value"] == pytest.approx(vmax[1], rel=0.05)
    assert p["v_max_joint1"]["value"] is None and "lower bound" in p["v_max_joint1"]["note"]
    # resampled fits that spread a limit past the demand (a gradual saturation fitted by a hard one): a lower bound,
    # not a value with an uncertainty wider than itself
    full = m["full"]["model"]
    spread = [SV.ServoModel(full.form, full.delay_s,
                            tuple((jp[0], jp[1] * k) if j == 1 else jp for j, jp in enumerate(full.joints)))
              for k in (0.9, 1.0, 3.0, 10.0)]
    p3 = _servo_parameters(dict(fam, bootstrap=lambda form: spread), "rate_limit+delay")
    assert p3["v_max_joint2"]["value"] is None and not p3["v_max_joint2"]["identifiable"]
    assert "resampled fits spread" in p3["v_max_joint2"]["note"]
    assert p3["v_max_joint4"]["value"] == pytest.approx(vmax[3], rel=0.05)
    # the same family on a plain lag: the limit lies above every run's peak speed, reported as a lower bound
    H2 = np.array([SV.ServoModel("first_order", 0.0, ((0.004,),) * 4).H(w) for w in om])
    fam2, _, _ = _family(H2 + 0.004 * (rng.normal(size=H.shape) + 1j * rng.normal(size=H.shape)), sig, om, c_cmd)
    assert fam2["chosen"] == "first_order"
    p2 = _servo_parameters(fam2, "rate_limit")
    assert p2["v_max_joint4"]["value"] is None and "lower bound" in p2["v_max_joint4"]["note"]


def test_lead_lag_fits_a_feed_forward_servo_written_elsewhere():
    """A position loop with velocity feed-forward (the reality's own transfer function, not the library's) leads
    the command when its gain is set above 100 %: only the lead-lag forms reach the scatter, and the fit says so
    (T_z > tau on every joint, the servo dominant, not the delay)."""
    from peel_ros.core.gap.fit import _servo_parameters
    from peel_ros.core.reality.effects import feedforward_H

    om = np.array([1.6, 1.9, 2.2, 2.5, 2.8]) * WN
    rng = np.random.default_rng(7)
    sd = 0.001
    tau, k_ff = np.array([0.003, 0.005, 0.004, 0.004]), np.array([1.2, 1.15, 1.2, 1.15])
    H = np.array([[feedforward_H(w, tau[j], k_ff[j], 300.0) for j in range(4)] for w in om])
    assert np.all(np.angle(H) > 0)   # it leads: no lag-only form can have this phase
    H = H + sd * (rng.normal(size=H.shape) + 1j * rng.normal(size=H.shape))
    sig = np.full(H.shape, sd)
    fam, runs, _ = _family(H, sig, om)
    assert fam["servo_form"].startswith("lead_lag") and fam["chosen"] == fam["servo_form"]
    best = fam["forms"][fam["chosen"]]["full"]
    assert best["chi2"] / best["n_res"] < 3.0
    for form in ("delay", "first_order+delay", "second_order+delay"):
        f = fam["forms"][form]["full"]
        assert f["chi2"] / f["n_res"] > 30 * best["chi2"] / best["n_res"], form
    m = best["model"]
    assert all(p[1] > p[0] for p in m.joints)
    assert SV.delay_share(m, om, np.array([r.c_cmd for r in runs])) < 0.5
    p = _servo_parameters(fam, fam["chosen"])
    assert p["t_z_joint4"]["unit"] == "ms" and p["t_z_joint4"]["fitted_value"] == pytest.approx(m.joints[3][1] * 1e3)
    # the net lead T_z - tau - delay is the low-frequency phase over omega of the true servo
    H0 = np.array([feedforward_H(om[0], tau[j], k_ff[j], 300.0) for j in range(4)])
    for j in range(4):
        lead = p[f"net_lead_joint{j + 1}"]
        assert lead["identifiable"] and lead["value"] == pytest.approx(np.angle(H0[j]) / om[0] * 1e3, rel=0.15)
    # at one frequency tau and T_z of a joint are two numbers from one gain and one phase: not separable
    f1 = _family(H[[2] * 5], sig[[2] * 5], np.full(5, om[2]))[0]
    assert not f1["forms"]["lead_lag"]["fitted"]
    p1 = _servo_parameters(f1, "lead_lag")
    assert p1["t_z_joint4"]["value"] is None and "tau and t_z" in p1["t_z_joint4"]["note"]


def test_plate_through_servo():
    w = 2.0 * WN
    # a delay common to every joint shifts X and Theta alike: same amplitudes, no relative phase
    A, Bmm, xph = SV.plate_through_servo(ARM, SV.ServoModel("delay", 0.02, (None,) * 4), 10.0, 3.0, w)
    assert (A, Bmm) == (pytest.approx(10.0, rel=1e-3), pytest.approx(3.0, rel=1e-3)) and abs(xph) < 0.1
    # a lag on joint4 only (Theta): A_p falls by |H4|, X leads Theta by its phase
    tau = 0.01
    A, Bmm, xph = SV.plate_through_servo(ARM, SV.ServoModel("first_order", 0.0, (None, None, None, (tau,))),
                                         10.0, 3.0, w)
    assert A == pytest.approx(10.0 / math.hypot(1, w * tau), rel=1e-3)
    assert xph == pytest.approx(math.degrees(math.atan(w * tau)), abs=0.5)


GOOD = {"schema": "peel_ros/effects/1",
        "actuation": {"effect": "actuator_lag", "form": "second_order+delay", "delay_ms": 12.0,
                      "joints": [{"f_n_hz": 14.0, "damping_ratio": 0.5}] * 3 + [None]},
        "object_dynamics": {"effect": "adhesion", "form": "adhesion", "parameters": {"adhesion_mn_per_tile": 3.0}},
        "sensing": {"effect": "camera_latency", "form": "delay", "parameters": {"delay_ms": 30.0}}}


def test_effects_file_round_trip_and_refusals(tmp_path):
    import yaml

    ef = parse_effects(GOOD)
    assert ef.names() == ["actuator_lag", "adhesion", "camera_latency"]
    assert ef.sheet_effects().adhesion_n == pytest.approx(0.003)
    assert parse_effects(effects_to_dict(ef)) == ef
    p = tmp_path / "e.yaml"
    p.write_text(yaml.safe_dump(GOOD))
    assert load_effects(p) == ef

    def bad(path, value, key):
        d = json.loads(json.dumps(GOOD))
        cur = d
        for k in path[:-1]:
            cur = cur[k]
        cur[path[-1]] = value
        with pytest.raises(ConfigError) as e:
            parse_effects(d)
        assert key in str(e.value)

    bad(("actuation", "effect"), "magic_lag", "actuation.effect")
    bad(("object_dynamics", "effect"), "glue", "object_dynamics.effect")
    bad(("actuation", "joints"), [{"f_n_hz": 900.0, "damping_ratio": 0.5}] * 4, "joints[0].f_n_hz")
    bad(("actuation", "joints"), [{"tau_ms": 3.0}] * 4, "joints[0].tau_ms")   # wrong key for the form
    bad(("actuation", "form"), "lead_lag+delay", "joints[0].f_n_hz: unknown key")   # not the form's keys
    bad(("object_dynamics", "parameters"), {"adhesion_mn_per_tile": -1.0}, "adhesion_mn_per_tile")
    bad(("sensing", "parameters"), {"delay_ms": 30.0, "jitter": 1}, "sensing.parameters.jitter")
    bad(("extra",), 1, "effects.extra")
    with pytest.raises(ConfigError, match="no such effects file"):
        load_effects(tmp_path / "missing.yaml")
    # the lead-lag form: tau_ms and t_z_ms per joint, both required, T_z in its range
    d = json.loads(json.dumps(GOOD))
    d["actuation"] = {"effect": "actuator_lag", "form": "lead_lag", "joints": [{"tau_ms": 4.0, "t_z_ms": 4.8}] * 4}
    ll = parse_effects(d)
    assert parse_effects(effects_to_dict(ll)) == ll
    assert ll.actuation.servo_model().joints[0] == pytest.approx((0.004, 0.0048))
    d["actuation"]["joints"] = [{"tau_ms": 4.0}] * 4
    with pytest.raises(ConfigError, match=r"joints\[0\]\.t_z_ms: required"):
        parse_effects(d)
    d["actuation"]["joints"] = [{"tau_ms": 4.0, "t_z_ms": 250.0}] * 4
    with pytest.raises(ConfigError, match=r"joints\[0\]\.t_z_ms: 250.0 is outside"):
        parse_effects(d)


@pytest.mark.parametrize("form,params,check", [
    ("adhesion_load", {"adhesion_mn_per_tile": 5.0, "range_mm": 0.1},
     lambda fx: fx.adhesion_load and fx.adhesion_n == pytest.approx(5e-3) and fx.adhesion_range_m == pytest.approx(1e-4)),
])
def test_effects_file_carries_the_newer_object_forms(form, params, check):
    d = json.loads(json.dumps(GOOD))
    d["object_dynamics"] = {"effect": "adhesion", "form": form, "parameters": params}
    ef = parse_effects(d)
    assert check(ef.sheet_effects())
    assert parse_effects(effects_to_dict(ef)) == ef
    d["object_dynamics"]["parameters"] = dict(params, range_mm=9.0)
    with pytest.raises(ConfigError, match="range_mm"):
        parse_effects(d)


@pytest.mark.parametrize("form", ["compliance", "bending"])
def test_effects_file_plate_compliance_at_its_resonance(form):
    """At omega = 2 pi f_n a mode of damping ratio zeta answers with 1 / (2 zeta), a quarter period late: the
    torsion forms scale A_p and put X 90 deg ahead of -Theta, the bending form scales B_p and puts X 90 deg
    behind; below the mode (omega -> 0) the plate is the commanded one."""
    from peel_ros.core.physics.params import PlateMotion

    d = json.loads(json.dumps(GOOD))
    d["actuation"] = None
    d["object_dynamics"] = {"effect": "plate_compliance", "form": form,
                            "parameters": {"f_n_hz": 12.0, "damping_ratio": 0.2}}
    ef = parse_effects(d)
    m = PlateMotion(amplitude_deg=10.0, linear_amplitude_mm=3.0, omega_p_rad_s=2 * math.pi * 12.0)
    got, xph = ef.plate_motion(m, load_arm(None))
    if form == "bending":
        assert (got.amplitude_deg, got.linear_amplitude_mm, xph) == pytest.approx((10.0, 3.0 / 0.4, -90.0))
    else:
        assert (got.amplitude_deg, got.linear_amplitude_mm, xph) == pytest.approx((10.0 / 0.4, 3.0, 90.0))
    slow, xph0 = ef.plate_motion(replace(m, omega_p_rad_s=1e-3), load_arm(None))
    assert (slow.amplitude_deg, slow.linear_amplitude_mm, xph0) == pytest.approx((10.0, 3.0, 0.0), abs=1e-3)


def test_effects_file_carries_the_film_form():
    d = json.loads(json.dumps(GOOD))
    d["object_dynamics"] = {"effect": "air_drag", "form": "film",
                            "parameters": {"film_n_s_per_m_per_tile": 0.1, "range_mm": 0.1}}
    fx = parse_effects(d).sheet_effects()
    assert fx.film_n_s_per_m == pytest.approx(0.1) and fx.film_range_m == pytest.approx(1e-4)
    d["object_dynamics"]["form"] = "adhesion_load"   # a form of another effect
    with pytest.raises(ConfigError, match="form"):
        parse_effects(d)


def test_sway_mode_is_a_base_excited_resonance():
    """The bar's lateral sway per unit lever and Theta: r^2 below resonance, 1/(2 zeta) lagging 90 deg at it,
    -> -1 (the plate's mass stays put while the bar turns under it) far above."""
    from peel_ros.core.gap import effects as E

    z = 0.1
    lo = E.sway_H(2 * math.pi * 1.0, 35.0, z)
    assert abs(lo) == pytest.approx((1.0 / 35.0) ** 2, rel=2e-3) and abs(np.angle(lo)) < 0.01
    at = E.sway_H(2 * math.pi * 35.0, 35.0, z)
    assert abs(at) == pytest.approx(1 / (2 * z)) and math.degrees(np.angle(at)) == pytest.approx(-90.0)
    hi = E.sway_H(2 * math.pi * 3500.0, 35.0, z)
    assert hi.real == pytest.approx(-1.0, abs=1e-3)
    # the scan's node u = (10 Hz / f_s)^2 at the form's lever: Y amplitude h |H_s| Theta, Theta and X untouched
    p0 = E.Plate(10.0, 3.0, 0.0)
    f_s = 20.0
    r = 12.0 / f_s
    assert (CFG.sway_lever_mm, CFG.sway_high_lever_mm) == (20.0, 40.0)
    for form, lever in (("sway", CFG.sway_lever_mm), ("sway_high", CFG.sway_high_lever_mm)):
        p = E.apply_plate_effect(form, (10.0 / f_s) ** 2, p0, 2 * math.pi * 12.0, CFG)
        assert p.lateral_amplitude_mm == pytest.approx(lever * math.radians(10.0) * r * r
                                                       / math.hypot(1 - r * r, 2 * z * r))
        assert p.lateral_phase_deg == pytest.approx(-math.degrees(math.atan2(2 * z * r, 1 - r * r)))
        assert (p.amplitude_deg, p.linear_amplitude_mm, p.x_phase_deg) == (10.0, 3.0, 0.0)
        assert not p.close_to(p0, 0.01, 1.0) and E.apply_plate_effect(form, 0.0, p0, 60.0, CFG) == p0
        assert E.grid(CFG, form) == (0.0, (10.0 / 30.0) ** 2, (10.0 / 16.0) ** 2)
        assert E.params_of("plate_compliance", 0.25, form, CFG)["lever_mm"] == lever


def test_lateral_plate_motion_in_the_kernel_is_consistent_and_off_by_default():
    """Y(t) of the kernel's sinusoid: velocity and acceleration are Y's derivatives (central differences, through
    the ramp), the rest of the plate state is untouched, and a zero amplitude is the paper's plate bit for bit."""
    from peel_ros.core.physics.params import PlateMotion
    from peel_ros.core.physics.sheet import plate_state_sinusoid

    m = PlateMotion(amplitude_deg=10.0, linear_amplitude_mm=3.0, omega_p_rad_s=70.0, ramp_s=0.2)
    h = 1e-5
    for t in (0.05, 0.13, 0.31):
        a = plate_state_sinusoid(m, t, (0.1, 0.2, 0.3), 5.0)
        z = plate_state_sinusoid(m, t, (0.1, 0.2, 0.3), 5.0, 0.0, 40.0)
        for f in ("position", "rotation", "velocity", "angular_velocity", "acceleration", "angular_acceleration"):
            assert np.array_equal(getattr(a, f), getattr(z, f))
        st = [plate_state_sinusoid(m, t + d, (0.1, 0.2, 0.3), 5.0, 2e-3, 40.0) for d in (-h, 0.0, h)]
        y = [s.position[1] - 0.2 for s in st]
        vy = [s.velocity[1] for s in st]
        assert st[1].velocity[1] == pytest.approx((y[2] - y[0]) / (2 * h), rel=1e-5, abs=1e-9)
        assert st[1].acceleration[1] == pytest.approx((vy[2] - vy[0]) / (2 * h), rel=1e-4, abs=1e-6)
        for k in (0, 2):
            assert st[1].position[k] == a.position[k] and st[1].velocity[k] == a.velocity[k]
        assert np.array_equal(st[1].rotation, a.rotation)
    # after the ramp: Y = 2 mm sin(w t + 40 deg)
    s = plate_state_sinusoid(m, 0.5, (0.0, 0.0, 0.0), 0.0, 2e-3, 40.0)
    assert s.position[1] == pytest.approx(2e-3 * math.sin(70.0 * 0.5 + math.radians(40.0)), abs=1e-12)


def test_effects_file_carries_the_sway_form_into_the_simulation():
    from peel_ros.core.gap import effects as E
    from peel_ros.core.physics.params import PlateMotion

    d = json.loads(json.dumps(GOOD))
    d["actuation"] = None
    d["object_dynamics"] = {"effect": "plate_compliance", "form": "sway",
                            "parameters": {"lever_mm": 20.0, "f_n_hz": 30.0, "damping_ratio": 0.1}}
    ef = parse_effects(d)
    assert parse_effects(effects_to_dict(ef)) == ef
    m = PlateMotion(amplitude_deg=12.0, linear_amplitude_mm=3.0, omega_p_rad_s=2 * math.pi * 12.0, ramp_s=0.2)
    seen, fx = ef.for_simulation(m, ARM)
    assert (seen.amplitude_deg, seen.linear_amplitude_mm) == (12.0, 3.0)   # the sway leaves Theta and X alone
    H = E.sway_H(m.omega_p_rad_s, 30.0, 0.1) * 20e-3 * math.radians(12.0)
    assert fx.lateral_amplitude_m == pytest.approx(abs(H))
    assert fx.lateral_phase_deg == pytest.approx(math.degrees(np.angle(H)))
    # the diagnosis writes the lever at the form's f_n: the same plate as its own scan
    from peel_ros.core.gap.effects_file import effects_from_report

    rep = {"verdict": {"stages": {"actuation": {"effect": "none"}, "sensing": {"effect": "none"},
                                  "object_dynamics": {"effect": "plate_compliance"}}}}
    ef2 = effects_from_report(rep, {"object_dynamics": (0.3, CFG, "sway")})
    assert ef2.object_dynamics.get("f_n_hz") == pytest.approx(10.0 / math.sqrt(0.3), rel=1e-3)  # file rounding
    _, fx2 = ef2.for_simulation(m, ARM)
    p = E.apply_plate_effect("sway", 0.3, E.Plate(12.0, 3.0, 0.0), m.omega_p_rad_s, CFG)
    assert fx2.lateral_amplitude_m * 1e3 == pytest.approx(p.lateral_amplitude_mm, rel=3e-3)
    assert fx2.lateral_phase_deg == pytest.approx(p.lateral_phase_deg, rel=3e-3)
    # the hub-mounted form carries its own lever into the file and the simulation
    ef3 = effects_from_report(rep, {"object_dynamics": (0.3, CFG, "sway_high")})
    assert ef3.object_dynamics.form == "sway_high" and ef3.object_dynamics.get("lever_mm") == 40.0
    assert parse_effects(effects_to_dict(ef3)) == ef3
    _, fx3 = ef3.for_simulation(m, ARM)
    assert fx3.lateral_amplitude_m == pytest.approx(2 * fx2.lateral_amplitude_m, rel=1e-9)
    d["object_dynamics"]["parameters"]["lever_mm"] = 500.0
    with pytest.raises(ConfigError, match="lever_mm"):
        parse_effects(d)
    d["object_dynamics"]["parameters"] = {"f_n_hz": 30.0, "damping_ratio": 0.1}
    with pytest.raises(ConfigError, match="lever_mm"):
        parse_effects(d)


def test_cli_simulate_with_effects(tmp_path, capsys):
    import yaml

    from peel_ros.cli import main

    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"actuation": {"effect": "actuator_lag", "form": "first_order",
                                                 "joints": [{"tau_ms": 500.0}] * 4}}))
    assert main(["simulate", "--effects", str(bad), "--duration-s", "0.05", "--settle-s", "0.02"]) == 2
    assert "joints[0].tau_ms" in capsys.readouterr().err
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump(GOOD))
    assert main(["simulate", "--effects", str(good), "--duration-s", "0.05", "--settle-s", "0.02", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["effects"] == ["actuator_lag", "adhesion", "camera_latency"]


# ---- a small blind case: time-domain servo + camera latency ------------------------------------------------

def _servo_bag(path, model, runs, d_cam, obj, seed=0):
    """Runs (ratio, A_deg) commanded as eqs. (10)-(11); the joints reach the command through ActuationFilter at
    1 kHz (time domain); the object is simulated on the plate motion the joints actually make (its steady
    fundamental); the camera sees it d_cam late."""
    from peel_ros.core.physics.params import PlateMotion, SheetEffects, SimConfig
    from peel_ros.core.physics.simulation import simulate

    rng = np.random.default_rng(seed)
    q0 = nominal_q(ARM)
    bw = B.BagWriter(path, "sqlite3")
    t_run, Bmm, ramp = 1.0, 3.0, 0.2
    dur = CFG.sim_duration_s + 0.25
    try:
        for k, (ratio, A) in enumerate(runs):
            w = ratio * WN
            tc = np.arange(0.0, dur + ramp + 1e-9, 1e-3)
            env = np.clip(tc / ramp, 0, 1) * np.clip((dur + ramp - tc) / ramp, 0, 1)
            env = 0.5 * (1 - np.cos(np.pi * env))
            s = env * np.sin(w * tc)
            qc = ik(ARM, Bmm * 1e-3 * s, -math.radians(A) * s)
            for c0 in range(0, len(tc), 250):
                sl = slice(c0, min(c0 + 251, len(tc)))
                bw.trajectory(t_run + tc[sl][0], tc[sl] - tc[sl][0], qc[sl])
            f = SV.ActuationFilter(model, 1e-3, q0)
            pre = np.arange(-0.5, 0.0, 1e-3)
            qa = np.array([f.step(q0) for _ in pre] + [f.step(q) for q in qc] + [f.step(q0) for _ in range(500)])
            ta = np.concatenate([pre, tc, tc[-1] + 1e-3 * np.arange(1, 501)])
            tj = np.arange(-0.5, ta[-1], 2e-3)
            for ti in tj:
                qi = np.array([np.interp(ti, ta, qa[:, j]) for j in range(4)]) + rng.normal(0, 1e-4, 4)
                bw.joint_state(t_run + ti, qi)
            # the plate motion actually made (steady part), relative to the commanded one
            m = (tc > ramp + 0.3) & (tc < dur)
            Xc, Tc = plate_xtheta(ARM, qc[m])
            Xa, Ta = plate_xtheta(ARM, qa[(ta > ramp + 0.3) & (ta < dur)][:m.sum()])
            fit = lambda v: B.fit_sinusoid(tc[m], v, w, 0.0)[2]
            hx, h4 = fit(Xa) / fit(Xc), fit(Ta) / fit(Tc)
            sim = SimConfig(dt_s=CFG.sim_dt_s, duration_s=dur, settle_s=0.4, stop_on_failure=False, seed=100 + k)
            pm = PlateMotion(amplitude_deg=A * abs(h4), linear_amplitude_mm=Bmm * abs(hx), omega_p_rad_s=w,
                             ramp_s=ramp)
            r = simulate(obj, pm, sim, seed=100 + k, record=True,
                         effects=SheetEffects(x_phase_deg=math.degrees(np.angle(hx / h4))))
            st = r.samples["t"]
            tv = np.arange(-0.4, dur, 1 / 60) + rng.uniform(0, 1 / 60)
            tau = tv - d_cam + float(np.angle(h4)) / w
            xs, ys, yw = (np.interp(tau, st, r.samples[c], left=r.samples[c][0]) for c in ("x", "y", "yaw"))
            for i in range(len(tv)):
                bw.pose(t_run + tv[i], xs[i] + rng.normal(0, 3e-4), ys[i] + rng.normal(0, 3e-4),
                        yw[i] + rng.normal(0, 0.005))
                bw.velocity(t_run + tv[i], 0.0, 0.0, 0.0)
            t_run += dur + ramp + 1.5
    finally:
        bw.close()


@pytest.mark.timeout(900)  # a time-domain case and a full diagnosis; the parameter check adds simulations
def test_servo_and_camera_case_both_named_and_effects_file_reproduces_heldout(tmp_path):
    from peel_ros.core.gap import effects as E
    from peel_ros.core.gap.fit import SimBank, diagnose, object_z
    from peel_ros.core.gap import stages as S
    from peel_ros.core.gap.report import write_report
    from peel_ros.core.physics.params import load_object

    obj = load_object("cheese")
    bag = tmp_path / "servo_bag"
    _servo_bag(bag, TRUE, [(1.5, 10.0), (1.8, 12.0), (2.1, 10.0), (2.3, 12.0)], 0.03, obj)
    runs = B.load_runs([bag], ARM, CFG)
    assert len(runs) == 4
    rep = diagnose(runs, obj, CFG, ARM, workers=2, progress=False,
                   effects=("actuator_lag", "command_latency", "camera_latency"))
    v = rep["verdict"]
    st = v["stages"]
    assert st["actuation"]["effect"] == "actuator_lag", v["summary"]
    assert st["actuation"]["form"].startswith("second_order"), st["actuation"]["forms"]
    f4 = st["actuation"]["parameters"]["f_n_joint4"]
    assert f4["identifiable"] and f4["value"] == pytest.approx(11.0, rel=0.15) and f4["unit"] == "Hz"
    assert st["sensing"]["effect"] == "camera_latency", v["summary"]
    assert st["sensing"]["parameters"]["delay"]["value"] == pytest.approx(30.0, abs=10.0)
    assert set(v["effects"]) >= {"actuator_lag", "camera_latency"} and v["effect"] in v["effects"]
    assert st["actuation"]["shrinkage"]["phase_err_deg"]["after"][3] < 0.2 * st["actuation"]["shrinkage"]["phase_err_deg"]["before"][3]
    out = write_report(rep, tmp_path / "report")
    assert json.loads((out / "report.json").read_text())["verdict"]["stages"]["actuation"]["effect"] == "actuator_lag"
    ef = load_effects(out / "effects.yaml")
    assert ef.names() == ["actuator_lag", "camera_latency"]
    # the file drives the simulator: a held-out run simulated through it matches the report's end-to-end gap
    k = 2
    run = runs[k]
    m, fx = ef.for_simulation(_motion(run), ARM)
    bank = SimBank(obj, runs, CFG, workers=2, progress=False)
    keys = bank.request(k, E.Plate(m.amplitude_deg, m.linear_amplitude_mm, fx.x_phase_deg), replace(fx, x_phase_deg=0.0))
    bank.run()
    model = bank.summary(keys)
    from peel_ros.core.gap.fit import shifted

    model = shifted(model, run.omega_p_rad_s, ef.sensing.delay_ms * 1e-3, run.plate_meas[1])
    g_file = float(np.sqrt(np.mean(object_z(S.real_object_stats(run, CFG), model, CFG, CFG.seeds) ** 2)))
    r = rep["runs"][k]["after"]
    assert r["end_to_end_object_gap"] < 0.5 * rep["runs"][k]["after"]["end_to_end_object_gap_before"] or \
        rep["runs"][k]["after"]["end_to_end_object_gap_before"] < 2.0
    assert g_file == pytest.approx(r["end_to_end_object_gap"], abs=0.5 + 0.3 * r["end_to_end_object_gap"])
    assert model["omega_deg_s"] == pytest.approx(r["omega_deg_s"], abs=max(4.0, 0.08 * abs(r["omega_deg_s"])))


def _motion(run):
    from peel_ros.core.physics.params import PlateMotion

    return PlateMotion(amplitude_deg=run.plate_cmd[0], linear_amplitude_mm=run.plate_cmd[1],
                       omega_p_rad_s=run.omega_p_rad_s, ramp_s=run.ramp_s)


def test_sweep_task_with_effects_and_bad_file_refused(tmp_path, capsys):
    """peel sweep --effects: a worker row carries the changed plate motion; a bad file exits 2, writes nothing."""
    import yaml

    from peel_ros.cli import main
    from dataclasses import replace

    from peel_ros.core.physics.params import load_object, load_sim
    from peel_ros.core.studies.sweep import build_tasks, run_task

    sim = load_sim(duration_s=0.05, settle_s=0.02)
    obj = load_object("cheese")
    t = build_tasks([("cheese", obj, WN)], [10.0], [2.0], 1, 3.0, sim)[0]
    ef = dict(GOOD, object_dynamics=None)
    row = run_task(replace(t, effects=ef))
    assert row["ratio"] == 2.0 and "omega_b_deg_s" in row
    # joints 1-3 at 14 Hz, damping 0.5, driven at 10 Hz: X amplified by |H| = 1.15; joint4 (Theta) not modelled
    assert row["effects_amplitude_deg"] == pytest.approx(10.0, rel=1e-3)
    assert row["effects_linear_amplitude_mm"] == pytest.approx(3.0 * 1.155, rel=0.02)
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(dict(GOOD, sensing={"effect": "camera_latency", "parameters": {"delay_ms": 900}})))
    out = tmp_path / "sweep_out"
    assert main(["sweep", "--effects", str(bad), "--ratios", "2.0", "--seeds", "1", "--duration-s", "0.05",
                 "--settle-s", "0.02", "--out", str(out)]) == 2
    assert "sensing.parameters.delay_ms" in capsys.readouterr().err and not out.exists()


def test_camera_family_latency_and_jitter():
    """Latency with frame-time jitter: the fundamental is delayed by d and averaged down by exp(-(w sigma)^2/2);
    the jitter is checked against a Monte Carlo of jittered sampling (not the formula it fits)."""
    from peel_ros.core.gap import effects as E

    rng = np.random.default_rng(4)
    om = np.array([1.5, 1.9, 2.3, 2.7]) * WN
    d, sig = 0.025, 0.008
    C_ref = np.exp(1j * rng.uniform(0, 2 * np.pi, (4, 2))) * 0.8
    t = np.arange(0.0, 4.0, 1 / 60)
    C_obs = np.zeros_like(C_ref)
    for i, w in enumerate(om):
        for k in range(2):
            # frame i shows the state at t - d + jitter; fit the fundamental at the stamped times
            v = np.imag(C_ref[i, k] * np.exp(1j * w * (t - d + rng.normal(0, sig, len(t)))))
            C_obs[i, k] = B.fit_sinusoid(t, v, w, 0.0)[2]
    f = E.fit_camera(om, C_obs, C_ref, np.ones((4, 2)), jitter=True)
    assert float(f) == pytest.approx(d, abs=0.0015) and f.sigma == pytest.approx(sig, abs=0.002)
    f0 = E.fit_camera(om, C_obs, C_ref, np.ones((4, 2)), jitter=False)
    assert f0.sigma == 0.0 and float(f0) == pytest.approx(d, abs=0.002)


def test_camera_stamped_early_fits_a_negative_offset():
    """A frame stamped at the start of a rolling readout is early against the rows' mean capture time: the
    camera family fits a negative offset (down to -30 ms), from sampling, not from its own formula."""
    from peel_ros.core.gap import effects as E

    rng = np.random.default_rng(5)
    om = np.array([1.6, 2.0, 2.4, 2.8]) * WN
    C_ref = np.exp(1j * rng.uniform(0, 2 * np.pi, (4, 2))) * 0.8
    t = np.arange(0.0, 4.0, 1 / 60)
    C_obs = np.zeros_like(C_ref)
    early = 0.012     # rows read over 24 ms after the stamp: the mean row is 12 ms after it
    for i, w in enumerate(om):
        for k in range(2):
            v = np.imag(C_ref[i, k] * np.exp(1j * w * (t + early)))
            C_obs[i, k] = B.fit_sinusoid(t, v, w, 0.0)[2]
    f = E.fit_camera(om, C_obs, C_ref, np.ones((4, 2)), jitter=False)
    assert float(f) == pytest.approx(-early, abs=5e-4)
    assert E.fit_camera(om, C_ref * np.exp(1j * om[:, None] * 0.05), C_ref, np.ones((4, 2)), False) >= E.CAMERA_OFFSET_MIN_S


def _tracked_fundamentals(om, C_ref, lam, d, fps, noise_mm, rng):
    """The centre fundamentals a camera whose pose goes through the fresh6 reality's time-domain alpha-beta
    filter (not the library's code) reports, stamped d late, at frame rate fps, with position noise."""
    from peel_ros.core.reality.effects import _alpha_beta, tracker_gains

    a, b = tracker_gains(lam)
    t = np.arange(0.0, 4.0, 1 / fps) + rng.uniform(0, 1 / fps)
    C_obs = np.zeros_like(C_ref)
    for i, w in enumerate(om):
        for k in range(C_ref.shape[1]):
            v = np.imag(C_ref[i, k] * np.exp(1j * w * t)) + rng.normal(0, noise_mm, len(t))
            f = _alpha_beta(np.ascontiguousarray(v), 1 / fps, a, b)
            m = t > 1.0      # past the filter's start-up
            C_obs[i, k] = B.fit_sinusoid(t[m] + d, f[m], w, 0.0)[2]
    return C_obs


def _heldout_per_run(form, om, C_obs, C_ref, w, frame_s, plate_x_mm=None, plate_theta_rad=None):
    """Per-run squared error of each run's fundamentals (along, across the bar) under the form fitted on the other
    runs; the measured plate's X amplitude 3 mm and its Theta fundamental -10 deg (in phase with X) in every run
    unless given. The marker form moves the drift alone: on the fundamentals it is the identity."""
    from peel_ros.core.gap import sensing as SN

    R = len(om)
    Bx = np.full(R, 3.0) if plate_x_mm is None else np.asarray(plate_x_mm, float)
    Th = np.full(R, -math.radians(10.0) + 0j) if plate_theta_rad is None else np.asarray(plate_theta_rad, complex)
    out = []
    for i in range(R):
        idx = np.array([j for j in range(R) if j != i])
        f = SN.CameraFit("marker", 0.0, marker_m=0.0) if form == "marker" else \
            SN.fit_camera(form, om[idx], C_obs[idx], C_ref[idx], w[idx], frame_s, plate_x_mm=Bx[idx],
                          plate_theta_rad=Th[idx])
        pred = C_ref[i] * SN.camera_H(om[i], f) + SN.camera_added(om[i], f, Bx[i], Th[i])
        out.append(float(np.sum(w[i] * np.abs(C_obs[i] - pred) ** 2)))
    return np.array(out)


PLATE_OM = np.array([1.65, 1.9, 2.15, 2.45, 2.75]) * WN
PLATE_BX = np.array([2.9, 3.0, 3.1, 2.8, 3.0])                  # the measured plate's X amplitude (mm)


def _plate_frame_camera(rng, fps: float, noise: float, leak_of):
    """Five runs of a camera whose pose along the bar carries a leak of the plate's own motion, built frame by frame
    and fitted like the vision's statistics: (C_obs, C_ref, w, every form's held-out per-run error). leak_of(rng)
    draws the leak's own randomness and returns leak(X, t), the leak of the plate's motion X(t) at the frames t."""
    from peel_ros.core.gap import sensing as SN

    C_ref = np.exp(1j * rng.uniform(0, 2 * np.pi, (5, 2))) * 1.5
    t = np.arange(0.0, 4.0, 1 / fps) + rng.uniform(0, 1 / fps)
    leak = leak_of(rng)
    C_obs = np.zeros_like(C_ref)
    for i, wk in enumerate(PLATE_OM):
        X = lambda tt: PLATE_BX[i] * np.sin(wk * tt)              # the plate along the bar, its phase the reference
        x = np.imag(C_ref[i, 0] * np.exp(1j * wk * t)) + leak(X, t) + rng.normal(0, noise, len(t))
        y = np.imag(C_ref[i, 1] * np.exp(1j * wk * t)) + rng.normal(0, noise, len(t))
        C_obs[i] = [_fund(t, x, wk), _fund(t, y, wk)]
    w = np.full(C_ref.shape, 1 / (noise * math.sqrt(2 / (4.0 * fps))) ** 2)
    per = {f: _heldout_per_run(f, PLATE_OM, C_obs, C_ref, w, 1 / fps, PLATE_BX) for f in SN.FORMS}
    return C_obs, C_ref, w, per


def test_transform_form_fits_a_plate_transform_of_another_time_in_the_time_domain():
    """A world-fixed camera's pose put into the plate frame with the plate's transform of another time than the
    exposure (newer: the latest transform for an image that arrives late; older: a transform buffer behind): the
    estimate along the bar is x(t) + X(t) - X(t + delta). The held-out choice keeps the transform form over every
    other, the fit recovers delta, and the multiplying forms cannot stand for it (it adds the plate's motion)."""
    from peel_ros.core.gap import sensing as SN

    rng, fps = np.random.default_rng(11), 60.0
    for delta in (0.023, -0.012):
        C_obs, C_ref, w, per = _plate_frame_camera(rng, fps, 0.3, lambda _: lambda X, t: X(t) - X(t + delta))
        assert SN.choose_form(per, CFG) == "transform", {f: v.mean() for f, v in per.items()}
        others = min(v.mean() for f, v in per.items() if f != "transform")
        assert others > 5 * per["transform"].mean()
        f = SN.fit_camera("transform", PLATE_OM, C_obs, C_ref, w, 1 / fps, plate_x_mm=PLATE_BX)
        assert f.transform_s == pytest.approx(delta, abs=5e-4) and float(f) == 0.0
    with pytest.raises(ValueError, match="plate_x_mm"):
        SN.fit_camera("transform", PLATE_OM, C_obs, C_ref, w, 1 / fps)


def test_interpolated_form_fits_a_plate_transform_interpolated_between_its_samples_in_the_time_domain():
    """A world-fixed camera's pose put into the plate frame at the exposure's time, with the plate's transform
    interpolated linearly between samples at f_tf (their phase against the frames arbitrary): the estimate along
    the bar is x(t) + X(t) - X_interp(t). The held-out choice keeps the interpolated form over every other (the
    transform form's leak is mostly in quadrature, the multiplying forms scale the object's own motion), and the
    fit recovers f_tf."""
    from peel_ros.core.gap import sensing as SN

    rng, fps = np.random.default_rng(12), 60.0
    for f_tf in (37.0, 52.0):
        def interpolated(r):
            ts = np.arange(-1.0, 5.0, 1 / f_tf) + r.uniform(0, 1 / f_tf)   # the transform's samples
            return lambda X, t: X(t) - np.interp(t, ts, X(ts))
        C_obs, C_ref, w, per = _plate_frame_camera(rng, fps, 0.15, interpolated)
        assert SN.choose_form(per, CFG) == "interpolated", {f: v.mean() for f, v in per.items()}
        others = min(v.mean() for f, v in per.items() if f != "interpolated")
        assert others > 20 * per["interpolated"].mean(), {f: v.mean() for f, v in per.items()}
        f = SN.fit_camera("interpolated", PLATE_OM, C_obs, C_ref, w, 1 / fps, plate_x_mm=PLATE_BX)
        assert f.tf_rate_hz == pytest.approx(f_tf, rel=0.08) and float(f) == 0.0
        # what it adds is real and in phase with the plate's X, a share 1 - sinc^2 of it
        a, across = SN.camera_added(PLATE_OM[-1], f, PLATE_BX[-1], 0.2j)
        share = 1 - np.sinc(PLATE_OM[-1] / (2 * np.pi) / f_tf) ** 2
        assert across == 0
        assert a.imag == 0.0 and a.real == pytest.approx(PLATE_BX[-1] * share, rel=0.15)
    with pytest.raises(ValueError, match="interpolated form needs .*plate_x_mm"):
        SN.fit_camera("interpolated", PLATE_OM, C_obs, C_ref, w, 1 / fps)


def _fund(t, v, w):
    """The fundamental at w of v(t) (phase reference t = 0), as the object statistics fit it."""
    return B.fit_sinusoid(t, v, w, 0.0)[2]


def test_tracker_form_fits_a_tracker_written_elsewhere():
    """A steady constant-velocity tracker (the fresh6 reality's time-domain filter) amplifies and lags the cycle
    motion: the held-out choice keeps the tracker form over the delay forms, and the fit recovers its tracking
    index and stamp offset; the library's frequency response agrees with that filter and with PoseTracker."""
    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.reality.effects import _alpha_beta, tracker_gains

    rng = np.random.default_rng(7)
    om = np.array([1.65, 1.9, 2.15, 2.45, 2.75]) * WN
    fps, lam, d = 90.0, 1.2, 0.008
    C_ref = np.exp(1j * rng.uniform(0, 2 * np.pi, (5, 2))) * 1.5   # mm
    noise = 0.3
    C_obs = _tracked_fundamentals(om, C_ref, lam, d, fps, noise, rng)
    sd = noise * math.sqrt(2 / (3.0 * fps))          # the fundamental's SE from 3 s of frames
    w = np.full(C_ref.shape, 1 / sd ** 2)
    per = {f: _heldout_per_run(f, om, C_obs, C_ref, w, 1 / fps) for f in SN.FORMS}
    assert SN.choose_form(per, CFG) in ("tracker+delay", "tracker"), {f: v.mean() for f, v in per.items()}
    assert per["delay+jitter"].mean() > 5 * per["tracker+delay"].mean()
    f = SN.fit_camera("tracker+delay", om, C_obs, C_ref, w, 1 / fps)
    assert f.tracking_index == pytest.approx(lam, rel=0.25) and float(f) == pytest.approx(d, abs=0.002)
    assert f.gains() == pytest.approx(tracker_gains(f.tracking_index))
    # the frequency response against the time-domain filters (fresh6's and PoseTracker), steady state
    t = np.arange(0.0, 3.0, 1 / fps)
    for wk in (om[0], om[-1]):
        x = np.sin(wk * t)
        pt = SN.PoseTracker(*SN.tracker_gains(lam))
        for y in (_alpha_beta(x, 1 / fps, *tracker_gains(lam)), np.array([pt.step(tk, [xk])[0] for tk, xk in zip(t, x)])):
            m = t > 1.0
            h = B.fit_sinusoid(t[m], y[m], wk, 0.0)[2] / B.fit_sinusoid(t[m], x[m], wk, 0.0)[2]
            assert h == pytest.approx(complex(SN.tracker_H(wk, 1 / fps, lam)), abs=2e-3)
    # a constant rate passes without lag (the yaw's spin): a type-2 loop
    pt = SN.PoseTracker(*SN.tracker_gains(lam))
    ys = [pt.step(tk, [3.0 * tk])[0] for tk in t]
    assert ys[-1] == pytest.approx(3.0 * t[-1], abs=1e-9)
    with pytest.raises(ValueError, match="stable region"):
        SN.PoseTracker(1.0, 2.5)


def test_a_plain_latency_is_not_taken_for_a_tracker():
    """A camera that is only late keeps the delay form: the tracker forms do not win on noise."""
    from peel_ros.core.gap import sensing as SN

    rng = np.random.default_rng(8)
    om = np.array([1.65, 1.9, 2.15, 2.45, 2.75]) * WN
    fps, d, noise = 60.0, 0.025, 0.3
    C_ref = np.exp(1j * rng.uniform(0, 2 * np.pi, (5, 2))) * 1.5
    t = np.arange(0.0, 4.0, 1 / fps) + rng.uniform(0, 1 / fps)
    C_obs = np.zeros_like(C_ref)
    for i, wk in enumerate(om):
        for k in range(2):
            v = np.imag(C_ref[i, k] * np.exp(1j * wk * (t - d))) + rng.normal(0, noise, len(t))
            C_obs[i, k] = B.fit_sinusoid(t, v, wk, 0.0)[2]
    sd = noise * math.sqrt(2 / (4.0 * fps))
    w = np.full(C_ref.shape, 1 / sd ** 2)
    per = {f: _heldout_per_run(f, om, C_obs, C_ref, w, 1 / fps) for f in SN.FORMS}
    assert SN.choose_form(per, CFG) == "delay", {f: v.mean() for f, v in per.items()}
    assert float(SN.fit_camera("delay", om, C_obs, C_ref, w, 1 / fps)) == pytest.approx(d, abs=0.001)


def test_predictor_form_fits_a_latency_compensation_written_elsewhere():
    """A vision pipeline that carries each pose ahead along the last two frames (the fresh11 reality's
    extrapolation, not the library's code) and stamps it late: the held-out choice keeps a predictor form over the
    delay and tracker forms, the fit recovers its horizon and offset, and the library's response agrees with that
    filter and with PosePredictor."""
    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.reality.effects import extrapolate

    rng = np.random.default_rng(9)
    om = np.array([1.65, 1.9, 2.15, 2.45, 2.75]) * WN
    fps, h, d = 60.0, 0.03, 0.012
    C_ref = np.exp(1j * rng.uniform(0, 2 * np.pi, (5, 2))) * 1.5   # mm
    noise = 0.3
    t = np.arange(0.0, 4.0, 1 / fps) + rng.uniform(0, 1 / fps)
    C_obs = np.zeros_like(C_ref)
    for i, wk in enumerate(om):
        for k in range(2):
            v = np.imag(C_ref[i, k] * np.exp(1j * wk * t)) + rng.normal(0, noise, len(t))
            C_obs[i, k] = B.fit_sinusoid(t[1:] + d, extrapolate(v, 1 / fps, h)[1:], wk, 0.0)[2]
    sd = noise * math.sqrt(2 / (4.0 * fps)) * math.hypot(1 + h * fps, h * fps)   # the noise through the predictor
    w = np.full(C_ref.shape, 1 / sd ** 2)
    per = {f: _heldout_per_run(f, om, C_obs, C_ref, w, 1 / fps) for f in SN.FORMS}
    assert SN.choose_form(per, CFG) in ("predictor+delay", "predictor"), {f: v.mean() for f, v in per.items()}
    assert min(per[f].mean() for f in SN.FORMS if not f.startswith("predictor")) > 5 * per["predictor+delay"].mean()
    f = SN.fit_camera("predictor+delay", om, C_obs, C_ref, w, 1 / fps)
    assert f.horizon_s == pytest.approx(h, abs=0.003) and float(f) == pytest.approx(d, abs=0.002)
    # the frequency response against the time-domain filters (the reality's and PosePredictor); it leads
    tt = np.arange(0.0, 2.0, 1 / fps)
    for wk in (om[0], om[-1]):
        x = np.sin(wk * tt)
        pp = SN.PosePredictor(h)
        for y in (extrapolate(x, 1 / fps, h), np.array([pp.step(tk, [xk])[0] for tk, xk in zip(tt, x)])):
            hh = B.fit_sinusoid(tt[1:], y[1:], wk, 0.0)[2] / B.fit_sinusoid(tt[1:], x[1:], wk, 0.0)[2]
            assert hh == pytest.approx(complex(SN.predictor_H(wk, 1 / fps, h)), abs=2e-3)
            assert abs(hh) > 1 and np.angle(hh) > 0
    pp = SN.PosePredictor(0.05)
    assert pp.step(0.0, [1.0])[0] == 1.0 and pp.step(0.1, [2.0])[0] == pytest.approx(2.5)
    assert pp.step(0.1, [7.0])[0] == pytest.approx(2.5)   # a repeated stamp keeps the last prediction
    with pytest.raises(ValueError, match="horizon 300 ms is outside"):
        SN.PosePredictor(0.3)


def test_effects_file_carries_the_predictor_and_sim_robot_applies_it():
    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.vision.camera import CameraConfig
    from peel_ros.nodes.sim_robot import SimRobot
    from peel_ros.sim.world import WorldConfig

    d = json.loads(json.dumps(GOOD))
    d["sensing"] = {"effect": "camera_latency", "form": "predictor+delay",
                    "parameters": {"delay_ms": 12.0, "horizon_ms": 30.0, "frame_rate_hz": 60.0}}
    ef = parse_effects(d)
    assert ef.sensing.horizon_ms == 30.0 and ef.sensing.delay_ms == 12.0
    assert parse_effects(effects_to_dict(ef)) == ef
    pr = SimRobot._make_tracker(ef.sensing, CameraConfig(rate_hz=60.0), WorldConfig())
    assert isinstance(pr, SN.PosePredictor) and pr.horizon_s == pytest.approx(0.03)
    with pytest.raises(ConfigError, match="frame_rate_hz is 60 Hz but camera_rate_hz is 30"):
        SimRobot._make_tracker(ef.sensing, CameraConfig(rate_hz=30.0), WorldConfig())
    d["sensing"]["parameters"]["horizon_ms"] = 250.0
    with pytest.raises(ConfigError, match=r"sensing\.parameters\.horizon_ms: 250.0 is outside"):
        parse_effects(d)
    del d["sensing"]["parameters"]["horizon_ms"]
    with pytest.raises(ConfigError, match=r"sensing\.parameters\.horizon_ms: required"):
        parse_effects(d)


@pytest.mark.parametrize("form,key,value,bad", [("transform", "transform_lead_ms", 23.0, 200.0),
                                                ("interpolated", "transform_rate_hz", 42.0, 5.0)])
def test_effects_file_carries_the_plate_frame_forms_and_sim_robot_refuses_them(tmp_path, form, key, value, bad):
    import yaml

    from peel_ros.nodes.sim_robot import SimRobot

    d = json.loads(json.dumps(GOOD))
    d["sensing"] = {"effect": "camera_latency", "form": form, "parameters": {key: value}}
    ef = parse_effects(d)
    assert getattr(ef.sensing, key) == value and ef.sensing.delay_ms == 0.0 and ef.sensing.plate_frame()
    assert parse_effects(effects_to_dict(ef)) == ef
    f = tmp_path / "effects.yaml"
    f.write_text(yaml.safe_dump(d))
    with pytest.raises(ConfigError, match=f"\\({form}\\).*look the plate's transform up at the image's stamp"):
        SimRobot._check_params(None, {"effects": str(f)})
    d["sensing"]["parameters"][key] = bad
    with pytest.raises(ConfigError, match=rf"sensing\.parameters\.{key}: {bad} is outside"):
        parse_effects(d)
    d["sensing"]["parameters"] = {"delay_ms": 5.0}
    with pytest.raises(ConfigError, match=r"sensing\.parameters\.delay_ms"):
        parse_effects(d)


def test_effects_file_carries_the_rate_limit_and_refuses_its_bad_keys():
    d = json.loads(json.dumps(GOOD))
    d["actuation"] = {"effect": "actuator_lag", "form": "rate_limit+delay", "delay_ms": 5.0,
                      "joints": [{"tau_ms": 4.0, "v_max_rad_s": 1.5}] * 3 + [{"tau_ms": 3.0, "v_max_rad_s": 9.0}]}
    ef = parse_effects(d)
    assert parse_effects(effects_to_dict(ef)) == ef
    m = ef.actuation.servo_model()
    assert m.joints[3] == pytest.approx((0.003, 9.0)) and m.delay_s == pytest.approx(0.005)
    with pytest.raises(ValueError, match="commanded joint amplitudes"):
        m.H(60.0)
    d["actuation"]["joints"][0] = {"tau_ms": 4.0, "v_max_rad_s": 500.0}
    with pytest.raises(ConfigError, match=r"joints\[0\]\.v_max_rad_s: 500.0 is outside"):
        parse_effects(d)
    d["actuation"]["joints"][0] = {"tau_ms": 4.0}
    with pytest.raises(ConfigError, match=r"joints\[0\]\.v_max_rad_s: required"):
        parse_effects(d)


def test_effects_file_carries_the_feedforward_form_and_refuses_its_bad_keys():
    from peel_ros.core.arm.kinematics import ArmConfig

    d = json.loads(json.dumps(GOOD))
    d["actuation"] = {"effect": "actuator_lag", "form": "feedforward", "joints": [
        {"f_n_hz": 25.0, "damping_ratio": 1.2, "ff_miss": -0.9}, {"f_n_hz": 30.0, "damping_ratio": 1.4, "ff_miss": -1.0},
        None, {"f_n_hz": 40.0, "damping_ratio": 1.0, "ff_miss": 0.0}]}
    ef = parse_effects(d)
    assert parse_effects(effects_to_dict(ef)) == ef
    m = ef.actuation.servo_model()
    assert m.joints[1] == pytest.approx((30.0, 1.4, -1.0)) and m.joints[2] is None and m.delay_s == 0.0
    w = 2 * math.pi * 11.0
    H = m.H(w)
    assert abs(H[1]) < 1 and np.angle(H[1]) > 0 and H[3] == pytest.approx(1.0)   # short of the load: down and ahead
    # through the arm: the plate's X loses amplitude and leads its roll (joint 4 exact)
    A, B, ph = SV.plate_through_servo(ArmConfig(), m, 10.0, 3.0, w)
    assert A == pytest.approx(10.0) and B < 3.0 * 0.97 and ph > 1.0
    d["actuation"]["joints"][0] = {"f_n_hz": 25.0, "damping_ratio": 1.2, "ff_miss": 5.0}
    with pytest.raises(ConfigError, match=r"joints\[0\]\.ff_miss: 5.0 is outside"):
        parse_effects(d)
    d["actuation"]["joints"][0] = {"f_n_hz": 25.0, "damping_ratio": 1.2}
    with pytest.raises(ConfigError, match=r"joints\[0\]\.ff_miss: required"):
        parse_effects(d)
    d["actuation"]["joints"][0] = {"f_n_hz": 25.0, "damping_ratio": 1.2, "ff_miss": 0.1, "tau_ms": 3.0}
    with pytest.raises(ConfigError, match=r"joints\[0\]\.tau_ms: unknown key"):
        parse_effects(d)


def test_effects_file_carries_the_tracker_and_refuses_its_bad_keys():
    from peel_ros.core.gap import sensing as SN

    d = json.loads(json.dumps(GOOD))
    d["sensing"] = {"effect": "camera_latency", "form": "tracker+delay",
                    "parameters": {"delay_ms": 5.0, "tracking_index": 1.4, "frame_rate_hz": 60.0}}
    ef = parse_effects(d)
    assert parse_effects(effects_to_dict(ef)) == ef
    assert ef.sensing.tracker_gains() == pytest.approx(SN.tracker_gains(1.4))
    assert parse_effects(GOOD).sensing.tracker_gains() is None
    for params, key in (({"delay_ms": 5.0, "tracking_index": 1.4}, "sensing.parameters.frame_rate_hz: required"),
                        ({"delay_ms": 5.0, "tracking_index": 500.0, "frame_rate_hz": 60.0},
                         "sensing.parameters.tracking_index: 500.0 is outside"),
                        ({"tracking_index": 1.4, "frame_rate_hz": 60.0, "jitter_ms": 1.0},
                         "sensing.parameters.jitter_ms: unknown key")):
        d["sensing"]["form"] = "tracker+delay" if "delay_ms" in params else "tracker"
        d["sensing"]["parameters"] = params
        with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
            parse_effects(d)
    d["sensing"]["form"] = "kalman"
    with pytest.raises(ConfigError, match="sensing.form: 'kalman'"):
        parse_effects(d)


def test_a_snapshot_displaced_to_the_tracked_pose_shows_that_pose():
    """sim_robot draws the object where the effects file's tracker reports it: the displaced tiles' rigid fit
    in the plate frame is the tracked pose, their heights and the plate unchanged."""
    from peel_ros.core.physics.layout import kabsch_2d
    from peel_ros.sim.world import _quat_xyzw_to_mat, displace_snapshot

    rng = np.random.default_rng(3)
    layout = rng.uniform(-0.03, 0.03, (40, 2))
    ax = rng.normal(size=3)
    ax /= np.linalg.norm(ax)
    ang = 0.3
    plate_q = (*(ax * math.sin(ang / 2)), math.cos(ang / 2))
    Rp = _quat_xyzw_to_mat(plate_q)
    o = np.array([0.4, -0.1, 0.8])
    pose = (0.004, -0.002, 0.7)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    loc = np.c_[layout @ np.array([[c, s], [-s, c]]) + pose[:2], np.full(40, 0.002)]
    x = o + loc @ Rp.T
    q = np.tile([0.0, 0.0, 0.0, 1.0], (40, 1))
    seen = (0.0052, -0.0011, 0.66)
    p2, q2p, x2, q2 = displace_snapshot((tuple(o), plate_q, x, q), pose, seen)
    loc2 = (x2 - o) @ Rp
    tx, ty, yaw = kabsch_2d(layout, loc2[:, :2])
    assert (tx, ty, yaw) == pytest.approx(seen, abs=1e-9)
    assert loc2[:, 2] == pytest.approx(loc[:, 2]) and q2p == plate_q
    # each tile turned by the yaw change about the plate's normal
    for k in (0, 17):
        R2 = _quat_xyzw_to_mat(q2[k])
        assert R2 @ Rp[:, 0] == pytest.approx(Rp @ np.array([math.cos(-0.04), math.sin(-0.04), 0.0]), abs=1e-9)
        assert np.linalg.norm(q2[k]) == pytest.approx(1.0)


def _actuation_verdict(H, sig, om):
    """The actuation stage's verdict from joint ratios alone (the object side empty)."""
    from peel_ros.core.gap.fit import Candidate, _stage_verdicts
    R = len(om)
    fam, runs, act_z = _family(H, sig, om)
    z = lambda i, Hp: {"actuation": act_z(i, Hp), "object_dynamics": np.zeros(6), "sensing": np.zeros(0)}
    cands = {"none": Candidate("none", "-", [z(i, np.ones(4)) for i in range(R)], None, None, [None] * R, [])}
    for name in ("command_latency", "actuator_lag"):
        form = "delay" if name == "command_latency" else fam["servo_form"]
        f = fam["forms"][form]
        c = Candidate(name, "actuation", [z(i, f["loo"][i].H(om[i], runs[i].c_cmd)) for i in range(R)], None,
                      f["full"]["model"], list(f["loo"]), f["boot"])
        c.form = form
        cands[name] = c
    return _stage_verdicts(cands, {}, CFG, fam, runs, om, _off(runs, CFG))["actuation"]


def test_a_servo_outside_the_linear_family_is_named_with_its_form_residual():
    om = np.array([1.6, 1.9, 2.2, 2.5, 2.8]) * WN
    H, sig = _noisy_H(SV.ServoModel("first_order", 0.0, ((0.004,),) * 4), om, seed=4)
    v = _actuation_verdict(H, sig, om)   # in the family: explained to the scatter, no residual
    assert v["effect"] == "actuator_lag" and not v["form_residual"] and v["gap_after"] < 3.0
    # the same lag whose gain also falls with the run's speed, as a rate limit's does: no linear form has that
    # shape, the family removes most of the excess and leaves a residual far above the encoders' scatter
    v = _actuation_verdict(H * np.array([1.0, 0.96, 0.93, 0.88, 0.85])[:, None], sig, om)
    assert v["effect"] == "actuator_lag" and v["form_residual"]
    assert v["gap_after"] > 3.0 and 0.6 <= v["reduction"] < 0.99
    # per-run errors with no frequency structure: the family removes little, the stage stays unexplained
    rng = np.random.default_rng(7)
    Hn = 1 + 0.03 * (rng.normal(size=(5, 4)) + 1j * rng.normal(size=(5, 4)))
    v = _actuation_verdict(Hn, np.full(Hn.shape, 0.004), om)
    assert v["significant"] and v["effect"] == "unexplained" and not v["form_residual"] and v["reduction"] < 0.6


_FAMILIES: dict = {}


def _verdicts_with_object_gap(H, sig, om, harmonics, obj_after, cfg=CFG, obj_before=5.0, plate=None, camera=None):
    """Stage verdicts with an object-stage gap of RMS z ``obj_before`` in every run (or per run, a sequence; or
    each run's six object z, (runs, 6)) and one object candidate ("adhesion") that leaves RMS z ``obj_after``; the
    runs' measured plate harmonics ratio is ``harmonics``, ``plate`` sets other measured-plate fields per run
    ({field: values}); ``camera``: each run's object z (runs, 6) under a camera_latency candidate (no ground
    truth: no sensing statistics)."""
    from peel_ros.core.gap.fit import Candidate, _stage_verdicts
    R = len(om)
    key = (H.tobytes(), sig.tobytes(), om.tobytes())
    if key not in _FAMILIES:   # the actuation family's fit is the slow part: once per arm
        _FAMILIES[key] = _family(H, sig, om)
    fam, runs, act_z = _FAMILIES[key]
    runs = [SimpleNamespace(**vars(r)) for r in runs]
    for r, h in zip(runs, harmonics):
        r.plate_harmonic_accel = h
    for k, vals in (plate or {}).items():
        for r, v in zip(runs, vals):
            setattr(r, k, v)
    before = np.asarray(obj_before, float)
    before = np.broadcast_to(before, (R,) if before.ndim < 2 else before.shape)
    z = lambda i, Hp, o: {"actuation": act_z(i, Hp), "object_dynamics": np.full(6, o), "sensing": np.zeros(0)}
    cands = {"none": Candidate("none", "-", [z(i, np.ones(4), before[i]) for i in range(R)], None, None, [None] * R,
                               [])}
    for name in ("command_latency", "actuator_lag"):
        form = "delay" if name == "command_latency" else fam["servo_form"]
        f = fam["forms"][form]
        c = Candidate(name, "actuation", [z(i, f["loo"][i].H(om[i], runs[i].c_cmd), before[i]) for i in range(R)],
                      None,
                      f["full"]["model"], list(f["loo"]), f["boot"])
        c.form = form
        cands[name] = c
    after = np.broadcast_to(np.asarray(obj_after, float), before.shape)
    cands["adhesion"] = Candidate("adhesion", "object_dynamics", [z(i, np.ones(4), after[i]) for i in range(R)],
                                  None, None, [None] * R, [])
    if camera is not None:
        cands["camera_latency"] = Candidate("camera_latency", "sensing", [z(i, np.ones(4), camera[i]) for i in range(R)],
                                            None, 0.005, [0.005] * R, [], form="delay")
    return _stage_verdicts(cands, {}, cfg, fam, runs, om, _off(runs, cfg))


def test_an_object_gap_no_effect_explains_is_put_on_a_servo_that_shakes_the_plate():
    from dataclasses import replace
    om = np.array([1.6, 1.9, 2.2, 2.5, 2.8]) * WN
    H, sig = _noisy_H(SV.ServoModel("first_order", 0.0, ((0.004,),) * 4), om, seed=4)
    shaken, smooth = [3.0] * 5, [0.1] * 5
    v = _verdicts_with_object_gap(H, sig, om, shaken, obj_after=4.8)
    assert v["actuation"]["effect"] == "actuator_lag"
    assert v["object_dynamics"]["effect"] == "none" and v["object_dynamics"]["attributed_to"] == "actuation"
    assert v["object_dynamics"]["significant"]                  # the gap itself is still reported
    # a smooth plate, a plate shaken in only 2 of 5 runs, the rule switched off: the gap stays unexplained
    for h, cfg in ((smooth, CFG), ([3.0, 3.0, 0.1, 0.1, 0.1], CFG), (shaken, replace(CFG, attribute_plate_harmonics=False)),
                   ([float("nan")] * 5, CFG)):
        v = _verdicts_with_object_gap(H, sig, om, h, obj_after=4.8, cfg=cfg)
        assert v["object_dynamics"]["effect"] == "unexplained" and v["object_dynamics"]["attributed_to"] is None
    # an object effect that explains the gap is named even on a shaken plate
    v = _verdicts_with_object_gap(H, sig, om, shaken, obj_after=1.0)
    assert v["object_dynamics"]["effect"] == "adhesion" and v["object_dynamics"]["attributed_to"] is None
    # no actuation effect named (an ideal arm): nothing to put the gap on
    v = _verdicts_with_object_gap(np.ones((5, 4), complex), sig, om, shaken, obj_after=4.8)
    assert v["actuation"]["effect"] == "none" and v["object_dynamics"]["effect"] == "unexplained"
    # shaken in 3 of 5 runs, the gap only there: the actuation's; the other two carrying it too: unexplained
    part = [3.0, 3.0, 3.0, 0.1, 0.1]
    v = _verdicts_with_object_gap(H, sig, om, part, obj_after=4.8, obj_before=[5.0, 5.0, 5.0, 0.8, 0.8])
    assert v["object_dynamics"]["attributed_to"] == "actuation"
    assert v["object_dynamics"]["attributed_runs"] == ["b#0", "b#1", "b#2"]
    v = _verdicts_with_object_gap(H, sig, om, part, obj_after=4.8)
    assert v["object_dynamics"]["effect"] == "unexplained" and v["object_dynamics"]["attributed_to"] is None


def test_an_object_gap_is_put_on_joints_that_tilt_or_yaw_the_plate_where_the_others_carry_none():
    """A plate the object stage does not simulate as measured: a mean tilt about the bar, a yaw of the bar, a
    motion across it (joints that do not follow alike). Only where the runs it simulates faithfully carry no
    object gap of their own."""
    from peel_ros.core.gap.fit import plate_off_model
    om = np.array([1.6, 1.9, 2.2, 2.5, 2.8]) * WN
    H, sig = _noisy_H(SV.ServoModel("first_order", 0.0, ((0.004,),) * 4), om, seed=4)
    smooth = [0.1] * 5
    gap = [0.8, 0.8, 5.0, 5.0, 5.0]
    for field, off, why in (("plate_yaw_deg", 0.3, "yaw"), ("plate_theta_offset_deg", -1.2, "theta_offset"),
                            ("plate_lateral_mm", 0.8, "lateral")):
        plate = {field: [0.0, 0.0, off, off, off]}
        v = _verdicts_with_object_gap(H, sig, om, smooth, obj_after=4.8, obj_before=gap, plate=plate)
        od = v["object_dynamics"]
        assert od["effect"] == "none" and od["attributed_to"] == "actuation" and od["significant"], field
        assert od["attributed_because"] == [why] and od["attributed_runs"] == ["b#2", "b#3", "b#4"]
        # the runs on the model carry a gap too: the object stage stays unexplained
        v = _verdicts_with_object_gap(H, sig, om, smooth, obj_after=4.8, obj_before=[3.5, 3.5, 5, 5, 5],
                                      plate=plate)
        assert v["object_dynamics"]["effect"] == "unexplained", field
    # within the tolerance at which a measured plate counts as the commanded one: on the model
    tol = CFG.snap_amplitude_frac * 10.0
    plate = {"plate_yaw_deg": [0.9 * tol] * 5, "plate_theta_offset_deg": [-0.9 * tol] * 5,
             "plate_lateral_mm": [0.09] * 5}
    v = _verdicts_with_object_gap(H, sig, om, smooth, obj_after=4.8, obj_before=gap, plate=plate)
    assert v["object_dynamics"]["effect"] == "unexplained"
    r = SimpleNamespace(plate_harmonic_accel=float("nan"), amplitude_deg=10.0, linear_amplitude_mm=3.0,
                        plate_theta_offset_deg=1.1 * tol, plate_yaw_deg=1.1 * tol, plate_lateral_mm=0.2)
    assert plate_off_model(r, CFG) == ["theta_offset", "yaw", "lateral"]


def test_the_runs_on_the_model_are_judged_with_the_camera_the_sensing_stage_names():
    """Without ground truth a camera's stamp offset shows in the object's cycle statistics of every run. Where the
    sensing stage names it, the runs on the model are judged with it taken out: their gap is the camera's, and the
    off-model runs' rest is put on the actuation; a camera that removes nothing leaves the stage unexplained."""
    om = np.array([1.6, 1.9, 2.2, 2.5, 2.8]) * WN
    H, sig = _noisy_H(SV.ServoModel("first_order", 0.0, ((0.004,),) * 4), om, seed=4)
    c, rest, left = 3.5, 10.0, 0.3
    on = [0.0, 0.0, rest, rest, rest]      # runs 0, 1 on the model: only the camera's cycle part
    before = np.array([[r, -r, c, -c, c, -c] for r in on])
    cam = np.array([[r, -r, left, -left, left, -left] for r in on])
    plate = {"plate_yaw_deg": [0.0, 0.0, 0.3, 0.3, 0.3]}
    v = _verdicts_with_object_gap(H, sig, om, [0.1] * 5, obj_after=before, obj_before=before, plate=plate, camera=cam)
    assert v["actuation"]["effect"] == "actuator_lag" and v["sensing"]["effect"] == "camera_latency"
    od = v["object_dynamics"]
    assert od["effect"] == "none" and od["attributed_to"] == "actuation"
    assert od["attributed_runs"] == ["b#2", "b#3", "b#4"]
    # the same gaps, a camera candidate that removes nothing: not named, and the on-model runs' own gap stands
    v = _verdicts_with_object_gap(H, sig, om, [0.1] * 5, obj_after=before, obj_before=before, plate=plate,
                                  camera=before)
    assert v["sensing"]["effect"] == "none" and v["object_dynamics"]["effect"] == "unexplained"


def test_both_actuation_ends_are_named_best_fitting_first():
    """A lead-lag whose lead cancels part of its delay's lag: the phase shares put it between the ends (both are
    named), and the first name is the end that fits held out (the servo), not the one the shares lean to."""
    om = np.array([1.6, 1.9, 2.2, 2.5, 2.8]) * WN
    true = SV.ServoModel("lead_lag+delay", 0.005, ((0.003, 0.006),) * 4)
    H, sig = _noisy_H(true, om, sig=0.001, seed=5)
    assert 0.5 < SV.delay_share(true, om, np.array([[0.0076, 0.015, 0.0076, 0.17]])) < 0.75
    v = _verdicts_with_object_gap(H, sig, om, [0.1] * 5, obj_after=5.0, obj_before=1.0)
    a = v["actuation"]
    assert a["form"].startswith("lead_lag") and a["dominant"] == "both"
    assert a["effects"] == ["actuator_lag", "command_latency"] and a["effect"] == "actuator_lag"


def test_a_weak_object_gap_beside_a_named_servo_is_not_flagged_by_an_improvement_alone():
    from dataclasses import replace
    om = np.array([1.6, 1.9, 2.2, 2.5, 2.8]) * WN
    H, sig = _noisy_H(SV.ServoModel("first_order", 0.0, ((0.004,),) * 4), om, seed=4)
    smooth = [0.1] * 5
    # object RMS z 1.8 (below significant_gap 2), lowered to 0.8 by a candidate: an improvement of 2.6 in mean z^2
    v = _verdicts_with_object_gap(H, sig, om, smooth, obj_after=0.8, obj_before=1.8)
    assert v["actuation"]["effect"] == "actuator_lag"
    assert v["object_dynamics"]["effect"] == "none" and not v["object_dynamics"]["significant"]
    assert v["object_dynamics"]["best_candidate"] == "adhesion"
    # the same improvement with an ideal arm, or with the rule off, flags and names it
    for h, cfg in ((np.ones((5, 4), complex), CFG), (H, replace(CFG, object_improvement_beside_actuation=True))):
        v = _verdicts_with_object_gap(h, sig, om, smooth, obj_after=0.8, obj_before=1.8, cfg=cfg)
        assert v["object_dynamics"]["effect"] == "adhesion" and v["object_dynamics"]["significant"]
    # beside the servo, an object gap above significant_gap is still named
    v = _verdicts_with_object_gap(H, sig, om, smooth, obj_after=0.8, obj_before=2.5)
    assert v["actuation"]["effect"] == "actuator_lag" and v["object_dynamics"]["effect"] == "adhesion"


def _camera_beside_an_unexplained_rest(cyc_before, cyc_after, rest=5.0, cfg=CFG):
    """Stage verdicts without ground truth: every run's object statistics carry z ``rest`` on omega_B and drift
    (what no candidate removes) and ``cyc_before`` on the four cycle components, which a camera latency fitted on
    top brings to ``cyc_after``; an object effect that changes nothing competes. No actuation family."""
    from peel_ros.core.gap.fit import Candidate, _stage_verdicts
    om = np.array([1.6, 1.9, 2.2, 2.5, 2.8]) * WN
    R = len(om)
    _, runs, act_z = _family(np.ones((R, 4), complex), np.full((R, 4), 0.004), om)
    for r in runs:
        r.plate_harmonic_accel = 0.1

    def z(c):
        return [{"actuation": act_z(i, np.ones(4)), "object_dynamics": np.array([rest, -rest] + [c, -c, c, -c]),
                 "sensing": np.zeros(0)} for i in range(R)]
    cands = {"none": Candidate("none", "-", z(cyc_before), None, None, [None] * R, []),
             "camera_latency": Candidate("camera_latency", "sensing", z(cyc_after), None, 0.005, [0.005] * R, [],
                                         form="delay"),
             "adhesion": Candidate("adhesion", "object_dynamics", z(cyc_before), None, None, [None] * R, [])}
    return _stage_verdicts(cands, {}, cfg, None, runs, om, _off(runs, cfg))


def test_a_camera_latency_is_named_on_the_cycle_statistics_beside_an_unexplained_object_rest():
    # the camera removes the whole cycle part (z 4 -> 0.5) but omega_B and drift keep z 5: over all six object
    # statistics it removes 58 % of the excess (< 60 %), so only the cycle statistics can show it
    v = _camera_beside_an_unexplained_rest(4.0, 0.5)
    assert v["sensing"]["effect"] == "camera_latency" and v["sensing"]["tested_on"] == "cycle statistics"
    assert v["sensing"]["gap_before"] == pytest.approx(4.0) and v["sensing"]["gap_after"] == pytest.approx(0.5)
    assert v["object_dynamics"]["effect"] == "unexplained"
    assert v["_object_side"]["chosen"] == "camera_latency"
    # switched off, a camera that leaves the cycle part standing, or a cycle part within the scatter: not named
    for args, cfg in (((4.0, 0.5), replace(CFG, camera_on_cycle_statistics=False)), ((4.0, 3.5), CFG),
                      ((1.8, 0.5), CFG)):
        v = _camera_beside_an_unexplained_rest(*args, cfg=cfg)
        assert v["sensing"]["effect"] == "none" and "tested_on" not in v["sensing"], (args, cfg)
    # where the whole object side is explained (the rest within the scatter) the ordinary test names it
    v = _camera_beside_an_unexplained_rest(4.0, 0.5, rest=0.8)
    assert v["sensing"]["effect"] == "camera_latency" and "tested_on" not in v["sensing"]
    assert v["object_dynamics"]["effect"] == "none"


def test_a_camera_named_on_the_cycle_statistics_ties_only_with_what_explains_those():
    from peel_ros.core.gap.fit import _cycle_z, _excesses, _ties
    R = 5
    rng = np.random.default_rng(5)
    boots = [rng.integers(0, R, R) for _ in range(200)]

    def z(rest, cyc):
        return [{"object_dynamics": np.array([rest, -rest, cyc, -cyc, cyc, -cyc]) * (1 + 0.1 * i)} for i in range(R)]
    # over the whole object side the compliance leaves exactly the camera's excess (2 x 9 + 4 x 8.25 = 2 x 25 + 4 x
    # 0.25), but on the cycle statistics it leaves z 2.9 where the camera leaves 0.5; the adhesion leaves the
    # camera's cycle part and a little more of the rest
    zs = {"camera_latency": z(5.0, 0.5), "plate_compliance": z(3.0, math.sqrt(8.25)), "adhesion": z(5.0, 0.6)}
    names = list(zs)
    assert _ties(*_excesses(zs, boots), "camera_latency", names, CFG) == ["plate_compliance"]
    assert _ties(*_excesses({n: _cycle_z(v) for n, v in zs.items()}, boots), "camera_latency", names,
                 CFG) == ["adhesion"]


def test_the_summary_says_which_stage_stays_unexplained_beside_a_named_one():
    from peel_ros.core.gap.fit import _summary
    where = {"object_dynamics": {"onset_ratio": None, "ratio_range": None}, "actuation": {"runs": []}}
    st = {"actuation": {"effect": "none"}, "sensing": {"effect": "camera_latency", "form": "delay"},
          "object_dynamics": {"effect": "unexplained"}}
    u = {"omega_rms_deg_s": 20.0}
    text = _summary("camera_latency", "camera_latency", [], 2.9, {"camera_latency": 2.1}, {"camera_latency": 0.5},
                    {}, where, u, u, CFG, st, {"effects": ["camera_latency"]}, 2.1)
    assert text.startswith("camera_latency explains part of the gap")
    assert "the object dynamics stage's gap stays unexplained" in text
    st["object_dynamics"] = {"effect": "none"}
    text = _summary("camera_latency", "camera_latency", [], 2.9, {"camera_latency": 1.1}, {"camera_latency": 0.9},
                    {}, where, u, u, CFG, st, {"effects": ["camera_latency"]}, 1.1)
    assert text.startswith("camera_latency explains the gap") and "stays unexplained" not in text


def test_report_values_are_rounded_to_their_uncertainty_and_never_print_long_zeros():
    from peel_ros.core.gap.report import fmt_params
    from peel_ros.core.report.numbers import with_uncertainty as fmt_value
    assert fmt_value(20.43, 0.8, "ms") == "20.4 ± 0.8 ms"
    assert fmt_value(5.951, 0.128, "ms") == "5.95 ± 0.13 ms"
    assert fmt_value(None) == "not identifiable"
    # a delay fitted to zero with a vanishing uncertainty: three decimals at most
    assert fmt_value(3.3e-19, 3.7e-13, "ms") == "0.000 ms (± < 0.001 ms)"
    # parameters the data do not determine are said once per reason, their joints grouped
    why = "the data do not constrain it (too few frequency points for the form)"
    un = dict(value=None, uncertainty=None, unit="Hz", identifiable=False, note=why)
    ps = {"delay": dict(value=1.41, uncertainty=0.08, unit="ms", identifiable=True, note="")}
    for j in range(1, 5):
        ps[f"f_n_joint{j}"] = un
        ps[f"damping_ratio_joint{j}"] = dict(un, unit="1")
    assert fmt_params(ps) == f"delay 1.41 ± 0.08 ms; f_n and damping ratio of joints 1-4: not identifiable, {why}"
    ps["f_n_joint4"] = dict(value=9.1, uncertainty=0.2, unit="Hz", identifiable=True, note="")
    assert fmt_params(ps) == (f"delay 1.41 ± 0.08 ms; joint4: f_n 9.1 ± 0.2 Hz; f_n of joints 1-3: not identifiable, "
                              f"{why}; damping ratio of joints 1-4: not identifiable, {why}")
    # a lead-lag's parameters whose SE exceeds half their value, each its own SE: the reason said once
    from peel_ros.core.gap import servo as SV

    ll = {}
    for j in range(1, 5):
        for k, v, se in (("tau", 3.0, 4259.8 * j), ("t_z", 2.0, 4264.7 * j), ("net_lead", -1.0, 4.9 * j)):
            ok, note = SV.identifiable(f"{k}_s", v * 1e-3, se * 1e-3)
            ll[f"{k}_joint{j}"] = dict(value=None, uncertainty=None, unit="ms", identifiable=ok, note=note, se=se)
    assert fmt_params(ll) == "tau, T_z and net lead of joints 1-4: not identifiable, the SE exceeds half the value"
    mode = dict(value=None, uncertainty=None, unit="", identifiable=True, note="torsional, driven by Theta''")
    assert fmt_params({"mode": mode}) == "mode: torsional, driven by Theta''"
    txt = fmt_params({"delay": dict(value=3.3e-19, uncertainty=3.7e-13, unit="ms", identifiable=True, note="")})
    assert "0000" not in txt and "e-" not in txt
    # a value the form fixes is said to be fixed, not "uncertain"; a wide bootstrap is said to be uncertain
    from peel_ros.core.gap.fit import FIXED_BY_FORM, _grid_parameters
    fixed = dict(value=0.4, uncertainty=None, unit="1", identifiable=False, fixed=True, note=FIXED_BY_FORM)
    wide = dict(value=2.154, uncertainty=1.41, unit="mN per tile", identifiable=False,
                note="bootstrap SD exceeds half the value")
    assert fmt_params({"damping_ratio": fixed}) == "damping ratio 0.400 (fixed by the chosen form, not fitted)"
    assert fmt_params({"adhesion": wide}) == "adhesion 2.2 ± 1.4 mN per tile (uncertain: bootstrap SD exceeds half the value)"
    # a compliance the grid left at the paper's model has no damping ratio or lever to report, only that
    unfitted = _grid_parameters("plate_compliance", 0.0, [0.0, 0.0], "sway")
    assert set(unfitted) == {"f_n", "mode"} and unfitted["f_n"]["value"] is None
    fitted = _grid_parameters("plate_compliance", 0.25, [0.24, 0.26], "compliance")
    assert fitted["damping_ratio"]["note"] == FIXED_BY_FORM and fitted["f_n"]["value"] > 0
    assert fitted["damping_ratio"]["fixed"] and "fixed" not in fitted["f_n"]
    # the paper's zero is not an uncertain fit either; a fitted value is not fixed
    zero = _grid_parameters("adhesion", 0.0, [0.0, 0.0, 0.0], "adhesion")
    assert zero["adhesion"]["fixed"] and fmt_params(zero) == "adhesion 0 mN per tile (zero: the paper's model)"
    some = _grid_parameters("adhesion", 0.004, [0.0039, 0.0041, 0.0040], "adhesion")
    assert not some["adhesion"]["fixed"] and fmt_params(some) == "adhesion 4.00 ± 0.08 mN per tile"


def test_parameter_check_note_says_the_stiffness_factor_and_what_to_do():
    from peel_ros.core.gap.report import parameter_check_note
    pc = dict(k_b_scale=0.56, with_camera=True, heldout_gap=0.631, effect_heldout_gap=0.682, effect="adhesion")
    amb = parameter_check_note(pc, True)
    assert amb.startswith("not named: ") and "stiffness × 0.56 (omega_n × 0.75) and a camera fitted on top" in amb
    assert "RMS z 0.63, against 0.68 for adhesion" in amb and "(peel estimate)" in amb
    clear = parameter_check_note(dict(pc, with_camera=False), False)
    assert clear.startswith("parameter check: ") and "camera" not in clear and "peel estimate" not in clear
    assert parameter_check_note(None, True) == ""


def test_a_staircase_plate_motion_is_told_from_a_smooth_one():
    from peel_ros.core.gap.bags import fit_sinusoid, plate_harmonic_accel
    w, dt = 2.3 * WN, 1 / 500.0
    t = np.arange(0.5, 1.4, dt)
    rng = np.random.default_rng(0)

    def ratio(theta):
        a, _, c, _ = fit_sinusoid(t, theta, w, 0.0)
        return plate_harmonic_accel(t, theta, w, 0.0, a, c)

    smooth = -0.17 * np.sin(w * t) + rng.normal(0, 1e-4, len(t))   # a servo's output with encoder noise
    assert ratio(smooth) < 0.3
    # the command held at 100 Hz and then a 3 ms first-order lag (sampled exactly, no noise)
    T, tau = 0.01, 0.003
    held = -0.17 * np.sin(w * (np.floor(t / T) * T))
    lagged = np.empty_like(held)
    y, k = held[0], dt / tau
    for i, u in enumerate(held):
        y += (u - y) * (1 - math.exp(-k))
        lagged[i] = y
    assert ratio(lagged) > 1.0
    assert math.isnan(plate_harmonic_accel(t[:3], smooth[:3], w, 0.0, 0.0, 0.1j))


def test_sim_robot_tracker_needs_its_frame_rate_and_the_fast_renderer():
    """sim_robot carries the effects file's tracker only where its gains mean what they were fitted as: at the
    fitted frame rate, drawn by the renderer that can show the object where the tracker reports it."""
    from peel_ros.core.vision.camera import CameraConfig
    from peel_ros.nodes.sim_robot import SimRobot
    from peel_ros.sim.world import WorldConfig

    d = json.loads(json.dumps(GOOD))
    d["sensing"] = {"effect": "camera_latency", "form": "tracker",
                    "parameters": {"tracking_index": 1.4, "frame_rate_hz": 60.0}}
    sens = parse_effects(d).sensing
    tr = SimRobot._make_tracker(sens, CameraConfig(rate_hz=60.0), WorldConfig())
    assert (tr.alpha, tr.beta) == pytest.approx(sens.tracker_gains())
    with pytest.raises(ConfigError, match="frame_rate_hz is 60 Hz but camera_rate_hz is 30"):
        SimRobot._make_tracker(sens, CameraConfig(rate_hz=30.0), WorldConfig())
    with pytest.raises(ConfigError, match="needs the fast renderer"):
        SimRobot._make_tracker(sens, CameraConfig(rate_hz=60.0), WorldConfig(renderer="tiny"))
    assert SimRobot._make_tracker(parse_effects(GOOD).sensing, CameraConfig(rate_hz=60.0), WorldConfig()) is None
    # the frame path: the snapshot drawn is the one displaced to the tracker's pose (a stand-in world)
    from peel_ros.sim.world import displace_snapshot

    x = np.array([[0.01, 0.0, 0.3], [-0.01, 0.0, 0.3], [0.0, 0.01, 0.3]])
    snap = ((0.0, 0.0, 0.3), (0.0, 0.0, 0.0, 1.0), x, np.tile([0.0, 0.0, 0.0, 1.0], (3, 1)))
    poses = iter([(0.0, 0.0, 0.0), (0.001, 0.0, 0.0)])
    world = SimpleNamespace(camera_snapshot=lambda: snap, object_pose=lambda: next(poses))
    node = SimpleNamespace(world=world, _tracker=tr)
    SimRobot._tracked_snapshot(node, 0.0)
    got = SimRobot._tracked_snapshot(node, 1 / 60)
    seen = (sens.tracker_gains()[0] * 0.001, 0.0, 0.0)   # the first update moves alpha of the residual
    assert got[2] == pytest.approx(displace_snapshot(snap, (0.001, 0.0, 0.0), seen)[2])
    assert not np.allclose(got[2], x)


def test_sensing_shrinkage_tells_a_late_camera_from_one_that_changes_the_cycle_amplitude():
    """The sensing stage's figures: a stamp offset d shows as timing d and no amplitude error, a gain on the cycle
    motion (a filter, jitter, a plate transform's leak) as an amplitude error and no timing, a roll leak only in the
    error across the bar."""
    from peel_ros.core.gap.fit import _amplitude_pct, _timing_ms

    om = np.array([1.7, 2.1, 2.6]) * WN
    ref = [dict(cx_re=1.2 * math.cos(p), cx_im=1.2 * math.sin(p)) for p in (0.3, 1.1, -0.7)]
    look = lambda h: [dict(cx_re=(complex(m["cx_re"], m["cx_im"]) * h(w)).real,
                           cx_im=(complex(m["cx_re"], m["cx_im"]) * h(w)).imag) for m, w in zip(ref, om)]
    late = look(lambda w: np.exp(-1j * w * 0.012))
    assert _timing_ms(late, ref, om) == pytest.approx(12.0, rel=1e-6)
    assert _amplitude_pct(late, ref) == pytest.approx(0.0, abs=1e-9)
    louder = look(lambda w: 1.15)
    assert _amplitude_pct(louder, ref) == pytest.approx(15.0, rel=1e-6)
    assert _timing_ms(louder, ref, om) == pytest.approx(0.0, abs=1e-9)
    # a roll leak moves the motion across the bar only: the figures along it stay, the one across shows it
    from peel_ros.core.gap.fit import _across_mm

    ref2 = [dict(m, cy_re=0.4, cy_im=-0.2) for m in ref]
    rolled = [dict(m, cy_re=m["cy_re"] + 0.3, cy_im=m["cy_im"] - 0.4) for m in ref2]
    assert _across_mm(rolled, ref2) == pytest.approx(0.5, rel=1e-9) and _across_mm(ref2, ref2) == 0.0
    assert _amplitude_pct(rolled, ref2) == 0.0 and _timing_ms(rolled, ref2, om) == 0.0


def test_log_scaled_camera_parameters_are_given_only_when_their_bootstrap_agrees_within_the_factor():
    """The tracking index and the plate transform's rate span decades: their spread is judged on a log scale
    (a factor 2 and 1.5), and where the draws disagree by more no value is reported, only the raw fit."""
    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.gap.fit import _grid_parameters

    rate = lambda r: SN.CameraFit("interpolated", 0.0, tf_rate_hz=r)
    tight = _grid_parameters("camera_latency", rate(50.0), [rate(r) for r in (48.0, 50.0, 52.0)], "interpolated")
    tr = tight["transform_rate"]
    assert tr["identifiable"] and tr["value"] == 50.0 and tr["unit"] == "Hz" and "delay" not in tight
    assert tr["uncertainty"] == pytest.approx(np.std([48.0, 50.0, 52.0]))
    loose = _grid_parameters("camera_latency", rate(50.0), [rate(r) for r in (20.0, 50.0, 120.0)], "interpolated")
    lr = loose["transform_rate"]
    assert not lr["identifiable"] and lr["value"] is None and lr["uncertainty"] is None and lr["fitted_value"] == 50.0
    assert lr["note"] == "bootstrap spread exceeds a factor 1.5"
    trk = lambda lam: SN.CameraFit("tracker", 0.0, 0.0, lam, 1 / 60)
    lam = _grid_parameters("camera_latency", trk(1.3), [trk(x) for x in (0.9, 1.3, 1.8)], "tracker")
    assert lam["tracking_index"]["identifiable"] and lam["alpha"]["identifiable"]      # within a factor 2
    wide = _grid_parameters("camera_latency", trk(1.3), [trk(x) for x in (0.1, 1.3, 20.0)], "tracker")
    assert wide["tracking_index"]["value"] is None and wide["beta"]["value"] is None
    assert wide["tracking_index"]["note"] == "bootstrap spread exceeds a factor 2"


def test_scale_form_fits_a_camera_whose_geometry_is_off_in_the_time_domain():
    """A camera whose image scale is off (a mis-measured height, an uncalibrated lens) reports every position scaled
    by s: the held-out choice keeps the scale form over every other (they lag or add, none scales without a lag),
    the fit recovers s, the drift is scaled with the cycle motion, and an exact camera is left to the simplest
    form with nothing gained. The effects file carries s, and sim_robot's camera shows the pose scaled."""
    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.gap.fit import shifted
    from peel_ros.core.vision.camera import CameraConfig
    from peel_ros.nodes.sim_robot import SimRobot
    from peel_ros.sim.world import WorldConfig

    rng, fps = np.random.default_rng(13), 60.0
    for s in (0.93, 1.06, 1.0):
        C_obs, C_ref, w, per = _plate_frame_camera(rng, fps, 0.15, lambda _: lambda X, t: 0.0 * t)
        C_obs = C_obs + (s - 1.0) * C_ref          # the noise-free part scaled, the noise as it was
        per = {f: _heldout_per_run(f, PLATE_OM, C_obs, C_ref, w, 1 / fps, PLATE_BX) for f in SN.FORMS}
        f = SN.fit_camera("scale", PLATE_OM, C_obs, C_ref, w, 1 / fps)
        assert f.scale == pytest.approx(s, abs=0.005) and float(f) == 0.0
        if s == 1.0:
            assert SN.choose_form(per, CFG) == "delay"
            continue
        assert SN.choose_form(per, CFG) == "scale", {k: v.mean() for k, v in per.items()}
        assert min(v.mean() for k, v in per.items() if k != "scale") > 3 * per["scale"].mean()
    model = {"drift_mm": 4.0, "drift_mm_var": 0.25, "cx_re": 1.0, "cx_im": 0.5, "cy_re": 0.0, "cy_im": 0.2}
    m = shifted(model, PLATE_OM[0], SN.CameraFit("scale", 0.0, scale=0.9), 3.0)
    assert (m["drift_mm"], m["drift_mm_var"], m["cx_re"], m["cx_im"], m["cy_im"]) == pytest.approx(
        (3.6, 0.2025, 0.9, 0.45, 0.18))
    d = json.loads(json.dumps(GOOD))
    d["sensing"] = {"effect": "camera_latency", "form": "scale", "parameters": {"image_scale": 0.953}}
    ef = parse_effects(d)
    assert ef.sensing.image_scale == 0.953 and parse_effects(effects_to_dict(ef)) == ef
    sc = SimRobot._make_tracker(ef.sensing, CameraConfig(rate_hz=30.0), WorldConfig())
    assert np.allclose(sc.step(0.1, (0.01, -0.02, 1.3)), (0.00953, -0.01906, 1.3))
    with pytest.raises(ConfigError, match="needs the fast renderer"):
        SimRobot._make_tracker(ef.sensing, CameraConfig(rate_hz=60.0), WorldConfig(renderer="tiny"))
    d["sensing"]["parameters"]["image_scale"] = 1.4
    with pytest.raises(ConfigError, match=r"sensing\.parameters\.image_scale: 1.4 is outside"):
        parse_effects(d)


def test_marker_form_fits_a_pose_that_follows_a_point_off_the_sheets_centre_in_the_time_domain():
    """A pose that follows a point off the sheet's centre and fixed on it (a tag stuck on by hand), p + R(yaw) o,
    leaves omega_B and the cycle motion as they were (its slow turn leaks under 0.1 mm into the cycle's fit), but
    the drift's vector between the statistics' two windows gains o du, du = <e^(i yaw)>_end - <e^(i yaw)>_start
    (sensing.drift_turn, whose vector is the statistics' drift). The camera family keeps the marker form over every
    other (none moves the drift of a sheet that stays put) and its measure, the part of the pose's path that turns
    with the yaw (sensing.path_terms), recovers o; with no offset it is not kept, nor where the sheet only walks
    further than the model's in each run (along a line: no part of its path turns with the yaw). The effects file carries r in mm and its angle, and sim_robot's camera
    reports the point."""
    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.gap import stages as S
    from peel_ros.core.gap.fit import CameraData, _camera_family, object_z, shifted
    from peel_ros.core.vision.camera import CameraConfig
    from peel_ros.nodes.sim_robot import SimRobot
    from peel_ros.sim.world import WorldConfig

    rng, fps, noise = np.random.default_rng(15), 60.0, 0.15
    om = PLATE_OM
    omega_b = np.radians([70.0, 95.0, 120.0, 150.0, 185.0])     # sliding sheets: they turn 60-170 deg in the window
    t = np.arange(-0.3, CFG.sim_duration_s + 1e-9, 1 / fps)
    tm = np.clip(t, 0.0, None)
    for case, r_m, extra_walk_mm in (("marker", 0.006, 0.0), ("none", 0.0, 0.0), ("walks further", 0.0, 4.0)):
        o = r_m * np.exp(1j * rng.uniform(0, 2 * np.pi))
        real, models = [], []
        for i, wk in enumerate(om):
            yaw = rng.uniform(0, 2 * np.pi) + omega_b[i] * tm + rng.normal(0, 0.002, len(t))
            c = np.exp(1j * rng.uniform(0, 2 * np.pi, 2)) * 1.5e-3
            head = np.exp(1j * rng.uniform(0, 2 * np.pi))
            walk = 1e-3 * rng.uniform(0.3, 1.0) * head * tm
            ph = tm * wk
            cyc = np.imag(c[0] * np.exp(1j * ph)) + 1j * np.imag(c[1] * np.exp(1j * ph))
            p, p_real = walk + cyc, walk * (1 + extra_walk_mm * rng.uniform(0.8, 1.5) / abs(walk[-1] * 1e3)) + cyc
            p_obs = p_real + o * np.exp(1j * yaw) + 1e-3 * (rng.normal(0, noise, len(t)) + 1j * rng.normal(0, noise,
                                                                                                          len(t)))
            st = lambda q: S.object_stats(t, q.real, q.imag, yaw, wk, 0.0, CFG.settle_s, CFG.sim_duration_s,
                                          CFG.drift_tail_s)
            turn = SN.drift_turn(t, p_obs.real, p_obs.imag, yaw, CFG.sim_duration_s, CFG.drift_tail_s)
            terms = SN.path_terms(t, p_obs.real, p_obs.imag, yaw, wk, CFG.settle_s, CFG.sim_duration_s)
            rr, mm = dict(st(p_obs), drift_turn=turn, path_terms=terms), st(p)
            # the part of the path that turns with the yaw is the offset (mm), a line's none, to the noise's 3 SD: the
            # noise weighs on runs that turn little (terms[1], what of the turn a line and the cycle leave, small)
            assert abs(terms[0] / terms[1] - 1e3 * o) < 3 * noise * math.sqrt(2 / terms[1])
            # the drift's vector is the statistics' drift, moved by o du
            assert abs(turn[0]) == pytest.approx(rr["drift_mm"], rel=1e-12)
            tail = (t >= CFG.sim_duration_s - CFG.drift_tail_s) & (t <= CFG.sim_duration_s + 1e-9)   # object_stats'
            u = np.exp(1j * yaw)
            assert turn[1] == pytest.approx(u[tail].mean() - u[t < 0].mean())
            d_vec = 1e3 * (p_real[tail].mean() - p_real[t < 0].mean() + o * turn[1])
            assert turn[0] == pytest.approx(d_vec, abs=0.2)       # the noise: 0.05 mm SD
            assert rr["omega_deg_s"] == pytest.approx(mm["omega_deg_s"], abs=0.5)
            for k in ("cx_re", "cx_im", "cy_re", "cy_im"):   # the slow turn's leak into the fit: under 0.1 mm
                assert rr[k] == pytest.approx(mm[k], abs=0.2)
            model = {k: mm[k] for k in S.OBJ_STATS}
            model.update({k + "_var": 0.01 for k in S.OBJ_STATS}, phase="sliding", n=CFG.seeds)
            real.append(rr)
            models.append(model)
        base_z = lambda i, model=None, Hp=None, d_cam=0.0: {"object_dynamics": object_z(real[i], model, CFG,
                                                                                        CFG.seeds)}
        boots = [rng.integers(0, len(om), len(om)) for _ in range(20)]
        cd = CameraData(real, [None] * len(om), om, 1 / fps, PLATE_BX, np.full(len(om), -0.17 + 0j), boots, base_z,
                        CFG)
        fam = _camera_family(models, cd)
        gaps = {f["form"]: f["heldout_gap"] for f in fam["forms"]}
        if case != "marker":
            assert fam["form"] != "marker", (case, gaps)
            continue
        assert fam["form"] == "marker", gaps
        assert min(g for f, g in gaps.items() if f != "marker") > 3 * gaps["marker"]
        f = fam["full"]
        assert f == SN.fit_marker([r["path_terms"] for r in real], range(len(om)))   # the same on any model
        assert f.marker_m == pytest.approx(r_m, rel=0.1)
        assert abs(np.angle(SN.marker_offset(f) / o, deg=True)) < 10.0
        assert float(f) == 0.0 and SN.camera_H(1.0, f) == 1.0
    with pytest.raises(ValueError, match="marker form is measured on the runs' paths"):
        SN.fit_camera("marker", om, np.ones((5, 2)), np.ones((5, 2)), np.ones((5, 2)), 1 / fps)
    # the model through the camera: the run's own drift is the measured one less the offset's turn (6 - 3 mm here),
    # which the model's is held against; the cycle motion as it was
    model = {"drift_mm": 4.0, "drift_mm_var": 0.25, "cx_re": 1.0, "cx_im": 0.5, "cy_re": 0.0, "cy_im": 0.2}
    m = shifted(model, om[0], SN.CameraFit("marker", 0.0, marker_m=0.003), 3.0, -0.17 + 0.05j, (6.0 + 0j, 1.0 + 0j))
    assert (m["drift_mm"], m["drift_mm_var"], m["cx_re"], m["cy_im"]) == pytest.approx((7.0, 0.25, 1.0, 0.2))
    d = json.loads(json.dumps(GOOD))
    d["sensing"] = {"effect": "camera_latency", "form": "marker",
                    "parameters": {"marker_offset_mm": 6.5, "marker_angle_deg": 30.0}}
    ef = parse_effects(d)
    assert ef.sensing.marker_offset_mm == 6.5 and parse_effects(effects_to_dict(ef)) == ef
    mk = SimRobot._make_tracker(ef.sensing, CameraConfig(rate_hz=30.0), WorldConfig())
    a = 1.3 + math.radians(30.0)
    assert np.allclose(mk.step(0.1, (0.01, -0.02, 1.3)), (0.01 + 0.0065 * math.cos(a), -0.02 + 0.0065 * math.sin(a),
                                                         1.3))
    d["sensing"]["parameters"]["marker_offset_mm"] = 25.0
    with pytest.raises(ConfigError, match=r"sensing\.parameters\.marker_offset_mm: 25.0 is outside"):
        parse_effects(d)


def test_roll_form_fits_a_camera_whose_view_moves_with_the_plates_roll_in_the_time_domain():
    """A world-fixed camera whose measure of the position moves with the plate's roll (a raised face through the
    plate plane's homography, a highlight about the camera's foot) shifts the pose across the bar by l Theta(t): the
    held-out choice keeps the roll form over every other (none adds the roll), the fit recovers l with the plate's
    Theta of any phase against X, and the statistics' phase reference of the measured plate (bags.plate_measured)
    is the one the form adds Theta in. The effects file carries l in mm/deg, and sim_robot's camera shifts the
    pose by l times the plate's roll at the frame."""
    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.gap.fit import shifted
    from peel_ros.core.vision.camera import CameraConfig
    from peel_ros.nodes.sim_robot import SimRobot
    from peel_ros.sim.world import WorldConfig

    rng, fps, noise = np.random.default_rng(14), 60.0, 0.15
    t = np.arange(0.0, 4.0, 1 / fps) + rng.uniform(0, 1 / fps)
    for l_m in (-0.012, 0.006):
        C_ref = np.exp(1j * rng.uniform(0, 2 * np.pi, (5, 2))) * 1.5
        C_obs, th_hat = np.zeros_like(C_ref), np.zeros(5, complex)
        for i, wk in enumerate(PLATE_OM):
            # the plate as the joint states give it: X and Theta with phases of their own (X against -Theta by
            # 0-40 deg), the cycle statistics referred to the phase bags.plate_measured gives
            p_x, xph = rng.uniform(0, 2 * np.pi), rng.uniform(0.0, 0.7)
            A = math.radians(rng.uniform(8.0, 12.0))
            X = PLATE_BX[i] * 1e-3 * np.sin(wk * t + p_x)
            Th = -A * np.sin(wk * t + p_x - xph)
            meas, x_ref = B.plate_measured(B.fit_sinusoid(t, Th, wk, 0.0)[2], B.fit_sinusoid(t, X, wk, 0.0)[2])
            assert meas == pytest.approx((math.degrees(A), PLATE_BX[i], math.degrees(xph)), rel=1e-6)
            th_hat[i] = SN.plate_theta_hat(meas)
            t_ref = -x_ref / wk
            ph = wk * (t - t_ref)
            x = np.imag(C_ref[i, 0] * np.exp(1j * ph)) + rng.normal(0, noise, len(t))
            y = np.imag(C_ref[i, 1] * np.exp(1j * ph)) + 1e3 * l_m * Th + rng.normal(0, noise, len(t))
            C_obs[i] = [B.fit_sinusoid(t, x, wk, t_ref)[2], B.fit_sinusoid(t, y, wk, t_ref)[2]]
            # the plate's Theta fundamental in the statistics' reference is plate_theta_hat
            assert B.fit_sinusoid(t, Th, wk, t_ref)[2] == pytest.approx(th_hat[i], abs=1e-9)
        w = np.full(C_ref.shape, 1 / (noise * math.sqrt(2 / (4.0 * fps))) ** 2)
        per = {f: _heldout_per_run(f, PLATE_OM, C_obs, C_ref, w, 1 / fps, PLATE_BX, th_hat) for f in SN.FORMS}
        assert SN.choose_form(per, CFG) == "roll", {k: v.mean() for k, v in per.items()}
        assert min(v.mean() for k, v in per.items() if k != "roll") > 5 * per["roll"].mean()
        f = SN.fit_camera("roll", PLATE_OM, C_obs, C_ref, w, 1 / fps, plate_theta_rad=th_hat)
        assert f.roll_m == pytest.approx(l_m, rel=0.05) and float(f) == 0.0 and SN.camera_H(1.0, f) == 1.0
        along, across = SN.camera_added(PLATE_OM[0], f, PLATE_BX[0], th_hat[0])
        assert along == 0 and across == pytest.approx(1e3 * f.roll_m * th_hat[0])
    with pytest.raises(ValueError, match="roll form needs .*plate_theta_rad"):
        SN.fit_camera("roll", PLATE_OM, C_obs, C_ref, w, 1 / fps)
    assert SN.fit_camera("roll", PLATE_OM, C_ref + 50.0 * th_hat[:, None], C_ref, w, 1 / fps,
                         plate_theta_rad=th_hat).roll_m == SN.ROLL_LEAK_RANGE_M[1]          # clipped: 50 mm/rad
    # the model through the camera: the roll added across the bar, the drift and the motion along it as they were
    model = {"drift_mm": 4.0, "drift_mm_var": 0.25, "cx_re": 1.0, "cx_im": 0.5, "cy_re": 0.0, "cy_im": 0.2}
    m = shifted(model, PLATE_OM[0], SN.CameraFit("roll", 0.0, roll_m=-0.01), 3.0, -0.17 + 0.05j)
    assert (m["drift_mm"], m["cx_re"], m["cx_im"], m["cy_re"], m["cy_im"]) == pytest.approx((4.0, 1.0, 0.5, 1.7, -0.3))
    d = json.loads(json.dumps(GOOD))
    d["sensing"] = {"effect": "camera_latency", "form": "roll", "parameters": {"roll_leak_mm_per_deg": -0.21}}
    ef = parse_effects(d)
    assert ef.sensing.roll_leak_mm_per_deg == -0.21 and parse_effects(effects_to_dict(ef)) == ef
    roll = iter([0.1, -0.2])
    rl = SimRobot._make_tracker(ef.sensing, CameraConfig(rate_hz=30.0), WorldConfig(), plate_roll=lambda: next(roll))
    l_rad = -0.21e-3 * 180 / math.pi
    assert np.allclose(rl.step(0.1, (0.01, -0.02, 1.3)), (0.01, -0.02 + 0.1 * l_rad, 1.3))
    assert np.allclose(rl.step(0.2, (0.01, -0.02, 1.3)), (0.01, -0.02 - 0.2 * l_rad, 1.3))
    with pytest.raises(ConfigError, match="needs the fast renderer"):
        SimRobot._make_tracker(ef.sensing, CameraConfig(rate_hz=60.0), WorldConfig(renderer="tiny"))
    d["sensing"]["parameters"]["roll_leak_mm_per_deg"] = 0.9
    with pytest.raises(ConfigError, match=r"sensing\.parameters\.roll_leak_mm_per_deg: 0.9 is outside"):
        parse_effects(d)
