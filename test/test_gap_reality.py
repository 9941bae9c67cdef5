"""The blind validation's reality (peel_ros.core.reality): kept apart from the library and the nominal force code,
its baseline close to but not equal to the nominal model, and each of its effects doing what its physics says."""
from __future__ import annotations

import ast
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from peel_ros.core.physics.params import DEG, ObjectConfig
from peel_ros.core.reality import effects as RE
from peel_ros.core.reality.cases import envelope
from peel_ros.core.reality.sheet import ContactForms, RealityNumerics, pose_from_tiles, simulate_reality

ROOT = Path(__file__).resolve().parents[1]
REALITY = ROOT / "peel_ros" / "core" / "reality"
FORBIDDEN = ("peel_ros.core.gap.effects", "peel_ros.core.gap.fit", "peel_ros.core.physics.sheet_kernel", "peel_ros.core.physics.sheet")


def _imports(path: Path) -> set[str]:
    """Modules a source file imports (absolute names; relative imports resolved against its package)."""
    tree = ast.parse(path.read_text())
    pkg = ".".join(path.relative_to(ROOT).with_suffix("").parts[:-1])
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = pkg.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1] + ([base] if base else []))
            out.add(base)
            out.update(f"{base}.{a.name}" for a in node.names)  # "from pkg import module"
    return out


def _module_file(name: str) -> Path | None:
    p = ROOT / Path(*name.split("."))
    if p.with_suffix(".py").exists():
        return p.with_suffix(".py")
    if (p / "__init__.py").exists():
        return p / "__init__.py"
    return None


def _closure(files: list[Path]) -> dict[str, set[str]]:
    """peel_ros modules reached from the files (transitively), each with what it imports."""
    seen: dict[str, set[str]] = {}
    todo = list(files)
    while todo:
        f = todo.pop()
        key = str(f)
        if key in seen:
            continue
        seen[key] = _imports(f)
        for name in seen[key]:
            if name.startswith("peel_ros"):
                parts = name.split(".")
                for k in range(1, len(parts) + 1):  # a package's __init__ runs too
                    mf = _module_file(".".join(parts[:k]))
                    if mf is not None and str(mf) not in seen:
                        todo.append(mf)
    return seen


def _violations(graph: dict[str, set[str]]) -> list[str]:
    return [f"{Path(f).relative_to(ROOT)} imports {n}" for f, names in graph.items() for n in names
            if any(n == b or n.startswith(b + ".") for b in FORBIDDEN)]


def test_reality_imports_nothing_from_the_library_effects_or_the_nominal_force_code():
    files = sorted(REALITY.glob("*.py"))
    assert len(files) >= 5
    bad = _violations(_closure(files))
    assert not bad, "\n".join(bad)
    # and at run time: importing the whole reality loads none of them
    code = ("import sys, peel_ros.core.reality.cases, peel_ros.core.reality.effects; "
            f"print([m for m in sys.modules if m in {FORBIDDEN!r}])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_import_check_catches_a_forbidden_import(tmp_path):
    # the checker itself can fail: a module importing the nominal kernel (directly or via a package) is caught
    pkg = ROOT / "peel_ros" / "core" / "reality"
    f = pkg / "_tmp_forbidden_probe.py"
    try:
        f.write_text("from peel_ros.core.physics import sheet_kernel as K\nfrom ..gap.fit import diagnose\n")
        bad = _violations(_closure([f]))
        assert any("sheet_kernel" in b for b in bad) and any("gap.fit" in b for b in bad), bad
    finally:
        f.unlink()


# ---- baseline -----------------------------------------------------------------------------------------------

def _sinusoid_traj(ratio, A_deg=12.0, B_mm=3.0, dur=1.0, dt=2.5e-5, t0=-0.1):
    w = ratio * 10 * math.pi
    t = t0 + np.arange(int(round((dur - t0) / dt)) + 1) * dt
    e = envelope(t, 0.2, 100.0)
    return t, RE.plate_trajectory(t, B_mm * 1e-3 * e * np.sin(w * t), -A_deg * DEG * e * np.sin(w * t))


def _omega_b(t, r, t_from=0.4):
    tt = r["t"] + t[0]
    sel = tt >= t_from
    return float(np.polyfit(tt[sel], r["yaw"][sel], 1)[0] / DEG)


def test_no_effect_baseline_close_to_but_not_the_nominal_model():
    from peel_ros.core.physics.params import PlateMotion, SimConfig
    from peel_ros.core.physics.simulation import simulate

    obj = ObjectConfig()
    t, tr = _sinusoid_traj(1.6)
    r = simulate_reality(obj, tr, seed=101)
    om_r = _omega_b(t, r)
    sim = SimConfig(duration_s=1.0, settle_s=0.4, stop_on_failure=False, seed=101)
    om_n = simulate(obj, PlateMotion(amplitude_deg=12, linear_amplitude_mm=3, omega_p_rad_s=16 * math.pi, ramp_s=0.2),
                    sim, seed=101).omega_b_deg_s
    rel = om_r / om_n - 1.0
    # a structural difference (contact points, friction regularisation, integrator), bounded
    assert 0.003 < abs(rel) < 0.25, (om_r, om_n)
    assert om_r > 30.0


# ---- contact effects against closed forms ---------------------------------------------------------------------

def _accel_traj(ax, az=0.0, dur=0.04, dt=2.5e-5, rest=0.02):
    t = -rest + np.arange(int(round((dur + rest) / dt)) + 1) * dt
    tp = np.clip(t, 0.0, None)
    tr = np.zeros((len(t), 15))
    tr[:, 0], tr[:, 5], tr[:, 10] = 0.5 * ax * tp ** 2, ax * tp, np.where(t > 0, ax, 0.0)
    tr[:, 2], tr[:, 7], tr[:, 12] = 0.5 * az * tp ** 2, az * tp, np.where(t > 0, az, 0.0)
    return t, tr


def _slip_ode(ax, geff, mu_of_v, dur=0.04, n=20000):
    """Slip of a rigid block on a plate accelerating at ax: dv/dt = ax - mu(v) g_eff, x = int v."""
    h = dur / n
    v = x = 0.0
    for _ in range(n):
        a = ax - mu_of_v(v) * geff
        v = max(v + h * a, 0.0)
        x += h * v
    return x


@pytest.mark.parametrize("cf, mu", [
    (ContactForms(), lambda v, N: 0.4),
    (ContactForms(friction="log_strengthening", friction_a=0.08, friction_b=1e-3), lambda v, N: 0.4 * (1 + 0.08 * math.log1p(v / 1e-3))),
    (ContactForms(friction="stribeck_lorentz", friction_a=0.05), lambda v, N: 0.4 + 0.35 / (1 + (v / 0.05) ** 2)),
    (ContactForms(friction="load_dependent", friction_a=0.3), lambda v, N: 0.4 * min(max(N ** -0.3, 0.5), 2.0)),
    (ContactForms(friction="stribeck_exp", friction_a=0.01, friction_b=0.7),
     lambda v, N: 0.4 + 0.35 * math.exp(-((v / 0.01) ** 0.7))),
    # a plate grooved along its x: sliding along the grooves, friction x (1 - a)
    (ContactForms(friction="anisotropic", friction_a=0.2), lambda v, N: 0.4 * 0.8),
])
def test_friction_forms_slide_as_their_law_says(cf, mu):
    obj = ObjectConfig()
    ax, az = 14.0, 4.9   # beyond static friction (mu_s (g + az) = 11 m/s^2): the sheet slides at once
    t, tr = _accel_traj(ax, az)
    r = simulate_reality(obj, tr, cf=cf, seed=0, num=RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0))
    # the sheet lags the plate: its slip (plate frame, -x) after 0.04 s of acceleration
    slip = -(r["x"][-1] - r["x"][np.searchsorted(r["t"] + t[0], 0.0)])
    g = 9.81 + az
    expect = _slip_ode(ax, g, lambda v: mu(v, g / 9.81))
    assert slip == pytest.approx(expect, rel=0.04), (slip, expect)


def test_anisotropic_friction_is_higher_across_the_grooves():
    obj = ObjectConfig()
    ax, az = 14.0, 4.9
    t, tr = _accel_traj(ax, az)
    tr[:, [1, 6, 11]] = tr[:, [0, 5, 10]]   # the same acceleration along the plate's y, across the grooves
    tr[:, [0, 5, 10]] = 0.0
    r = simulate_reality(obj, tr, cf=ContactForms(friction="anisotropic", friction_a=0.2), seed=0,
                         num=RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0))
    slip = -(r["y"][-1] - r["y"][np.searchsorted(r["t"] + t[0], 0.0)])
    assert slip == pytest.approx(_slip_ode(ax, 9.81 + az, lambda v: 0.4 * 1.2), rel=0.04)


def test_adhesion_pulls_the_sheet_into_the_contact():
    obj = ObjectConfig()
    t, tr = _accel_traj(0.0, dur=0.08)
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    m = obj.mass_kg / 52
    z = {}
    for name, cf in (("none", ContactForms()),
                     ("exp", ContactForms(adhesion="exp_decay", adhesion_n=2 * m * 9.81, adhesion_len_m=1e-4)),
                     ("breakoff", ContactForms(adhesion="break_off", adhesion_n=2 * m * 9.81, adhesion_len_m=1e-4)),
                     ("meniscus", ContactForms(adhesion="meniscus", adhesion_n=2 * m * 9.81, adhesion_len_m=3e-4)),
                     ("power", ContactForms(adhesion="power_law", adhesion_n=2 * m * 9.81, adhesion_len_m=5e-5))):
        r = simulate_reality(obj, tr, num, cf, seed=0)
        z[name] = float(r["tiles"][-1, :, 2].mean())
    for name, F in (("none", 0.0), ("exp", 2 * m * 9.81), ("breakoff", 2 * m * 9.81), ("meniscus", 2 * m * 9.81),
                    ("power", 2 * m * 9.81)):
        a = ((m * 9.81 + F) / obj.k_contact_si) ** (1 / obj.contact_exponent)
        assert z[name] == pytest.approx(obj.thickness_m / 2 - a, abs=0.03 * a), name


# ---- actuation and compliance against their transfer functions ---------------------------------------------------

def _fit(t, y, w, t_from):
    sel = t >= t_from
    M = np.column_stack([np.sin(w * t[sel]), np.cos(w * t[sel]), np.ones(sel.sum())])
    c = np.linalg.lstsq(M, y[sel], rcond=None)[0]
    return complex(c[0], c[1])  # y ~ Im-part convention: a sin + b cos = Re((a - i b) e^{i w t}) -> ratio below


def _ratio(t, y, x, w, t_from=0.6):
    a, b = _fit(t, y, w, t_from), _fit(t, x, w, t_from)
    # a sin + b cos = |.| sin(w t + phi), phi = atan2(b, a): the complex "a + i b" carries gain and phase
    return a / b


def test_actuation_forms_match_their_transfer_functions():
    dt, t, w, amp, cmd, _, _, _ = _servo_bench()
    p = dict(f_n_hz=[15.0, 20.0], zeta=[0.3, 0.45])
    q = RE.actuate("servo2_resonant", p, t, cmd)
    for j, g in ((0, 0), (3, 1)):
        H = _ratio(t, q[:, j], cmd(t)[:, j], w)
        Hx = RE.servo2_H(w, p["f_n_hz"][g], p["zeta"][g])
        assert abs(H) == pytest.approx(abs(Hx), rel=0.005)
        assert math.degrees(np.angle(H)) == pytest.approx(math.degrees(np.angle(Hx)), abs=0.5)
    q = RE.actuate("lag3", dict(tau_s=[2e-3, 3e-3]), t, cmd)
    H = _ratio(t, q[:, 3], cmd(t)[:, 3], w)
    assert H == pytest.approx(RE.lag3_H(w, 3e-3), abs=0.005)
    # slew limit: linear first-order lag when the limit is far, a clipped (smaller) swing when it bites
    far = RE.actuate("slew_limited", dict(tau_s=[2e-3, 2e-3], v_max_rad_s=[100.0, 1e3]), t, cmd)
    H = _ratio(t, far[:, 3], cmd(t)[:, 3], w)
    assert H == pytest.approx(1 / (1 + 1j * w * 2e-3), abs=0.005)
    v_pk = 0.15 * w
    tight = RE.actuate("slew_limited", dict(tau_s=[2e-3, 2e-3], v_max_rad_s=[100.0, 0.7 * v_pk]), t, cmd)
    assert np.abs(np.gradient(tight[:, 3], dt)).max() <= 0.7 * v_pk * 1.001
    assert abs(_ratio(t, tight[:, 3], cmd(t)[:, 3], w)) < 0.9 * abs(H)
    dj = RE.actuate("delay_jitter", dict(delay_s=0.02, jitter_sd_s=0.002, jitter_hz=[3.0, 4.0, 5.0],
                                         jitter_phase=[0.0, 1.0, 2.0]), t, cmd)
    ph = -np.angle(_ratio(t, dj[:, 3], cmd(t)[:, 3], w)) / w
    assert ph == pytest.approx(0.02, abs=0.002)
    # backlash after a lag: the output never leaves the input by more than half the play, and (describing
    # function of a play of half width h on an amplitude A) its fundamental loses amplitude and phase
    pl = RE.actuate("backlash_lag", dict(tau_s=[3e-3, 3e-3], play_frac=[0.1, 0.1]), t, cmd)
    lag = RE.actuate("backlash_lag", dict(tau_s=[3e-3, 3e-3], play_frac=[0.0, 0.0]), t, cmd)
    assert np.abs(pl[:, 3] - lag[:, 3]).max() <= 0.1 * 0.15 + 1e-12
    Hb, Hl = _ratio(t, pl[:, 3], cmd(t)[:, 3], w), _ratio(t, lag[:, 3], cmd(t)[:, 3], w)
    assert Hl == pytest.approx(1 / (1 + 1j * w * 3e-3), abs=0.005)
    assert abs(Hb) < abs(Hl) - 0.03 and np.angle(Hb) < np.angle(Hl) - 0.02
    # a zero-order hold at the update rate, then the lag: the servo's input is a staircase, and its fundamental
    # is the sampled sinusoid's, (1 - exp(-i w T)) / (i w T) (a mean delay of T / 2), times the lag's
    T = 1 / 150.0
    zl = RE.actuate("zoh_lag", dict(update_hz=150.0, hold_phase=0.3, tau_s=[2e-3, 3e-3]), t, cmd)
    Hz = _ratio(t, zl[:, 3], cmd(t)[:, 3], w)
    Hx = (1 - np.exp(-1j * w * T)) / (1j * w * T) / (1 + 1j * w * 3e-3)
    assert Hz == pytest.approx(Hx, abs=0.01)
    # ... and it is not a pure delay of T / 2: the staircase leaves ripple at the update rate on the output
    lagged = RE.actuate("backlash_lag", dict(tau_s=[2e-3, 3e-3], play_frac=[0.0, 0.0]), t - T / 2, cmd)
    ripple = (zl[:, 3] - lagged[:, 3])[t > 0.5]
    assert 0.002 * 0.15 < np.abs(ripple).max() < 0.15 * w * T


def test_fresh3_actuation_forms_match_their_physics():
    dt, t, w, amp, cmd, _, _, _ = _servo_bench()
    x = cmd(t)[:, 3]
    # interpolated set-points: one period late, low-passed by the triangle's sinc^2, then the lag; the joint
    # velocity is piecewise constant before the lag (its steps are what shakes the sheet)
    T, tau = 1 / 125.0, 2e-3
    fo = RE.actuate("foh_lag", dict(update_hz=125.0, hold_phase=0.4, tau_s=[1e-3, tau]), t, cmd)
    sinc2 = (math.sin(w * T / 2) / (w * T / 2)) ** 2
    Hx = sinc2 * np.exp(-1j * w * T) / (1 + 1j * w * tau)
    assert _ratio(t, fo[:, 3], x, w) == pytest.approx(Hx, abs=0.01)
    # mid-period, a fast lag (tau 0.1 ms << T / 2) trails the ramp from set-point k-1 to k by exactly tau
    ramp = RE.actuate("foh_lag", dict(update_hz=125.0, hold_phase=0.4, tau_s=[1e-4, 1e-4]), t, cmd)[:, 3]
    t_k = (np.arange(70, 140) + 0.4) * T
    i = np.searchsorted(t, t_k + T / 2)
    c_prev, c_k = cmd(t_k - T)[:, 3], cmd(t_k)[:, 3]
    want = c_prev + (t[i] - 1e-4 - t_k) / T * (c_k - c_prev)
    assert np.abs(ramp[i] - want).max() < 1e-4 * 0.15
    # dead band: without it, the first-order lag (the bilinear filter, another discretisation); with it, the
    # loop stops while the error is inside the band (flat spots at each reversal) and its fundamental lags more
    nb0 = RE.actuate("deadband_servo", dict(tau_s=[2e-3, 3e-3], band_frac=[0.0, 0.0]), t, cmd)[:, 3]
    lag = RE.actuate("backlash_lag", dict(tau_s=[2e-3, 3e-3], play_frac=[0.0, 0.0]), t, cmd)[:, 3]
    assert np.abs(nb0 - lag).max() < 1e-4 * 0.15
    db = RE.actuate("deadband_servo", dict(tau_s=[2e-3, 3e-3], band_frac=[0.04, 0.04]), t, cmd)[:, 3]
    late = t > 0.5
    assert np.abs(x - db)[late].max() <= 0.04 * 0.15 + np.abs(x - lag)[late].max() + 1e-6
    assert np.mean(np.diff(db)[late[1:]] == 0.0) > 0.05
    Hd, Hl = _ratio(t, db, x, w), _ratio(t, lag, x, w)
    assert abs(Hd) < abs(Hl) and np.angle(Hd) < np.angle(Hl) - 0.01
    # stepper: microsteps of 2 % of the amplitude through the rotor's mode; the fundamental is the mode's
    # (quantisation adds harmonics, not gain), the output within a few steps of the unquantised mode's
    p = dict(step_frac=[0.02, 0.02], f_n_hz=[100.0, 100.0], zeta=[0.2, 0.2])
    st = RE.actuate("stepper_servo2", p, t, cmd)[:, 3]
    smooth = RE.actuate("servo2_resonant", dict(f_n_hz=[100.0, 100.0], zeta=[0.2, 0.2]), t, cmd)[:, 3]
    assert _ratio(t, st, x, w) == pytest.approx(RE.servo2_H(w, 100.0, 0.2), abs=0.01)
    assert 0.002 * 0.15 < np.abs(st - smooth)[late].max() < 3 * 0.02 * 0.15


def _crossing_hz(t, y):
    """Frequency of y from its zero crossings (linearly interpolated), first to last."""
    s = np.flatnonzero(np.signbit(y[1:]) != np.signbit(y[:-1]))
    tc = t[s] - y[s] * (t[s + 1] - t[s]) / (y[s + 1] - y[s])
    return (len(tc) - 1) / (2.0 * (tc[-1] - tc[0]))


def _servo_bench():
    """The grid, the ramped sinusoidal command, a constant-speed joint-4 command and joint 4's command of the
    servo-form tests."""
    dt = 2.5e-5
    t = -0.05 + np.arange(int(1.2 / dt)) * dt
    w = 2.2 * 10 * math.pi
    amp = np.array([0.01, -0.02, 0.01, 0.15])

    def cmd(tq, stop=100.0):
        return envelope(tq, 0.2, stop)[:, None] * np.sin(w * tq)[:, None] * amp

    def ramp(v, stop=100.0):  # joint 4 at a constant speed v from t = 0 to stop, then held
        return lambda tq: np.clip(tq, 0.0, stop)[:, None] * np.array([0.0, 0.0, 0.0, v])

    return dt, t, w, amp, cmd, ramp, cmd(t)[:, 3], t > 0.5


def test_fresh4_actuation_forms_match_their_physics():
    from scipy import signal

    dt, t, w, amp, cmd, ramp, x, late = _servo_bench()
    # cogging: without it, the cascade (position loop tau around a velocity loop f_v); at a constant joint speed
    # v, a ripple at k v, k = detents x gear per joint radian, of the torque's amplitude through the loop's
    # disturbance response a / |s^2 + w_v s + w_v / tau|; with a sinusoid, at most a tau / w_v (w_v tau >= 4:
    # that response never changes sign) from the rest pose's offset of as much again
    tau, fv, wv = 2e-3, 500.0, 2 * math.pi * 500.0
    cog = dict(tau_s=[tau, tau], f_v_hz=fv, gear=[80.0, 30.0], detents=[12, 12], a_cog_rad_s2=[0.0, 0.0],
               cog_phase=[0.3] * 4)
    lin = RE.actuate("cogging_servo", cog, t, cmd)[:, 3]
    assert _ratio(t, lin, x, w) == pytest.approx(RE.cascade_H(w, tau, fv), abs=5e-4)
    cog_a = dict(cog, a_cog_rad_s2=[10.0, 100.0])
    k = 12 * 30.0
    for v in (5.0, 10.0):
        y = (RE.actuate("cogging_servo", cog_a, t, ramp(v)) - RE.actuate("cogging_servo", cog, t, ramp(v)))[:, 3]
        sel = (t > 0.2) & (t < 0.5)
        s = 1j * k * v
        assert _crossing_hz(t[sel], y[sel] - y[sel].mean()) == pytest.approx(k * v / (2 * math.pi), rel=0.005)
        assert math.sqrt(2) * y[sel].std() == pytest.approx(100.0 / abs(s * s + wv * s + wv / tau), rel=0.03)
    ripple = np.abs(RE.actuate("cogging_servo", cog_a, t, cmd)[:, 3] - lin)[late]
    assert 0.2 * 100.0 * tau / wv < ripple.max() <= 2 * 100.0 * tau / wv
    # gear mesh: without the error, the lag then the mode; at a constant speed v the mesh error at Z v through
    # the mode (x 4.8 at 90 Hz on a 100 Hz mode); when the joint stops, the mode rings at f_n (1 - zeta^2)^0.5
    # and decays by exp(-2 pi zeta / (1 - zeta^2)^0.5) a period
    gm = dict(tau_s=[tau, tau], teeth=[60, 60], te_rad=[0.0, 0.0], f_n_hz=[100.0, 100.0], zeta=[0.05, 0.05],
              te_phase=[0.5] * 4)
    lin = RE.actuate("gear_mesh_mode", gm, t, cmd)[:, 3]
    assert _ratio(t, lin, x, w) == pytest.approx(RE.servo2_H(w, 100.0, 0.05) / (1 + 1j * w * tau), abs=5e-4)
    gm_e = dict(gm, te_rad=[5e-5, 5e-5])
    v = 2 * math.pi * 90.0 / 60
    y = (RE.actuate("gear_mesh_mode", gm_e, t, ramp(v, 0.5)) - RE.actuate("gear_mesh_mode", gm, t, ramp(v, 0.5)))[:, 3]
    sel = (t > 0.3) & (t < 0.5)
    assert _crossing_hz(t[sel], y[sel] - y[sel].mean()) == pytest.approx(90.0, rel=0.005)
    assert math.sqrt(2) * y[sel].std() == pytest.approx(5e-5 * abs(RE.servo2_H(2 * math.pi * 90, 100.0, 0.05)),
                                                        rel=0.03)
    ring = (y - y[-1])[(t > 0.53) & (t < 0.63)]
    tr = t[(t > 0.53) & (t < 0.63)]
    assert _crossing_hz(tr, ring) == pytest.approx(100.0 * math.sqrt(1 - 0.05 ** 2), rel=0.005)
    pk = np.array([np.abs(ring[(tr >= a) & (tr < a + 0.01)]).max() for a in np.arange(0.53, 0.62, 0.01)])
    assert np.median(pk[1:] / pk[:-1]) == pytest.approx(math.exp(-2 * math.pi * 0.05 / math.sqrt(1 - 0.05 ** 2)),
                                                        rel=0.03)
    # quantised encoder: without a quantum, the PI cascade; with one of 1 % of the amplitude, the output keeps
    # within (quantum / 2) x the loop's |impulse response| integral of the unquantised loop's; at rest it hunts on
    # the count boundary nearest the command, its reading dithering between the two counts with no mean error
    tau, ti, fv = 3e-3, 30e-3, 250.0
    enc = dict(tau_s=[tau, tau], ti_per_tau=[10.0, 10.0], quant_frac=[0.0, 0.0], f_v_hz=fv, servo_hz=1 / dt,
               enc_phase=[0.2] * 4)
    lin = RE.actuate("encoder_quantized_servo", enc, t, cmd)[:, 3]
    assert _ratio(t, lin, x, w) == pytest.approx(RE.pi_cascade_H(w, tau, ti, fv), abs=1e-3)
    kk = 2 * math.pi * fv / tau
    th = np.arange(0, 0.4, 1e-6)
    l1 = np.abs(signal.impulse(([kk, kk / ti], [1, 2 * math.pi * fv, kk, kk / ti]), T=th)[1]).sum() * 1e-6
    d = 0.01 * 0.15
    for hz in (1 / dt, 2000.0):
        p = dict(enc, servo_hz=hz)
        err = np.abs(RE.actuate("encoder_quantized_servo", dict(p, quant_frac=[0.01, 0.01]), t, cmd)[:, 3]
                     - RE.actuate("encoder_quantized_servo", p, t, cmd)[:, 3])[late]
        assert 0.05 * d < err.max() <= 1.05 * l1 * d / 2
    q = RE.actuate("encoder_quantized_servo", dict(enc, quant_frac=[0.01, 0.01], servo_hz=2000.0), t,
                   lambda tq: cmd(tq, 0.5))[:, 3]
    rest = t > 0.85
    reading = d * (np.floor(q[rest] / d + 0.2) + 0.5 - 0.2)
    assert sorted(np.unique(np.round(reading / d, 6))) == [-0.7, 0.3]
    assert np.abs(q[rest] + 0.2 * d).max() < 0.2 * d and q[rest].std() > 0.01 * d
    assert abs(reading.mean()) < 0.05 * d
    # the draws stay in the documented ranges
    rng = np.random.default_rng(4)
    for _ in range(200):
        c, g, e = (RE.draw_params(f, rng) for f in ("cogging_servo", "gear_mesh_mode", "encoder_quantized_servo"))
        assert all(1e-3 <= v <= 4e-3 for v in c["tau_s"] + g["tau_s"]) and 300 <= c["f_v_hz"] <= 800
        assert 50 <= c["gear"][0] <= 120 and 20 <= c["gear"][1] <= 50 and set(c["detents"]) <= {6, 12, 18}
        assert 2 <= c["a_cog_rad_s2"][0] <= 10 and 20 <= c["a_cog_rad_s2"][1] <= 100
        assert all(40 <= z <= 120 and z == int(z) for z in g["teeth"]) and all(1e-5 <= v <= 1e-4 for v in g["te_rad"])
        assert all(60 <= f <= 200 for f in g["f_n_hz"]) and all(0.02 <= z <= 0.1 for z in g["zeta"])
        assert all(2e-3 <= v <= 5e-3 for v in e["tau_s"]) and all(5 <= r <= 15 for r in e["ti_per_tau"])
        assert all(0.005 <= f <= 0.02 for f in e["quant_frac"]) and 150 <= e["f_v_hz"] <= 400
        assert 1000 <= e["servo_hz"] <= 4000 and all(0 <= ph <= 1 for ph in e["enc_phase"])
        # cogging never traps the loop in a detent (one rest pose): k a tau / w_v < 1
        assert max(c["detents"][i] * c["gear"][i] * c["a_cog_rad_s2"][i] * c["tau_s"][i] for i in (0, 1)) \
            < 2 * math.pi * c["f_v_hz"]


def _peaks(spec, n):
    """Indices of the n largest local maxima of spec."""
    from scipy.signal import find_peaks
    i, _ = find_peaks(spec)
    return i[np.argsort(spec[i])[-n:]]


def test_fresh5_forms_match_their_physics():
    dt, t, w, amp, cmd, ramp, x, late = _servo_bench()
    # feed-forward: its transfer function; k_ff = 1 tracks to within s^2 / (w_v / tau) (a lead-lag about 1),
    # k_ff 0.8 lags and 1.2 leads
    for k_ff in (0.8, 1.0, 1.2):
        ff = dict(tau_s=[4e-3, 4e-3], k_ff=[k_ff, k_ff], f_v_hz=300.0)
        H = _ratio(t, RE.actuate("feedforward_servo", ff, t, cmd)[:, 3], x, w)
        assert H == pytest.approx(RE.feedforward_H(w, 4e-3, k_ff, 300.0), abs=5e-4)
        assert k_ff == 1.0 or np.sign(np.angle(H)) == np.sign(k_ff - 1.0)
    assert abs(RE.feedforward_H(w, 4e-3, 1.0, 300.0) - 1) < 0.05 < abs(RE.feedforward_H(w, 4e-3, 0.8, 300.0) - 1)
    # friction compensation: no friction (a_f 0) is the cascade; at a constant speed V the friction and its
    # compensation shift the position error by (1 - k) a_f tau / w_v, opposite for -V; k = 1 removes it; at rest
    # the joint sticks within a_f tau / w_v of the command
    tau, fv, wv = 2e-3, 500.0, 2 * math.pi * 500.0
    fc = dict(tau_s=[tau, tau], f_v_hz=fv, a_f_rad_s2=[0.0, 0.0], k_comp=[0.5, 0.5])
    lin = RE.actuate("friction_comp_servo", fc, t, cmd)[:, 3]
    assert _ratio(t, lin, x, w) == pytest.approx(RE.cascade_H(w, tau, fv), abs=5e-4)
    cog = dict(fc, gear=[1.0, 1.0], detents=[1, 1], a_cog_rad_s2=[0.0, 0.0], cog_phase=[0.0] * 4)
    assert np.allclose(lin, RE.actuate("cogging_servo", cog, t, cmd)[:, 3], atol=2e-4 * 0.15)
    a_f = 200.0
    sel = (t > 0.2) & (t < 0.4)
    for k in (0.5, 1.0, 1.5):
        p = dict(fc, a_f_rad_s2=[20.0, a_f], k_comp=[k, k])
        for V in (2.0, -2.0):
            d = (RE.actuate("friction_comp_servo", p, t, ramp(V, 0.5)) - RE.actuate("friction_comp_servo", fc, t,
                                                                                   ramp(V, 0.5)))[:, 3]
            assert d[sel].mean() == pytest.approx(-np.sign(V) * (1 - k) * a_f * tau / wv, abs=1e-3 * a_f * tau / wv)
            q = RE.actuate("friction_comp_servo", p, t, ramp(V, 0.5))[:, 3]
            rest = t > 0.8
            assert np.ptp(q[rest]) == 0.0 and 0.0 < abs(q[rest][0] - 0.5 * V) <= a_f * tau / wv * (1 + 1e-9)
    # moving through a sinusoid, a glitch at each reversal: the deviation from the friction-free response is largest
    # near the joint's reversals (|x'| low), small mid-stroke, bounded by the friction's error swing 2 a_f tau / w_v
    p = dict(fc, a_f_rad_s2=[20.0, a_f], k_comp=[1.0, 1.0])
    dev = np.abs(RE.actuate("friction_comp_servo", p, t, cmd)[:, 3] - lin)[late]
    ph = np.abs(np.cos(w * t[late]))          # |x'| / (A w) in steady state
    assert 0.2 * a_f * tau / wv < dev.max() <= 2 * a_f * tau / wv
    assert dev[ph > 0.9].max() < 0.5 * dev[ph < 0.4].max()
    # two-mode bar: with e = 0 the torsion alone (Theta'' drives phi only) and the bending alone (s X'' drives u);
    # with e the coupled response (K - w^2 M + i w C) y = w^2 M (s X, Theta); no drive, no motion
    t2 = -0.05 + np.arange(int(1.5 / dt)) * dt
    w2 = 2.4 * 10 * math.pi
    th = -0.2 * envelope(t2, 0.2, 100.0) * np.sin(w2 * t2)
    X = -0.003 * envelope(t2, 0.2, 100.0) * np.sin(w2 * t2)
    pc = dict(f_b_hz=30.0, f_t_hz=25.0, zeta_b=0.05, zeta_t=0.1, e_m=0.0, r_g_m=0.035, s=0.1)
    tr = RE.plate_trajectory(t2, X * 0, th, "bar_coupled_modes", pc)
    assert np.allclose(tr, RE.plate_trajectory(t2, X * 0, th, "torsion_offset", dict(f_c_hz=25.0, zeta=0.1, e_m=0.0,
                                                                                    r_g_m=0.035)), atol=1e-9)
    tr = RE.plate_trajectory(t2, X, th * 0, "bar_coupled_modes", pc, bar_length_m=0.5)
    assert np.allclose(tr, RE.plate_trajectory(t2, X, th * 0, "bar_bending", dict(f_b_hz=30.0, zeta=0.05, e_m=0.0,
                                                                                 s=0.1), bar_length_m=0.5), atol=1e-9)
    assert np.allclose(RE.plate_trajectory(t2, X * 0, th * 0, "bar_coupled_modes", pc),
                       RE.plate_trajectory(t2, X * 0, th * 0), atol=0)
    pc = dict(pc, e_m=0.006)
    tr = RE.plate_trajectory(t2, X, th, "bar_coupled_modes", pc, bar_length_m=0.5)
    M, C, K = RE.coupled_modes_matrices(pc)
    Y = np.linalg.solve(K - w2 ** 2 * M + 1j * w2 * C, w2 ** 2 * M @ np.array([0.1 * 0.003 / 0.2, 1.0]))  # / Theta
    assert _ratio(t2, tr[:, 2], th, w2, t_from=0.8) == pytest.approx(Y[0], abs=0.01 * abs(Y[0]))
    assert _ratio(t2, tr[:, 3] - th, th, w2, t_from=0.8) == pytest.approx(Y[1], abs=0.01 * abs(Y[1]))
    assert np.allclose(tr[:, 4], -1.5 / 0.5 * tr[:, 2])
    # the coupling moves the modes: free vibration at the roots of det(K - w^2 M) (ring-down after the drive stops)
    th_s = -0.2 * envelope(t2, 0.2, 0.5) * np.sin(w2 * t2)
    ring = RE.plate_trajectory(t2, X * 0, th_s, "bar_coupled_modes", dict(pc, zeta_b=0.0, zeta_t=0.0))[:, 3] - th_s
    wr = np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real) / (2 * math.pi)
    sel = t2 > 0.8
    f = np.fft.rfftfreq(2 ** 20, dt)
    spec = np.abs(np.fft.rfft(ring[sel] * np.hanning(sel.sum()), 2 ** 20))
    peaks = sorted(f[i] for i in _peaks(spec, 2))
    assert peaks == pytest.approx(sorted(wr), abs=0.3)
    assert min(abs(wr - 25.0)) > 0.3 and min(abs(wr - 30.0)) > 0.3
    # rocking: beta / X = (h / r_y^2) w^2 / (w_r^2 - w^2 + 2 i zeta w_r w); Theta and the heave are the joint's;
    # h = 0 is the rigid plate
    pr = dict(f_r_hz=40.0, zeta=0.05, h_m=0.01, r_y_m=0.03)
    tr = RE.plate_trajectory(t2, X, th, "plate_rocking", pr)
    wr = 2 * math.pi * 40.0
    Hb = 0.01 / 0.03 ** 2 * w2 ** 2 / (wr ** 2 - w2 ** 2 + 2j * 0.05 * wr * w2)
    assert _ratio(t2, tr[:, 4], X, w2, t_from=0.8) == pytest.approx(Hb, abs=0.01 * abs(Hb))
    assert np.allclose(tr[:, 3], th) and np.allclose(tr[:, 2], 0.0)
    assert np.array_equal(RE.plate_trajectory(t2, X, th, "plate_rocking", dict(pr, h_m=0.0)),
                          RE.plate_trajectory(t2, X, th))
    # the draws stay in the documented ranges
    rng = np.random.default_rng(5)
    for _ in range(200):
        f_, c, b, r = (RE.draw_params(n, rng) for n in ("feedforward_servo", "friction_comp_servo",
                                                          "bar_coupled_modes", "plate_rocking"))
        assert all(2e-3 <= v <= 6e-3 for v in f_["tau_s"]) and all(0.8 <= k <= 1.2 for k in f_["k_ff"])
        assert 150 <= f_["f_v_hz"] <= 500 and all(1e-3 <= v <= 4e-3 for v in c["tau_s"]) and 300 <= c["f_v_hz"] <= 800
        assert 10 <= c["a_f_rad_s2"][0] <= 30 and 100 <= c["a_f_rad_s2"][1] <= 300
        assert all(0.5 <= k <= 1.5 for k in c["k_comp"])
        assert 18 <= b["f_b_hz"] <= 35 and 18 <= b["f_t_hz"] <= 35 and 0.02 <= b["zeta_b"] <= 0.08
        assert 0.02 <= b["zeta_t"] <= 0.1 and 0.002 <= b["e_m"] <= 0.008 and 0.03 <= b["r_g_m"] <= 0.04
        assert 0.05 <= b["s"] <= 0.15 and 25 <= r["f_r_hz"] <= 60 and 0.02 <= r["zeta"] <= 0.1
        assert 0.005 <= r["h_m"] <= 0.015 and 0.025 <= r["r_y_m"] <= 0.035
    assert {f: RE.FORMS[f][2] for f in RE.forms(split="fresh5")} == dict.fromkeys(
        ("feedforward_servo", "friction_comp_servo", "bar_coupled_modes", "plate_rocking"), "fresh5")
    assert {RE.FORMS[f][1] for f in RE.forms(split="fresh5")} == {"actuation", "object_dynamics"}


def _state_response(A, B, C, w):
    """C (i w - A)^-1 B: the steady response at w of x' = A x + B u, y = C x."""
    return complex(C @ np.linalg.solve(1j * w * np.eye(len(B)) - A, B))


def test_fresh6_actuation_forms_match_their_physics():
    from scipy import signal

    dt, t, w, amp, cmd, ramp, x, late = _servo_bench()
    # torque PID, derivative of the (filtered) error: its equations as a state space (q, q', int e, z), the error
    # low-passed z' = (e - z) / T_f: the steady response at w and the whole time response (lsim's exact
    # interpolation, another discretisation) agree with the form's; it overshoots (|H| > 1)
    p = dict(f_c_hz=[25.0, 40.0], zeta=[0.7, 0.8], n_i=[5.0, 4.0], n_f=[8.0, 6.0])
    q = RE.actuate("pid_torque_servo", p, t, cmd)
    for j, g in ((0, 0), (3, 1)):
        wc = 2 * math.pi * p["f_c_hz"][g]
        kp, kd, ki, tf = wc ** 2, 2 * p["zeta"][g] * wc, wc ** 3 / p["n_i"][g], 1 / (p["n_f"][g] * wc)
        A = np.array([[0, 1, 0, 0], [-kp - kd / tf, 0, ki, -kd / tf], [-1, 0, 0, 0], [-1 / tf, 0, 0, -1 / tf]])
        B, C = np.array([0, kp + kd / tf, 1, 1 / tf]), np.array([1.0, 0, 0, 0])
        H = _ratio(t, q[:, j], cmd(t)[:, j], w)
        assert H == pytest.approx(_state_response(A, B, C, w), abs=1e-4) and abs(H) > 1.0
        y = signal.lsim((A, B[:, None], C[None, :], np.zeros((1, 1))), cmd(t)[:, j], t - t[0])[1]
        assert np.abs(y - q[:, j]).max() < 1e-4 * abs(amp[j])
    # a type-3 loop: at a constant speed no error once the integral has settled (a P loop would trail by v / k)
    v = 5.0
    qr = RE.actuate("pid_torque_servo", p, t, ramp(v))[:, 3]
    sel = (t > 0.4) & (t < 0.6)
    assert np.abs(qr - v * t)[sel].max() < 1e-3 * v / (2 * math.pi * 40.0)
    # two-mass: motor (q_m) and load (q_l) behind the gear's spring and damper, the cascade closed on the motor, the
    # load reported; again the state space (q_m, q_m', q_l, q_l') at w and in time
    p = dict(tau_s=[4e-3, 4e-3], f_v_hz=[50.0, 100.0], f_a_hz=[35.0, 80.0], inertia_ratio=[1.5, 2.0],
             zeta_g=[0.05, 0.03])
    q = RE.actuate("two_mass_servo", p, t, cmd)
    for j, g in ((0, 0), (3, 1)):
        tau, wv, r = p["tau_s"][g], 2 * math.pi * p["f_v_hz"][g], p["inertia_ratio"][g]
        K, D = (2 * math.pi * p["f_a_hz"][g]) ** 2, 2 * p["zeta_g"][g] * 2 * math.pi * p["f_a_hz"][g]
        A = np.array([[0, 1, 0, 0], [-(1 + r) * wv / tau - r * K, -(1 + r) * wv - r * D, r * K, r * D],
                      [0, 0, 0, 1], [K, D, -K, -D]])
        B, C = np.array([0, (1 + r) * wv / tau, 0, 0]), np.array([0, 0, 1.0, 0])
        H = _ratio(t, q[:, j], cmd(t)[:, j], w)
        assert H == pytest.approx(_state_response(A, B, C, w), abs=1e-4)
        y = signal.lsim((A, B[:, None], C[None, :], np.zeros((1, 1))), cmd(t)[:, j], t - t[0])[1]
        assert np.abs(y - q[:, j]).max() < 1e-4 * abs(amp[j])
        # the gear makes it more than the rigid cascade (w_v / tau) / (s^2 + w_v s + w_v / tau): the load overshoots
        s = 1j * w
        rigid = (wv / tau) / (s * s + wv * s + wv / tau)
        assert abs(H) > abs(rigid) * 1.005
    # a load light against the motor (r -> 0): the loop feels no reaction, the load follows the rigid cascade's
    # motor through its own mode (w_a^2 + 2 zeta_g w_a s) / (s^2 + 2 zeta_g w_a s + w_a^2)
    lin = RE.actuate("two_mass_servo", dict(p, inertia_ratio=[1e-9, 1e-9]), t, cmd)[:, 3]
    wv, wa, s = 2 * math.pi * 100.0, 2 * math.pi * 80.0, 1j * w
    mode = (wa * wa + 2 * 0.03 * wa * s) / (s * s + 2 * 0.03 * wa * s + wa * wa)
    assert _ratio(t, lin, x, w) == pytest.approx(mode * (wv / 4e-3) / (s * s + wv * s + wv / 4e-3), abs=1e-4)
    # when the command stops, the load rings at the coupled resonance (the lightly damped eigenvalue pair)
    stop = RE.actuate("two_mass_servo", dict(p, zeta_g=[0.01, 0.01]), t, lambda tq: cmd(tq, 0.5))[:, 3]
    wa, r, tau, wv = 2 * math.pi * 80.0, 2.0, 4e-3, 2 * math.pi * 100.0
    A = np.array([[0, 1, 0, 0], [-(1 + r) * wv / tau - r * wa * wa, -(1 + r) * wv - r * 0.02 * wa, r * wa * wa,
                                 r * 0.02 * wa], [0, 0, 0, 1], [wa * wa, 0.02 * wa, -wa * wa, -0.02 * wa]])
    ev = np.linalg.eigvals(A)
    f_ring = np.abs(ev[np.argmin(np.abs(ev.real) / np.abs(ev))].imag) / (2 * math.pi)
    sel = (t > 0.75) & (t < 1.0)
    f = np.fft.rfftfreq(2 ** 20, dt)
    spec = np.abs(np.fft.rfft((stop[sel] - stop[-1]) * np.hanning(sel.sum()), 2 ** 20))
    assert f[_peaks(spec, 1)[0]] == pytest.approx(f_ring, rel=0.01)
    # the draws stay in the documented ranges (and every drawn loop is stable)
    rng = np.random.default_rng(6)
    for _ in range(200):
        a, b = RE.draw_params("pid_torque_servo", rng), RE.draw_params("two_mass_servo", rng)
        assert 20 <= a["f_c_hz"][0] <= 40 and 30 <= a["f_c_hz"][1] <= 60
        assert all(0.6 <= z <= 1.0 for z in a["zeta"]) and all(3 <= n <= 10 for n in a["n_i"])
        assert all(5 <= n <= 10 for n in a["n_f"]) and all(3e-3 <= v <= 6e-3 for v in b["tau_s"])
        assert 30 <= b["f_v_hz"][0] <= 80 and 60 <= b["f_v_hz"][1] <= 150
        assert 25 <= b["f_a_hz"][0] <= 50 and 50 <= b["f_a_hz"][1] <= 150
        assert all(0.5 <= v <= 3 for v in b["inertia_ratio"]) and all(0.02 <= z <= 0.1 for z in b["zeta_g"])
        for g in (0, 1):
            wc = 2 * math.pi * a["f_c_hz"][g]
            kp, kd, ki, tf = wc ** 2, 2 * a["zeta"][g] * wc, wc ** 3 / a["n_i"][g], 1 / (a["n_f"][g] * wc)
            A = np.array([[0, 1, 0, 0], [-kp - kd / tf, 0, ki, -kd / tf], [-1, 0, 0, 0], [-1 / tf, 0, 0, -1 / tf]])
            assert np.linalg.eigvals(A).real.max() < 0
            tau, wv, r = b["tau_s"][g], 2 * math.pi * b["f_v_hz"][g], b["inertia_ratio"][g]
            wa = 2 * math.pi * b["f_a_hz"][g]
            K, D = wa * wa, 2 * b["zeta_g"][g] * wa
            A = np.array([[0, 1, 0, 0], [-(1 + r) * wv / tau - r * K, -(1 + r) * wv - r * D, r * K, r * D],
                          [0, 0, 0, 1], [K, D, -K, -D]])
            assert np.linalg.eigvals(A).real.max() < 0


def test_fresh6_adhesion_dwell_bond_ages_and_breaks():
    from scipy.integrate import solve_ivp

    obj = ObjectConfig()
    m, g = obj.mass_kg / 52, 9.81
    F0, tau = 2 * m * g, 0.02
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    dwell = lambda tau_s: ContactForms(adhesion="dwell", adhesion_n=F0, adhesion_len_m=1e-4, adhesion_tau_s=tau_s)
    # at rest on the plate, the pull grows as F0 (1 - exp(-t / tau)) and each tile sinks as one on eq. (1) under it:
    # m a'' = m g + F0 (1 - exp(-t / tau)) - k a^2.2 - c a' (the contact's damping is slow: c / k' ~ 30 ms)
    t, tr = _accel_traj(0.0, dur=0.1, rest=1e-3)
    r = simulate_reality(obj, tr, num, dwell(tau), seed=0)
    k, c, pe = obj.k_contact_si, obj.c_contact_si, obj.contact_exponent
    a0 = (m * g / k) ** (1 / pe)
    sol = solve_ivp(lambda tt, y: [y[1], (m * g + F0 * (1 - math.exp(-tt / tau)) - k * max(y[0], 0) ** pe
                                          - c * y[1]) / m], (0, 0.1), [a0, 0], method="Radau", rtol=1e-9,
                    atol=1e-12, dense_output=True)
    for tq in (0.01, 0.02, 0.04, 0.08):
        i = np.searchsorted(r["t"], tq)
        a = sol.sol(r["t"][i])[0]
        assert r["tiles"][i, :, 2] == pytest.approx(obj.thickness_m / 2 - a, abs=0.02 * (a - a0))
    # a bond aged over 0.1 s holds the sheet on a plate accelerating down at g + F0 / (2 m) (it needs half the
    # pull); a fresh one (tau 100 s: 0.1 % of F0 by then) lets it fly off, beyond the break-off gap
    t, tr = _accel_traj(0.0, -(g + 0.5 * F0 / m), dur=0.03, rest=0.1)
    held = simulate_reality(obj, tr, num, dwell(0.01), seed=0)["tiles"][-1, :, 2]
    free = simulate_reality(obj, tr, num, dwell(100.0), seed=0)["tiles"][-1, :, 2]
    assert held.max() < obj.thickness_m / 2 and free.min() > obj.thickness_m / 2 + 1e-3
    # draws and the case's contact forms
    from peel_ros.core.reality.cases import contact_forms

    rng = np.random.default_rng(7)
    for _ in range(200):
        p = RE.draw_params("adhesion_dwell", rng)
        assert 0.3 <= p["force_n"] / RE.TILE_WEIGHT_N <= 3 and 5e-5 <= p["length_m"] <= 3e-4
        assert 0.02 <= p["tau_s"] <= 0.2
    cf = contact_forms(dict(effects=[dict(form="adhesion_dwell", params=p)]))
    assert (cf.adhesion, cf.adhesion_n, cf.adhesion_len_m, cf.adhesion_tau_s) == ("dwell", p["force_n"],
                                                                                   p["length_m"], p["tau_s"])


def test_fresh6_fibrous_sheet_bends_stiffer_along_its_x():
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.cases import contact_forms, real_object
    from peel_ros.core.reality.sheet import reality_params

    # two tiles, the second turned by phi (rate w) about the bending axis of their joint, far above the plate:
    # the anisotropy adds -a (k_b phi + c_b w) to the restoring torque between x-neighbours, +a between y-neighbours
    obj, num = ObjectConfig(), RealityNumerics()
    l, phi, wr, a = obj.tile_m, 0.05, 2.0, 0.4
    row = np.zeros(15)
    row[2] = -1.0
    for e, axis in (((1.0, 0.0, 0.0), 1), ((0.0, 1.0, 0.0), 0)):
        sgn = 1.0 if axis == 1 else -1.0           # rotating j about +y (x pair) or -x (y pair) tilts it down
        torque = []
        for aniso in (0.0, a):
            x = np.array([[0.0, 0.0, 0.0], [l * e[0], l * e[1], 0.0]])
            qj = np.zeros(4)
            qj[0], qj[1 + axis] = math.cos(phi / 2), sgn * math.sin(phi / 2)
            q = np.array([[1.0, 0, 0, 0], qj])
            w = np.zeros((2, 3))
            w[1, axis] = sgn * wr
            F, T, Rt = np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3, 3))
            prm = reality_params(obj, num, ContactForms(bending_anisotropy=aniso))
            K.forces(x, np.zeros((2, 3)), q, w, np.zeros((8, 2)), np.zeros(8, np.int64), np.zeros(8, np.int64),
                     np.zeros(8), prm, np.array([0]), np.array([1]), np.array([e]), row, F, T, Rt)
            torque.append(T.copy())
        dT = (torque[1] - torque[0])[1, axis] * sgn
        assert dT == pytest.approx(-sgn * a * (obj.k_b_si * phi + obj.c_b_si * wr), rel=1e-6)
        assert np.allclose(torque[1][0] + torque[1][1], torque[0][0] + torque[0][1], atol=1e-15)
    rng = np.random.default_rng(8)
    draws = [RE.draw_params("fibrous_sheet", rng)["anisotropy"] for _ in range(200)]
    assert all(0.35 <= abs(d) <= 0.6 for d in draws) and min(draws) < 0 < max(draws)
    case = dict(effects=[dict(form="fibrous_sheet", params=dict(anisotropy=-0.5))],
                perturb=dict.fromkeys(("mu_s", "mu_k", "k_b_nmm_per_deg", "c_b_nmm_s_per_deg", "k_c_n_per_mm",
                                       "mass_g"), 0.0))
    assert contact_forms(case).bending_anisotropy == -0.5 and real_object(obj, case) == obj
    with pytest.raises(ValueError):
        reality_params(obj, num, ContactForms(bending_anisotropy=1.0))


def test_slip_weakening_refuses_an_adhesion_that_keeps_its_own_contact_memory():
    from peel_ros.core.reality.sheet import MEMORY_ADHESIONS, reality_params

    obj, num = ObjectConfig(), RealityNumerics()
    weak = dict(friction="slip_weakening", friction_a=0.3, friction_b=1e-3, friction_heal_s=0.5)
    valid = dict(adhesion_nsat_n=1e-3, adhesion_peak_m=1e-4, adhesion_len_m=5e-4, adhesion_slip_m=0.01,
                 adhesion_tau_s=2.0, adhesion_c_n_s_per_m=0.02, adhesion_film_m=3e-5, adhesion_n=1e-3,
                 adhesion_make_n=1e-3, adhesion_dry_s=5.0, adhesion_volume_m=3e-5, adhesion_beta_m=2e-5,
                 adhesion_k0_per_s=5.0, adhesion_kon_per_s=100.0, adhesion_pin_m=2e-5, adhesion_advancing=0.4)
    for adh in MEMORY_ADHESIONS:
        with pytest.raises(ValueError, match=f"the {adh} adhesion share"):
            reality_params(obj, num, ContactForms(adhesion=adh, **weak, **valid))
        assert np.isfinite(reality_params(obj, num, ContactForms(adhesion=adh, **valid))).all()
    assert np.isfinite(reality_params(obj, num, ContactForms(adhesion="exp_decay", **weak))).all()


def _wobbling_tiles(f: float, spin: float, wob: float):
    """2 s of the nominal layout's tiles at 1 kHz: a spin (rad/s) plus a yaw wobble (rad) at f Hz and an x
    wobble of 2 mm at f, 0.3 rad ahead: (times, tiles (n, tiles, 3), layout)."""
    from peel_ros.core.physics.layout import tile_layout

    xy, _ = tile_layout(ObjectConfig())
    rt = np.arange(0, 2.0, 1e-3)
    th = spin * rt + wob * np.sin(2 * math.pi * f * rt)
    X = 0.002 * np.sin(2 * math.pi * f * rt + 0.3)
    tiles = np.zeros((len(rt), len(xy), 3))
    c, s = np.cos(th)[:, None], np.sin(th)[:, None]
    tiles[:, :, 0] = c * xy[:, 0] - s * xy[:, 1] + X[:, None]
    tiles[:, :, 1] = s * xy[:, 0] + c * xy[:, 1]
    return rt, tiles, xy


def test_fresh6_kalman_tracker_filters_the_pose_as_its_gains_say():
    from scipy.linalg import solve_discrete_are

    # the gains are the steady Kalman filter's of the constant-velocity model (acceleration white, held over a
    # frame): tracking index Lambda = sigma_a T^2 / sigma_m
    T = 1 / 60.0
    for lam in (0.4, 1.0, 3.0):
        Fm, G = np.array([[1.0, T], [0.0, 1.0]]), np.array([[T * T / 2], [T]])
        P = solve_discrete_are(Fm.T, np.array([[1.0], [0.0]]), G @ G.T * (lam / T ** 2) ** 2, np.array([[1.0]]))
        Kg = P[:, 0] / (P[0, 0] + 1.0)
        assert RE.tracker_gains(lam) == pytest.approx((Kg[0], Kg[1] * T), rel=1e-9)
    # a constant velocity is tracked without lag (after the start-up transient)
    v = 0.05
    rt, tiles, xy = _moving_tiles(v)
    p = dict(fps=90.0, tracking_index=0.8)
    st, x, y, yaw = RE.observe("kalman_tracker", p, rt, tiles, xy, 0.0, 0.9, np.random.default_rng(0),
                               pose_from_tiles)
    assert np.diff(st).mean() == pytest.approx(1 / 90, rel=1e-6)
    assert np.abs(x - v * st)[st > 0.4].max() < 1e-9 and np.abs(x - v * st)[:3].max() > 1e-4
    # a spin plus a wobble at f: the spin is kept, the wobble goes through the filter's frequency response, from the
    # recursion s_k = (1 - K H) F s_k-1 + K z_k, K = (alpha, beta / T)
    f, spin, wob = 11.0, 2.0, 0.05
    rt, tiles, xy = _wobbling_tiles(f, spin, wob)
    T = 1 / 60.0
    st, x, y, yaw = RE.observe("kalman_tracker", dict(fps=60.0, tracking_index=0.8), rt, tiles, xy, 0.0, 1.9,
                               np.random.default_rng(1), pose_from_tiles)
    al, be = RE.tracker_gains(0.8)
    Kv = np.array([al, be / T])
    Mr = (np.eye(2) - np.outer(Kv, [1.0, 0.0])) @ np.array([[1.0, T], [0.0, 1.0]])
    zz = np.exp(-2j * math.pi * f * T)
    H = complex(np.linalg.solve(np.eye(2) - zz * Mr, Kv)[0])
    sel = st > 0.5
    Mf = np.column_stack([st[sel], np.ones(sel.sum()), np.sin(2 * math.pi * f * st[sel]),
                          np.cos(2 * math.pi * f * st[sel])])
    cy = np.linalg.lstsq(Mf, yaw[sel], rcond=None)[0]
    assert cy[0] == pytest.approx(spin, rel=1e-4)
    assert complex(cy[2], cy[3]) / wob == pytest.approx(H, abs=2e-3)
    # x (the fit's translation, the layout turning about its own origin): the same filter on the sideways wobble
    cx = np.linalg.lstsq(Mf[:, 1:], x[sel], rcond=None)[0]
    assert complex(cx[1], cx[2]) / (0.002 * np.exp(0.3j)) == pytest.approx(H, abs=2e-3)
    assert 0.05 < abs(H - 1) < 0.6
    rng = np.random.default_rng(9)
    for _ in range(100):
        d = RE.draw_params("kalman_tracker", rng)
        assert d["fps"] in (60.0, 90.0, 120.0) and 0.4 <= d["tracking_index"] <= 3.0


def _check_split_draws(split: str, seed: int, n: int) -> None:
    """Every kind of the split draws the right number of its own forms (two effects on two stages, an outside
    form exactly in the outside kind), and n draws of each kind reach every form of the split."""
    from peel_ros.core.reality.cases import draw_case

    seen = set()
    for kind, n_eff in (("single", 1), ("two", 2), ("none", 0), ("outside", 1)):
        for i in range(n):
            c = draw_case(np.random.default_rng([seed, i]), split, 5, kind=kind)
            assert c["kind"] == kind and len(c["effects"]) == n_eff and len(c["ratios"]) == 5
            assert all(RE.FORMS[e["form"]][2] == split for e in c["effects"])
            assert (kind == "outside") == any(e["family"] == "outside" for e in c["effects"])
            if kind == "two":
                assert len({e["stage"] for e in c["effects"]}) == 2
            seen.update(e["form"] for e in c["effects"])
    assert seen == set(RE.forms(split=split))


def test_fresh6_split_and_its_cases():
    from peel_ros.core.reality import SPLITS

    assert "fresh6" in SPLITS
    assert RE.forms(split="fresh6") == ["pid_torque_servo", "two_mass_servo", "adhesion_dwell", "kalman_tracker",
                                        "fibrous_sheet"]
    assert {f: RE.FORMS[f][:2] for f in RE.forms(split="fresh6")} == {
        "pid_torque_servo": ("actuation", "actuation"), "two_mass_servo": ("actuation", "actuation"),
        "adhesion_dwell": ("adhesion", "object_dynamics"), "kalman_tracker": ("sensing", "sensing"),
        "fibrous_sheet": ("outside", "object_dynamics")}
    _check_split_draws("fresh6", 6, 12)


# ---- fresh7 ---------------------------------------------------------------------------------------------------------

def test_fresh7_actuation_forms_match_their_physics():
    from scipy import signal

    dt, t, w, amp, cmd, ramp, x, late = _servo_bench()
    s = 1j * w
    # notch cascade: the torque reference x'' + w_v (x' - q') + (w_v / tau) (x - q) through the notch N onto a rigid
    # joint; the closed loop from its polynomials, H = N P / (s^2 + N (P - s^2)), P = s^2 + w_v s + w_v / tau, at w
    # and in time (lsim of the transfer function: no state of the form's, no derivative of the command taken)
    p = dict(f_n_hz=[30.0, 22.0], depth_db=[20.0, 15.0], zeta_n=[0.3, 0.35], mode_over_fv=[2.0, 1.6], n_p=[4.0, 5.0])
    q = RE.actuate("notch_cascade_servo", p, t, cmd)
    for j, g in ((0, 0), (3, 1)):
        wn, zn = 2 * math.pi * p["f_n_hz"][g], p["zeta_n"][g]
        zz = zn * 10 ** (-p["depth_db"][g] / 20)
        wv = wn / p["mode_over_fv"][g]
        tau = p["n_p"][g] / wv
        Nn, Nd = np.array([1, 2 * zz * wn, wn * wn]), np.array([1, 2 * zn * wn, wn * wn])
        P = np.array([1, wv, wv / tau])
        num, den = np.polymul(Nn, P), np.polyadd(np.polymul([1, 0, 0], Nd), np.polymul(Nn, [wv, wv / tau]))
        H = _ratio(t, q[:, j], cmd(t)[:, j], w)
        assert H == pytest.approx(np.polyval(num, s) / np.polyval(den, s), abs=1e-4)
        y = signal.lsim((num, den), cmd(t)[:, j], t - t[0])[1]
        assert np.abs(y - q[:, j]).max() < 1e-4 * abs(amp[j])
        # the notch below its centre: a gain above 1 with a phase lag (a lag's gain falls as its phase does)
        assert abs(H) > 1.02 and np.angle(H) < -0.02
    # no notch (0 dB): the feed-forward makes the joint follow the command exactly
    flat = RE.actuate("notch_cascade_servo", dict(p, depth_db=[0.0, 0.0]), t, cmd)
    assert np.abs(flat - cmd(t)).max() < 1e-5 * np.abs(amp).max()
    # disturbance observer: the joint s^2 q = rho u, u = a_ref + Q (u - s^2 q) give, eliminating u,
    # H = (s^2 + k_d s + k_p) / (s^2 M + k_d s + k_p), M = (1 - Q) / rho + Q, Q = w_q^2 / (s + w_q)^2
    p = dict(f_c_hz=[15.0, 20.0], zeta=[0.8, 0.9], q_over_fc=[3.0, 2.5], inertia_ratio=[0.6, 1.6],
             a_f_rad_s2=[0.0, 0.0])
    q = RE.actuate("dob_servo", p, t, cmd)
    for j, g in ((0, 0), (3, 1)):
        wc = 2 * math.pi * p["f_c_hz"][g]
        kp, kd, wq, rho = wc * wc, 2 * p["zeta"][g] * wc, p["q_over_fc"][g] * wc, p["inertia_ratio"][g]
        Q = wq * wq / (s + wq) ** 2
        Hx = (s * s + kd * s + kp) / (s * s * ((1 - Q) / rho + Q) + kd * s + kp)
        H = _ratio(t, q[:, j], cmd(t)[:, j], w)
        assert H == pytest.approx(Hx, abs=1e-4) and abs(H - 1) > 0.03
        # the same as polynomials: rho (s + w_q)^2 (s^2 + k_d s + k_p) over s^2 ((s + w_q)^2 + (rho - 1) w_q^2) +
        # rho (s + w_q)^2 (k_d s + k_p)
        sq = np.polymul([1, wq], [1, wq])
        num = rho * np.polymul(sq, [1, kd, kp])
        den = np.polyadd(np.polymul([1, 0, 0], np.polyadd(sq, [(rho - 1) * wq * wq])), rho * np.polymul(sq, [kd, kp]))
        y = signal.lsim((num, den), cmd(t)[:, j], t - t[0])[1]
        assert np.abs(y - q[:, j]).max() < 1e-4 * abs(amp[j])
    # a matched inertia: the observer makes the joint the nominal double integrator, and the feed-forward tracks it
    same = RE.actuate("dob_servo", dict(p, inertia_ratio=[1.0, 1.0]), t, cmd)
    assert np.abs(same - cmd(t)).max() < 1e-5 * np.abs(amp).max()
    # the joint's Coulomb friction at a constant speed: the observer (Q(0) = 1) removes it, no error left, where the
    # loop alone would trail by a_f / (rho k_p)
    v, a_f = 5.0, 80.0
    pf = dict(p, a_f_rad_s2=[5.0, a_f])
    qr = RE.actuate("dob_servo", pf, t, ramp(v))[:, 3]
    sel = (t > 0.4) & (t < 0.6)
    pd_lag = a_f / (1.6 * (2 * math.pi * 20.0) ** 2)
    assert np.abs(qr - v * t)[sel].max() < 1e-3 * pd_lag
    # ... and on the sinusoid its residual is small against the friction-free joint's motion
    qf = RE.actuate("dob_servo", pf, t, cmd)[:, 3]
    assert 0 < np.abs(qf - q[:, 3])[late].max() < 0.05 * amp[3]
    # the draws stay in the documented ranges and every drawn loop is stable
    rng = np.random.default_rng(71)
    for _ in range(200):
        a, b = RE.draw_params("notch_cascade_servo", rng), RE.draw_params("dob_servo", rng)
        assert all(20 <= f <= 60 for f in a["f_n_hz"]) and all(10 <= d <= 25 for d in a["depth_db"])
        assert all(0.15 <= z <= 0.4 for z in a["zeta_n"]) and all(1.5 <= r <= 3 for r in a["mode_over_fv"])
        assert all(3 <= n <= 6 for n in a["n_p"]) and all(10 <= f <= 25 for f in b["f_c_hz"])
        assert all(0.7 <= z <= 1.0 for z in b["zeta"]) and all(2 <= r <= 4 for r in b["q_over_fc"])
        assert all(1.25 - 1e-9 <= max(r, 1 / r) <= 2 + 1e-9 for r in b["inertia_ratio"])
        assert 2 <= b["a_f_rad_s2"][0] <= 10 and 20 <= b["a_f_rad_s2"][1] <= 100
        for g in (0, 1):
            wn, zn = 2 * math.pi * a["f_n_hz"][g], a["zeta_n"][g]
            zz = zn * 10 ** (-a["depth_db"][g] / 20)
            wv = wn / a["mode_over_fv"][g]
            den = np.polyadd(np.polymul([1, 0, 0], [1, 2 * zn * wn, wn * wn]),
                             np.polymul([1, 2 * zz * wn, wn * wn], [wv, wv * wv / a["n_p"][g]]))
            assert np.roots(den).real.max() < 0
            wc = 2 * math.pi * b["f_c_hz"][g]
            wq, rho = b["q_over_fc"][g] * wc, b["inertia_ratio"][g]
            sq = np.polymul([1, wq], [1, wq])
            den = np.polyadd(np.polymul([1, 0, 0], np.polyadd(sq, [(rho - 1) * wq * wq])),
                             rho * np.polymul(sq, [2 * b["zeta"][g] * wc, wc * wc]))
            assert np.roots(den).real.max() < 0


def test_fresh7_rate_dependent_adhesion_holds_harder_the_faster_it_is_peeled():
    from peel_ros.core.reality.cases import contact_forms

    obj = ObjectConfig()
    m, g = obj.mass_kg / 52, 9.81
    F0, v0, n = 1.0 * m * g, 0.02, 0.5
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    cf = ContactForms(adhesion="rate", adhesion_n=F0, adhesion_len_m=3e-3, adhesion_v0_m_s=v0, adhesion_exp=n)
    # the plate pulled down at g + alpha: in its frame each tile is drawn off by m alpha against F0 (1 + (u / v0)^n);
    # above F0 it peels at the speed where the two balance, u* = v0 (m alpha / F0 - 1)^(1 / n), set by the load
    for k in (2.0, 3.0):
        t, tr = _accel_traj(0.0, -(g + k * F0 / m), dur=0.17 / k, rest=0.02)
        r = simulate_reality(obj, tr, num, cf, seed=0)
        gap = r["tiles"][:, :, 2].mean(axis=1) - obj.thickness_m / 2
        sel = (gap > 1.2e-3) & (gap < 2.8e-3)   # past the approach (time constant m / (d pull / du): 4-8 ms)
        u = np.polyfit(r["t"][sel], gap[sel], 1)[0]
        assert u == pytest.approx(v0 * (k - 1) ** (1 / n), rel=0.03), k
    # below F0 it holds; a rate-independent pull of the same F0 (break-off) lets go and the tile flies off
    t, tr = _accel_traj(0.0, -(g + 0.8 * F0 / m), dur=0.04, rest=0.02)
    held = simulate_reality(obj, tr, num, cf, seed=0)["tiles"][-1, :, 2]
    assert held.max() < obj.thickness_m / 2 + 1e-6
    t, tr = _accel_traj(0.0, -(g + 2.0 * F0 / m), dur=0.03, rest=0.02)
    static = ContactForms(adhesion="break_off", adhesion_n=F0, adhesion_len_m=3e-3)
    free = simulate_reality(obj, tr, num, static, seed=0)["tiles"][:, :, 2].mean(axis=1)
    peel = simulate_reality(obj, tr, num, cf, seed=0)["tiles"][:, :, 2].mean(axis=1)
    assert free[-1] - obj.thickness_m / 2 > 2 * (peel[-1] - obj.thickness_m / 2) > 0
    rng = np.random.default_rng(72)
    for _ in range(200):
        p = RE.draw_params("rate_dependent_adhesion", rng)
        assert 0.3 <= p["force_n"] / RE.TILE_WEIGHT_N <= 3 and 5e-5 <= p["length_m"] <= 3e-4
        assert 0.01 <= p["v0_m_s"] <= 0.05 and 0.3 <= p["exponent"] <= 0.7
    c = contact_forms(dict(effects=[dict(form="rate_dependent_adhesion", params=p)]))
    assert (c.adhesion, c.adhesion_n, c.adhesion_len_m, c.adhesion_v0_m_s, c.adhesion_exp) == (
        "rate", p["force_n"], p["length_m"], p["v0_m_s"], p["exponent"])


def _ramped_accel_traj(a, t_ramp=0.05, hold=0.1, dt=2.5e-5, rest=0.02):
    """The plate accelerating along x, the acceleration raised smoothly (a cosine) from 0 to a over t_ramp."""
    t = -rest + np.arange(int(round((t_ramp + hold + rest) / dt)) + 1) * dt
    acc = np.where(t < 0, 0.0, np.where(t < t_ramp, 0.5 * a * (1 - np.cos(np.pi * np.clip(t, 0, None) / t_ramp)), a))
    vel = np.concatenate([[0.0], np.cumsum(0.5 * (acc[1:] + acc[:-1]) * dt)])
    pos = np.concatenate([[0.0], np.cumsum(0.5 * (vel[1:] + vel[:-1]) * dt)])
    tr = np.zeros((len(t), 15))
    tr[:, 0], tr[:, 5], tr[:, 10] = pos, vel, acc
    return t, tr


def test_fresh7_dahl_friction_presliding_and_its_coulomb_limit():
    from scipy.integrate import solve_ivp

    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import reality_params

    obj = ObjectConfig()
    g, xc, m = 9.81, 1e-5, obj.mass_kg / 52
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    dahl = ContactForms(friction="dahl", friction_a=xc)
    # one tile resting on the plate (each point at the resting overlap), moved along x by x(t) = X sin(w t): the
    # kernel's friction force against Dahl's ODE z' = u - |u| z / x_c per point (x_c = F_c / sigma0, F_c = mu_k m g
    # / 4), F = -4 (sigma0 z + sigma1 z'), solved by solve_ivp: the pre-sliding spring 4 sigma0 at small
    # amplitude, the hysteresis loop and the Coulomb level mu_k m g at large amplitude
    prm = reality_params(obj, num, dahl)
    s0, s1 = prm[K.R_FRIC_A], prm[K.R_FRIC_B]
    assert s0 == pytest.approx(obj.mu_k * m * g / 4 / xc)
    a0 = (m * g / obj.k_contact_si) ** (1 / obj.contact_exponent)
    dt, w = num.dt_s, 2 * math.pi * 20.0
    for X in (0.05 * xc, 3 * xc, 30 * xc):
        # called at t_k as the integrator does: the positions at t_k, the velocity of the step's middle
        tt = np.arange(1, int(0.1 / dt)) * dt
        anc, slide, incont, bond = np.zeros((4, 2)), np.zeros(4, np.int64), np.zeros(4, np.int64), np.zeros(4)
        F, T, Rt = np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3, 3))
        fx = np.empty(len(tt))
        q, wv = np.array([[1.0, 0, 0, 0]]), np.zeros((1, 3))
        for k, tk in enumerate(tt):
            xs = np.array([[X * math.sin(w * tk), 0.0, obj.thickness_m / 2 - a0]])
            v = np.array([[X * w * math.cos(w * (tk - dt / 2)), 0.0, 0.0]])
            K.forces(xs, v, q, wv, anc, slide, incont, bond, prm, np.zeros(0, np.int64), np.zeros(0, np.int64),
                     np.zeros((0, 3)), np.zeros(15), F, T, Rt)
            fx[k] = F[0, 0]
        fc = obj.mu_k * m * g / 4
        uu = lambda tq: X * w * math.cos(w * tq)
        sol = solve_ivp(lambda tq, z: [uu(tq) - abs(uu(tq)) * s0 * z[0] / fc], (0, tt[-1]), [0.0], rtol=1e-10,
                        atol=1e-16, dense_output=True, max_step=1e-4)
        z = sol.sol(tt)[0]
        want = -4 * (s0 * z + s1 * (np.array([uu(tq) for tq in tt]) - np.abs([uu(tq) for tq in tt]) * s0 * z / fc))
        assert np.abs(fx - want).max() < 0.01 * np.abs(want).max(), X
        if X < xc:   # the pre-sliding spring (and its damper): -4 (sigma0 x + sigma1 x')
            lin = -4 * (s0 * X * np.sin(w * tt) + s1 * X * w * np.cos(w * tt))
            assert np.abs(fx - lin).max() < 0.05 * np.abs(lin).max()
        if X > 10 * xc:  # sliding most of the cycle: at the fastest slip the Coulomb level mu_k m g
            fast = (np.abs(np.cos(w * tt)) > 0.9) & (tt > 0.02)
            assert np.abs(fx[fast]) == pytest.approx(obj.mu_k * m * g, rel=0.02)
    # the sheet on a plate raised slowly to an acceleration a < mu_k g lags it by about x_c ln(1 / (1 - a / (mu_k
    # g))) (Dahl's monotonic curve F = F_c (1 - exp(-x / x_c)); the tiles' contact jitter lets it creep back a
    # little, Dahl's drift), 20 x more than the regularised law's stick spring (a / w_t^2)
    t, tr = _ramped_accel_traj(0.5 * obj.mu_k * g, hold=0.01)
    r = simulate_reality(obj, tr, num, dahl, seed=0)
    lag = -(r["x"][-1] - r["x"][np.searchsorted(r["t"] + t[0], 0.0)])
    assert lag == pytest.approx(xc * math.log(2), rel=0.15)
    base = simulate_reality(obj, tr, num, ContactForms(), seed=0)
    assert -(base["x"][-1] - base["x"][np.searchsorted(base["t"] + t[0], 0.0)]) < 0.1 * lag
    # sliding: Dahl has no static peak, the sheet slides at mu_k from the start -- at an acceleration between mu_k g
    # and mu_s g too, where the regularised Coulomb law (mu_s 0.75) holds it; once it slides (10-40 ms) the slip
    # accelerates at a - mu_k g_eff (the start's transient shifts the slip by a few 10 um)
    for ax, az in ((14.0, 4.9), (4.6, 0.0)):
        t, tr = _accel_traj(ax, az)
        r = simulate_reality(obj, tr, num, dahl, seed=0)
        tt = r["t"] + t[0]
        slip = -(r["x"] - r["x"][np.searchsorted(tt, 0.0)])
        sel = tt > 0.01
        assert 2 * np.polyfit(tt[sel], slip[sel], 2)[0] == pytest.approx(ax - obj.mu_k * (g + az), rel=0.01), ax
        assert slip[-1] == pytest.approx(_slip_ode(ax, g + az, lambda v: obj.mu_k), abs=1.5e-4)
    r = simulate_reality(obj, tr, num, ContactForms(), seed=0)
    assert abs(r["x"][-1] - r["x"][np.searchsorted(r["t"] + t[0], 0.0)]) < 1e-5
    rng = np.random.default_rng(73)
    for _ in range(200):
        p = RE.draw_params("dahl_friction", rng)
        assert 2e-6 <= p["presliding_m"] <= 2e-5
    c = contact_forms(dict(effects=[dict(form="dahl_friction", params=p)]))
    assert (c.friction, c.friction_a) == ("dahl", p["presliding_m"])


def test_fresh7_ema_smoother_gain_phase_and_latency():
    # a constant velocity: seen late by the EMA's (1 - alpha) / alpha frames plus the stamps' latency
    v = 0.05
    rt, tiles, xy = _moving_tiles(v)
    p = dict(fps=90.0, alpha=0.4, latency_s=0.008)
    st, x, y, yaw = RE.observe("ema_smoother", p, rt, tiles, xy, 0.0, 0.9, np.random.default_rng(0), pose_from_tiles)
    assert np.diff(st).mean() == pytest.approx(1 / 90, rel=1e-6)
    lag = (st - x / v)[st > 0.4]
    assert np.abs(lag - (0.008 + 0.6 / 0.4 / 90)).max() < 1e-9
    # a spin plus a wobble at f: the spin's rate is kept; the wobble goes through alpha / (1 - (1 - alpha) z^-1)
    # (z = exp(i w T)) and the latency exp(-i w L), fitted against the stamps
    f, spin, wob = 11.0, 2.0, 0.05
    rt, tiles, xy = _wobbling_tiles(f, spin, wob)
    p = dict(fps=60.0, alpha=0.5, latency_s=0.012)
    st, x, y, yaw = RE.observe("ema_smoother", p, rt, tiles, xy, 0.0, 1.9, np.random.default_rng(1), pose_from_tiles)
    wf = 2 * math.pi * f
    H = 0.5 / (1 - 0.5 * np.exp(-1j * wf / 60.0)) * np.exp(-1j * wf * 0.012)
    sel = st > 0.5
    Mf = np.column_stack([st[sel], np.ones(sel.sum()), np.sin(wf * st[sel]), np.cos(wf * st[sel])])
    cy = np.linalg.lstsq(Mf, yaw[sel], rcond=None)[0]
    assert cy[0] == pytest.approx(spin, rel=1e-4)
    assert complex(cy[2], cy[3]) / wob == pytest.approx(H, abs=2e-3)
    cx = np.linalg.lstsq(Mf[:, 1:], x[sel], rcond=None)[0]
    assert complex(cx[1], cx[2]) / (0.002 * np.exp(0.3j)) == pytest.approx(H, abs=2e-3)
    assert abs(H) < 0.8 and np.angle(H) < -0.5
    rng = np.random.default_rng(74)
    for _ in range(100):
        d = RE.draw_params("ema_smoother", rng)
        assert d["fps"] in (60.0, 90.0, 120.0) and 0.3 <= d["alpha"] <= 0.8 and 0 <= d["latency_s"] <= 0.015


def test_fresh7_camera_scale_error_scales_and_turns_the_positions():
    from peel_ros.core.arm.kinematics import load_arm
    from peel_ros.core.reality.cases import draw_case, simulate_run

    # the error as a similarity in the complex plane: x + i y -> k e^(i r) (x + i y), yaw + r
    rng = np.random.default_rng(75)
    x, y, yaw = rng.normal(0, 2e-3, 50), rng.normal(0, 2e-3, 50), np.cumsum(rng.normal(0.05, 0.01, 50))
    p = dict(scale=0.94, rotation_deg=-3.0)
    xc, yc, yawc = RE.camera_error(p, x, y, yaw)
    z = 0.94 * np.exp(-3j * math.pi / 180) * (x + 1j * y)
    assert np.allclose(xc, z.real, rtol=0, atol=1e-15) and np.allclose(yc, z.imag, rtol=0, atol=1e-15)
    assert np.allclose(np.diff(yawc), np.diff(yaw)) and yawc[0] - yaw[0] == pytest.approx(-3 * DEG)
    assert np.hypot(xc, yc) == pytest.approx(0.94 * np.hypot(x, y), rel=1e-12)
    # in a case's run the camera's error is applied to what the camera reports (the truth is not touched)
    case = draw_case(np.random.default_rng([7, 0]), "fresh7", 1, kind="none")
    run = lambda c: simulate_run((ObjectConfig(), c, 0, load_arm(None), 10 * math.pi, 0.2, None))
    r0 = run(case)
    r1 = run(dict(case, effects=[dict(form="camera_scale_error", family="outside", stage="sensing", params=p)]))
    assert np.array_equal(r0["tv"], r1["tv"]) and np.array_equal(r0["gt"][0], r1["gt"][0])
    want = RE.camera_error(p, r0["x"], r0["y"], r0["yaw"])
    for a, b in zip((r1["x"], r1["y"], r1["yaw"]), want):
        assert np.array_equal(a, b)
    for _ in range(200):
        d = RE.draw_params("camera_scale_error", rng)
        assert 0.03 <= abs(d["scale"] - 1) <= 0.08 and 1 <= abs(d["rotation_deg"]) <= 4


def test_fresh7_warped_sheet_rests_on_its_rim_or_its_centre():
    from scipy.spatial.transform import Rotation

    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.cases import contact_forms, real_object
    from peel_ros.core.reality.sheet import reality_params

    # two tiles, the second turned by phi about the bending axis of their joint: the rest angle phi0 moves the
    # spring's zero, the torque -(k_b (phi - phi0) + c_b w) (zero at phi = phi0 and w = 0)
    obj, num = ObjectConfig(), RealityNumerics()
    l, phi0 = obj.tile_m, 0.2
    row = np.zeros(15)
    row[2] = -1.0
    for phi, wr in ((0.05, 0.0), (0.2, 0.0), (0.3, 0.0), (0.3, 1.5)):
        torque = []
        for rest in (0.0, phi0):
            # j's centre where its attachment point meets i's (no compression or shear spring force)
            xs = np.array([[0.0, 0.0, 0.0], [l / 2 * (1 + math.cos(phi)), 0.0, -l / 2 * math.sin(phi)]])
            q = np.array([[1.0, 0, 0, 0], [math.cos(phi / 2), 0.0, math.sin(phi / 2), 0.0]])
            w = np.array([[0.0, 0, 0], [0.0, wr, 0]])
            F, T, Rt = np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3, 3))
            prm = reality_params(obj, num, ContactForms(bending_rest_rad=rest))
            K.forces(xs, np.zeros((2, 3)), q, w, np.zeros((8, 2)), np.zeros(8, np.int64), np.zeros(8, np.int64),
                     np.zeros(8), prm, np.array([0]), np.array([1]), np.array([[1.0, 0, 0]]), row, F, T, Rt)
            torque.append(T[1, 1])
        assert torque[1] - torque[0] == pytest.approx(obj.k_b_si * phi0, rel=1e-6)
        if wr == 0.0:   # (turning, the shear dampers add their torque to both)
            assert torque[0] == pytest.approx(-obj.k_b_si * phi, rel=1e-6)
            assert torque[1] == pytest.approx(-obj.k_b_si * (phi - phi0), rel=1e-6, abs=1e-12)
    # on a still plate, settled: the contact points' loads (from the tiles' final poses, eq. (1) at each point)
    # carry the weight; a bowl (rim up) leaves the rim's points off and puts the load toward the centre, a dome
    # (rim down) the other way; the flat sheet touches at every point, the rim's tiles carrying 69 % of the load
    xy, _ = tile_layout(obj)
    rim = np.hypot(xy[:, 0], xy[:, 1]) > 0.025
    gq, hd = obj.tile_m / (2 * math.sqrt(3)), obj.thickness_m / 2
    pts = np.array([[sx * gq, sy * gq, -hd] for sy in (-1, 1) for sx in (-1, 1)])
    t = np.arange(int(0.6 / 2.5e-5) + 1) * 2.5e-5
    out = {}
    for rest in (0.0, -0.3, 0.3):
        r = simulate_reality(obj, np.zeros((len(t), 15)), RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0),
                             ContactForms(bending_rest_rad=rest), seed=0)
        R = Rotation.from_quat(r["final"]["q"][:, [1, 2, 3, 0]]).as_matrix()
        P = r["final"]["x"][:, None, :] + np.einsum("nij,cj->nci", R, pts)
        load = obj.k_contact_si / 4 * np.clip(-P[..., 2], 0, None) ** obj.contact_exponent
        assert load.sum() == pytest.approx(obj.mass_kg * 9.81, rel=0.01)
        out[rest] = (np.mean(load > 0), load[rim].sum() / load.sum(), r["tiles"][-1, :, 2].max() - hd)
    assert out[0.0][0] == 1.0 and out[0.0][1] == pytest.approx(rim.mean(), abs=0.02)
    assert out[-0.3][0] < 0.6 and out[-0.3][1] < out[0.0][1] - 0.1 and out[-0.3][2] > 1e-3
    assert out[0.3][0] < 0.6 and out[0.3][1] > out[0.0][1] + 0.1
    rng = np.random.default_rng(76)
    draws = [RE.draw_params("warped_sheet", rng)["rest_angle_rad"] for _ in range(200)]
    assert all(0.15 <= abs(d) <= 0.3 for d in draws) and min(draws) < 0 < max(draws)
    case = dict(effects=[dict(form="warped_sheet", params=dict(rest_angle_rad=-0.2))],
                perturb=dict.fromkeys(("mu_s", "mu_k", "k_b_nmm_per_deg", "c_b_nmm_s_per_deg", "k_c_n_per_mm",
                                       "mass_g"), 0.0))
    assert contact_forms(case).bending_rest_rad == -0.2 and real_object(obj, case) == obj


def _check_split(split: str, seed: int, forms: dict, rng: np.random.Generator) -> None:
    """A split's forms (name -> (family, stage), in FORMS' order), its case draws, and a short run of every form:
    finite joints and poses, the camera's frames."""
    from peel_ros.core.arm.kinematics import load_arm
    from peel_ros.core.reality import SPLITS
    from peel_ros.core.reality.cases import draw_case, simulate_run

    assert split in SPLITS
    assert RE.forms(split=split) == list(forms)
    assert {f: RE.FORMS[f][:2] for f in forms} == forms
    _check_split_draws(split, seed, 16)
    arm = load_arm(None)
    base = draw_case(np.random.default_rng([seed, 99]), split, 1, kind="none")
    for f in forms:
        fam, st, _ = RE.FORMS[f]
        case = dict(base, effects=[dict(form=f, family=fam, stage=st, params=RE.draw_params(f, rng))])
        r = simulate_run((ObjectConfig(), case, 0, arm, 10 * math.pi, 0.2, None))
        assert np.isfinite(r["qj"]).all() and np.isfinite(r["x"]).all() and np.isfinite(r["yaw"]).all(), f
        assert len(r["tv"]) > 20, f


def test_fresh7_split_its_cases_and_a_short_run_of_every_form():
    _check_split("fresh7", 7, {
        "notch_cascade_servo": ("actuation", "actuation"), "dob_servo": ("actuation", "actuation"),
        "rate_dependent_adhesion": ("adhesion", "object_dynamics"), "dahl_friction": ("friction", "object_dynamics"),
        "ema_smoother": ("sensing", "sensing"), "camera_scale_error": ("outside", "sensing"),
        "warped_sheet": ("outside", "object_dynamics")}, np.random.default_rng(77))


def test_compliance_forms_move_the_plate_off_the_joints():
    dt = 2.5e-5
    t = -0.05 + np.arange(int(1.5 / dt)) * dt
    w = 2.4 * 10 * math.pi
    th = -0.2 * envelope(t, 0.2, 100.0) * np.sin(w * t)
    X = np.zeros_like(t)
    p = dict(f_c_hz=25.0, zeta=0.15)
    tr = RE.plate_trajectory(t, X, th, "torsion_kv", p)
    wc = 2 * math.pi * 25.0
    Hx = (wc ** 2 + 2j * 0.15 * wc * w) / (wc ** 2 - w ** 2 + 2j * 0.15 * wc * w)
    H = _ratio(t, tr[:, 3], th, w, t_from=0.8)
    assert abs(H) == pytest.approx(abs(Hx), rel=0.01)
    assert np.angle(H) == pytest.approx(np.angle(Hx), abs=0.01)
    # the offset mode: driven by Theta'' + (e / r_g^2) X'' (here X in phase with Theta: the drive adds up)
    X2 = -0.003 * envelope(t, 0.2, 100.0) * np.sin(w * t)
    po = dict(f_c_hz=25.0, zeta=0.1, e_m=0.006, r_g_m=0.035)
    tr = RE.plate_trajectory(t, X2, th, "torsion_offset", po)
    k = 0.006 / 0.035 ** 2 * 0.003 / 0.2          # X'' / Theta'' amplitude ratio times e / r_g^2
    Hphi = w ** 2 * (1 + k) / (wc ** 2 - w ** 2 + 2j * 0.1 * wc * w)   # phi / Theta
    assert _ratio(t, tr[:, 3] - th, th, w, t_from=0.8) == pytest.approx(Hphi, abs=0.01 * abs(Hphi))
    pb = dict(f_b_hz=30.0, zeta=0.05, e_m=0.006, s=0.1)
    tr = RE.plate_trajectory(t, X, th, "bar_bending", pb, bar_length_m=0.5)
    wb = 2 * math.pi * 30.0
    Hu = 0.006 * w ** 2 / (wb ** 2 - w ** 2 + 2j * 0.05 * wb * w)   # u / Theta
    assert _ratio(t, tr[:, 2], th, w, t_from=0.8) == pytest.approx(Hu, abs=0.01 * abs(Hu))
    assert np.allclose(tr[:, 4], -1.5 / 0.5 * tr[:, 2])
    assert np.allclose(tr[:, 3], th)   # the bending mode leaves Theta to the joint


# ---- sensing -----------------------------------------------------------------------------------------------------

def _moving_tiles(v=0.05, T=1.0):
    obj = ObjectConfig()
    from peel_ros.core.physics.layout import tile_layout

    xy, _ = tile_layout(obj)
    rt = np.arange(0, T, 1e-3)
    tiles = np.zeros((len(rt), len(xy), 3))
    tiles[:, :, 0] = xy[:, 0] + v * rt[:, None]
    tiles[:, :, 1] = xy[:, 1]
    return rt, tiles, xy


def test_sensing_forms_see_the_object_late_or_skewed():
    v = 0.05
    rt, tiles, xy = _moving_tiles(v)
    rng = np.random.default_rng(0)
    st, x, y, yaw = RE.observe(None, None, rt, tiles, xy, 0.1, 0.9, rng, pose_from_tiles)
    assert np.allclose(x, v * st, atol=1e-9) and np.allclose(yaw, 0, atol=1e-9)
    assert np.diff(st).mean() == pytest.approx(1 / 60, rel=1e-6)
    st, x, y, yaw = RE.observe("frame_latency", dict(fps=90.0, latency_s=0.03, jitter_sd_s=0.002), rt, tiles, xy,
                               0.1, 0.9, rng, pose_from_tiles)
    lag = st - x / v
    assert lag.mean() == pytest.approx(0.03, abs=0.001) and 0.001 < lag.std() < 0.003
    assert np.all(np.diff(st) > 0) and np.diff(st).mean() == pytest.approx(1 / 90, rel=0.05)
    st, x, y, yaw = RE.observe("rolling_shutter", dict(readout_s=0.02, latency_s=0.005), rt, tiles, xy, 0.1, 0.9,
                               rng, pose_from_tiles)
    # rows read over 20 ms: the centre is seen ~10 ms after the first row; the frame stamped 5 ms after it
    assert (x / v - (st - 0.005)).mean() == pytest.approx(0.010, abs=0.001)
    # motion blur: the pose is the mean over the exposure, i.e. of mid-exposure; stamped at its start + latency
    st, x, y, yaw = RE.observe("motion_blur", dict(fps=30.0, exposure_s=0.012, latency_s=0.02), rt, tiles, xy,
                               0.1, 0.9, rng, pose_from_tiles)
    assert np.diff(st).mean() == pytest.approx(1 / 30, rel=1e-6)
    assert (x / v - (st - 0.02)).mean() == pytest.approx(0.006, abs=2e-4)
    # a lossy link: about drop_p of the frames lost, the rest late by the latency + an exponential transport time
    rt, tiles, xy = _moving_tiles(v, T=10.0)
    st, x, y, yaw = RE.observe("frame_drops", dict(drop_p=0.2, latency_s=0.02, transport_mean_s=0.003), rt, tiles,
                               xy, 0.1, 9.9, rng, pose_from_tiles)
    assert len(st) / (9.8 * 60) == pytest.approx(0.8, abs=0.04)
    lag = st - x / v
    assert lag.mean() == pytest.approx(0.023, abs=5e-4) and lag.min() >= 0.02 - 1e-9
    assert lag.std() == pytest.approx(0.003, rel=0.15) and np.all(np.diff(st) >= 0)


# ---- end to end -----------------------------------------------------------------------------------------------

def test_tiny_validation_end_to_end(tmp_path):
    from dataclasses import replace

    from peel_ros.core.gap.config import load_gap_config
    from peel_ros.core.gap.validate import format_tables, run_validation
    from peel_ros.core.arm.kinematics import load_arm

    cfg = replace(load_gap_config(None), seeds=2)
    lines = []
    res = run_validation(1, 3, ObjectConfig(), load_arm(None), cfg, workdir=tmp_path, n_runs=3, workers=2,
                         progress=False, keep=True, log=lines.append, split="heldout", kinds=("single",),
                         sim_duration_s=1.0, diagnose_effects=("command_latency",))
    assert res["heldout"]["cases"] == 1 and res["calibration"]["cases"] == 0
    pc = res["per_case"][0]
    assert pc["split"] == "heldout" and pc["truth"][0] in RE.forms(split="heldout")
    assert pc["verdict"] in ("none", "unexplained", "command_latency")
    assert (tmp_path / "truth" / "case_000.json").exists() and (tmp_path / "case_000" / "bag").exists()
    assert "held-out forms" in format_tables(res) and len(lines) == 1
    # no ground-truth topics in the blind bag
    from peel_ros.core.gap.bags import read_bag

    bd = read_bag(tmp_path / "case_000" / "bag")
    assert getattr(bd, "gt_pose", None) is None or len(bd.gt_pose[0]) == 0


def test_every_field_that_can_change_a_simulation_changes_the_cache_key():
    from dataclasses import fields, replace

    from peel_ros.core.gap.config import GapConfig
    from peel_ros.core.gap.validate import DECISION_FIELDS, sim_cache_key

    cfg, obj = GapConfig(), ObjectConfig()
    names = {f.name for f in fields(GapConfig)}
    assert DECISION_FIELDS <= names, DECISION_FIELDS - names          # a renamed field is not silently dropped
    k0 = sim_cache_key(cfg, obj)
    assert sim_cache_key(GapConfig(), ObjectConfig()) == k0
    for f in fields(GapConfig):
        v = getattr(cfg, f.name)
        other = {"thrown_runs": "omit", "running_drift": "keep"}.get(f.name, {"node": "corners"}.get(v, "node"))
        nv = (v + 1 if isinstance(v, int) else v * 1.01 if isinstance(v, float) else tuple(x * 1.01 for x in v)
              if isinstance(v, tuple) else other)   # a valid other choice
        changed = sim_cache_key(replace(cfg, **{f.name: nv}), obj) != k0
        assert changed == (f.name not in DECISION_FIELDS), f.name
    assert sim_cache_key(cfg, replace(obj, mass_g=obj.mass_g * 1.01)) != k0


@pytest.mark.timeout(900)  # two validations of one case (a diagnosis each); the parameter check adds simulations
def test_the_validation_cache_is_reused_until_what_it_depends_on_changes(tmp_path, monkeypatch):
    import json
    from dataclasses import replace

    from peel_ros.core.arm.kinematics import load_arm
    from peel_ros.core.gap import validate as V
    from peel_ros.core.gap.config import load_gap_config

    cfg = replace(load_gap_config(None), seeds=2, floor_structural_factor=0.0)   # no structural check: its sims cost
    cache = tmp_path / "cache"

    def run(c):
        res = V.run_validation(1, 3, ObjectConfig(), load_arm(None), c, workdir=tmp_path / "w", n_runs=3, workers=2,
                               progress=False, split="heldout", kinds=("single",), sim_duration_s=0.9,
                               diagnose_effects=("command_latency",), cache_dir=cache)
        d = V.case_cache_dir(cache, "heldout", 3, 3, 0)
        return res["per_case"][0]["verdict"], (d / "sims.pkl").stat().st_mtime_ns, (d / "case.json").stat().st_mtime_ns

    v1, sims1, bag1 = run(cfg)
    assert run(cfg) == (v1, sims1, bag1)                                      # nothing simulated again
    assert run(replace(cfg, significant_gap=2.5))[1:] == (sims1, bag1)        # a decision: re-scored from the cache
    _, sims2, bag2 = run(replace(cfg, drift_tail_s=0.2))                       # the statistics change: simulated again
    assert sims2 != sims1 and bag2 == bag1
    monkeypatch.setattr(V, "reality_key", lambda arm: dict(code="another reality"))
    _, sims3, bag3 = run(cfg)                                                  # another reality: a new bag ...
    assert bag3 != bag1
    stamp = json.loads((V.case_cache_dir(cache, "heldout", 3, 3, 0) / "case.json").read_text())
    assert stamp["reality"] == dict(code="another reality")
    monkeypatch.setattr(V, "reality_key", lambda arm: dict(code="a third reality"))
    _, sims4, bag4 = run(cfg)          # a new bag drawn bit for bit as before (that form's code did not change) ...
    assert bag4 != bag3 and sims4 == sims3                                     # ... keeps its simulations
    from peel_ros.core.reality import cases as RC
    real_object = RC.real_object
    monkeypatch.setattr(RC, "real_object", lambda nominal, case: replace(real_object(nominal, case),
                                                                         mass_g=1.05 * real_object(nominal, case).mass_g))
    monkeypatch.setattr(V, "reality_key", lambda arm: dict(code="a heavier reality"))
    _, sims5, bag5 = run(cfg)                                                  # a bag that differs: simulated again
    assert bag5 != bag4 and sims5 != sims4


def test_figure_intervals_against_scipy_and_by_coverage():
    from scipy.stats import binomtest

    from peel_ros.core.gap.validate import median_interval, target_reading, wilson_interval

    for k, n in ((8, 12), (0, 4), (15, 15), (1, 7)):
        ref = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval([1] * k + [0] * (n - k)) == pytest.approx((ref.low, ref.high), abs=1e-4)
    assert wilson_interval([]) is None and median_interval([0.1] * 5) is None
    # the median's interval covers the true median of a skewed law in >= 95 % of samples of 12 (exactly 96.1 %)
    rng = np.random.default_rng(0)
    hits = [lo <= np.log(2) <= hi for lo, hi in (median_interval(rng.exponential(size=12)) for _ in range(4000))]
    assert 0.95 <= np.mean(hits) <= 0.975
    assert target_reading(0.67, (0.39, 0.86), ">=", 0.90) == "missed"
    assert target_reading(0.67, (0.39, 0.86), ">=", 0.80) == "undecided"
    assert target_reading(0.0, (0.0, 0.49), "<=", 0.10) == "undecided"
    assert target_reading(0.0, (0.0, 0.05), "<=", 0.10) == "met"


def test_scoring_reads_todays_and_per_stage_reports():
    from peel_ros.core.gap.validate import read_report, score_reality

    legacy = dict(verdict=dict(effect="unexplained"),
                  candidates=[dict(effect="viscous_friction", stage="object_dynamics",
                                   heldout_stage_gap=dict(actuation=1.0, object_dynamics=2.0, sensing=0.0))],
                  stages=dict(actuation=dict(significant=False, gap_before=1.0),
                              object_dynamics=dict(significant=True, gap_before=4.0)))
    r = read_report(legacy)
    assert r["names"] == set() and r["flagged"] == {"object_dynamics"}
    per = dict(verdict=dict(effect="actuator_lag", stages=dict(
        actuation=dict(effect="actuator_lag", effects=["actuator_lag", "command_latency"], gap_before=10.0, gap_after=1.5),
        object_dynamics=dict(effect="none"), sensing=dict(effect="camera_latency", gap_before=4.0, gap_after=1.0))),
        candidates=[], stages={})
    p = read_report(per)
    assert p["names"] == {"actuator_lag", "command_latency", "camera_latency"}
    assert p["flagged"] == {"actuation", "sensing"} and p["shrinkage"]["actuation"] == pytest.approx(0.85)
    e = lambda form, fam, st: dict(form=form, family=fam, stage=st, params={})
    results = [
        dict(case=dict(split="heldout", kind="single", effects=[e("stribeck_lorentz", "friction", "object_dynamics")]),
             read=r, shrink=0.5),
        dict(case=dict(split="heldout", kind="two", effects=[e("servo2_resonant", "actuation", "actuation"),
                                                             e("rolling_shutter", "sensing", "sensing")]),
             read=p, shrink=None),
        dict(case=dict(split="heldout", kind="none", effects=[]), read=r, shrink=None),
        dict(case=dict(split="calibration", kind="outside", effects=[e("softer_sheet", "outside", "object_dynamics")]),
             read=r, shrink=None),
    ]
    s = score_reality(results)
    h, c = s["heldout"], s["calibration"]
    assert h["cases"] == 3 and h["top1_in_library"] == 0.0 and h["median_stage_shrinkage"] == 0.5
    assert h["both_named"] == 1.0 and h["false_alarm_rate"] == 1.0 and h["right_stage"] == pytest.approx(2 / 3)
    assert h["confusion_stage"]["actuation+sensing"] == {"actuation+sensing": 1}
    assert c["outside_not_blamed"] == 1.0 and c["right_stage"] == 1.0
    assert "stands_clear" not in h  # no case carries its effect size


def test_scoring_also_gives_the_cases_whose_effects_stand_clear():
    from peel_ros.core.gap.validate import format_tables, score_reality

    e = lambda form, fam, st: dict(form=form, family=fam, stage=st, params={})
    said = lambda name, st: dict(overall=name, per_stage={st: name}, names={name} - {"none"},
                                 flagged=set() if name == "none" else {st}, shrinkage={})
    fric = e("dahl_friction", "friction", "object_dynamics")
    results = [dict(case=dict(split="fresh7", kind="single", effects=[fric]), read=said("none", "object_dynamics"),
                    shrink=None, stands_clear=False),
               dict(case=dict(split="fresh7", kind="single", effects=[fric]),
                    read=said("viscous_friction", "object_dynamics"), shrink=0.8, stands_clear=True),
               dict(case=dict(split="fresh7", kind="none", effects=[]), read=said("none", "object_dynamics"),
                    shrink=None, stands_clear=False)]
    s = score_reality(results)["fresh7"]
    assert s["top1_in_library"] == 0.5 and s["n_in_library"] == 2 and s["right_stage"] == pytest.approx(2 / 3)
    sc = s["stands_clear"]
    # the invisible friction is left out; a no-effect case always counts (its right answer is none)
    assert sc["left_out"] == 1 and sc["cases"] == 2 and sc["n_none"] == 1
    assert sc["top1_in_library"] == 1.0 and sc["right_stage"] == 1.0 and sc["median_stage_shrinkage"] == 0.8
    text = format_tables({"fresh7": s})
    assert "Over the 2 cases whose every effect stands clear" in text and "1 cases left out" in text
    # one case without a measured size: no subset at all, rather than a subset that silently drops it
    results[0]["stands_clear"] = None
    assert "stands_clear" not in score_reality(results)["fresh7"]


def test_scoring_pools_splits_into_one_set():
    from peel_ros.core.gap.validate import format_tables, score_reality

    e = lambda form, fam, st: dict(form=form, family=fam, stage=st, params={})
    said = lambda name, st: dict(overall=name, per_stage={st: name}, names={name} - {"none"},
                                 flagged=set() if name == "none" else {st}, shrinkage={})
    results = [dict(case=dict(split="fresh9", kind="single", effects=[e("grain_friction", "friction",
                                                                          "object_dynamics")]),
                    read=said("viscous_friction", "object_dynamics"), shrink=0.9),
               dict(case=dict(split="fresh10", kind="single", effects=[e("wet_film_friction", "friction",
                                                                           "object_dynamics")]),
                    read=said("none", "object_dynamics"), shrink=None),
               dict(case=dict(split="fresh10", kind="none", effects=[]), read=said("none", "object_dynamics"),
                    shrink=None)]
    res = score_reality(results, {"both": ("fresh9", "fresh10")})
    assert res["fresh9"]["top1_in_library"] == 1.0 and res["fresh10"]["top1_in_library"] == 0.0
    assert res["both"]["cases"] == 3 and res["both"]["top1_in_library"] == 0.5 and res["both"]["n_none"] == 1
    assert res["both"]["pool"] == ["fresh9", "fresh10"]
    assert "### fresh9 + fresh10 pooled: 3 cases" in format_tables(res)
    # a validation's result also carries its cases and its seed beside the tables
    assert format_tables(dict(res, per_case=[{}], seed=3)) == format_tables(res)
    with pytest.raises(ValueError, match="fresh99"):
        score_reality(results, {"both": ("fresh9", "fresh99")})


def test_a_two_effect_case_draws_from_the_stages_its_split_has():
    from peel_ros.core.reality.cases import draw_case
    for i in range(20):
        c = draw_case(np.random.default_rng([5, i]), "fresh5", 5, kind="two")
        assert sorted(e["stage"] for e in c["effects"]) == ["actuation", "object_dynamics"]
        assert all(RE.FORMS[e["form"]][2] == "fresh5" for e in c["effects"])
    with pytest.raises(ValueError, match="fresh4"):
        draw_case(np.random.default_rng(0), "fresh4", 5, kind="two")


# ---- fresh8 ---------------------------------------------------------------------------------------------------------

def test_fresh8_actuation_forms_match_their_physics():
    from scipy import signal

    # the delayed digital loop against scipy's dlsim of K z^-2 / (1 - z^-1 + K z^-2) and its closed-form response
    fs, tau, w = 500.0, 8e-3, 2 * math.pi * 11
    k = np.arange(2000)
    xs = np.sin(w * k / fs) * np.minimum(k / 200.0, 1.0)
    q = RE._delayed_digital_loop(xs, 1 / (fs * tau))
    _, ref = signal.dlsim(([0, 0, 1 / (fs * tau)], [1, -1, 1 / (fs * tau)], 1 / fs), xs)
    assert np.allclose(q, ref[:, 0], atol=1e-12)
    H = _ratio(k / fs, q, xs, w, t_from=2.0)
    assert abs(H - RE.delayed_loop_H(w, fs, tau)) < 2e-3
    # in actuate: the joint at the sample instants is the loop's output, linear between them
    t = -0.1 + np.arange(int(1.0 / 2.5e-5) + 1) * 2.5e-5
    cmd = lambda tq: np.outer(np.sin(w * np.clip(tq, 0, None)) * (tq > 0), [0.01, 0.02, 0.01, 0.2])
    p = dict(servo_hz=fs, servo_phase=0.4, tau_s=[tau, 4 / fs])
    out = RE.actuate("delayed_digital_servo", p, t, cmd)
    for j, tj in ((1, tau), (3, 4 / fs)):
        assert abs(_ratio(t, out[:, j], cmd(t)[:, j], w, 0.5) - RE.delayed_loop_H(w, fs, tj)) < 0.01
    # the reference smoothing: a moving average over T, (1 - e^(-i w T)) / (i w T), then the first-order loop
    T, tau1 = 0.012, 2e-3
    p = dict(window_s=[T, T], tau_s=[tau1, tau1])
    out = RE.actuate("reference_smoothing_servo", p, t, cmd)
    want = (1 - np.exp(-1j * w * T)) / (1j * w * T) / (1 + 1j * w * tau1)
    assert abs(_ratio(t, out[:, 3], cmd(t)[:, 3], w, 0.5) - want) < 3e-3
    ma = RE.moving_average(np.ones(1000), 1e-3, 0.0105)
    assert ma[20] == pytest.approx(1.0) and ma[5] == pytest.approx(6 / 10.5)   # a step ramps up over the window


def test_fresh8_hardening_mount_against_its_ode():
    from scipy.integrate import solve_ivp

    dt, wn, z, ph = 2.5e-5, 2 * math.pi * 22, 0.1, 0.04
    t = np.arange(0, 0.5, dt)
    f = 1000.0 * np.sin(2 * math.pi * 11 * t)
    u, du, _ = RE._hardening_mode(f, dt, wn, z, ph)
    sol = solve_ivp(lambda s, y: [y[1], 1000.0 * math.sin(2 * math.pi * 11 * s) - 2 * z * wn * y[1]
                                  - wn * wn * (y[0] + y[0] ** 3 / ph ** 2)], (0, t[-1]), [0, 0], t_eval=t,
                    rtol=1e-9, atol=1e-12)
    assert np.max(np.abs(u - sol.y[0])) < 1e-4 * np.max(np.abs(sol.y[0]))
    # a soft spring (phi_h large) is the linear mode; the hardening one moves less at the same drive
    ul = RE._mode(f, dt, wn, z)[0]
    assert np.max(np.abs(RE._hardening_mode(f, dt, wn, z, 1e3)[0] - ul)) < 1e-4 * np.max(np.abs(ul))
    assert np.max(np.abs(u)) < 0.9 * np.max(np.abs(ul))
    # in the plate: Theta_plate = Theta_joint + phi, phi driven by -Theta''
    th = 0.17 * np.sin(2 * math.pi * 11 * t)
    tr = RE.plate_trajectory(t, np.zeros_like(t), th, "hardening_mount", dict(f_0_hz=22.0, zeta=0.1, phi_h_rad=ph))
    ddth = np.gradient(np.gradient(th, dt), dt)
    assert np.allclose(tr[:, 3] - th, RE._hardening_mode(np.ascontiguousarray(-ddth), dt, wn, z, ph)[0])


def test_fresh8_patchy_adhesion_pulls_only_inside_its_patch():
    obj = ObjectConfig()
    t, tr = _accel_traj(0.0, dur=0.04)
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    F = 2 * obj.mass_kg / 52 * 9.81
    run = lambda cf: simulate_reality(obj, tr, num, cf, seed=0)["tiles"]
    patch = lambda r: ContactForms(adhesion="patch", adhesion_n=F, adhesion_len_m=1e-4, adhesion_patch_m=(0, 0, r))
    # a film over the whole plate is the break-off pull; a film of no size is no pull
    assert np.array_equal(run(patch(1.0)), run(ContactForms(adhesion="break_off", adhesion_n=F, adhesion_len_m=1e-4)))
    assert np.array_equal(run(patch(0.0)), run(ContactForms(adhesion="patch", adhesion_len_m=1e-4)))
    # a film of radius 25 mm about the centre: the tiles inside are pressed in as by weight + F, those outside not
    tiles = run(patch(0.025))[-1]
    r = np.hypot(tiles[:, 0], tiles[:, 1])
    m = obj.mass_kg / 52
    for sel, load in ((r < 0.012, m * 9.81 + F), (r > 0.032, m * 9.81)):
        assert sel.sum() >= 4
        a = (load / obj.k_contact_si) ** (1 / obj.contact_exponent)
        assert tiles[sel, 2].mean() == pytest.approx(obj.thickness_m / 2 - a, abs=0.15 * a)
    from peel_ros.core.reality.cases import contact_forms

    p = RE.draw_params("patchy_adhesion", np.random.default_rng(3))
    c = contact_forms(dict(effects=[dict(form="patchy_adhesion", params=p)]))
    assert c.adhesion == "patch" and c.adhesion_patch_m == (*p["centre_m"], p["radius_m"])


def test_fresh8_slip_weakening_friction_slides_as_its_law_says():
    obj = ObjectConfig()
    ax, az = 14.0, 4.9
    t, tr = _accel_traj(ax, az)
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    slip = lambda cf: (lambda r: -(r["x"][-1] - r["x"][np.searchsorted(r["t"] + t[0], 0.0)]))(
        simulate_reality(obj, tr, num, cf, seed=0))
    w, dc = 0.4, 2e-4
    cf = ContactForms(friction="slip_weakening", friction_a=w, friction_b=dc, friction_heal_s=0.1)
    g, h, v, x = 9.81 + az, 0.04 / 20000, 0.0, 0.0
    for _ in range(20000):   # a rigid block: v' = ax - mu_k (1 - w (1 - exp(-x / D_c))) g
        v = max(v + h * (ax - obj.mu_k * (1 - w * (1 - math.exp(-x / dc))) * g), 0.0)
        x += h * v
    assert slip(cf) == pytest.approx(x, rel=0.04)
    # no weakening: the Coulomb law, bitwise
    a = simulate_reality(obj, tr, num, ContactForms(friction="slip_weakening", friction_a=0.0, friction_b=dc,
                                                     friction_heal_s=0.1), seed=0)["tiles"]
    assert np.array_equal(a, simulate_reality(obj, tr, num, ContactForms(), seed=0)["tiles"])
    with pytest.raises(ValueError):
        simulate_reality(obj, tr, num, ContactForms(friction="slip_weakening", friction_a=0.3, friction_b=dc,
                                                    friction_heal_s=0.1, adhesion="dwell", adhesion_tau_s=0.1))


def test_fresh8_butterworth_pose_gain_phase():
    from scipy import signal

    fps, fc = 90.0, 12.0
    b, a = RE.butterworth_ba(fc, fps)
    k = np.arange(900)
    for f in (2.0, 8.0, 14.0):
        z = np.sin(2 * math.pi * f * k / fps)
        y = RE.butterworth(z, b, a)
        H = _ratio(k / fps, y, z, 2 * math.pi * f, t_from=4.0)
        # the bilinear Butterworth: the analog one at the pre-warped frequency tan(pi f / fps) / tan(pi fc / fps)
        r = math.tan(math.pi * f / fps) / math.tan(math.pi * fc / fps)
        assert abs(H - 1 / (1 - r * r + 1j * math.sqrt(2) * r)) < 2e-3
    assert abs(signal.freqz(b, a, [fc], fs=fps)[1][0]) == pytest.approx(2 ** -0.5)
    assert np.allclose(RE.butterworth(np.full(50, 0.3), b, a), 0.3)   # started at rest on the first frame


def test_fresh8_torn_sheet_misses_the_tiles_at_its_tear():
    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality.sheet import torn_keep

    obj = ObjectConfig()
    xy0, _ = tile_layout(obj)
    keep = torn_keep(xy0, 8, 0.0)
    gone = np.setdiff1d(np.arange(len(xy0)), keep)
    assert len(keep) == len(xy0) - 8 and len(gone) == 8
    assert np.all(xy0[gone, 0] > xy0[:, 0].mean())                 # on the side of the tear (+x)
    t, tr = _accel_traj(0.0, dur=0.03)
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    r = simulate_reality(obj, tr, num, ContactForms(torn_tiles=8, torn_angle_rad=0.0), seed=0)
    assert r["tiles"].shape[1] == len(xy0) - 8 and np.allclose(r["layout"], xy0[keep])
    # each remaining tile as heavy as before: it rests at the same overlap
    a = (obj.mass_kg / len(xy0) * 9.81 / obj.k_contact_si) ** (1 / obj.contact_exponent)
    assert r["tiles"][-1, :, 2].mean() == pytest.approx(obj.thickness_m / 2 - a, abs=0.03 * a)


def test_fresh8_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh8" in SPLITS
    rng = np.random.default_rng(88)
    for _ in range(50):
        d = RE.draw_params("delayed_digital_servo", rng)
        assert all(3.0 <= tau * d["servo_hz"] <= 8.0 for tau in d["tau_s"])   # K = T / tau <= 1/3: stable
    _check_split("fresh8", 8, {
        "delayed_digital_servo": ("actuation", "actuation"), "reference_smoothing_servo": ("actuation", "actuation"),
        "patchy_adhesion": ("adhesion", "object_dynamics"), "slip_weakening_friction": ("friction", "object_dynamics"),
        "hardening_mount": ("plate_compliance", "object_dynamics"), "butterworth_pose": ("sensing", "sensing"),
        "torn_sheet": ("outside", "object_dynamics")}, rng)


# ---- fresh9 ---------------------------------------------------------------------------------------------------------

def test_fresh9_actuation_forms_match_their_physics():
    # each against its own state equations (the closed loop's states), evaluated apart from the transfer functions
    t = -0.1 + np.arange(int(1.0 / 2.5e-5) + 1) * 2.5e-5
    w = 2 * math.pi * 11
    cmd = lambda tq: np.outer(np.sin(w * np.clip(tq, 0, None)) * (tq > 0), [0.01, 0.02, 0.01, 0.2])
    p = dict(f_v_hz=[70.0, 140.0], n_p=[5.0, 3.5], r_f=[1.8, 0.8])
    out = RE.actuate("velocity_filter_servo", p, t, cmd)
    for j, g in ((0, 0), (3, 1)):
        wv = 2 * math.pi * p["f_v_hz"][g]
        tau, tf = p["n_p"][g] / wv, p["r_f"][g] / wv
        # q' = v, v' = w_v ((x - q) / tau - v_f), v_f' = (v - v_f) / T_f
        A = np.array([[0, 1, 0], [-wv / tau, 0, -wv], [0, 1 / tf, -1 / tf]])
        want = _state_response(A, np.array([0, wv / tau, 0]), np.array([1.0, 0, 0]), w)
        assert abs(_ratio(t, out[:, j], cmd(t)[:, j], w, 0.5) - want) < 3e-3
        assert abs(RE.tf_H(RE.velocity_filter_tf(p, g), w) - want) < 1e-9
    p = dict(f_v_hz=[70.0, 180.0], n_p=[5.0, 3.0], n_n=[2.5, 5.0], f_c_hz=900.0)
    out = RE.actuate("pi_velocity_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        kv = 2 * math.pi * p["f_v_hz"][g]
        kp, tn, tc = kv / p["n_p"][g], p["n_n"][g] / kv, 1 / (2 * math.pi * p["f_c_hz"])
        # q' = v, v' = i, I' = e_v = K_p (x - q) - v, i' = (K_v (e_v + I / T_n) - i) / T_c
        A = np.array([[0, 1, 0, 0], [0, 0, 0, 1], [-kp, -1, 0, 0], [-kv * kp / tc, -kv / tc, kv / (tn * tc), -1 / tc]])
        want = _state_response(A, np.array([0, 0, kp, kv * kp / tc]), np.array([1.0, 0, 0, 0]), w)
        assert abs(_ratio(t, out[:, j], cmd(t)[:, j], w, 0.5) - want) < 3e-3
        assert abs(RE.tf_H(RE.pi_velocity_tf(p, g), w) - want) < 1e-9
    # every draw stable
    rng = np.random.default_rng(19)
    for _ in range(200):
        for f, tf_ in (("velocity_filter_servo", RE.velocity_filter_tf), ("pi_velocity_servo", RE.pi_velocity_tf)):
            d = RE.draw_params(f, rng)
            for g in (0, 1):
                assert np.all(np.roots(tf_(d, g)[1]).real < 0), (f, d)


def test_fresh9_pressure_adhesion_pulls_as_hard_as_the_film_was_pressed():
    obj = ObjectConfig()
    t, tr = _accel_traj(0.0, dur=0.08)
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    W = obj.mass_kg / 52 * 9.81
    for F0, ns, load in ((1.0 * W, 4.0 * W, W / (1 - 0.25)),   # below saturation: N = W + F0 N / N_sat
                         (3.0 * W, 1.5 * W, 4.0 * W)):          # pressed past N_sat by its own pull: N = W + F0
        cf = ContactForms(adhesion="pressure", adhesion_n=F0, adhesion_len_m=1e-4, adhesion_nsat_n=ns)
        z = float(simulate_reality(obj, tr, num, cf, seed=0)["tiles"][-1, :, 2].mean())
        a = (load / obj.k_contact_si) ** (1 / obj.contact_exponent)
        assert z == pytest.approx(obj.thickness_m / 2 - a, abs=0.03 * a), (F0, ns)
    with pytest.raises(ValueError):
        simulate_reality(obj, tr, num, ContactForms(adhesion="pressure", adhesion_n=W, adhesion_len_m=1e-4), seed=0)


def test_fresh9_grain_friction_turns_with_the_sheet():
    obj = ObjectConfig()
    ax, az = 14.0, 4.9
    t, tr = _accel_traj(ax, az)
    a = 0.3
    for seed in (0, 3):
        num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=90.0)
        rng = np.random.default_rng(seed)
        rng.uniform(-1, 1, 2)
        yaw0 = rng.uniform(-1, 1) * 90.0 * DEG           # the sheet's start yaw (sheet.simulate_reality's draw)
        r = simulate_reality(obj, tr, num, ContactForms(friction="grain", friction_a=a), seed=seed)
        slip = -(r["x"][-1] - r["x"][np.searchsorted(r["t"] + t[0], 0.0)])
        mu = 0.4 * (1 - a * math.cos(2 * yaw0))          # sliding along the plate's x, at yaw0 to the grain
        assert slip == pytest.approx(_slip_ode(ax, 9.81 + az, lambda v: mu), rel=0.05), (seed, yaw0)


def test_fresh9_bar_sway_moves_the_plate_sideways_as_its_mode_says():
    dt = 2.5e-5
    t = np.arange(0, 1.0, dt)
    w, A = 2 * math.pi * 11, 0.17
    th = A * np.sin(w * t) * np.minimum(t / 0.2, 1.0)
    p = dict(f_s_hz=17.0, zeta=0.03, h_m=0.04)
    tr = RE.plate_trajectory(t, np.zeros_like(t), th, "bar_sway", p)
    base = RE.plate_trajectory(t, np.zeros_like(t), th)
    assert np.array_equal(np.delete(tr, [1, 6, 11], axis=1), np.delete(base, [1, 6, 11], axis=1))
    wn = 2 * math.pi * p["f_s_hz"]
    # steady state: Y = -h Theta'' / (w_n^2 - w^2 + 2 i zeta w_n w), Theta'' = -w^2 Theta
    want = p["h_m"] * w * w / (wn * wn - w * w + 2j * p["zeta"] * wn * w)
    assert abs(_ratio(t, tr[:, 1], th, w, 0.6) - want) < 0.01 * abs(want)
    s = t > 0.3
    assert np.allclose(tr[s, 11], np.gradient(tr[:, 6], dt)[s], atol=0.02 * np.max(np.abs(tr[s, 11])))


def test_fresh9_resampled_pose_holds_the_latest_frame():
    fps, hz, L = 30.0, 137.3, 0.004   # a tick rate not commensurate with the frames (drawn: 100-200 Hz)
    te = np.arange(0.0, 6.0, 1 / fps) + 0.01
    w = 2 * math.pi * 8.0
    st, x = RE.resample_hold(te + L, (np.sin(w * te),), hz, 0.0, 6.0)
    assert st[0] >= te[0] + L and np.all(np.diff(st) > 0)
    k = np.searchsorted(te + L, st, side="right") - 1
    assert np.array_equal(x, np.sin(w * te[k]))                       # the latest frame ready at each tick
    H = _ratio(st, x, np.sin(w * st), w, t_from=1.0)
    T = 1 / fps
    want = np.exp(-1j * w * L) * (1 - np.exp(-1j * w * T)) / (1j * w * T)   # a hold of T, L late
    assert abs(H - want) < 0.02
    assert abs(np.angle(H)) > 0.5 * w * T


def test_fresh9_outside_forms_change_the_sheet_and_the_plate():
    from peel_ros.core.reality.cases import real_object

    obj = ObjectConfig()
    case = dict(perturb={k: 0.0 for k in ("mu_s", "mu_k", "k_b_nmm_per_deg", "c_b_nmm_s_per_deg", "k_c_n_per_mm",
                                           "mass_g")}, effects=[dict(form="viscous_sheet", params=dict(c_b_scale=40.0))])
    ro = real_object(obj, case)
    assert ro.c_b_nmm_s_per_deg == pytest.approx(40 * obj.c_b_nmm_s_per_deg) and ro.k_b_si == obj.k_b_si
    dt = 2.5e-5
    t = np.arange(0, 0.3, dt)
    th = 0.1 * np.sin(2 * math.pi * 9 * t)
    vib = dict(f_hz=30.0, accel_m_s2=10.0, phase=0.7)
    tr = RE.plate_trajectory(t, np.zeros_like(t), th, vibration=vib)
    base = RE.plate_trajectory(t, np.zeros_like(t), th)
    assert np.array_equal(np.delete(tr, [2, 7, 12], axis=1), np.delete(base, [2, 7, 12], axis=1))
    assert np.max(np.abs(tr[:, 12])) == pytest.approx(10.0, rel=1e-3)
    assert np.allclose(tr[1:-1, 7], np.gradient(tr[:, 2], dt)[1:-1], atol=1e-3 * np.max(np.abs(tr[:, 7])))
    assert np.allclose(tr[1:-1, 12], np.gradient(tr[:, 7], dt)[1:-1], atol=1e-3 * 10.0)


def test_fresh9_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh9" in SPLITS
    _check_split("fresh9", 9, {
        "velocity_filter_servo": ("actuation", "actuation"), "pi_velocity_servo": ("actuation", "actuation"),
        "pressure_adhesion": ("adhesion", "object_dynamics"), "grain_friction": ("friction", "object_dynamics"),
        "bar_sway": ("plate_compliance", "object_dynamics"), "resampled_pose": ("sensing", "sensing"),
        "viscous_sheet": ("outside", "object_dynamics"), "plate_vibration": ("outside", "object_dynamics")},
        np.random.default_rng(99))


# ---- fresh10 --------------------------------------------------------------------------------------------------------

def _pade_delay(d: float, n: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """The (n, n) Pade approximant of e^(-s d) (numerator, denominator in s; highest power first), from that of
    e^(-x) with x = s d."""
    from scipy.interpolate import pade

    p, q = pade([(-1.0) ** k / math.factorial(k) for k in range(2 * n + 1)], n)
    sc = d ** np.arange(n, -1, -1.0)
    return np.asarray(p.coeffs) * sc, np.asarray(q.coeffs) * sc


def test_fresh10_actuation_forms_match_their_physics():
    t = -0.1 + np.arange(int(1.0 / 2.5e-5) + 1) * 2.5e-5
    dt = 2.5e-5
    w = 2 * math.pi * 11
    cmd = lambda tq: np.outer(np.sin(w * np.clip(tq, 0, None)) * (tq > 0), [0.01, 0.02, 0.01, 0.2])
    # the ZV shaper: its impulses sum to 1 and cancel the residual vibration of the mode it is tuned to
    p = dict(f_s_hz=[30.0, 45.0], zeta_s=[0.05, 0.09], tau_s=[2e-3, 1.2e-3])
    for g in (0, 1):
        a1, a2, td = RE.zv_shaper(p["f_s_hz"][g], p["zeta_s"][g])
        assert a1 + a2 == pytest.approx(1.0) and a2 < a1
        step = (t >= 0).astype(float)
        shaped = a1 * step + a2 * (t >= td)
        late = t > td + 0.002
        y_raw = RE._mode2(step, p["f_s_hz"][g], p["zeta_s"][g], dt)
        y_zv = RE._mode2(shaped, p["f_s_hz"][g], p["zeta_s"][g], dt)
        assert np.max(np.abs(y_zv[late] - 1)) < 0.02 * np.max(np.abs(y_raw[late] - 1))
    out = RE.actuate("zv_shaper_servo", p, t, cmd)
    for j, g in ((0, 0), (3, 1)):
        a1, a2, td = RE.zv_shaper(p["f_s_hz"][g], p["zeta_s"][g])
        want = (a1 + a2 * np.exp(-1j * w * td)) / (1 + 1j * w * p["tau_s"][g])
        assert abs(_ratio(t, out[:, j], cmd(t)[:, j], w, 0.5) - want) < 2e-3
        assert abs(RE.zv_shaper_H(w, p["f_s_hz"][g], p["zeta_s"][g], p["tau_s"][g]) - want) < 1e-12
    # the delayed host loop against its delay-differential equation's response, and without the delay the
    # velocity-feed-forward cascade (k_ff = 1, tau = 1 / k_p)
    p = dict(k_p=[40.0, 60.0], delay_s=0.004, f_v_hz=[90.0, 70.0])
    out = RE.actuate("delayed_feedback_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        kp, wv, s = p["k_p"][g], 2 * math.pi * p["f_v_hz"][g], 1j * w
        want = wv * (s + kp) / (s * (s + wv) + wv * kp * np.exp(-s * p["delay_s"]))
        assert abs(_ratio(t, out[:, j], cmd(t)[:, j], w, 0.5) - want) < 3e-3
        assert abs(RE.delayed_feedback_H(w, kp, 0.0, p["f_v_hz"][g]) - RE.feedforward_H(w, 1 / kp, 1.0, p["f_v_hz"][g])) \
            < 1e-12
    # its state read late: a step of the command moves the joint at once (feed-forward of x' is an impulse here:
    # a ramp instead), the correction on the late state overshoots, and every draw is stable (the characteristic
    # s (s + w_v) + w_v k_p e^(-s d), the delay as a (6, 6) Pade approximant)
    pn, pd = _pade_delay(0.005)   # the check can fail: a position gain of 500 1/s on a 5 ms old state is unstable
    assert np.roots(np.polyadd(np.polymul([1.0, 2 * math.pi * 60, 0.0], pd), 2 * math.pi * 60 * 500 * pn)).real.max() > 0
    rng = np.random.default_rng(1011)
    for _ in range(100):
        d = RE.draw_params("delayed_feedback_servo", rng)
        pn, pd = _pade_delay(d["delay_s"])
        for g in (0, 1):
            wv, kp = 2 * math.pi * d["f_v_hz"][g], d["k_p"][g]
            char = np.polyadd(np.polymul([1.0, wv, 0.0], pd), wv * kp * pn)
            assert np.all(np.roots(char).real < 0), d
        z = RE.draw_params("zv_shaper_servo", rng)
        assert all(25 <= f <= 50 for f in z["f_s_hz"]) and all(0.02 <= x <= 0.1 for x in z["zeta_s"])


def _one_tile(cf: ContactForms):
    """A single tile (no joints) over a plate at rest, its force evaluated at chosen gaps: returns f(gap) -> F_z
    (N) with the contact points' memory carried from call to call."""
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.sheet import reality_params

    obj = ObjectConfig()
    prm = reality_params(obj, RealityNumerics(), cf)
    st = dict(anc=np.zeros((4, 2)), slide=np.zeros(4, np.int64), incont=np.zeros(4, np.int64), bond=np.zeros(4))
    e = np.zeros((0, 3))
    ii = np.zeros(0, np.int64)

    def fz(gap: float, vt: float = 0.0) -> tuple[float, float]:
        x = np.array([[0.0, 0.0, obj.thickness_m / 2 + gap]])
        v = np.array([[vt, 0.0, 0.0]])
        F, T, Rt = np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3, 3))
        K.forces(x, v, np.array([[1.0, 0, 0, 0]]), np.zeros((1, 3)), st["anc"], st["slide"], st["incont"],
                 st["bond"], prm, ii, ii, e, np.zeros(15), F, T, Rt)
        return float(F[0, 2] + prm[K.R_M] * 9.81), float(F[0, 0])

    return fz, prm


def test_fresh10_cohesive_adhesion_follows_its_traction_separation_law():
    W = ObjectConfig().mass_kg / 52 * 9.81
    F0, hp, hc = 1.5 * W, 1e-4, 5e-4
    fz, prm = _one_tile(ContactForms(adhesion="cohesive", adhesion_n=F0, adhesion_len_m=hc, adhesion_peak_m=hp))
    pull = lambda g: -fz(g)[0]
    assert fz(-1e-5)[0] > 0                                     # touching: pressed, no pull
    assert pull(0.5 * hp) == pytest.approx(0.5 * F0, rel=1e-9)  # the rising branch, F0 h / h_p
    assert pull(hp) == pytest.approx(F0, rel=1e-9)
    assert pull(0.3 * hp) == pytest.approx(0.3 * F0, rel=1e-9)  # undamaged below the peak: reversible
    h2 = 3e-4
    env = F0 * (hc - h2) / (hc - hp)
    assert pull(h2) == pytest.approx(env, rel=1e-9)             # past the peak: the softening envelope
    assert pull(2e-4) == pytest.approx(env * 2e-4 / h2, rel=1e-9)   # damaged: back along the secant
    assert pull(h2) == pytest.approx(env, rel=1e-9)
    assert pull(4e-4) == pytest.approx(F0 * (hc - 4e-4) / (hc - hp), rel=1e-9)
    assert pull(hc) == 0.0 and pull(1e-4) == 0.0                 # broken: no pull until it touches again
    fz(-1e-5)
    assert pull(0.5 * hp) == pytest.approx(0.5 * F0, rel=1e-9)  # touched: a fresh bond
    # the work of separation per tile, F0 h_c / 2, and the form's draw
    for _ in range(50):
        d = RE.draw_params("cohesive_adhesion", np.random.default_rng(_))
        assert d["peak_m"] < d["length_m"] and 0.5 * W <= d["force_n"] <= 2.0 * W
    with pytest.raises(ValueError):
        _one_tile(ContactForms(adhesion="cohesive", adhesion_n=F0, adhesion_len_m=hp, adhesion_peak_m=hc))


def test_fresh10_wet_film_friction_adds_a_viscous_shear():
    c = 4e-3
    fz, prm = _one_tile(ContactForms(friction="wet_film", friction_film_n_s_per_m=c))
    fz0, _ = _one_tile(ContactForms())
    a = 2e-5   # pressed in: in contact at its four points
    for vt in (0.05, 0.2):
        fz(-a, 0.0)
        fz0(-a, 0.0)
        f_wet, f_dry = fz(-a, vt)[1], fz0(-a, vt)[1]
        # the film adds -c v_t (a quarter of c at each of the four points) to the regularised Coulomb force
        assert f_wet - f_dry == pytest.approx(-c * vt, rel=1e-9)
    # lifted off: no film force
    assert fz(1e-4, 0.1)[1] == 0.0
    # a sheet sliding on a plate accelerating at ax: m v' = m ax - mu_k m g_eff - c v (per tile)
    obj = ObjectConfig()
    ax, az = 14.0, 4.9
    t, tr = _accel_traj(ax, az)
    r = simulate_reality(obj, tr, cf=ContactForms(friction="wet_film", friction_film_n_s_per_m=c), seed=0,
                         num=RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0))
    slip = -(r["x"][-1] - r["x"][np.searchsorted(r["t"] + t[0], 0.0)])
    m = obj.mass_kg / 52
    h, v, x = 0.04 / 20000, 0.0, 0.0
    for _ in range(20000):
        v = max(v + h * (ax - 0.4 * (9.81 + az) - c / m * v), 0.0)
        x += h * v
    assert slip == pytest.approx(x, rel=0.04)
    assert slip < 0.9 * _slip_ode(ax, 9.81 + az, lambda v: 0.4)


def test_fresh10_arm_axial_mode_moves_the_plate_along_the_bar_as_its_mode_says():
    dt = 2.5e-5
    t = np.arange(0, 1.0, dt)
    w, B = 2 * math.pi * 11, 0.003
    X = B * np.sin(w * t) * np.minimum(t / 0.2, 1.0)
    th = 0.17 * np.sin(w * t)
    p = dict(f_a_hz=22.0, zeta=0.05)
    tr = RE.plate_trajectory(t, X, th, "arm_axial_mode", p)
    base = RE.plate_trajectory(t, X, th)
    assert np.array_equal(np.delete(tr, [0, 5, 10], axis=1), np.delete(base, [0, 5, 10], axis=1))
    wn = 2 * math.pi * p["f_a_hz"]
    # u'' + 2 zeta w_n u' + w_n^2 u = -X'': X_plate / X = 1 + w^2 / (w_n^2 - w^2 + 2 i zeta w_n w)
    want = 1 + w * w / (wn * wn - w * w + 2j * p["zeta"] * wn * w)
    assert abs(_ratio(t, tr[:, 0], X, w, 0.6) - want) < 0.01 * abs(want)
    s = t > 0.3
    assert np.allclose(tr[s, 5], np.gradient(tr[:, 0], dt)[s], atol=0.01 * np.max(np.abs(tr[s, 5])))
    assert np.allclose(tr[s, 10], np.gradient(tr[:, 5], dt)[s], atol=0.02 * np.max(np.abs(tr[s, 10])))


def test_fresh10_median_pose_lags_a_ramp_and_drops_an_outlier():
    for n in (3, 5, 7):
        z = np.arange(40, dtype=float)
        m = RE.running_median(z, n)
        assert np.array_equal(m[n:], z[n:] - (n - 1) // 2)      # a monotone pose: (n - 1) / 2 frames late
        spike = np.zeros(30)
        spike[12] = 5.0
        assert np.array_equal(RE.running_median(spike, n), np.zeros(30))   # one bad frame: removed
    # through the camera: the frames at its fps, stamped at the exposure + L, each the median of the last n
    v, T = 0.05, 1.0
    rec_t, tiles, layout = _moving_tiles(v, T)
    p = dict(fps=90.0, window=5, latency_s=0.006)
    st, x, _, _ = RE.observe("median_pose", p, rec_t, tiles, layout, 0.0, T, np.random.default_rng(0), pose_from_tiles)
    st0, x0, _, _ = RE.observe(None, None, rec_t, tiles, layout, 0.0, T, np.random.default_rng(0), pose_from_tiles)
    assert np.allclose(np.diff(st), 1 / 90.0)
    k = len(x) // 2
    # x moves at v: the median of the last 5 frames is the frame 2 frames back
    assert x[k] == pytest.approx(v * (st[k] - 0.006 - 2 / 90.0) + (x0[0] - v * st0[0]), abs=1e-5)


def test_fresh10_raised_plate_swings_its_surface_about_the_axis():
    dt = 2.5e-5
    t = np.arange(0, 0.3, dt)
    th = 0.2 * np.sin(2 * math.pi * 9 * t)
    h = 0.012
    tr = RE.plate_trajectory(t, np.zeros_like(t), th, raised_m=h)
    base = RE.plate_trajectory(t, np.zeros_like(t), th)
    assert np.array_equal(np.delete(tr, [1, 2, 6, 7, 11, 12], axis=1), np.delete(base, [1, 2, 6, 7, 11, 12], axis=1))
    # the surface's centre h above the axis, turned by Theta about it (the nominal surface contains the axis)
    assert np.allclose(tr[:, 1], -h * np.sin(th), atol=1e-15) and np.allclose(tr[:, 2], h * (np.cos(th) - 1), atol=1e-15)
    for c in (1, 2):
        d1, d2 = tr[:, c + 5], tr[:, c + 10]
        assert np.allclose(d1[1:-1], np.gradient(tr[:, c], dt)[1:-1], atol=1e-3 * np.max(np.abs(d1)))
        assert np.allclose(d2[2:-2], np.gradient(d1, dt)[2:-2], atol=2e-3 * np.max(np.abs(d2)))


def test_fresh10_spongy_contact_sinks_the_sheet_deeper():
    from peel_ros.core.reality.cases import real_object

    obj = ObjectConfig()
    case = dict(perturb={k: 0.0 for k in ("mu_s", "mu_k", "k_b_nmm_per_deg", "c_b_nmm_s_per_deg", "k_c_n_per_mm",
                                           "mass_g")}, effects=[dict(form="spongy_contact", params=dict(contact_scale=0.2))])
    ro = real_object(obj, case)
    assert ro.k_contact_si == pytest.approx(0.2 * obj.k_contact_si) and ro.c_contact_si == pytest.approx(0.2 * obj.c_contact_si)
    assert ro.k_b_si == obj.k_b_si and ro.mass_kg == obj.mass_kg
    # at rest on the plate each tile sinks to the overlap of eq. (1) under its weight, (m g / k)^(1 / 2.2)
    t, tr = _accel_traj(0.0, dur=0.08)
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    z = float(simulate_reality(ro, tr, num, seed=0)["tiles"][-1, :, 2].mean())
    a = (obj.mass_kg / 52 * 9.81 / ro.k_contact_si) ** (1 / obj.contact_exponent)
    assert z == pytest.approx(obj.thickness_m / 2 - a, abs=0.03 * a)
    assert a == pytest.approx(5 ** (1 / 2.2) * (obj.mass_kg / 52 * 9.81 / obj.k_contact_si) ** (1 / 2.2))


def test_fresh10_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh10" in SPLITS
    _check_split("fresh10", 10, {
        "zv_shaper_servo": ("actuation", "actuation"), "delayed_feedback_servo": ("actuation", "actuation"),
        "cohesive_adhesion": ("adhesion", "object_dynamics"), "wet_film_friction": ("friction", "object_dynamics"),
        "arm_axial_mode": ("plate_compliance", "object_dynamics"), "median_pose": ("sensing", "sensing"),
        "raised_plate": ("outside", "object_dynamics"), "spongy_contact": ("outside", "object_dynamics")},
        np.random.default_rng(1010))


# ---- fresh11 --------------------------------------------------------------------------------------------------------

def _torque_limited_ode(t, x, xd, xdd, kp, kd, a_max, inv_v0):
    """The bounded cascade q'' = clip(x'' + k_d (x' - q') + k_p (x - q), -a_max (1 + q' / v0), a_max (1 - q' / v0))
    (the inputs linear between samples), integrated by scipy from rest; returns q on t."""
    from scipy.integrate import solve_ivp

    def f(tq, y):
        xa, xda, xdda = (np.interp(tq, t, c) for c in (x, xd, xdd))
        a = xdda + kd * (xda - y[1]) + kp * (xa - y[0])
        return [y[1], min(max(a, -a_max * (1 + y[1] * inv_v0)), a_max * (1 - y[1] * inv_v0))]

    sol = solve_ivp(f, (t[0], t[-1]), [0.0, 0.0], method="RK45", rtol=1e-8, atol=1e-11, max_step=1e-4, t_eval=t)
    return sol.y[0]


def _joint_sine_command(duration_s: float, dt: float = 2.5e-5):
    """An 11 Hz joint command from rest at t = 0 (joint amplitudes of a typical run, joint 4 the spin): the time
    grid from -50 ms, the angular frequency, the amplitudes, the command as a function of time and its samples on
    the grid."""
    t = -0.05 + np.arange(int(duration_s / dt) + 1) * dt
    w = 2 * math.pi * 11
    amps = np.array([0.004, 0.008, 0.004, 0.17])
    cmd = lambda tq: np.outer(np.sin(w * np.clip(tq, 0, None)) * (tq > 0), amps)
    return t, w, amps, cmd, cmd(t)


def test_fresh11_actuation_forms_match_their_physics():
    dt = 2.5e-5
    t, _, amps, cmd, x = _joint_sine_command(0.35, dt)
    # below its limit the fed-forward cascade tracks exactly (its error dynamics start from rest at rest)
    p = dict(a_max_rad_s2=[1e4, 1e5], f_c_hz=[15.0, 20.0])
    out = RE.actuate("current_limited_servo", p, t, cmd)
    assert np.max(np.abs(out - x)[t > 0.15]) < 1e-4 * amps.max()
    for form, p in (("current_limited_servo", dict(a_max_rad_s2=[40.0, 500.0], f_c_hz=[15.0, 20.0])),
                    ("back_emf_servo", dict(a_stall_rad_s2=[60.0, 600.0], v0_rad_s=[1.1, 11.0], f_c_hz=[15.0, 20.0]))):
        out = RE.actuate(form, p, t, cmd)
        for j, g in ((1, 0), (3, 1)):
            wc = 2 * math.pi * p["f_c_hz"][g]
            a_max = p["a_max_rad_s2"][g] if form == "current_limited_servo" else p["a_stall_rad_s2"][g]
            inv_v0 = 0.0 if form == "current_limited_servo" else 1.0 / p["v0_rad_s"][g]
            xd = np.gradient(x[:, j], dt)
            sub = slice(None, None, 4)
            q = _torque_limited_ode(t[sub], x[sub, j], xd[sub], np.gradient(xd, dt)[sub], wc * wc, 2 * wc, a_max,
                                    inv_v0)
            s = t[sub] > 0
            assert np.max(np.abs(out[sub, j][s] - q[s])) < 5e-3 * amps[j], (form, j)
            assert np.max(np.abs(out[:, j] - x[:, j])) > 0.05 * amps[j]      # the limit bites
            # the drive's envelope: the acceleration within [-a (1 + v / v0), a (1 - v / v0)]
            v = np.gradient(out[:, j], dt)
            a = np.gradient(v, dt)
            k = (t > 0.001) & (t < t[-10])    # (the numerical derivatives smear the start's kink)
            assert np.all(a[k] <= a_max * (1 - v[k] * inv_v0) + 0.02 * a_max)
            assert np.all(a[k] >= -a_max * (1 + v[k] * inv_v0) - 0.02 * a_max)
    rng = np.random.default_rng(1111)
    for _ in range(50):
        d = RE.draw_params("back_emf_servo", rng)
        assert 8.0 <= d["v0_rad_s"][1] <= 12.0 and 350 <= d["a_stall_rad_s2"][1] <= 700


def test_fresh11_triboelectric_adhesion_charges_by_rubbing_and_leaks():
    from peel_ros.core.reality import kernel as K

    W = ObjectConfig().mass_kg / 52 * 9.81
    F0, s_c, tau, ell = 1.2 * W, 2e-4, 0.5, 5e-3
    cf = ContactForms(adhesion="triboelectric", adhesion_n=F0, adhesion_slip_m=s_c, adhesion_tau_s=tau,
                      adhesion_len_m=ell)
    fz, prm = _one_tile(cf)
    fz0, _ = _one_tile(ContactForms())
    a, dt = 2e-5, prm[K.R_DT]
    leak = math.exp(-dt / tau)
    for _ in range(5):      # pressed and stuck: no charge, no pull
        assert fz(-a, 0.0)[0] == pytest.approx(fz0(-a, 0.0)[0], rel=1e-12)
    b, vt = 0.0, 0.2       # sliding: each step charges by (1 - b) |u| dt / s_c, after the step's leak
    for _ in range(400):
        got = fz(-a, vt)[0] - fz0(-a, vt)[0]
        b *= leak
        assert got == pytest.approx(-F0 * b * b, rel=1e-9, abs=1e-15)
        b += (1 - b) * vt * dt / s_c
    # the slip path S charged it to about 1 - exp(-S / s_c) (here with a little leak)
    assert b == pytest.approx(1 - math.exp(-400 * vt * dt / s_c), rel=0.02)
    for h in (1e-3, 4e-3, 1.2e-2):   # lifted: the charge stays (leaking), the pull falls as 1 / (1 + h / len)^2
        b *= leak
        assert -fz(h)[0] == pytest.approx(F0 * b * b / (1 + h / ell) ** 2, rel=1e-9)
    b *= leak ** 2
    assert fz(0.03)[0] == 0.0     # beyond 4 len: no pull, the charge kept
    assert -fz(1e-3)[0] == pytest.approx(F0 * b * b / (1 + 1e-3 / ell) ** 2, rel=1e-9)
    with pytest.raises(ValueError):
        _one_tile(ContactForms(adhesion="triboelectric", adhesion_n=F0, adhesion_slip_m=0.0, adhesion_tau_s=tau,
                               adhesion_len_m=ell))


def test_fresh11_ratchet_friction_is_higher_sliding_towards_plus_x():
    a_r = 0.25
    fz, _ = _one_tile(ContactForms(friction="ratchet", friction_a=a_r))
    fz0, _ = _one_tile(ContactForms())
    a = 2e-5
    for vt, fac in ((0.1, 1 + a_r), (-0.1, 1 - a_r)):
        fz(-a, 0.0)
        fz0(-a, 0.0)
        f_r, f_c = fz(-a, vt)[1], fz0(-a, vt)[1]
        assert f_c * vt < 0 and f_r == pytest.approx(fac * f_c, rel=1e-9)
    # a sheet sliding on a plate accelerating along -x (the sheet slips towards +x, m v' = m ax - mu_k (1 + a) m
    # g_eff) slips less than on the plain plate, and more when the plate accelerates the other way
    obj = ObjectConfig()
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    ax, az = 14.0, 4.9
    slips = {}
    for sgn in (1.0, -1.0):
        t, tr = _accel_traj(sgn * ax, az)
        r = simulate_reality(obj, tr, cf=ContactForms(friction="ratchet", friction_a=a_r), seed=0, num=num)
        slips[sgn] = abs(r["x"][-1] - r["x"][np.searchsorted(r["t"] + t[0], 0.0)])
    # the plate accelerating along +x leaves the sheet slipping towards -x relative to it: the low side
    assert slips[1.0] == pytest.approx(_slip_ode(ax, 9.81 + az, lambda v: 0.4 * (1 - a_r)), rel=0.05)
    assert slips[-1.0] == pytest.approx(_slip_ode(ax, 9.81 + az, lambda v: 0.4 * (1 + a_r)), rel=0.05)


def test_fresh11_table_rocking_moves_tilts_and_lifts_the_plate_as_its_mode_says():
    dt = 2.5e-5
    t = np.arange(0, 1.0, dt)
    w, B = 2 * math.pi * 11, 0.003
    X = B * np.sin(w * t) * np.minimum(t / 0.2, 1.0)
    th = 0.17 * np.sin(w * t)
    p = dict(f_t_hz=15.0, zeta=0.05, kappa_per_m=0.8, h_m=0.4, l_m=0.95)
    tr = RE.plate_trajectory(t, X, th, "table_rocking", p)
    base = RE.plate_trajectory(t, X, th)
    moved = [0, 2, 4, 5, 7, 9, 10, 12, 14]
    assert np.array_equal(np.delete(tr, moved, axis=1), np.delete(base, moved, axis=1))
    wn = 2 * math.pi * p["f_t_hz"]
    # psi'' + 2 zeta w_t psi' + w_t^2 psi = -kappa X'': psi / X = kappa w^2 / (w_t^2 - w^2 + 2 i zeta w_t w)
    psi_x = p["kappa_per_m"] * w * w / (wn * wn - w * w + 2j * p["zeta"] * wn * w)
    assert abs(_ratio(t, tr[:, 4], X, w) - psi_x) < 0.01 * abs(psi_x)
    assert abs(_ratio(t, tr[:, 0], X, w) - (1 + p["h_m"] * psi_x)) < 0.01 * abs(p["h_m"] * psi_x)
    assert np.allclose(tr[:, 2], -p["l_m"] * tr[:, 4], rtol=0, atol=1e-15)
    s = t > 0.3
    assert np.allclose(tr[s, 7], np.gradient(tr[:, 2], dt)[s], atol=0.01 * np.max(np.abs(tr[s, 7])))


def test_fresh11_extrapolated_pose_predicts_a_ramp_and_overshoots_a_sinusoid():
    v, T = 0.05, 1.0
    rec_t, tiles, layout = _moving_tiles(v, T)
    p = dict(fps=90.0, latency_s=0.025)
    st, x, _, _ = RE.observe("extrapolated_pose", p, rec_t, tiles, layout, 0.0, T, np.random.default_rng(0),
                             pose_from_tiles)
    st0, x0, _, _ = RE.observe(None, None, rec_t, tiles, layout, 0.0, T, np.random.default_rng(0), pose_from_tiles)
    assert np.allclose(np.diff(st), 1 / 90.0)
    # a ramp is carried exactly to its stamp (the publish time)
    assert np.allclose(x[1:], v * st[1:] + (x0[0] - v * st0[0]), atol=1e-6)
    # a sinusoid: the prediction z_k + L (z_k - z_k-1) / T against the truth at t_k + L
    Tf, L, f = 1 / 90.0, 0.025, 11.0
    tk = np.arange(0, 2.0, Tf)
    z = np.sin(2 * math.pi * f * tk)
    zp = RE.extrapolate(z, Tf, L)
    wT = 2 * math.pi * f * Tf
    want = (1 + L / Tf * (1 - np.exp(-1j * wT))) * np.exp(-2j * math.pi * f * L)
    assert abs(_ratio(tk + L, zp, np.sin(2 * math.pi * f * (tk + L)), 2 * math.pi * f, 0.2) - want) < 1e-3


def test_fresh11_outside_forms_lay_the_sheet_off_centre_and_turn_the_plate_off_its_zero():
    from peel_ros.core.reality.cases import contact_forms

    case = dict(effects=[dict(form="off_centre_sheet", params=dict(across_m=-0.006, along_m=0.002))])
    cf = contact_forms(case)
    assert cf.placement_m == (0.002, -0.006)
    t, tr = _accel_traj(0.0, dur=0.03)
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    r = simulate_reality(ObjectConfig(), tr, num, cf, seed=0)
    r0 = simulate_reality(ObjectConfig(), tr, num, seed=0)
    assert np.allclose(r["x"] - r0["x"], 0.002, atol=2e-6) and np.allclose(r["y"] - r0["y"], -0.006, atol=2e-6)
    # joint 4's zero: the plate turned that much further about the bar, everything else the joints' own
    dt = 2.5e-5
    t = np.arange(0, 0.2, dt)
    th = 0.17 * np.sin(2 * math.pi * 9 * t)
    X = 0.003 * np.sin(2 * math.pi * 9 * t)
    d = 2.0 * DEG
    tr = RE.plate_trajectory(t, X, th, roll_offset_rad=d)
    base = RE.plate_trajectory(t, X, th)
    assert np.allclose(tr[:, 3], base[:, 3] + d, rtol=0, atol=1e-15)
    assert np.array_equal(np.delete(tr, 3, axis=1), np.delete(base, 3, axis=1))
    for _ in range(20):
        p = RE.draw_params("theta_zero_offset", np.random.default_rng(_))
        assert 1.0 <= abs(p["offset_deg"]) <= 3.0
        p = RE.draw_params("off_centre_sheet", np.random.default_rng(_))
        assert 0.003 <= abs(p["across_m"]) <= 0.007 and abs(p["along_m"]) <= 0.003


def test_fresh11_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh11" in SPLITS and SPLITS[SPLITS.index("fresh11") + 1:] == ("fresh12", "fresh13", "fresh14",
                                                                                 "fresh15", "fresh16", "fresh17",
                                                                                 "fresh18", "fresh19", "fresh20")
    _check_split("fresh11", 11, {
        "current_limited_servo": ("actuation", "actuation"), "back_emf_servo": ("actuation", "actuation"),
        "triboelectric_adhesion": ("adhesion", "object_dynamics"), "ratchet_friction": ("friction", "object_dynamics"),
        "table_rocking": ("plate_compliance", "object_dynamics"), "extrapolated_pose": ("sensing", "sensing"),
        "off_centre_sheet": ("outside", "object_dynamics"), "theta_zero_offset": ("outside", "object_dynamics")},
        np.random.default_rng(1111))


# ---- fresh12 --------------------------------------------------------------------------------------------------------

def _windup_ode(t, x, xd, kp, kv, tn, a_max):
    """The saturated P-PI loop with back-calculation, written out for scipy: states q, q', I; u = k_v e + I,
    e = x' + k_p (x - q) - q', q'' = clip(u), I' = (k_v e + clip(u) - u) / T_n."""
    from scipy.integrate import solve_ivp

    def f(tq, y):
        xa, xda = np.interp(tq, t, x), np.interp(tq, t, xd)
        e = xda + kp * (xa - y[0]) - y[1]
        u = kv * e + y[2]
        a = min(max(u, -a_max), a_max)
        return [y[1], a, (kv * e + a - u) / tn]

    sol = solve_ivp(f, (t[0], t[-1]), [0.0, 0.0, 0.0], method="RK45", rtol=1e-8, atol=1e-11, max_step=1e-4, t_eval=t)
    return sol.y[0]


def test_fresh12_actuation_forms_match_their_physics():
    from scipy import signal

    dt = 2.5e-5
    t, w, amps, cmd, x = _joint_sine_command(0.45, dt)
    # windup_servo below its limit: the linear P-PI loop's transfer function (scipy's lsim)
    p = dict(a_max_rad_s2=[1e5, 1e6], f_v_hz=[50.0, 90.0], n_p=[4.0, 3.5], n_n=[4.0, 5.0])
    out = RE.actuate("windup_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        kv = 2 * math.pi * p["f_v_hz"][g]
        kp, tn = kv / p["n_p"][g], p["n_n"][g] / kv
        num = np.polymul([kv * tn, kv], [1.0, kp])     # k_v (T_n s + 1)(s + k_p) over T_n s^3 + that
        den = np.polyadd([tn, 0.0, 0.0, 0.0], num)
        sub = slice(None, None, 8)
        y = signal.lsim((num, den), x[sub, j], t[sub] - t[0])[1]
        assert np.max(np.abs(out[sub, j] - y)) < 2e-3 * amps[j], j
    # at its limit: the same loop integrated by scipy; the acceleration within the limit
    p = dict(a_max_rad_s2=[45.0, 420.0], f_v_hz=[50.0, 90.0], n_p=[4.0, 3.5], n_n=[4.0, 5.0])
    out = RE.actuate("windup_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        kv = 2 * math.pi * p["f_v_hz"][g]
        xd = np.gradient(x[:, j], dt)
        sub = slice(None, None, 4)
        q = _windup_ode(t[sub], x[sub, j], xd[sub], kv / p["n_p"][g], kv, p["n_n"][g] / kv, p["a_max_rad_s2"][g])
        assert np.max(np.abs(out[sub, j] - q)) < 5e-3 * amps[j], j
        assert np.max(np.abs(out[:, j] - x[:, j])) > 0.1 * amps[j]          # the limit bites
        a = np.gradient(np.gradient(out[:, j], dt), dt)
        assert np.percentile(np.abs(a[5:-5]), 99.5) < 1.02 * p["a_max_rad_s2"][g]   # (but at its switchings)
    # window_velocity_servo: the fundamental against (w_v / tau) / (s^2 + w_v (1 - e^(-s T_w)) / T_w + w_v / tau)
    p = dict(f_v_hz=[80.0, 120.0], n_p=[4.0, 3.0], r_w=[1.2, 0.8])
    out = RE.actuate("window_velocity_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        wv = 2 * math.pi * p["f_v_hz"][g]
        tau, tw = p["n_p"][g] / wv, p["r_w"][g] / wv
        s_ = 1j * w
        want = (wv / tau) / (s_ * s_ + wv * (1 - np.exp(-s_ * tw)) / tw + wv / tau)
        assert abs(_ratio(t, out[:, j], x[:, j], w, 0.2) - want) < 2e-3, j
    # every draw of its range is stable: the characteristic equation with the window's delay as a Pade approximant,
    # T_w s^2 D + w_v (D - N) + (w_v T_w / tau) D = 0
    rng = np.random.default_rng(1212)
    for _ in range(100):
        d = RE.draw_params("window_velocity_servo", rng)
        for g in (0, 1):
            wv = 2 * math.pi * d["f_v_hz"][g]
            tau, tw = d["n_p"][g] / wv, d["r_w"][g] / wv
            N, D = _pade_delay(tw)
            char = np.polyadd(np.polyadd(np.polymul([tw, 0.0, 0.0], D), wv * np.polysub(D, N)), wv * tw / tau * D)
            assert np.all(np.roots(char).real < 0), d
        e = RE.draw_params("windup_servo", rng)
        assert 300 <= e["a_max_rad_s2"][1] <= 700 and 30 <= e["a_max_rad_s2"][0] <= 70


def _tile_forces(cf: ContactForms, n: int = 1):
    """Tiles (no joints) over a plate at rest: f(x, v) -> (F, T) (n, 3) for positions and velocities (n, 3), the
    contact points' memory carried from call to call; x[:, 2] is the gap of the tile's lower face."""
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.sheet import reality_params

    obj = ObjectConfig()
    prm = reality_params(obj, RealityNumerics(), cf)
    st = dict(anc=np.zeros((4 * n, 2)), slide=np.zeros(4 * n, np.int64), incont=np.zeros(4 * n, np.int64),
              bond=np.zeros(4 * n))

    def f(x, v, q=None, pairs=(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 3)))):
        x = np.array(x, float) + np.array([0.0, 0.0, obj.thickness_m / 2])
        F, T, Rt = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3))
        q = np.tile([1.0, 0, 0, 0], (n, 1)) if q is None else np.asarray(q, float)
        K.forces(x, np.array(v, float), q, np.zeros((n, 3)), st["anc"], st["slide"], st["incont"], st["bond"], prm,
                 *pairs, np.zeros(15), F, T, Rt)
        F[:, 2] += prm[K.R_M] * 9.81
        return F, T

    return f, prm


def test_fresh12_stefan_adhesion_resists_only_the_films_thickening():
    c, hf, hc = 0.5, 3e-5, 3e-4
    cf = ContactForms(adhesion="stefan", adhesion_c_n_s_per_m=c, adhesion_film_m=hf, adhesion_len_m=hc)
    f, _ = _tile_forces(cf)
    f0, _ = _tile_forces(ContactForms())
    fz = lambda fn, h, u: fn([[0.0, 0.0, h]], [[0.0, 0.0, u]])[0][0, 2]
    assert fz(f, 1e-4, 0.01) == 0.0                     # never touched: no film bridge, no pull
    a = 2e-5
    got = fz(f, -a, 0.01) - fz(f0, -a, 0.01)            # touching and unloading: the film at h_f resists
    assert got == pytest.approx(-c * 0.01, rel=1e-9)
    for h, u in ((5e-5, 0.02), (1e-4, 0.005), (2.5e-4, 0.03)):   # lifted: Stefan's 1 / h^3, with the film h_f
        assert fz(f, h, u) == pytest.approx(-c * (hf / (hf + h)) ** 3 * u, rel=1e-9)
        assert fz(f, h, -u) == 0.0                      # approaching: nothing (the film does not push)
    assert fz(f, 3.5e-4, 0.01) == 0.0                   # beyond the bridge's rupture: broken,
    assert fz(f, 1e-4, 0.01) == 0.0                     # and no pull back below it until the point touches again
    fz(f, -a, 0.0)
    assert fz(f, 1e-4, 0.01) == pytest.approx(-c * (hf / (hf + 1e-4)) ** 3 * 0.01, rel=1e-9)
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(adhesion="stefan", adhesion_c_n_s_per_m=c, adhesion_film_m=hc, adhesion_len_m=hc))


def test_fresh12_rate_state_friction_ages_at_rest_and_forgets_over_its_memory_length():
    from peel_ros.core.reality import kernel as K

    obj = ObjectConfig()
    a_rs, dc, v0, age = 0.02, 2e-5, 1e-3, 1.0
    cf = ContactForms(friction="rate_state", friction_a=a_rs, friction_b=dc, friction_v0_m_s=v0, friction_age_s=age)
    f, prm = _tile_forces(cf)
    f0, _ = _tile_forces(ContactForms())
    dt, th0 = prm[K.R_DT], dc / v0
    b = (obj.mu_s - obj.mu_k) / math.log(1 + age / th0)   # a contact aged 1 s holds mu_s
    press = 2e-5
    fx = lambda fn, vt: fn([[0.0, 0.0, -press]], [[vt, 0.0, 0.0]])[0][0, 0]
    n_rest = 800
    for _ in range(n_rest):                               # at rest the contact ages: theta = t
        fx(f, 0.0)
        fx(f0, 0.0)
    theta, vt = n_rest * dt, 0.2
    for k in range(300):                                  # sliding: theta -> D_c / v over the memory length
        mu = obj.mu_k + b * math.log(1 + theta / th0) + a_rs * math.log(1 + vt / v0)
        got, coul = fx(f, vt), fx(f0, vt)
        assert got == pytest.approx(mu / obj.mu_k * coul, rel=1e-9), k
        lam = vt / dc
        theta = 1 / lam + (theta - 1 / lam) * math.exp(-lam * dt)
    # after a slip of 15 D_c the age is the steady D_c / v: only the direct effect is left
    assert theta == pytest.approx(dc / vt, rel=1e-3)
    assert fx(f, vt) / fx(f0, vt) == pytest.approx((obj.mu_k + b * math.log(1 + dc / vt / th0)
                                                    + a_rs * math.log(1 + vt / v0)) / obj.mu_k, rel=1e-6)
    from peel_ros.core.reality.sheet import reality_params
    with pytest.raises(ValueError, match="share"):
        reality_params(obj, RealityNumerics(), ContactForms(friction="rate_state", friction_b=dc, adhesion="dwell",
                                                            adhesion_tau_s=0.1))


def test_fresh12_wrist_pitch_modes_move_lift_and_pitch_the_plate_as_their_modes_say():
    dt = 2.5e-5
    t = np.arange(0, 1.0, dt)
    w, B = 2 * math.pi * 11, 0.003
    X = B * np.sin(w * t) * np.minimum(t / 0.2, 1.0)
    th = 0.17 * np.sin(w * t)
    p = dict(f_u_hz=28.0, f_p_hz=35.0, zeta_u=0.05, zeta_p=0.06, mu=0.45, d_m=0.012, r_m=0.3, l_m=0.55)
    tr = RE.plate_trajectory(t, X, th, "wrist_pitch_modes", p)
    base = RE.plate_trajectory(t, X, th)
    moved = [0, 2, 4, 5, 7, 9, 10, 12, 14]
    assert np.array_equal(np.delete(tr, moved, axis=1), np.delete(base, moved, axis=1))
    # steady state of m [[1, -mu d], [-mu d, mu r^2]] y'' + C y' + K y = -M (X'', 0), written out here
    wu, wp, mu, d, r2 = 2 * math.pi * 28.0, 2 * math.pi * 35.0, 0.45, 0.012, 0.09
    M = np.array([[1.0, -mu * d], [-mu * d, mu * r2]])
    C = np.diag([2 * 0.05 * wu, mu * r2 * 2 * 0.06 * wp])
    Kk = np.diag([wu * wu, mu * r2 * wp * wp])
    Y = np.linalg.solve(-w * w * M + 1j * w * C + Kk, w * w * M @ np.array([1.0, 0.0]))   # per unit X
    u_x, d_x = complex(Y[0]), complex(Y[1])
    assert abs(_ratio(t, tr[:, 0] - X, X, w) - u_x) < 0.01 * abs(u_x)
    assert abs(_ratio(t, tr[:, 4], X, w) - d_x) < 0.01 * abs(d_x)
    assert np.allclose(tr[:, 2], -0.55 * tr[:, 4], rtol=0, atol=1e-15)
    s = t > 0.3
    assert np.allclose(tr[s, 9], np.gradient(tr[:, 4], dt)[s], atol=0.01 * np.max(np.abs(tr[s, 9])))


def _ghk_A(theta: float, T: float) -> np.ndarray:
    """The tracker's frame-to-frame state matrix (I - K h) F."""
    g, h, k = 1 - theta ** 3, 1.5 * (1 - theta) ** 2 * (1 + theta), 0.5 * (1 - theta) ** 3
    F = np.array([[1.0, T, T * T / 2], [0.0, 1.0, T], [0.0, 0.0, 1.0]])
    return (np.eye(3) - np.outer([g, h / T, 2 * k / (T * T)], [1.0, 0.0, 0.0])) @ F


def _ghk_H(theta: float, T: float, L: float, omega: float) -> complex:
    """The g-h-k tracker with its prediction, frame to frame: s_n = (I - K h) F s_n-1 + K z_n, y = (1, L, L^2 / 2) s;
    at z = e^(i w T) against the truth at the stamp (t + L)."""
    g, h, k = 1 - theta ** 3, 1.5 * (1 - theta) ** 2 * (1 + theta), 0.5 * (1 - theta) ** 3
    Kg = np.array([g, h / T, 2 * k / (T * T)])
    A = _ghk_A(theta, T)
    z = np.exp(1j * omega * T)
    s = np.linalg.solve(np.eye(3) - A / z, Kg)
    return complex(np.array([1.0, L, L * L / 2]) @ s) * np.exp(-1j * omega * L)


def test_fresh12_ghk_predictor_predicts_a_parabola_and_leads_a_sinusoid():
    T, L, th = 1 / 90.0, 0.025, 0.5
    assert np.allclose(np.abs(np.linalg.eigvals(_ghk_A(th, T))), th, atol=1e-4)   # critically damped at theta
    tk = np.arange(0, 1.5, T)
    z = 0.3 * tk * tk + 0.02 * tk
    zp = RE._ghk_predict(z, T, *RE.ghk_gains(th), L)
    tl = tk + L
    # a type-3 tracker: exact in steady state
    assert np.allclose(zp[60:], 0.3 * tl[60:] ** 2 + 0.02 * tl[60:], rtol=0, atol=1e-9)
    for f in (8.0, 11.0):
        w = 2 * math.pi * f
        zp = RE._ghk_predict(np.sin(w * tk), T, *RE.ghk_gains(th), L)
        assert abs(_ratio(tl, zp, np.sin(w * tl), w, 0.6) - _ghk_H(th, T, L, w)) < 1e-3
    # in the camera: frames at fps, stamped at exposure + L
    v, Tr = 0.05, 1.0
    rec_t, tiles, layout = _moving_tiles(v, Tr)
    st, x, _, _ = RE.observe("ghk_predictor", dict(fps=90.0, theta=th, latency_s=L), rec_t, tiles, layout, 0.0, Tr,
                             np.random.default_rng(0), pose_from_tiles)
    st0, x0, _, _ = RE.observe(None, None, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0), pose_from_tiles)
    assert np.allclose(np.diff(st), 1 / 90.0)
    assert np.allclose(x[40:], v * st[40:] + (x0[0] - v * st0[0]), atol=1e-6)
    assert abs(_ghk_H(0.3, 1 / 120, 0.01, 2 * math.pi * 10)) > 1.05   # its weak end overshoots


def test_fresh12_outside_forms_curve_the_plate_and_skin_the_sheet():
    from peel_ros.core.reality.cases import contact_forms

    # a dished plate: at rest the sheet's tiles lie on the surface z = k r^2 / 2
    k = 1.0 / 1.2
    cf = contact_forms(dict(effects=[dict(form="dished_plate", params=dict(radius_m=1.2))]))
    assert cf.plate_curvature_per_m == pytest.approx(k)
    t, tr = _accel_traj(0.0, dur=0.05)
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    for kk in (k, -k):
        r = simulate_reality(ObjectConfig(), tr, num, ContactForms(plate_curvature_per_m=kk), seed=0)
        P = r["tiles"][-1]
        surf = 0.5 * kk * (P[:, 0] ** 2 + P[:, 1] ** 2)
        assert np.ptp(surf) > 5e-4 and np.std(P[:, 2] - surf) < 0.03 * np.ptp(surf)
    # a single point's contact is along the surface's normal: a tile on the dish's slope is pushed to its centre
    f, _ = _tile_forces(ContactForms(plate_curvature_per_m=k))
    rx = 0.03
    al = math.atan(k * rx)     # the tile tilted to the surface under it (turned by -al about y)
    F, _ = f([[rx, 0.0, 0.5 * k * rx * rx - 2e-5]], [[0.0, 0.0, 0.0]],
             q=[[math.cos(al / 2), 0.0, -math.sin(al / 2), 0.0]])
    assert F[0, 0] < 0 and F[0, 0] / F[0, 2] == pytest.approx(-k * rx, rel=0.02)
    # a skinned sheet: the bending spring k_b (1 + a) bent rim-down (a positive angle about b), (1 - a) rim-up
    obj = ObjectConfig()
    h = obj.tile_m / 2
    pairs = (np.array([0], np.int64), np.array([1], np.int64), np.array([[1.0, 0.0, 0.0]]))
    a_s = 0.4
    torque = {}
    for a in (a_s, 0.0):
        f, prm = _tile_forces(ContactForms(bending_skin=a), n=2)
        for phi in (0.05, -0.05):
            c, s_ = math.cos(phi), math.sin(phi)
            qj = [math.cos(phi / 2), 0.0, math.sin(phi / 2), 0.0]    # tile j turned by phi about y
            xj = np.array([h, 0, 0]) + h * np.array([c, 0.0, -s_])    # its -x edge on tile i's +x edge
            _, T = f([[0.0, 0.0, 0.01], xj + [0.0, 0.0, 0.01]], np.zeros((2, 3)), q=[[1.0, 0, 0, 0], qj], pairs=pairs)
            torque[a, phi] = T[1, 1]
    from peel_ros.core.reality import kernel as K
    assert torque[0.0, 0.05] == pytest.approx(-prm[K.R_KB] * 0.05, rel=1e-6)
    assert torque[a_s, 0.05] == pytest.approx((1 + a_s) * torque[0.0, 0.05], rel=1e-9)
    assert torque[a_s, -0.05] == pytest.approx((1 - a_s) * torque[0.0, -0.05], rel=1e-9)
    for i in range(20):
        d = RE.draw_params("dished_plate", np.random.default_rng(i))
        assert 1.0 <= abs(d["radius_m"]) <= 1.5
        d = RE.draw_params("skinned_sheet", np.random.default_rng(i))
        assert 0.3 <= abs(d["skin"]) <= 0.6


def test_fresh12_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh12" in SPLITS and SPLITS[SPLITS.index("fresh12") + 1:] == ("fresh13", "fresh14", "fresh15",
                                                                                 "fresh16", "fresh17", "fresh18",
                                                                                 "fresh19", "fresh20")
    _check_split("fresh12", 12, {
        "windup_servo": ("actuation", "actuation"), "window_velocity_servo": ("actuation", "actuation"),
        "stefan_adhesion": ("adhesion", "object_dynamics"), "rate_state_friction": ("friction", "object_dynamics"),
        "wrist_pitch_modes": ("plate_compliance", "object_dynamics"), "ghk_predictor": ("sensing", "sensing"),
        "dished_plate": ("outside", "object_dynamics"), "skinned_sheet": ("outside", "object_dynamics")},
        np.random.default_rng(1212))


# ---- fresh13 --------------------------------------------------------------------------------------------------------

def _trapezoid(t, D, v, a):
    """A time-optimal rest-to-rest move of D under |r'| <= v, |r''| <= a, from t = 0 (closed form)."""
    if D < v * v / a:            # a triangle: the speed never reaches v
        v = math.sqrt(D * a)
    t1, T = v / a, D / v + v / a
    r = np.where(t < t1, 0.5 * a * t * t, np.where(t < T - t1, 0.5 * v * t1 + v * (t - t1),
                                                   D - 0.5 * a * np.clip(T - t, 0, None) ** 2))
    return np.where(t < 0, 0.0, np.where(t > T, D, r))


def test_fresh13_speed_saturating_servos_match_their_physics():
    from scipy import signal
    from scipy.integrate import solve_ivp

    dt = 2.5e-5
    t = -0.01 + np.arange(int(0.3 / dt) + 1) * dt
    # profiled_setpoint_servo: a step's setpoint is the trapezoid, the joint its first-order lag
    D, v, a, tau = 0.3, 10.0, 2000.0, 2e-3
    p = dict(v_max_rad_s=[1.0, v], a_max_rad_s2=[100.0, a], tau_s=[1e-3, tau])
    step = lambda tq: np.outer(tq >= 0, [0.0, 0.0, 0.0, D])
    q = RE.actuate("profiled_setpoint_servo", p, t, step)[:, 3]
    want = signal.lsim(([1.0], [tau, 1.0]), _trapezoid(t, D, v, a), t - t[0])[1]
    assert np.max(np.abs(q - want)) < 5e-3 * D
    # a slow, small sinusoid passes the generator untouched: the first-order loop alone
    w = 2 * math.pi * 10
    amps = np.array([0.02, 0.04, 0.02, 0.5])
    cmd = lambda tq: np.outer(np.sin(w * np.clip(tq, 0, None)) * np.minimum(np.clip(tq, 0, None) / 0.05, 1.0), amps)
    x = cmd(t)
    p = dict(v_max_rad_s=[4.0, 40.0], a_max_rad_s2=[400.0, 5000.0], tau_s=[1e-3, tau])
    q = RE.actuate("profiled_setpoint_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        want = signal.lsim(([1.0], [p["tau_s"][g], 1.0]), x[:, j], t - t[0])[1]
        assert np.max(np.abs(q[:, j] - want)) < 1e-3 * amps[j], j
    # saturated (v_max below the commanded 31 rad/s): the joint's speed stays at or below v_max
    p = dict(v_max_rad_s=[2.0, 15.0], a_max_rad_s2=[400.0, 5000.0], tau_s=[1e-3, tau])
    q = RE.actuate("profiled_setpoint_servo", p, t, cmd)[:, 3]
    assert np.max(np.abs(np.gradient(q, dt))) < 1.001 * 15.0 and np.ptp(q[t > 0.15]) < 0.9 * 2 * amps[3]
    # valve_flow_servo: q' = v_max tanh((x(t - d) - q) / (v_max tau)) by scipy
    p = dict(v_max_rad_s=[1.5, 15.0], tau_s=[3e-3, 4e-3], delay_s=1e-3)
    q = RE.actuate("valve_flow_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        vm, ta = p["v_max_rad_s"][g], p["tau_s"][g]
        f = lambda tq, y: [vm * math.tanh((float(cmd(np.array([tq - 1e-3]))[0, j]) - y[0]) / (vm * ta))]
        sol = solve_ivp(f, (t[0], t[-1]), [0.0], rtol=1e-9, atol=1e-12, max_step=2e-4, t_eval=t[::8])
        assert np.max(np.abs(q[::8, j] - sol.y[0])) < 2e-3 * amps[j], j
    assert np.max(np.abs(np.gradient(q[:, 3], dt))) < 15.0 and np.ptp(q[t > 0.15, 3]) < 0.9 * 2 * amps[3]
    # clamped_cascade_servo: the drive's recurrence at its control rate, written out here
    p = dict(rate_hz=1000.0, v_max_rad_s=[0.3, 15.0], f_v_hz=[40.0, 50.0], n_p=[4.0, 5.0], n_n=[6.0, 5.0])
    q = RE.actuate("clamped_cascade_servo", p, t, cmd)
    ns = 40
    for j, g in ((1, 0), (3, 1)):
        kv = 2 * math.pi * p["f_v_hz"][g]
        kp, tn, T, vm = kv / p["n_p"][g], p["n_n"][g] / kv, 1e-3, p["v_max_rad_s"][g]
        xs = x[::ns, j]
        qq, vv, ig, qp, xp, got = 0.0, 0.0, 0.0, 0.0, 0.0, []
        for xk in xs:
            got.append(qq)
            vc = min(max((xk - xp) / T + kp * (xk - qq), -vm), vm)
            e = vc - (qq - qp) / T
            ig += kv * T / tn * e
            u = kv * e + ig
            qp, xp = qq, xk
            qq, vv = qq + vv * T + 0.5 * u * T * T, vv + u * T
        assert np.max(np.abs(q[::ns, j] - np.array(got))) < 1e-9 * amps[j] + 1e-15, j
    assert np.ptp(q[t > 0.15, 1]) < 0.9 * 2 * amps[1]          # joint 2 clamped at 0.3 rad/s (asked 2.5)
    # every draw's linear loop is stable: the sampled closed loop (q, v, I, q_k-1, at the control rate)
    rng = np.random.default_rng(1313)
    for _ in range(100):
        d = RE.draw_params("clamped_cascade_servo", rng)
        T = 1.0 / d["rate_hz"]
        for g in (0, 1):
            kv = 2 * math.pi * d["f_v_hz"][g]
            kp, tn = kv / d["n_p"][g], d["n_n"][g] / kv
            # e = -kp q - (q - qp) / T, I+ = I + kv T / tn e, u = kv e + I+
            ce = np.array([-kp - 1 / T, 0.0, 0.0, 1 / T])
            ci = np.array([0.0, 0.0, 1.0, 0.0]) + kv * T / tn * ce
            cu = kv * ce + ci
            A = np.array([[1.0, T, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], ci, [1.0, 0.0, 0.0, 0.0]])
            A[0] += 0.5 * T * T * cu
            A[1] += T * cu
            assert np.max(np.abs(np.linalg.eigvals(A))) < 0.995, d
        for f in ("profiled_setpoint_servo", "valve_flow_servo"):
            e = RE.draw_params(f, rng)
            assert 0.8 <= e["v_max_rad_s"][0] <= 2.0 and 9.0 <= e["v_max_rad_s"][1] <= 20.0


def test_fresh13_yield_bridge_pulls_only_against_separation_once_pressed():
    from peel_ros.core.reality import kernel as K

    F0, make, hb = 4e-3, 4e-3, 3e-4
    cf = ContactForms(adhesion="yield_bridge", adhesion_n=F0, adhesion_make_n=make, adhesion_len_m=hb)
    f, prm = _tile_forces(cf)
    f0, _ = _tile_forces(ContactForms())
    fz = lambda fn, h, u: fn([[0.0, 0.0, h]], [[0.0, 0.0, u]])[0][0, 2]
    press = lambda fn, a: fn([[0.0, 0.0, -a]], [[0.0, 0.0, 0.0]])
    # resting load (a quarter per point below make / 4): no bridge made, no pull lifting off
    a_rest = (prm[K.R_M] * 9.81 / prm[K.R_KCON]) ** (1 / prm[K.R_EXP])
    press(f, a_rest)
    assert fz(f, 5e-5, 0.01) == 0.0
    # pressed to a contact force above make: the bridge is made
    a_make = 1.3 * (make / prm[K.R_KCON]) ** (1 / prm[K.R_EXP])
    press(f, a_make)
    for h, u in ((5e-5, 0.01), (1e-4, 5e-4), (2e-4, 0.03)):
        assert fz(f, h, u) == pytest.approx(-F0 * min(u / 1e-3, 1.0), rel=1e-9)   # a yield-stress pull
        assert fz(f, h, -u) == 0.0 and fz(f, h, 0.0) == 0.0                       # closing or at rest: nothing
    got = fz(f, -a_rest, 0.01) - fz(f0, -a_rest, 0.01)           # touching and unloading: the pull too
    assert got == pytest.approx(-F0, rel=1e-9)
    assert fz(f, 3.5e-4, 0.01) == 0.0 and fz(f, 1e-4, 0.01) == 0.0    # broken at h_b, not remade lifted
    press(f, a_rest)
    assert fz(f, 1e-4, 0.01) == 0.0                               # nor by a light touch
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(adhesion="yield_bridge", adhesion_n=F0, adhesion_len_m=hb))
    d = RE.draw_params("yield_bridge_adhesion", np.random.default_rng(4))
    assert 0.5 <= d["force_n"] / RE.TILE_WEIGHT_N <= 2 and 1.5 <= 4 * d["make_n"] / RE.TILE_WEIGHT_N <= 3


def test_fresh13_elliptic_friction_caps_on_its_ellipse_and_slides_by_maximum_dissipation():
    from scipy.optimize import minimize_scalar

    obj = ObjectConfig()
    a, psi = 0.3, 0.6
    cf = ContactForms(friction="elliptic", friction_a=a, friction_b=psi)
    press = 2e-5
    for ang in (0.0, 0.4, 1.3, 2.2, -0.9):
        f, prm = _tile_forces(cf)
        f0, _ = _tile_forces(ContactForms())
        vv = 0.1 * np.array([math.cos(ang), math.sin(ang), 0.0])
        F, _ = f([[0.0, 0.0, -press]], [vv])
        F0, _ = f0([[0.0, 0.0, -press]], [vv])
        N = np.hypot(F0[0, 0], F0[0, 1]) / obj.mu_k          # the point loads (Coulomb: mu_k N along -v)
        # maximum dissipation over the ellipse, by scipy: f(s) = mu_k N R(psi) (m1 cos s, m2 sin s)
        c, s_ = math.cos(psi), math.sin(psi)
        Rm = np.array([[c, -s_], [s_, c]])
        fe = lambda th: obj.mu_k * N * Rm @ np.array([(1 + a) * math.cos(th), (1 - a) * math.sin(th)])
        best = minimize_scalar(lambda th: fe(th) @ vv[:2], bounds=(-math.pi, math.pi), method="bounded",
                               options=dict(xatol=1e-10))
        cand = [fe(best.x), fe(best.x + math.pi)]
        want = min(cand, key=lambda z: z @ vv[:2])
        assert np.allclose(F[0, :2], want, rtol=0, atol=1e-6 * N), ang
    # sticking: a tangential load inside the ellipse holds, outside it slips (at the static level)
    f, prm = _tile_forces(cf)
    from peel_ros.core.reality import kernel as K
    assert prm[K.R_FRIC_MODE] == 12
    d = RE.draw_params("elliptic_friction", np.random.default_rng(2))
    assert 0.15 <= d["a"] <= 0.35 and 20 <= abs(d["axis_rad"]) * 180 / math.pi <= 70


def test_fresh13_jenkins_mount_is_linear_stuck_and_slipping_and_dissipates_its_loop():
    dt = 2.5e-5
    t = np.arange(0, 1.0, dt)
    w = 2 * math.pi * 11
    A = 0.17
    th = A * np.sin(w * t) * np.minimum(t / 0.2, 1.0)
    f0, zeta, r = 32.0, 0.02, 0.55
    wn = 2 * math.pi * f0
    base = RE.plate_trajectory(t, np.zeros_like(t), th)
    for phi_y, wk in ((10.0, wn), (1e-9, wn * math.sqrt(1 - r))):
        tr = RE.plate_trajectory(t, np.zeros_like(t), th, "jenkins_mount", dict(f_0_hz=f0, r=r, phi_y_rad=phi_y,
                                                                                 zeta=zeta))
        want = w * w / (wk * wk - w * w + 2j * zeta * wn * w)    # phi / Theta of the linear mode
        assert abs(_ratio(t, tr[:, 3] - base[:, 3], th, w) - want) < 0.01 * abs(want), phi_y
    # in between: the slider's loop, a parallelogram of area 4 z_y (Phi - phi_y) per cycle
    phi_y = 0.004
    ddth = np.gradient(np.gradient(th, dt), dt)
    phi, dphi, _, z = RE._jenkins_mode(np.ascontiguousarray(-ddth), dt, wn, zeta, r, phi_y)
    zy = r * wn * wn * phi_y
    assert np.max(np.abs(z)) <= zy * (1 + 1e-12)
    cyc = (t > 0.6) & (t <= 0.6 + 4 * 2 * math.pi / w)
    Phi = 0.5 * np.ptp(phi[cyc])
    assert Phi > 2 * phi_y
    area = -np.sum(z[cyc][1:] * np.diff(phi[cyc])) / 4     # per cycle (clockwise: the work done on the slider)
    assert abs(area) == pytest.approx(4 * zy * (Phi - phi_y), rel=0.03)
    d = RE.draw_params("jenkins_mount", np.random.default_rng(3))
    assert 30 <= d["f_0_hz"] <= 45 and 0.3 <= d["r"] <= 0.55 and 0.004 <= d["phi_y_rad"] <= 0.015


def test_fresh13_held_pose_dropouts_repeat_the_last_good_pose_in_bursts():
    rng = np.random.default_rng(5)
    lost = RE.burst_losses(200000, 0.2, 3.0, rng)
    assert lost.mean() == pytest.approx(0.2, abs=0.01)
    starts = np.flatnonzero(lost[1:] & ~lost[:-1]) + 1
    ends = np.flatnonzero(~lost[1:] & lost[:-1]) + 1
    n = min(len(starts), len(ends[ends > starts[0]]))
    assert np.mean(ends[ends > starts[0]][:n] - starts[:n]) == pytest.approx(3.0, rel=0.03)   # geometric bursts
    v, Tr = 0.05, 1.0
    rec_t, tiles, layout = _moving_tiles(v, Tr)
    p = dict(fps=90.0, loss=0.25, burst=2.5, latency_s=0.004)
    st, x, _, _ = RE.observe("held_pose_dropouts", p, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0),
                             pose_from_tiles)
    st0, x0, _, _ = RE.observe(None, None, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0), pose_from_tiles)
    assert np.allclose(np.diff(st), 1 / 90.0)
    texp = st - 0.004
    true = v * texp + (x0[0] - v * st0[0])
    held = ~np.isclose(x, true, atol=1e-9)
    assert 0.15 < held.mean() < 0.35
    assert np.all(np.diff(x) >= -1e-12) and np.all(np.isclose(np.diff(x)[held[1:]], 0.0, atol=1e-12))


def test_fresh13_outside_forms_slot_the_plate_and_cut_an_oval_sheet():
    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import oval_keep

    cf = contact_forms(dict(effects=[dict(form="slotted_plate", params=dict(width_m=4e-3, pitch_m=15e-3,
                                                                            offset_m=0.2))]))
    assert cf.slots_m == (4e-3, 15e-3, 0.2)
    f, prm = _tile_forces(cf)
    f0, _ = _tile_forces(ContactForms())
    g = prm[__import__("peel_ros.core.reality.kernel", fromlist=["R_GAUSS"]).R_GAUSS]
    for yc in np.linspace(-0.02, 0.02, 17):          # a tile at y: its points at y +- g over a slot carry nothing
        pts = [yc - g, yc + g]
        over = [((yy - 0.003) / 0.015 - math.floor((yy - 0.003) / 0.015)) * 0.015 < 4e-3 for yy in pts]
        Fz = f([[0.0, yc, -2e-5]], [[0.0, 0.0, 0.0]])[0][0, 2]
        Fz0 = f0([[0.0, yc, -2e-5]], [[0.0, 0.0, 0.0]])[0][0, 2]
        assert Fz == pytest.approx(Fz0 * (2 - sum(over)) / 2, rel=1e-9, abs=1e-15), yc
    # an oval sheet: the tiles inside the ellipse
    xy, _ = tile_layout(ObjectConfig())
    for asp in (0.65, 0.85):
        k = oval_keep(xy, asp, 0.3)
        assert 0.5 * asp * len(xy) < len(k) < min(1.3 * asp, 1.0) * len(xy)
        d = xy[k] - xy.mean(axis=0)
        short = d @ np.array([math.cos(0.3), math.sin(0.3)])
        assert np.max(np.abs(short)) < asp * np.max(np.linalg.norm(xy - xy.mean(axis=0), axis=1)) + 1e-9
    t, tr = _accel_traj(0.0, dur=0.05)
    r = simulate_reality(ObjectConfig(), tr, RealityNumerics(), ContactForms(oval=(0.7, 0.3)), seed=0)
    assert r["tiles"].shape[1] == len(oval_keep(xy, 0.7, 0.3)) and np.isfinite(r["tiles"]).all()
    for i in range(20):
        dd = RE.draw_params("slotted_plate", np.random.default_rng(i))
        assert 3e-3 <= dd["width_m"] <= 5e-3 < 12e-3 <= dd["pitch_m"] <= 20e-3
        dd = RE.draw_params("oval_sheet", np.random.default_rng(i))
        assert 0.65 <= dd["aspect"] <= 0.85


def test_fresh13_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh13" in SPLITS and SPLITS[SPLITS.index("fresh13") + 1:] == ("fresh14", "fresh15", "fresh16",
                                                                                 "fresh17", "fresh18", "fresh19",
                                                                                 "fresh20")
    _check_split("fresh13", 13, {
        "profiled_setpoint_servo": ("actuation", "actuation"), "valve_flow_servo": ("actuation", "actuation"),
        "clamped_cascade_servo": ("actuation", "actuation"), "yield_bridge_adhesion": ("adhesion", "object_dynamics"),
        "elliptic_friction": ("friction", "object_dynamics"), "jenkins_mount": ("plate_compliance", "object_dynamics"),
        "held_pose_dropouts": ("sensing", "sensing"), "slotted_plate": ("outside", "object_dynamics"),
        "oval_sheet": ("outside", "object_dynamics")}, np.random.default_rng(1313))


# ---- fresh14 --------------------------------------------------------------------------------------------------------

def _smooth_joint_command(duration_s: float, dt: float = 2.5e-5):
    """An 11 Hz joint command ramped up over 50 ms from rest at t = 0: grid, amplitudes, the command function and its
    samples."""
    t = -0.01 + np.arange(int(duration_s / dt) + 1) * dt
    w = 2 * math.pi * 11
    amps = np.array([0.004, 0.008, 0.004, 0.17])
    env = lambda tq: 0.5 * (1 - np.cos(math.pi * np.clip(tq, 0, 0.05) / 0.05))
    cmd = lambda tq: np.outer(np.sin(w * np.clip(tq, 0, None)) * env(tq), amps)
    return t, amps, cmd, cmd(t)


def test_fresh14_actuation_forms_match_their_physics():
    from scipy import signal
    from scipy.integrate import solve_ivp

    t, amps, cmd, x = _smooth_joint_command(0.25)
    dt = t[1] - t[0]
    lag = lambda y, tau: signal.lsim(([1.0], [tau, 1.0]), y, t - t[0])[1]
    # mesh_friction_servo: without friction the fed-forward cascade tracks; with it, q'' = u - c |u| tanh(q' / v_s)
    p = dict(c=[0.0, 0.0], f_c_hz=[15.0, 15.0])
    q = RE.actuate("mesh_friction_servo", p, t, cmd)
    assert np.max(np.abs(q - x) / amps) < 2e-3
    p = dict(c=[0.25, 0.3], f_c_hz=[12.0, 18.0])
    q = RE.actuate("mesh_friction_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        wc, c = 2 * math.pi * p["f_c_hz"][g], p["c"][g]
        xd = np.gradient(x[:, j], dt)
        xdd = np.gradient(xd, dt)

        def f(tq, y, xj=x[:, j], xd=xd, xdd=xdd, wc=wc, c=c):
            xi, xdi, xddi = (np.interp(tq, t, a) for a in (xj, xd, xdd))
            u = xddi + 2 * wc * (xdi - y[1]) + wc * wc * (xi - y[0])
            return [y[1], u - c * abs(u) * math.tanh(y[1] / 0.02)]
        sol = solve_ivp(f, (t[0], t[-1]), [0.0, 0.0], rtol=1e-8, atol=1e-11, max_step=5e-5, t_eval=t[::10])
        assert np.max(np.abs(q[::10, j] - sol.y[0])) < 3e-3 * amps[j], j
        assert np.max(np.abs(q[:, j] - x[:, j])) > 0.02 * amps[j]
    # speed_scaled_servo: below its limits the first-order drive alone
    p = dict(v_lim_rad_s=[100.0, 100.0], t_s=8e-3, tau_s=2e-3)
    q = RE.actuate("speed_scaled_servo", p, t, cmd)
    for j in range(4):
        assert np.max(np.abs(q[:, j] - lag(x[:, j], 2e-3))) < 1e-3 * amps[j], j
    # a ramp faster than joint 4's limit: s = st + (1 - st) exp(-t / t_s), the trajectory's time its integral
    v0, vl, ts, tau = 12.0, 8.0, 8e-3, 2e-3
    ramp = lambda tq: np.outer(v0 * np.clip(tq, 0, None), [0.0, 0.0, 0.0, 1.0])
    q, s = RE._speed_scaled(np.ascontiguousarray(ramp(t)), np.ascontiguousarray(np.gradient(ramp(t), dt, axis=0)),
                            dt, np.array([2.0, 2.0, 2.0, vl]), ts, tau)
    st = vl / v0
    tt = np.clip(t, 0, None)
    assert np.max(np.abs(s[t > 1e-3] - (st + (1 - st) * np.exp(-tt[t > 1e-3] / ts)))) < 2e-3
    want = lag(v0 * (st * tt + (1 - st) * ts * (1 - np.exp(-tt / ts))), tau)
    assert np.max(np.abs(q[:, 3] - want)) < 1e-4 * v0 * t[-1]
    assert np.gradient(q[:, 3], dt)[-1] == pytest.approx(vl, rel=1e-3)       # the joint at its limit, not faster
    # slip_clutch_servo: a strong clutch is the motor's first-order loop; a weak one slips and keeps its offset
    p = dict(a_slip_rad_s2=[1e6, 1e7], tau_s=[2e-3, 2.5e-3])
    q = RE.actuate("slip_clutch_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        assert np.max(np.abs(q[:, j] - lag(x[:, j], p["tau_s"][g]))) < 1e-3 * amps[j], j
    a_s, v0 = 200.0, 5.0
    qo = RE._slip_clutch(np.ascontiguousarray(v0 * tt), dt, 2e-3, a_s)
    assert np.max(np.abs(np.diff(qo, 2))) / dt ** 2 <= a_s * (1 + 1e-6)
    assert (v0 * tt - qo)[-1] == pytest.approx(v0 * v0 / (2 * a_s), rel=2e-3)   # accelerated at a_s until v0
    p = dict(a_slip_rad_s2=[40.0, 400.0], tau_s=[2e-3, 2e-3])
    q = RE.actuate("slip_clutch_servo", p, t, cmd)
    assert np.max(np.abs(np.diff(q[:, 3], 2))) / dt ** 2 <= 400.0 * (1 + 1e-6)
    assert np.max(np.abs(q[:, 3] - lag(x[:, 3], 2e-3))) > 0.05 * amps[3]
    rng = np.random.default_rng(1414)
    for _ in range(20):
        d = RE.draw_params("speed_scaled_servo", rng)
        assert 7.0 <= d["v_lim_rad_s"][1] <= 10.0 and 1.5 <= d["v_lim_rad_s"][0] <= 3.0
        d = RE.draw_params("slip_clutch_servo", rng)
        assert 350.0 <= d["a_slip_rad_s2"][1] <= 600.0 and 35.0 <= d["a_slip_rad_s2"][0] <= 60.0
        d = RE.draw_params("mesh_friction_servo", rng)
        assert all(0.15 <= c <= 0.35 for c in d["c"])


def test_fresh14_wiped_film_is_wiped_by_sliding_and_wets_again_while_stuck():
    F0, s_w, tau_r, hb = 3e-3, 2e-3, 0.05, 2e-4
    cf = ContactForms(adhesion="wiped_film", adhesion_n=F0, adhesion_slip_m=s_w, adhesion_tau_s=tau_r,
                      adhesion_len_m=hb)
    f, prm = _tile_forces(cf)
    f0, _ = _tile_forces(ContactForms())
    from peel_ros.core.reality import kernel as K
    dt = prm[K.R_DT]
    press, v = 2e-5, 0.1

    def pull(vx):   # the adhesion's share of the vertical force at a pressed point sliding at vx
        args = ([[0.0, 0.0, -press]], [[vx, 0.0, 0.0]])
        return f(*args)[0][0, 2] - f0(*args)[0][0, 2]
    a = v * dt / s_w
    for k in range(300):                       # sliding: F0 (1 - a)^k, full at touch-down
        assert pull(v) == pytest.approx(-F0 * (1 - a) ** k, rel=1e-9), k
    w = 1 - (1 - a) ** 300
    keep = math.exp(-dt / tau_r)
    for k in range(200):                       # stuck: the wiped share decays with tau_r
        assert pull(0.0) == pytest.approx(-F0 * (1 - w * keep ** k), rel=1e-9), k
    w *= keep ** 200
    lift = lambda h: f([[0.0, 0.0, h]], [[0.0, 0.0, 0.0]])[0][0, 2]
    assert lift(1e-4) == pytest.approx(-F0 * (1 - w), rel=1e-9)       # lifted below h_b: kept
    assert lift(3e-4) == 0.0                                            # beyond h_b: broken
    assert pull(0.0) == pytest.approx(-F0, rel=1e-9)                    # back on: a fresh film
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(adhesion="wiped_film", adhesion_n=F0, adhesion_len_m=hb))
    d = RE.draw_params("wiped_film_adhesion", np.random.default_rng(6))
    assert 0.5 <= d["force_n"] / RE.TILE_WEIGHT_N <= 2 and 1e-3 <= d["wipe_m"] <= 5e-3


def test_fresh14_area_lag_friction_grows_with_the_load_and_falls_with_it_at_once():
    from peel_ros.core.reality import kernel as K

    tau, b = 0.02, 0.3
    cf = ContactForms(friction="area_lag", friction_a=tau, friction_b=b)
    f, prm = _tile_forces(cf)
    f0, _ = _tile_forces(ContactForms())
    keep = math.exp(-prm[K.R_DT] / tau)
    vv = [[0.1, 0.0, 0.0]]
    for k in range(1, 400):                    # sliding on a fresh contact: mu_k N (1 - b keep^k)
        F = f([[0.0, 0.0, -2e-5]], vv)[0][0, 0]
        F0 = f0([[0.0, 0.0, -2e-5]], vv)[0][0, 0]
        assert F == pytest.approx(F0 * (1 - b * keep ** k), rel=1e-9), k
    for ov in (1e-5, 5e-6):                    # unloading: the area follows at once
        assert f([[0.0, 0.0, -ov]], vv)[0][0, 0] == pytest.approx(f0([[0.0, 0.0, -ov]], vv)[0][0, 0], rel=1e-9)
    # reloading from the lower load: the retarded share starts from it
    N1 = f0([[0.0, 0.0, -5e-6]], vv)[0][0, 0]
    N2 = f0([[0.0, 0.0, -2e-5]], vv)[0][0, 0]
    got = f([[0.0, 0.0, -2e-5]], vv)[0][0, 0]
    assert got == pytest.approx((1 - b) * N2 + b * (N2 + (N1 - N2) * keep), rel=1e-9)
    assert prm[K.R_FRIC_MODE] == 13
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(friction="area_lag", friction_a=0.0, friction_b=b))
    with pytest.raises(ValueError):            # both keep their state in the contact points' memory
        _tile_forces(ContactForms(friction="area_lag", friction_a=tau, friction_b=b, adhesion="wiped_film",
                                  adhesion_n=1e-3, adhesion_slip_m=1e-3, adhesion_tau_s=0.05, adhesion_len_m=1e-4))
    d = RE.draw_params("area_lag_friction", np.random.default_rng(7))
    assert 0.01 <= d["tau_s"] <= 0.05 and 0.2 <= d["share"] <= 0.4


def test_fresh14_keyed_hub_play_is_free_in_its_clearance_and_linear_without_it():
    from scipy.integrate import solve_ivp

    dt = 2.5e-5
    t = np.arange(0, 0.8, dt)
    w = 2 * math.pi * 11
    A = 0.17
    th = A * np.sin(w * t) * np.minimum(t / 0.2, 1.0)
    f0, zeta = 40.0, 0.03
    wn = 2 * math.pi * f0
    base = RE.plate_trajectory(t, np.zeros_like(t), th)
    tr = RE.plate_trajectory(t, np.zeros_like(t), th, "keyed_hub_play", dict(f_0_hz=f0, zeta=zeta, gap_rad=0.0))
    want = w * w / (wn * wn - w * w + 2j * zeta * wn * w)      # no clearance: the linear mode
    assert abs(_ratio(t, tr[:, 3] - base[:, 3], th, w, t_from=0.5) - want) < 0.01 * abs(want)
    # with a clearance: the piecewise ODE by scipy
    gap = 0.004
    ddth = np.gradient(np.gradient(th, dt), dt)
    phi, _, _ = RE._play_mode(np.ascontiguousarray(-ddth), dt, wn, zeta, gap)

    def rhs(tq, y):
        r = 0.0
        if abs(y[0]) > gap:
            r = wn * wn * (y[0] - math.copysign(gap, y[0])) + 2 * zeta * wn * y[1]
        return [y[1], -np.interp(tq, t, ddth) - r]
    sol = solve_ivp(rhs, (0, 0.4), [0.0, 0.0], rtol=1e-9, atol=1e-12, max_step=2e-5, t_eval=t[t <= 0.4][::20])
    assert np.max(np.abs(phi[t <= 0.4][::20] - sol.y[0])) < 0.01 * np.max(np.abs(sol.y[0]))
    assert np.max(np.abs(phi)) > 1.5 * gap
    # a motion too gentle to close the clearance: the plate keeps still in space (phi = -Theta)
    small = 1e-4 * np.sin(w * t) * np.minimum(t / 0.2, 1.0)
    dds = np.gradient(np.gradient(small, dt), dt)
    ph, _, _ = RE._play_mode(np.ascontiguousarray(-dds), dt, wn, zeta, gap)
    assert np.max(np.abs(ph + small - small[0])) < 0.02 * 1e-4
    d = RE.draw_params("keyed_hub_play", np.random.default_rng(8))
    assert 30 <= d["f_0_hz"] <= 50 and 0.0015 <= d["gap_rad"] <= 0.005


def _plate_frame_scene():
    """Tiles sliding at 0.05 m/s, 2 mm above the plate, for 1 s, a plate moving at 10 Hz along the bar (B 3 mm) and
    about it (A 0.17 rad), and what the base camera sees of the tiles: (rec_t, tiles, layout, T, (B, A, w), plate
    (t, X, Theta), the base camera's (stamps, x, y, yaw))."""
    v, Tr = 0.05, 1.0
    rec_t, tiles, layout = _moving_tiles(v, Tr)
    tiles[:, :, 2] = 2e-3
    B, A, w = 3e-3, 0.17, 2 * math.pi * 10
    plate = (rec_t, B * np.sin(w * rec_t), A * np.sin(w * rec_t))
    base = RE.observe(None, None, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0), pose_from_tiles)
    return rec_t, tiles, layout, Tr, (B, A, w), plate, base


def _assert_plate_motion_added(seen, base, dX, dth, B, where=slice(None)):
    """The pose put into the plate frame with the wrong plate transform: the base camera's pose with the plate's
    motion between the two times, dX along the bar and dth about it (the tile 2 mm above the bar), its yaw kept."""
    (x, y, yaw), (x0, y0, yaw0) = seen, base
    assert np.max(np.abs((x - (x0 + dX))[where])) < 1e-3 * B
    assert np.max(np.abs((y - (y0 * np.cos(dth) - 2e-3 * np.sin(dth)))[where])) < 1e-3 * B
    assert np.allclose(yaw, yaw0, atol=1e-3)


def test_fresh14_stale_transform_pose_adds_the_plates_own_motion():
    rec_t, tiles, layout, Tr, (B, A, w), plate, (st0, x0, y0, yaw0) = _plate_frame_scene()
    p = dict(fps=60.0, lead_s=0.0)
    st, x, y, yaw = RE.observe("stale_transform_pose", p, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0),
                               pose_from_tiles, plate=plate)
    assert np.array_equal(st, st0) and np.array_equal(x, x0) and np.array_equal(y, y0)    # no lead: the base camera
    d = 0.012
    st, x, y, yaw = RE.observe("stale_transform_pose", dict(fps=60.0, lead_s=d), rec_t, tiles, layout, 0.0, Tr,
                               np.random.default_rng(0), pose_from_tiles, plate=plate)
    assert np.array_equal(st, st0)                                      # stamped at the exposure
    dX = np.interp(st, *plate[:2]) - np.interp(st + d, *plate[:2])
    dth = np.interp(st, plate[0], plate[2]) - np.interp(st + d, plate[0], plate[2])
    assert np.max(np.abs(dX)) > 0.5 * B * w * d
    _assert_plate_motion_added((x, y, yaw), (x0, y0, yaw0), dX, dth, B)
    d = RE.draw_params("stale_transform_pose", np.random.default_rng(9))
    assert d["fps"] in (60.0, 90.0, 120.0) and 5e-3 <= d["lead_s"] <= 25e-3


def test_fresh14_ring_sheet_misses_its_centre():
    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import ring_keep

    xy, _ = tile_layout(ObjectConfig())
    r = np.linalg.norm(xy - xy.mean(axis=0), axis=1)
    for hole in (0.3, 0.5):
        k = ring_keep(xy, hole)
        assert set(k) == set(np.flatnonzero(r >= hole * r.max() - 1e-12)) and 0 < len(xy) - len(k) <= 12
    cf = contact_forms(dict(effects=[dict(form="ring_sheet", params=dict(hole=0.4))]))
    assert cf.ring_hole == 0.4
    _, tr = _accel_traj(0.0, dur=0.05)
    res = simulate_reality(ObjectConfig(), tr, RealityNumerics(), cf, seed=0)
    assert res["tiles"].shape[1] == len(ring_keep(xy, 0.4)) and np.isfinite(res["tiles"]).all()
    assert np.allclose(res["tiles"][-1, :, :2].mean(axis=0), xy[ring_keep(xy, 0.4)].mean(axis=0), atol=2e-3)
    for i in range(20):
        assert 0.3 <= RE.draw_params("ring_sheet", np.random.default_rng(i))["hole"] <= 0.5


def test_fresh14_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh14" in SPLITS and SPLITS[SPLITS.index("fresh14") + 1:] == ("fresh15", "fresh16", "fresh17",
                                                                                 "fresh18", "fresh19", "fresh20")
    _check_split("fresh14", 14, {
        "mesh_friction_servo": ("actuation", "actuation"), "speed_scaled_servo": ("actuation", "actuation"),
        "slip_clutch_servo": ("actuation", "actuation"), "wiped_film_adhesion": ("adhesion", "object_dynamics"),
        "area_lag_friction": ("friction", "object_dynamics"), "keyed_hub_play": ("plate_compliance", "object_dynamics"),
        "stale_transform_pose": ("sensing", "sensing"), "ring_sheet": ("outside", "object_dynamics")},
        np.random.default_rng(1414))


# ---- fresh15 --------------------------------------------------------------------------------------------------------

def test_fresh15_backlash_link_coasts_in_its_play_on_one_joint():
    from scipy import signal
    from scipy.integrate import solve_ivp

    t, amps, cmd, x = _smooth_joint_command(0.25)
    lag = lambda y, tau: signal.lsim(([1.0], [tau, 1.0]), y, t - t[0])[1]
    f_g, zeta, tau = 40.0, 0.1, 2e-3
    wg = 2 * math.pi * f_g
    for j in (0, 1):
        # no play: the link on its gear's spring, base-excited by the motor: (2 zeta w s + w^2) / (s^2 + ...)
        p = dict(joint=j, tau_s=[tau, 2.5e-3], gap_rad=0.0, f_g_hz=f_g, zeta=zeta)
        q = RE.actuate("backlash_link_servo", p, t, cmd)
        want = signal.lsim(([2 * zeta * wg, wg * wg], np.polymul([1.0, 2 * zeta * wg, wg * wg], [tau, 1.0])), x[:, j],
                           t - t[0])[1]
        assert np.max(np.abs(q[:, j] - want)) < 3e-3 * amps[j], j
        for k in set(range(4)) - {j}:          # the other joints: the motor's loop alone
            assert np.max(np.abs(q[:, k] - lag(x[:, k], p["tau_s"][1 if k == 3 else 0]))) < 1e-3 * amps[k], k
    # with a play: the motor's lag and the link's piecewise law by scipy (absolute coordinates)
    gap = 8e-4
    p = dict(joint=1, tau_s=[tau, 2.5e-3], gap_rad=gap, f_g_hz=f_g, zeta=zeta)
    q = RE.actuate("backlash_link_servo", p, t, cmd)

    def rhs(tq, y):
        m, ql, vl = y
        dm = (np.interp(tq, t, x[:, 1]) - m) / tau
        ph, dph = ql - m, vl - dm
        r = 0.0
        if abs(ph) > gap:
            r = wg * wg * (ph - math.copysign(gap, ph)) + 2 * zeta * wg * dph
        return [dm, vl, -r]
    sol = solve_ivp(rhs, (t[0], t[-1]), [0.0, 0.0, 0.0], rtol=1e-9, atol=1e-12, max_step=2e-5, t_eval=t[::20])
    phi = sol.y[1] - sol.y[0]
    assert np.max(np.abs(q[::20, 1] - sol.y[1])) < 0.02 * np.max(np.abs(phi))
    assert np.max(np.abs(phi)) > 1.2 * gap                              # the link hits the gear's flanks
    assert np.array_equal(q[:, 0], RE.actuate("backlash_link_servo", dict(p, gap_rad=0.0), t, cmd)[:, 0])
    for i in range(20):
        d = RE.draw_params("backlash_link_servo", np.random.default_rng(i))
        assert d["joint"] in (0, 1) and 5e-4 <= d["gap_rad"] <= 1.5e-3 and 30 <= d["f_g_hz"] <= 50


def test_fresh15_dragging_brake_sticks_until_the_drive_breaks_it_away():
    from scipy import signal

    t, amps, cmd, x = _smooth_joint_command(0.25)
    dt = t[1] - t[0]
    p = dict(joint=1, f_v_hz=[80.0, 120.0], n_p=[4.0, 4.0], n_n=[5.0, 5.0], a_s_rad_s2=0.0, kinetic=0.6,
             v_s_rad_s=0.01)
    q0 = RE.actuate("dragging_brake_servo", p, t, cmd)
    for j in range(4):                          # no drag: the P-PI cascade's transfer function
        kv = 2 * math.pi * p["f_v_hz"][1 if j == 3 else 0]
        kp, tn = kv / 4.0, 5.0 / kv
        num = np.polymul([kv * tn, kv], [1.0, kp])
        want = signal.lsim((num, np.polyadd([tn, 0.0, 0.0, 0.0], num)), x[:, j], t - t[0])[1]
        assert np.max(np.abs(q0[:, j] - want)) < 3e-3 * amps[j], j
    q = RE.actuate("dragging_brake_servo", dict(p, a_s_rad_s2=60.0), t, cmd)
    assert np.array_equal(q[:, [0, 2, 3]], q0[:, [0, 2, 3]])            # the other joints untouched
    assert np.max(np.abs(q[:, 1] - q0[:, 1])) > 0.03 * amps[1]
    # a ramp from rest: stuck (exactly still) until the drive's u = k_v v0 (1 + k_p t) + (k_v / T_n) v0 (t + k_p t^2
    # / 2) reaches a_s, then at the ramp's speed (the integrator takes the kinetic drag)
    kv, kp, tn, a_s, v0 = 2 * math.pi * 80, 2 * math.pi * 20, 5.0 / (2 * math.pi * 80), 60.0, 0.05
    tt = np.arange(0, 0.3, dt)
    y = RE._stiction_cascade(v0 * tt, np.full_like(tt, v0), dt, kp, kv, tn, a_s, 0.6 * a_s, 0.01)
    a2, a1, a0 = kv * kp * v0 / (2 * tn), kv * v0 * (kp + 1 / tn), kv * v0 - a_s
    t_b = (-a1 + math.sqrt(a1 * a1 - 4 * a2 * a0)) / (2 * a2)
    moving = np.flatnonzero(y != 0.0)[0]
    assert abs(tt[moving] - t_b) < 3 * dt and np.all(y[:moving] == 0.0)
    assert np.gradient(y, dt)[-1] == pytest.approx(v0, rel=1e-3)
    for i in range(20):
        d = RE.draw_params("dragging_brake_servo", np.random.default_rng(i))
        assert d["joint"] in (0, 1) and 40 <= d["a_s_rad_s2"] <= 100 and 0.5 <= d["kinetic"] <= 0.8


def test_fresh15_host_stall_holds_every_joints_last_velocity():
    from scipy.linalg import expm

    t, amps, cmd, x = _smooth_joint_command(0.25)
    dt = t[1] - t[0]
    xd = np.gradient(x, dt, axis=0)
    p = dict(host_hz=1000.0, host_phase=0.5, k_p=50.0, f_v_hz=[150.0, 120.0], stall_rate_hz=20.0, stall_s=8e-3,
             seed=3)
    nh, i0 = 40, 20
    lost = RE.stalled_cycles((len(t) - i0) // nh + 1, nh * dt, p["stall_rate_hz"], p["stall_s"], p["seed"])
    assert lost.any() and not lost.all()
    for stalls in (False, True):
        pp = p if stalls else dict(p, stall_rate_hz=1e-12)
        q = RE.actuate("host_stall_servo", pp, t, cmd)
        miss = lost if stalls else np.zeros_like(lost)
        for j in (1, 3):
            # the reference: the drive's (q, v) carried exactly over each host period under the held command
            wv = 2 * math.pi * pp["f_v_hz"][1 if j == 3 else 0]
            Ad = expm(np.array([[0.0, 1.0, 0.0], [0.0, -wv, wv], [0.0, 0.0, 0.0]]) * nh * dt)
            y, u = np.zeros(3), 0.0
            for k, i in enumerate(range(i0, len(t) - nh, nh)):
                y[:2] = np.interp(t[i], t, q[:, j]), y[1]   # the position at the tick from the form (checked below)
                if not miss[k]:
                    u = xd[i, j] + pp["k_p"] * (x[i, j] - y[0])
                y[2] = u
                y = Ad @ y
                assert y[0] == pytest.approx(q[i + nh, j], abs=1e-9 * amps[j] + 1e-6 * abs(q[i + nh, j])), (j, k)
        if stalls:
            assert np.max(np.abs(q[:, 3] - x[:, 3])) > 0.03 * amps[3]
    # the stalls' share of the cycles: 1 - exp(-rate x mean stall) and a cycle's rounding
    lost = RE.stalled_cycles(200000, 1e-3, 4.0, 8e-3, 11)
    assert lost.mean() == pytest.approx(1 - math.exp(-4.0 * (8e-3 + 1e-3)), rel=0.15)
    for i in range(20):
        d = RE.draw_params("host_stall_servo", np.random.default_rng(i))
        assert d["host_hz"] in (500.0, 1000.0) and 1.0 <= d["stall_rate_hz"] <= 4.0 and 3e-3 <= d["stall_s"] <= 8e-3


def test_fresh15_wetting_adhesion_grows_while_touching_and_dries_while_lifted():
    from peel_ros.core.reality import kernel as K

    F0, tau_w, tau_d, hb = 3e-3, 0.5, 4.0, 2e-4
    cf = ContactForms(adhesion="wetting", adhesion_n=F0, adhesion_tau_s=tau_w, adhesion_dry_s=tau_d, adhesion_len_m=hb)
    f, prm = _tile_forces(cf)
    f0, _ = _tile_forces(ContactForms())
    dt = prm[K.R_DT]
    wet, dry = math.exp(-dt / tau_w), math.exp(-dt / tau_d)

    def pull(z):
        args = ([[0.0, 0.0, z]], [[0.0, 0.0, 0.0]])
        return f(*args)[0][0, 2] - f0(*args)[0][0, 2]
    for k in range(1, 300):                    # touching: the underside wets, w = 1 - wet^k
        assert pull(-2e-5) == pytest.approx(-F0 * (1 - wet ** k), rel=1e-9), k
    w = 1 - wet ** 299
    for k in range(1, 100):                    # lifted below h_b: it dries, the pull F0 w
        assert pull(1e-4) == pytest.approx(-F0 * w * dry ** k, rel=1e-9), k
    w *= dry ** 99
    assert pull(5e-3) == 0.0                   # far off: no pull, the wetness kept (drying)
    w *= dry
    assert pull(-2e-5) == pytest.approx(-F0 * (1 - (1 - w) * wet), rel=1e-9)   # back on: wetter still
    assert prm[K.R_ADH_MODE] == 14 and prm[K.R_ADH_DRY] == tau_d
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(adhesion="wetting", adhesion_n=F0, adhesion_tau_s=tau_w, adhesion_len_m=hb))
    d = RE.draw_params("wetting_adhesion", np.random.default_rng(5))
    assert 0.5 <= d["force_n"] / RE.TILE_WEIGHT_N <= 2 and 0.2 <= d["uptake_s"] <= 1.0 and 3 <= d["dry_s"] <= 10


def test_fresh15_nap_friction_is_odd_in_the_sheets_frame():
    from peel_ros.core.reality import kernel as K

    a_n = 0.1
    yaw = lambda ang: [[math.cos(ang / 2), 0.0, 0.0, math.sin(ang / 2)]]
    for ang, b, fac in ((0.0, 0.0, (1 + a_n, 1 - a_n)), (math.pi / 2, 0.0, (1.0, 1.0)),
                        (math.pi / 2, -math.pi / 2, (1 + a_n, 1 - a_n)), (0.0, math.pi, (1 - a_n, 1 + a_n)),
                        (math.pi / 3, 0.0, (1 + a_n / 2, 1 - a_n / 2))):
        f, prm = _tile_forces(ContactForms(friction="nap", friction_a=a_n, friction_b=b))
        f0, _ = _tile_forces(ContactForms())
        for vt, fc in zip((0.1, -0.1), fac):   # sliding along the plate's +x and -x, the tile turned by ang
            args = ([[0.0, 0.0, -2e-5]], [[vt, 0.0, 0.0]], yaw(ang))
            F, F0 = f(*args)[0][0], f0(*args)[0][0]
            assert F0[0] * vt < 0 and F[0] == pytest.approx(fc * F0[0], rel=1e-9), (ang, b, vt)
            assert F[1] == pytest.approx(fc * F0[1], abs=1e-12)
    assert prm[K.R_FRIC_MODE] == 14
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(friction="nap", friction_a=1.0))
    for i in range(20):
        d = RE.draw_params("nap_friction", np.random.default_rng(i))
        assert 0.04 <= d["a"] <= 0.1 and 0 <= d["angle_rad"] <= 2 * math.pi


def test_fresh15_zener_bushing_against_its_transfer_function():
    dt = 2.5e-5
    t = np.arange(0, 0.8, dt)
    A = 0.17
    base = None
    for w in (2 * math.pi * 8, 2 * math.pi * 14):
        th = A * np.sin(w * t) * np.minimum(t / 0.2, 1.0)
        base = RE.plate_trajectory(t, np.zeros_like(t), th)
        for p in (dict(f_0_hz=20.0, stiffening=1.6, tau_s=4e-3), dict(f_0_hz=26.0, stiffening=1.3, tau_s=8e-3)):
            tr = RE.plate_trajectory(t, np.zeros_like(t), th, "zener_bushing", p)
            want = RE.zener_H(w, p)
            assert abs(_ratio(t, tr[:, 3] - base[:, 3], th, w, t_from=0.5) - want) < 0.01 * abs(want), (w, p)
            assert np.max(np.abs(tr[:, 8] - np.gradient(tr[:, 3], dt))) < 1e-3 * np.max(np.abs(tr[:, 8]))
    # the two limits: relaxed (tau -> 0) and unrelaxed (tau -> infinity) springs, no damping
    w, p = 2 * math.pi * 10, dict(f_0_hz=20.0, stiffening=1.5, tau_s=1e-9)
    assert RE.zener_H(w, p) == pytest.approx(w * w / ((2 * math.pi * 20) ** 2 - w * w), rel=1e-5)
    assert RE.zener_H(w, dict(p, tau_s=1e9)) == pytest.approx(w * w / ((2 * math.pi * 30) ** 2 - w * w), rel=1e-5)
    d = RE.draw_params("zener_bushing", np.random.default_rng(3))
    assert 22 <= d["f_0_hz"] <= 30 and 1.3 <= d["stiffening"] <= 1.7 and 2e-3 <= d["tau_s"] <= 8e-3


def test_fresh15_interpolated_tf_pose_misses_the_plates_motion_between_its_samples():
    rec_t, tiles, layout, Tr, (B, A, w), plate, (st0, x0, y0, yaw0) = _plate_frame_scene()
    p = dict(fps=60.0, tf_hz=1e5, tf_phase=0.0)
    st, x, y, yaw = RE.observe("interpolated_tf_pose", p, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0),
                               pose_from_tiles, plate=plate)
    assert np.array_equal(st, st0) and np.allclose(x, x0, atol=1e-12) and np.allclose(y, y0, atol=1e-12)
    ramp = (rec_t, 0.02 * rec_t, 0.3 * rec_t)          # a linear motion: interpolated exactly
    st, x, y, yaw = RE.observe("interpolated_tf_pose", dict(p, tf_hz=30.0, tf_phase=0.4), rec_t, tiles, layout, 0.0,
                               Tr, np.random.default_rng(0), pose_from_tiles, plate=ramp)
    within = (st >= 0.4 / 30.0) & (st <= (0.4 + int((Tr - 0.4 / 30.0) * 30.0)) / 30.0)   # between the first and last
    assert within.sum() > 50 and np.allclose(x[within], x0[within], atol=1e-12)
    assert np.allclose(y[within], y0[within], atol=1e-12)
    f_tf, ph = 40.0, 0.3
    st, x, y, yaw = RE.observe("interpolated_tf_pose", dict(p, tf_hz=f_tf, tf_phase=ph), rec_t, tiles, layout, 0.0,
                               Tr, np.random.default_rng(0), pose_from_tiles, plate=plate)
    assert np.array_equal(st, st0)                     # stamped at the exposure
    tk = (ph + np.arange(int(Tr * f_tf) + 1)) / f_tf   # the tf samples, the plate's own motion at them
    tk = tk[tk < rec_t[-1]]
    Xi, Thi = np.interp(st, tk, B * np.sin(w * tk)), np.interp(st, tk, A * np.sin(w * tk))
    dX, dth = B * np.sin(w * st) - Xi, A * np.sin(w * st) - Thi
    inside = (st > tk[0]) & (st < tk[-1])
    assert np.max(np.abs(dX[inside])) > 0.1 * B
    _assert_plate_motion_added((x, y, yaw), (x0, y0, yaw0), dX, dth, B, inside)
    d = RE.draw_params("interpolated_tf_pose", np.random.default_rng(9))
    assert d["fps"] in (60.0, 90.0, 120.0) and 30.0 <= d["tf_hz"] <= 60.0


def test_the_librarys_interpolated_form_predicts_what_the_realitys_interpolated_transform_adds():
    """The diagnosis' interpolated camera form (peel_ros.core.gap.sensing: B (1 - sinc^2(f_p / f_tf)) added, in
    phase with the plate's X) against the reality's interpolated transform, written apart from it: the fundamental
    at f_p of what the reality's camera adds along the bar, over 2 s of frames, at plate frequencies 8-14 Hz,
    60-120 fps and transform rates 34-57 Hz with their own sample phases."""
    from peel_ros.core.gap import sensing as SN

    Tr, B, A = 2.0, 3e-3, 0.17
    rec_t, tiles, layout = _moving_tiles(0.05, Tr)
    tiles[:, :, 2] = 2e-3
    st0, x0, _, _ = RE.observe(None, None, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0), pose_from_tiles)
    worst = 0.0
    for f_p, fps, f_tf, ph in ((8.0, 60.0, 34.0, 0.3), (11.0, 90.0, 43.0, 0.8), (14.0, 120.0, 57.0, 0.1),
                               (14.0, 60.0, 34.0, 0.6), (11.0, 120.0, 57.0, 0.9)):
        w = 2 * math.pi * f_p
        plate = (rec_t, B * np.sin(w * rec_t), A * np.sin(w * rec_t))
        st, x, _, _ = RE.observe("interpolated_tf_pose", dict(fps=fps, tf_hz=f_tf, tf_phase=ph), rec_t, tiles,
                                 layout, 0.0, Tr, np.random.default_rng(0), pose_from_tiles, plate=plate)
        inside = (st > 0.1) & (st < Tr - 0.1)
        M = np.c_[np.sin(w * st[inside]), np.cos(w * st[inside])]
        (c_in, c_quad), *_ = np.linalg.lstsq(M, (x - np.interp(st, st0, x0))[inside], rcond=None)
        pred = SN.camera_added(w, SN.CameraFit("interpolated", 0.0, tf_rate_hz=f_tf), B)[0]
        assert pred.imag == 0.0 and 0.05 * B < pred.real < 0.5 * B
        assert abs(c_quad) < 0.01 * B                      # in phase with the plate's X
        worst = max(worst, abs(c_in - pred.real) / B)
    assert worst < 0.02, worst


def test_fresh15_lopsided_sheet_is_heavier_on_one_side():
    from dataclasses import replace

    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import mass_scale, reality_params

    obj = ObjectConfig()
    xy, _ = tile_layout(obj)
    g, ang = 0.3, 0.7
    ms = mass_scale(xy, g, ang)
    d = (xy - xy.mean(axis=0)) @ [math.cos(ang), math.sin(ang)]
    assert ms.mean() == pytest.approx(1.0, abs=1e-12) and np.max(np.abs(ms - 1.0)) == pytest.approx(g, rel=1e-12)
    assert np.allclose(ms - 1.0, g * d / np.max(np.abs(d)), atol=1e-15)
    # each tile's weight in the kernel
    prm = reality_params(obj, RealityNumerics())
    n = 3
    F, T, Rt = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3))
    z = np.zeros((n, 3))
    z[:, 2] = 0.05
    K.forces(z, np.zeros((n, 3)), np.tile([1.0, 0, 0, 0], (n, 1)), np.zeros((n, 3)), np.zeros((4 * n, 2)),
             np.zeros(4 * n, np.int64), np.zeros(4 * n, np.int64), np.zeros(4 * n), prm, np.zeros(0, np.int64),
             np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(15), F, T, Rt, np.array([0.7, 1.0, 1.3]))
    assert np.array_equal(F[:, 2], -np.array([0.7, 1.0, 1.3]) * prm[K.R_M] * prm[K.R_G])
    cf = contact_forms(dict(effects=[dict(form="lopsided_sheet", params=dict(gradient=g, angle_rad=ang))]))
    assert cf.mass_gradient == (g, ang)
    # at rest on the plate each tile sinks to its own static overlap (m_i g / k)^(1 / e)
    num = RealityNumerics(perturb_position_mm=0, perturb_yaw_deg=0)
    _, tr = _accel_traj(0.0, dur=0.05)
    res = simulate_reality(obj, tr, num, cf, seed=0)
    sink = obj.thickness_m / 2 - res["tiles"][-1, :, 2]
    want = (prm[K.R_M] * ms * 9.81 / obj.k_contact_si) ** (1.0 / obj.contact_exponent)
    assert np.corrcoef(sink, want)[0, 1] > 0.99 and np.max(np.abs(sink - want)) < 0.1 * want.max()
    res0 = simulate_reality(obj, tr, num, replace(cf, mass_gradient=(0.0, 0.0)), seed=0)
    assert np.ptp(obj.thickness_m / 2 - res0["tiles"][-1, :, 2]) < 0.2 * np.ptp(sink)
    for i in range(20):
        d = RE.draw_params("lopsided_sheet", np.random.default_rng(i))
        assert 0.15 <= d["gradient"] <= 0.35


def test_fresh15_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh15" in SPLITS and SPLITS[SPLITS.index("fresh15") + 1:] == ("fresh16", "fresh17", "fresh18",
                                                                                 "fresh19", "fresh20")
    _check_split("fresh15", 15, {
        "backlash_link_servo": ("actuation", "actuation"), "dragging_brake_servo": ("actuation", "actuation"),
        "host_stall_servo": ("actuation", "actuation"), "wetting_adhesion": ("adhesion", "object_dynamics"),
        "nap_friction": ("friction", "object_dynamics"), "zener_bushing": ("plate_compliance", "object_dynamics"),
        "interpolated_tf_pose": ("sensing", "sensing"), "lopsided_sheet": ("outside", "object_dynamics")},
        np.random.default_rng(1515))


# ---- fresh16 --------------------------------------------------------------------------------------------------------

def test_fresh16_cubic_interpolated_servo_passes_its_set_points_with_a_continuous_slope():
    dt, t, w, amp, cmd, ramp, x, late = _servo_bench()
    f_u, ph = 150.0, 0.3
    T = 1.0 / f_u
    # a constant speed is reproduced exactly, one period late
    ref = RE.hermite_reference(t, ramp(0.5), f_u, ph)
    inside = (t > 3 * T) & (t < 1.0)
    assert np.allclose(ref[inside, 3], 0.5 * (t[inside] - T), atol=1e-12)
    # on the sinusoid: at the update instants the set-point of one period before, the slope continuous (no jump at
    # the knots, where a linear interpolation's slope jumps), the value off the linear interpolation between them
    ref = RE.hermite_reference(t, cmd, f_u, ph)
    tk = (ph + np.arange(10, 150)) * T
    k = np.clip(np.searchsorted(t, tk), 0, len(t) - 1)
    assert np.allclose(ref[k, 3], cmd(t[k] - T)[:, 3], atol=1e-3 * amp[3])
    d1 = np.diff(ref[:, 3]) / dt
    assert np.max(np.abs(np.diff(d1))) < 0.01 * np.max(np.abs(d1))
    lin = np.interp(t, tk, cmd(tk - T)[:, 3])
    mid = (t > tk[0]) & (t < tk[-1])
    assert np.max(np.abs(ref[mid, 3] - lin[mid])) > 1e-3 * amp[3]
    # the fundamental through the drive's loop against the cubic's averaged response
    p = dict(update_hz=f_u, hold_phase=ph, tau_s=[2e-3, 1.5e-3])
    q = RE.actuate("cubic_interpolated_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        want = RE.hermite_H(w, f_u) / (1 + 1j * w * p["tau_s"][g])
        assert abs(_ratio(t, q[:, j], cmd(t)[:, j], w) - want) < 0.005 * abs(want), j
    assert abs(np.angle(RE.hermite_H(w, 100.0))) > abs(np.angle(RE.hermite_H(w, 250.0))) > 0.1
    for i in range(20):
        d = RE.draw_params("cubic_interpolated_servo", np.random.default_rng(i))
        assert 100 <= d["update_hz"] <= 250 and all(1e-3 <= v <= 3e-3 for v in d["tau_s"])


def test_fresh16_dead_time_servo_has_no_torque_in_its_dead_band():
    from scipy import signal

    t, amps, cmd, x = _smooth_joint_command(0.25)
    dt = t[1] - t[0]
    p = dict(dead_share=0.0, a_dead_rad_s2=[0.0, 0.0], f_v_hz=[80.0, 120.0], n_p=[4.0, 4.0], n_n=[5.0, 5.0])
    q0 = RE.actuate("dead_time_servo", p, t, cmd)
    for j in range(4):                          # no dead time: the P-PI cascade's transfer function
        kv = 2 * math.pi * p["f_v_hz"][1 if j == 3 else 0]
        kp, tn = kv / 4.0, 5.0 / kv
        num = np.polymul([kv * tn, kv], [1.0, kp])
        want = signal.lsim((num, np.polyadd([tn, 0.0, 0.0, 0.0], num)), x[:, j], t - t[0])[1]
        assert np.max(np.abs(q0[:, j] - want)) < 3e-3 * amps[j], j
    q = RE.actuate("dead_time_servo", dict(p, a_dead_rad_s2=[20.0, 200.0]), t, cmd)
    assert np.max(np.abs(q[:, 3] - q0[:, 3])) > 0.004 * amps[3] and np.max(np.abs(q[:, 1] - q0[:, 1])) > 0.004 * amps[1]
    # a ramp from rest: the joint does not move until the drive's u = k_v v0 (1 + k_p t) + (k_v / T_n) v0 (t + k_p t^2
    # / 2) leaves the dead band a_d
    kv, kp, tn, a_d, v0 = 2 * math.pi * 80, 2 * math.pi * 20, 5.0 / (2 * math.pi * 80), 60.0, 0.05
    tt = np.arange(0, 0.3, dt)
    y = RE._dead_time_cascade(v0 * tt, np.full_like(tt, v0), dt, kp, kv, tn, a_d)
    a2, a1, a0 = kv * kp * v0 / (2 * tn), kv * v0 * (kp + 1 / tn), kv * v0 - a_d
    t_b = (-a1 + math.sqrt(a1 * a1 - 4 * a2 * a0)) / (2 * a2)
    moving = np.flatnonzero(y != 0.0)[0]
    assert abs(tt[moving] - t_b) < 3 * dt and np.all(y[:moving] == 0.0)
    # at a low speed the loop cannot hold a drive within the band: it hunts about the ramp, following it on average
    late = tt > 0.15
    assert (y[-1] - y[late][0]) / (tt[-1] - tt[late][0]) == pytest.approx(v0, rel=0.05)
    assert np.max(np.abs(v0 * tt - y)[late]) < 0.05 * v0 * tt[-1]
    assert np.ptp(np.gradient(y, dt)[late]) > 0.5 * v0
    for i in range(20):
        d = RE.draw_params("dead_time_servo", np.random.default_rng(i))
        assert 0.03 <= d["dead_share"] <= 0.06
        assert d["a_dead_rad_s2"] == pytest.approx([d["dead_share"] * 600.0, d["dead_share"] * 6000.0])


def test_fresh16_inertia_mismatch_servo_against_its_transfer_function():
    dt, t, w, amp, cmd, ramp, x, late = _servo_bench()
    q = RE.actuate("inertia_mismatch_servo", dict(ratio=[1.0, 1.0], f_c_hz=[12.0, 18.0]), t, cmd)
    assert np.max(np.abs(q - cmd(t)) / amp) < 1e-3          # the right inertia: exact tracking
    p = dict(ratio=[0.7, 1.3], f_c_hz=[12.0, 18.0])
    q = RE.actuate("inertia_mismatch_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        want = RE.inertia_mismatch_H(w, p["ratio"][g], p["f_c_hz"][g])
        assert abs(_ratio(t, q[:, j], cmd(t)[:, j], w) - want) < 0.003 * abs(want), j
        assert abs(want - 1.0) > 0.05
    # too little inertia lags, too much leads
    assert np.angle(RE.inertia_mismatch_H(w, 0.7, 12.0)) < 0 < np.angle(RE.inertia_mismatch_H(w, 1.3, 12.0))
    for i in range(30):
        d = RE.draw_params("inertia_mismatch_servo", np.random.default_rng(i))
        e = np.array(d["ratio"]) - 1.0
        assert np.all((0.2 <= np.abs(e)) & (np.abs(e) <= 0.4)) and e[0] * e[1] > 0


def test_fresh16_pendular_bridge_falls_with_the_gap_and_ruptures():
    from peel_ros.core.reality import kernel as K

    F0, s_v, h_r = 2e-3, 4e-5, 3e-4
    cf = ContactForms(adhesion="pendular", adhesion_n=F0, adhesion_volume_m=s_v, adhesion_len_m=h_r)
    f, prm = _tile_forces(cf)
    f0, _ = _tile_forces(ContactForms())

    def pull(z):
        args = ([[0.0, 0.0, z]], [[0.0, 0.0, 0.0]])
        return f(*args)[0][0, 2] - f0(*args)[0][0, 2]
    assert pull(1e-4) == 0.0                    # never touched: no bridge
    assert pull(-2e-5) == pytest.approx(-F0, rel=1e-9)     # touching: the full pull
    for h in (1e-5, 4e-5, 1e-4, 2e-4, 2.9e-4):  # lifted: the fixed volume's law, not linear
        assert pull(h) == pytest.approx(-F0 * (1 - h / math.sqrt(h * h + s_v * s_v)), rel=1e-9), h
    assert pull(4e-5) / pull(1e-5) < 0.5 * (1 + (1 - 4e-5 / h_r) / (1 - 1e-5 / h_r))
    assert pull(3.1e-4) == 0.0 and pull(1e-4) == 0.0       # ruptured: not remade until it touches again
    assert pull(-2e-5) == pytest.approx(-F0, rel=1e-9) and pull(1e-4) < 0.0
    assert prm[K.R_ADH_MODE] == 15 and prm[K.R_ADH_VOL] == s_v
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(adhesion="pendular", adhesion_n=F0, adhesion_len_m=h_r))
    for i in range(20):
        d = RE.draw_params("pendular_bridge_adhesion", np.random.default_rng(i))
        vol = math.pi * d["asperity_m"] * d["volume_m"] ** 2
        assert d["length_m"] == pytest.approx((1 + d["contact_angle_rad"] / 2) * vol ** (1 / 3), rel=1e-12)
        assert 1e-4 < d["length_m"] < 4.5e-4 and 0.3 <= d["force_n"] / RE.TILE_WEIGHT_N <= 1.0


def test_fresh16_ploughing_friction_grows_with_the_root_of_the_overlap():
    from peel_ros.core.reality import kernel as K

    obj = ObjectConfig()
    a = 0.2
    _, prm = _tile_forces(ContactForms(friction="plough", friction_a=a))
    d0 = prm[K.R_FRIC_B]
    m = obj.mass_kg / 52
    assert obj.k_contact_si * d0 ** obj.contact_exponent == pytest.approx(m * 9.81, rel=1e-9)
    for ov in (0.5 * d0, d0, 3 * d0):
        f, _ = _tile_forces(ContactForms(friction="plough", friction_a=a))
        f0, _ = _tile_forces(ContactForms())
        args = ([[0.0, 0.0, -ov]], [[0.1, 0.0, 0.0]])    # sliding along +x at an overlap ov
        F, F0 = f(*args)[0][0], f0(*args)[0][0]
        N = F0[2]
        assert F0[0] / N == pytest.approx(-obj.mu_k, rel=1e-6)
        assert F[0] / N == pytest.approx(-(obj.mu_k + a * math.sqrt(ov / d0)), rel=1e-6), ov
    assert prm[K.R_FRIC_MODE] == 15
    for i in range(20):
        assert 0.1 <= RE.draw_params("ploughing_friction", np.random.default_rng(i))["a"] <= 0.3


def test_fresh16_grommet_mount_decays_by_a_fixed_ratio_each_half_cycle():
    dt = 2.5e-5
    f0, eta = 30.0, 0.3
    wn = 2 * math.pi * f0
    n = int(0.2 / dt)
    for phi0 in (0.01, 0.04):                   # free decay from a twist: rate- and amplitude-independent
        phi, dphi, _ = RE._grommet_mode(np.zeros(n), dt, wn, eta, phi0)
        s = np.flatnonzero(np.sign(dphi[1:]) != np.sign(dphi[:-1]))   # the turning points
        s = s[np.abs(phi[s]) > 1e-6 * phi0]
        peaks = np.abs(phi[s])
        assert len(peaks) >= 6
        r = peaks[1:6] / peaks[:5]
        assert np.allclose(r, math.sqrt((1 - eta) / (1 + eta)), rtol=2e-3), phi0
        half = math.pi / (2 * wn) * (1 / math.sqrt(1 - eta) + 1 / math.sqrt(1 + eta))
        assert np.allclose(np.diff(s[:6]) * dt, half, rtol=5e-3)
    # on the plate: the twist added to the joint's roll, its derivatives consistent
    t = np.arange(0, 0.6, dt)
    th = 0.17 * np.sin(2 * math.pi * 10 * t) * np.minimum(t / 0.2, 1.0)
    base = RE.plate_trajectory(t, np.zeros_like(t), th)
    tr = RE.plate_trajectory(t, np.zeros_like(t), th, "grommet_mount", dict(f_0_hz=f0, eta=eta))
    phi, _, _ = RE._grommet_mode(np.ascontiguousarray(-np.gradient(np.gradient(th, dt), dt)), dt, wn, eta, 0.0)
    assert np.allclose(tr[:, 3] - base[:, 3], phi) and np.max(np.abs(phi)) > 0.01
    assert np.max(np.abs(tr[:, 8] - np.gradient(tr[:, 3], dt))) < 1e-3 * np.max(np.abs(tr[:, 8]))
    d = RE.draw_params("grommet_mount", np.random.default_rng(2))
    assert 25 <= d["f_0_hz"] <= 40 and 0.1 <= d["eta"] <= 0.4


def test_fresh16_lens_distortion_pulls_points_towards_the_principal_point():
    p = dict(fps=60.0, k1=-0.3, height_m=0.12, centre_m=0.015, centre_angle_rad=0.8)
    c = 0.015 * np.array([math.cos(0.8), math.sin(0.8)])
    P = np.array([[c[0], c[1]], [c[0] + 0.03, c[1]], [c[0], c[1] - 0.06], [0.0, 0.0]])
    D = RE.lens_distortion(P, p)
    assert np.allclose(D[0], c, atol=1e-15)
    for k in range(1, 4):                       # along its ray from c, shortened by k1 (r / H)^2
        r, rd = np.linalg.norm(P[k] - c), np.linalg.norm(D[k] - c)
        assert rd == pytest.approx(r * (1 - 0.3 * (r / 0.12) ** 2), rel=1e-12)
        u, v = P[k] - c, D[k] - c
        assert u[0] * v[1] - u[1] * v[0] == pytest.approx(0.0, abs=1e-15)
    rec_t, tiles, layout, Tr, _, _, (st0, x0, y0, yaw0) = _plate_frame_scene()
    st, x, y, yaw = RE.observe("lens_distortion_pose", dict(p, k1=0.0), rec_t, tiles, layout, 0.0, Tr,
                               np.random.default_rng(0), pose_from_tiles)
    assert np.array_equal(st, st0) and np.allclose(x, x0, atol=1e-12) and np.allclose(yaw, yaw0, atol=1e-12)
    st, x, y, yaw = RE.observe("lens_distortion_pose", p, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0),
                               pose_from_tiles)
    xw, yw, yaww = pose_from_tiles(layout, RE.lens_distortion(tiles[:, :, :2], p))
    k = np.clip(np.searchsorted(rec_t, st), 0, len(rec_t) - 1)
    assert np.array_equal(st, st0)
    assert np.max(np.abs(x - np.interp(st, rec_t, xw))) < 1e-5 and np.max(np.abs(y - np.interp(st, rec_t, yw))) < 1e-5
    assert np.max(np.abs(np.hypot(x - c[0], y - c[1]) - np.hypot(x0 - c[0], y0 - c[1]))) > 1e-3
    assert k.size > 20
    for i in range(20):
        d = RE.draw_params("lens_distortion_pose", np.random.default_rng(i))
        assert -0.4 <= d["k1"] <= -0.2 and 0.1 <= d["height_m"] <= 0.15 and 0.01 <= d["centre_m"] <= 0.025


def test_fresh16_floured_plate_lowers_friction_inside_its_disc_only():
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.cases import contact_forms

    obj = ObjectConfig()
    fac = 0.5
    cf = ContactForms(flour_disc_m=(0.005, 0.0, 0.02), flour_factor=fac)
    for xc, inside in ((0.0, True), (0.04, False)):
        f, prm = _tile_forces(cf)
        f0, _ = _tile_forces(ContactForms())
        args = ([[xc, 0.0, -2e-5]], [[0.1, 0.0, 0.0]])
        F, F0 = f(*args)[0][0], f0(*args)[0][0]
        assert F0[0] / F0[2] == pytest.approx(-obj.mu_k, rel=1e-6)
        assert F[0] == pytest.approx((fac if inside else 1.0) * F0[0], rel=1e-9), xc
    assert prm[K.R_FLOUR_R] == 0.02 and prm[K.R_FLOUR_K] == fac
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(flour_disc_m=(0.0, 0.0, 0.02), flour_factor=1.5))
    d = RE.draw_params("floured_plate", np.random.default_rng(4))
    cf = contact_forms(dict(effects=[dict(form="floured_plate", params=d)]))
    c = d["centre_m"] * np.array([math.cos(d["centre_angle_rad"]), math.sin(d["centre_angle_rad"])])
    assert np.allclose(cf.flour_disc_m, (*c, d["radius_m"])) and cf.flour_factor == d["factor"]
    for i in range(20):
        d = RE.draw_params("floured_plate", np.random.default_rng(i))
        assert 0.4 <= d["factor"] <= 0.7 and 0.02 <= d["radius_m"] <= 0.035 and d["centre_m"] <= 0.02


def test_fresh16_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh16" in SPLITS and SPLITS[SPLITS.index("fresh16") + 1:] == ("fresh17", "fresh18", "fresh19",
                                                                                 "fresh20")
    _check_split("fresh16", 16, {
        "cubic_interpolated_servo": ("actuation", "actuation"), "dead_time_servo": ("actuation", "actuation"),
        "inertia_mismatch_servo": ("actuation", "actuation"),
        "pendular_bridge_adhesion": ("adhesion", "object_dynamics"),
        "ploughing_friction": ("friction", "object_dynamics"), "grommet_mount": ("plate_compliance", "object_dynamics"),
        "lens_distortion_pose": ("sensing", "sensing"), "floured_plate": ("outside", "object_dynamics")},
        np.random.default_rng(1616))


SPIN_T, SPIN_W_B = 2.0, 250.0 * DEG   # the spinning-sheet scene of the camera-form tests: 2 s at 250 deg/s


def _spinning_sheet(xy, w, C, z=0.0):
    """(rec_t, tiles) of a sheet (layout xy about its centre) spinning at SPIN_W_B for SPIN_T, sampled at 1 kHz, its
    centre moving in a cycle at w with fundamentals C (mm, complex: along and across the bar), its tiles at z."""
    rt = np.arange(0.0, SPIN_T, 1e-3)
    c, s_ = np.cos(SPIN_W_B * rt), np.sin(SPIN_W_B * rt)
    R_ = np.stack([c, -s_, s_, c], -1).reshape(-1, 2, 2)
    cen = np.stack([np.imag(C[0] * np.exp(1j * w * rt)), np.imag(C[1] * np.exp(1j * w * rt))], -1) * 1e-3
    tiles = np.zeros((len(rt), len(xy), 3))
    tiles[:, :, :2] = np.einsum("tij,nj->tni", R_, xy) + cen[:, None, :]
    tiles[:, :, 2] = z
    return rt, tiles


def _fundamentals_mm(st, w, *series):
    """The fundamentals at w (mm, complex, phase reference t = 0, a constant beside them) of position series (m)."""
    M = np.c_[np.sin(w * st), np.cos(w * st), np.ones_like(st)]
    return np.array([complex(*np.linalg.lstsq(M, v * 1e3, rcond=None)[0][:2]) for v in series])


def test_the_librarys_marker_form_takes_up_what_the_realitys_offset_tag_does_to_the_drift():
    """The diagnosis' marker camera form (peel_ros.core.gap.sensing: the sheet's own drift the measured one less o du,
    du the turn of the measured yaw between the drift's windows, o the part of the pose's path that turns with the
    yaw) against the reality's tag stuck on the sheet (offset_tag_pose: the tag's centre carried by the tiles under
    it, its axes turned), written apart from it: sheets at rest, then spinning at 60-200 deg/s for 1.2 s while their
    centres cycle at 8-14 Hz and walk 1 mm. The library's measure on the tag's poses finds the tag's offset within
    15 % (its direction in the tag's turned frame within 10 deg) and takes up most of the drift's squared z against
    the sheets' own; the yaw rate and the cycle motion are as they were."""
    from dataclasses import replace

    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.gap import stages as S
    from peel_ros.core.gap.config import load_gap_config
    from peel_ros.core.gap.fit import object_z, shifted
    from peel_ros.core.physics.layout import tile_layout

    cfg = replace(load_gap_config(None), sim_duration_s=1.2, settle_s=0.5)
    xy, _ = tile_layout(ObjectConfig())
    xy = xy - xy.mean(axis=0)
    rng = np.random.default_rng(18)
    t0 = 0.4                                         # at rest before it: the drift's first window
    rt = np.arange(0.0, t0 + cfg.sim_duration_s + 0.05, 1e-3)
    tm = np.clip(rt - t0, 0.0, None)
    for _ in range(3):
        p = RE.draw_params("offset_tag_pose", rng)
        real, model = [], []
        for w_b_deg, f_p in zip((60.0, 95.0, 130.0, 165.0, 200.0), (8.0, 9.5, 11.0, 12.5, 14.0)):
            w = 2 * math.pi * f_p
            yaw_t = rng.uniform(0, 2 * math.pi) + w_b_deg * DEG * tm
            C = np.array([3.0 * np.exp(1j * rng.uniform(0, 2 * np.pi)), 1.0 * np.exp(1j * rng.uniform(0, 2 * np.pi))])
            walk = 1e-3 * np.exp(1j * rng.uniform(0, 2 * np.pi)) * tm / cfg.sim_duration_s
            cen = np.stack([np.imag(C[0] * np.exp(1j * w * tm)) * 1e-3 + walk.real,
                            np.imag(C[1] * np.exp(1j * w * tm)) * 1e-3 + walk.imag], -1)
            c, s_ = np.cos(yaw_t), np.sin(yaw_t)
            R_ = np.stack([c, -s_, s_, c], -1).reshape(-1, 2, 2)
            tiles = np.zeros((len(rt), len(xy), 3))
            tiles[:, :, :2] = np.einsum("tij,nj->tni", R_, xy) + cen[:, None, :]
            st, x, y, yaw = RE.observe("offset_tag_pose", p, rt, tiles, xy, 0.0, rt[-1] - 0.01,
                                       np.random.default_rng(0), pose_from_tiles)
            ts = st - t0
            stats = lambda xs, ys, yws: S.object_stats(ts, xs, ys, yws, w, 0.0, cfg.settle_s, cfg.sim_duration_s,
                                                       cfg.drift_tail_s)
            at = lambda v: np.interp(st, rt, v)
            truth = stats(at(cen[:, 0]), at(cen[:, 1]), at(yaw_t))
            seen = dict(stats(x, y, yaw), path_terms=SN.path_terms(ts, x, y, yaw, w, cfg.settle_s, cfg.sim_duration_s),
                        drift_turn=SN.drift_turn(ts, x, y, yaw, cfg.sim_duration_s, cfg.drift_tail_s))
            assert seen["omega_deg_s"] == pytest.approx(truth["omega_deg_s"], abs=0.5)
            for k in ("cx_re", "cx_im", "cy_re", "cy_im"):
                assert seen[k] == pytest.approx(truth[k], abs=0.25)
            m = {k: truth[k] for k in S.OBJ_STATS}
            m.update({k + "_var": 0.01 for k in S.OBJ_STATS}, phase="sliding")
            real.append(seen)
            model.append(m)

        def dz(g, i):
            m = shifted(model[i], 1.0, g, 3.0, 0j, real[i]["drift_turn"])
            return object_z(real[i], m, cfg, cfg.seeds)[S.OBJ_STATS.index("drift_mm")]
        f = SN.fit_marker([r["path_terms"] for r in real], range(len(real)))
        assert f.marker_m == pytest.approx(p["offset_m"], rel=0.15), p
        # the tag's offset in the frame of its own yaw, which is the sheet's turned by turn_deg
        o_tag = p["offset_m"] * np.exp(1j * (p["offset_angle_rad"] - math.radians(p["turn_deg"])))
        assert abs(np.angle(SN.marker_offset(f) / o_tag, deg=True)) < 10.0, p
        before = sum(float(dz(SN.CameraFit("marker", 0.0, marker_m=0.0), i)) ** 2 for i in range(len(real)))
        after = sum(float(dz(f, i)) ** 2 for i in range(len(real)))
        assert after < 0.05 * before, (after, before, p)


def test_the_librarys_scale_form_takes_up_what_the_realitys_lens_distortion_does_to_the_cycle_motion():
    """The diagnosis' scale camera form (peel_ros.core.gap.sensing: H = s, real, the same at every omega_p) against
    the reality's uncalibrated lens, written apart from it: a sheet spinning at 250 deg/s whose centre moves in a
    cycle at f_p 8-14 Hz, seen through the reality's radial distortion. The distortion's effect on the centre's
    fundamental is a real map, the same at every f_p; averaged over the spinning sheet its Jacobian is
    (1 + k1 (|c|^2 + 2 <r^2>) / H^2) I + 2 k1 c c^T / H^2 (<r^2> the tiles' mean squared radius), whose isotropic
    part the library's fit finds, and the form takes up most of the effect; the yaw rate is unchanged."""
    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.physics.layout import tile_layout

    xy, _ = tile_layout(ObjectConfig())
    xy = xy - xy.mean(axis=0)
    r2 = float(np.mean(np.sum(xy ** 2, axis=1)))
    rng = np.random.default_rng(17)
    for _ in range(4):
        p = RE.draw_params("lens_distortion_pose", rng)
        C_ref, C_obs, om = [], [], []
        for f_p in (8.0, 9.5, 11.0, 12.5, 14.0):
            w = 2 * math.pi * f_p
            C = np.array([3.0 * np.exp(1j * rng.uniform(0, 2 * np.pi)), 1.0 * np.exp(1j * rng.uniform(0, 2 * np.pi))])
            rt, tiles = _spinning_sheet(xy, w, C)
            st, x, y, yaw = RE.observe("lens_distortion_pose", p, rt, tiles, xy, 0.0, SPIN_T,
                                       np.random.default_rng(0), pose_from_tiles)
            C_ref.append(C), C_obs.append(_fundamentals_mm(st, w, x, y)), om.append(w)
            assert np.polyfit(st, np.unwrap(yaw), 1)[0] == pytest.approx(SPIN_W_B, rel=1e-3)
        C_ref, C_obs, om = np.array(C_ref), np.array(C_obs), np.array(om)
        k, H, c = p["k1"], p["height_m"], p["centre_m"]
        u = np.array([math.cos(p["centre_angle_rad"]), math.sin(p["centre_angle_rad"])])
        J = (1 + k * (c * c + 2 * r2) / H ** 2) * np.eye(2) + 2 * k * c * c / H ** 2 * np.outer(u, u)
        assert np.abs(C_obs - C_ref @ J.T).max() < 0.01 * np.abs(C_ref).max()    # the map is J, at every f_p
        f = SN.fit_camera("scale", om, C_obs, C_ref, np.ones(C_ref.shape), 1 / p["fps"])
        s_iso = 1 + k * (c * c + 2 * r2) / H ** 2 + k * c * c / H ** 2            # trace(J) / 2
        assert f.scale == pytest.approx(s_iso, abs=0.01) and f.scale < 0.99
        before = np.sum(np.abs(C_obs - C_ref) ** 2)
        after = np.sum(np.abs(C_obs - C_ref * SN.camera_H(om[0], f)) ** 2)
        assert after < 0.1 * before, (after / before, p)


def test_fresh17_regen_bus_servo_stops_braking_at_its_bus_limit_and_keeps_its_energy_books():
    t, w, amps, cmd, x = _joint_sine_command(0.35)
    dt = t[1] - t[0]
    p = dict(f_c_hz=[15.0, 15.0], bus_f=220e-6, v_max=28.0, e_max_rad2_s2=1e9, b_per_s=150.0)
    late = t > 0.15
    q = RE.actuate("regen_bus_servo", p, t, cmd)          # a bus that takes any energy: exact tracking
    assert np.max(np.abs(q - x)[late]) < 1e-3 * amps.max()
    q = RE.actuate("regen_bus_servo", dict(p, e_max_rad2_s2=8.0), t, cmd)
    assert np.max(np.abs(q[:, :3] - x[:, :3])[late]) < 1e-3 * amps.max()   # joints 1-3 brake into a resistor
    assert np.max(np.abs(q[t > 0.1, 3])) > 1.05 * amps[3]             # joint 4 cannot stop at its turning points
    # the bus's books, from the joint's own motion (semi-implicit steps: v_i = (q_i - q_i-1) / dt, the drive's u_i+1
    # = (v_i+1 - v_i) / dt): while the bus is within its limits it takes -(u v + u^2 / b) dt a step, the braking power
    # less the winding's copper loss; at its limit no braking charges it (u v + u^2 / b >= 0)
    kv, kp, e_max, b = 2 * 2 * math.pi * 15.0, (2 * math.pi * 15.0) ** 2, 8.0, 150.0
    xd = np.gradient(x[:, 3], dt)
    y, e = RE._regen_bus(x[:, 3].copy(), xd, np.gradient(xd, dt), dt, kp, kv, e_max, b)
    v = np.diff(y) / dt
    u = np.diff(v) / dt
    pw = u * v[:-1] + u * u / b
    de = np.diff(e)[1:]
    inside = (e[1:-1] > 1e-9) & (e[2:] > 1e-9) & (e[1:-1] < e_max) & (e[2:] < e_max)
    assert inside.sum() > 1000 and np.allclose(de[inside], -pw[inside] * dt, rtol=1e-6, atol=1e-12)
    full = (e[1:-1] == e_max) & (e[2:] == e_max)
    assert full.sum() > 100 and np.all(pw[full] >= -1e-5)
    assert np.max(e) == e_max and np.min(e[t > 0.05]) == 0.0
    for i in range(30):
        d = RE.draw_params("regen_bus_servo", np.random.default_rng(i))
        want = 0.5 * d["bus_f"] * (d["v_max"] ** 2 - 24.0 ** 2) / RE.REGEN_INERTIA_KG_M2
        assert d["e_max_rad2_s2"] == pytest.approx(want, rel=1e-12) and 6.0 < want < 20.0
        assert 100.0 <= d["b_per_s"] <= 200.0 and all(10.0 <= f <= 20.0 for f in d["f_c_hz"])


def test_fresh17_gear_ratio_servo_turns_joint_4_by_its_real_ratio():
    dt, t, w, amp, cmd, ramp, x, late = _servo_bench()
    p = dict(scale=51.45 / 50.0)        # a nominal 50:1 gearhead whose exact ratio is 51.45:1, inverted
    q = RE.actuate("gear_ratio_servo", p, t, cmd)
    assert np.array_equal(q[:, :3], cmd(t)[:, :3])
    assert np.allclose(q[:, 3], p["scale"] * x, rtol=1e-12, atol=0)
    assert abs(_ratio(t, q[:, 3], x, w) - p["scale"]) < 1e-9        # a gain, no phase
    v = RE.actuate("gear_ratio_servo", p, t, ramp(0.5))[:, 3]        # a constant speed: scale x as fast
    assert np.allclose(np.gradient(v, dt)[late], 0.5 * p["scale"], rtol=1e-9)
    for i in range(40):
        s = RE.draw_params("gear_ratio_servo", np.random.default_rng(i))["scale"]
        assert 0.01 <= abs(s - 1.0) <= 0.04


def test_fresh17_bell_bonds_form_while_touching_and_rupture_at_bells_rate():
    from scipy.special import lambertw

    from peel_ros.core.reality import kernel as K

    F0, hs, beta, k0, kon = 2e-3, 1e-4, 2e-5, 5.0, 100.0
    cf = ContactForms(adhesion="bell", adhesion_n=F0, adhesion_len_m=hs, adhesion_beta_m=beta, adhesion_k0_per_s=k0,
                      adhesion_kon_per_s=kon)
    dt = RealityNumerics().dt_s

    def puller():
        f, prm = _tile_forces(cf)
        f0, _ = _tile_forces(ContactForms())

        def pull(z):
            args = ([[0.0, 0.0, z]], [[0.0, 0.0, 0.0]])
            return f(*args)[0][0, 2] - f0(*args)[0][0, 2]
        return pull, prm
    pull, prm = puller()
    assert prm[K.R_ADH_MODE] == 16 and prm[K.R_ADH_BETA] == beta
    assert pull(5e-5) == 0.0                    # never touched: no bonds
    n_touch = 400
    for _ in range(n_touch):                    # touching: bonds form, unstretched they pull nothing
        assert pull(-2e-5) == 0.0
    n = 1.0 - math.exp(-kon * n_touch * dt)
    h = 4e-5
    rate = k0 * math.exp(h / beta)
    for k in range(1, 300):                     # held lifted at h: the bonds pull F0 n h / h_s, decaying at Bell's rate
        got = pull(h)
        assert got == pytest.approx(-F0 * n * math.exp(-rate * k * dt) * h / hs, rel=1e-9), k
    # a lift at a constant speed u from fully bonded: the continuum law n = exp(-(k0 beta / u)(e^(h / beta) - 1)),
    # the pull F0 n h / h_s peaking at a gap that grows with the log of the speed (Evans and Ritchie's rupture law)
    peaks = []
    for u_ in (0.005, 0.05):
        pull, _ = puller()
        for _ in range(4000):
            pull(-2e-5)
        hh = np.arange(1, int(3e-4 / (u_ * dt))) * u_ * dt
        got = np.array([pull(z) for z in hh])
        want = -F0 * hh / hs * np.exp(-(k0 * beta / u_) * (np.exp(hh / beta) - 1.0))
        assert np.max(np.abs(got - want)) < 0.05 * np.max(np.abs(want)), u_   # (the kernel's steps: 1-6 % of beta)
        # the peak where (h / beta) e^(h / beta) = u / (k0 beta): h* = beta W(u / (k0 beta)), W Lambert's
        assert hh[np.argmin(got)] == pytest.approx(beta * lambertw(u_ / (k0 * beta)).real, rel=0.03), u_
        peaks.append(-got.min())
    assert peaks[1] > 1.3 * peaks[0]                 # a peel ten times faster pulls harder
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(adhesion="bell", adhesion_n=F0, adhesion_len_m=hs, adhesion_k0_per_s=k0,
                                  adhesion_kon_per_s=kon))
    for i in range(20):
        d = RE.draw_params("bell_bond_adhesion", np.random.default_rng(i))
        assert 0.5 <= d["force_n"] / RE.TILE_WEIGHT_N <= 2.0 and 1.5e-5 <= d["beta_m"] <= 4e-5
        assert 5e-5 <= d["stretch_m"] <= 1.5e-4 and 1.0 <= d["k0_per_s"] <= 10.0 and 50.0 <= d["kon_per_s"] <= 200.0


def test_fresh17_derjaguin_friction_is_affine_in_the_load():
    from peel_ros.core.reality import kernel as K

    obj = ObjectConfig()
    share = 0.5
    m = obj.mass_kg / 52
    _, prm = _tile_forces(ContactForms(friction="derjaguin", friction_a=share))
    assert prm[K.R_FRIC_MODE] == 16 and prm[K.R_FRIC_B] == pytest.approx(share * m * 9.81 / 4, rel=1e-12)
    d0 = (m * 9.81 / obj.k_contact_si) ** (1.0 / obj.contact_exponent)   # a tile's static overlap
    loads, frictions = [], []
    for ov in (0.05 * d0, 0.5 * d0, d0, 3 * d0):
        f, _ = _tile_forces(ContactForms(friction="derjaguin", friction_a=share))
        f0, _ = _tile_forces(ContactForms())
        args = ([[0.0, 0.0, -ov]], [[0.1, 0.0, 0.0]])    # sliding along +x
        F, F0 = f(*args)[0][0], f0(*args)[0][0]
        assert F[2] == F0[2] and F0[0] / F0[2] == pytest.approx(-obj.mu_k, rel=1e-6)   # the load is the contact's
        loads.append(F0[2])
        frictions.append(-F[0])
    # Derjaguin's two-term law: mu_k (N + N0), N0 = share x the tile's weight: a friction at a vanishing load
    slope, icept = np.polyfit(loads, frictions, 1)
    assert slope == pytest.approx(obj.mu_k, rel=1e-6) and icept == pytest.approx(obj.mu_k * share * m * 9.81, rel=1e-6)
    assert frictions[0] > 0.5 * obj.mu_k * share * m * 9.81 > 20 * obj.mu_k * loads[0]
    for i in range(20):
        assert 0.2 <= RE.draw_params("derjaguin_friction", np.random.default_rng(i))["share"] <= 0.8


def test_fresh17_seal_drag_holds_the_plate_until_the_bar_twists_past_the_drag():
    dt = 2.5e-5
    wn, zeta, a_f = 2 * math.pi * 40.0, 0.03, 100.0
    # no drag: the bar's linear torsional mode
    t = np.arange(0, 0.5, dt)
    th = 0.17 * np.sin(2 * math.pi * 10 * t) * np.minimum(t / 0.2, 1.0)
    dth = np.gradient(th, dt)
    ddth = np.gradient(dth, dt)
    phi0, _, _ = RE._seal_mode(th, dth, ddth, dt, wn, zeta, 0.0)
    lin, _, _ = RE._mode(np.ascontiguousarray(-ddth), dt, wn, zeta)
    assert np.max(np.abs(phi0 - lin)) < 0.01 * np.max(np.abs(lin))
    # a joint turning slowly one way, then back: sliding, the bar carries the drag (the plate a_f / w_n^2 behind);
    # at the reversal the plate stays put until the joint has turned back by 2 a_f / w_n^2
    om, t_r = 0.02, 0.35
    t = np.arange(0, 0.9, dt)
    s = np.clip(t / 0.05, 0, 1)
    vel = om * (s * s * (3 - 2 * s)) * np.where(t < t_r, 1.0, -1.0)
    ramp = 0.5 * (1 - np.cos(math.pi * np.clip((t - t_r) / 0.01 + 0.5, 0, 1)))   # a 10 ms reversal
    vel = np.where(np.abs(t - t_r) < 0.005, om * (1 - 2 * ramp), vel)
    th = np.cumsum(vel) * dt
    dth = vel
    ddth = np.gradient(vel, dt)
    phi, dphi, _ = RE._seal_mode(th, dth, ddth, dt, wn, zeta, a_f)
    lag = a_f / wn ** 2
    slide = (t > 0.25) & (t < t_r - 0.01)
    assert np.allclose(phi[slide], -lag, rtol=0.03)
    plate = th + phi
    held = np.abs(dphi + dth) == 0.0
    k0 = np.flatnonzero(held & (t > t_r - 0.01))[0]
    k1 = k0 + np.flatnonzero(~held[k0:])[0]
    assert np.ptp(plate[k0:k1]) < 1e-15 and abs(t[k0] - t_r) < 0.01
    assert th[k0] - th[k1] == pytest.approx(2 * lag, rel=0.05)
    assert np.allclose(phi[t > t_r + 2 * lag / om + 0.2], lag, rtol=0.03)
    # on the plate: the twist added to the joint's roll, its derivatives consistent
    t = np.arange(0, 0.6, dt)
    th = 0.17 * np.sin(2 * math.pi * 10 * t) * np.minimum(t / 0.2, 1.0)
    base = RE.plate_trajectory(t, np.zeros_like(t), th)
    p = dict(f_c_hz=40.0, zeta=zeta, a_f_rad_s2=a_f)
    tr = RE.plate_trajectory(t, np.zeros_like(t), th, "seal_drag_torsion", p)
    phi, _, _ = RE._seal_mode(th, base[:, 8].copy(), base[:, 13].copy(), dt, wn, zeta, a_f)
    assert np.allclose(tr[:, 3] - base[:, 3], phi) and np.max(np.abs(phi)) > 2 * lag
    assert np.max(np.abs(tr[:, 8] - np.gradient(tr[:, 3], dt))) < 2e-3 * np.max(np.abs(tr[:, 8]))
    for i in range(20):
        d = RE.draw_params("seal_drag_torsion", np.random.default_rng(i))
        assert 30 <= d["f_c_hz"] <= 50 and 0.02 <= d["zeta"] <= 0.05 and 50 <= d["a_f_rad_s2"] <= 200


def test_fresh17_specular_glare_drops_the_highlight_from_the_objects_mask():
    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality import kernel as K

    # the camera in the plate's frame, against the kernel's plate rotation
    off, H = (0.01, -0.005), 0.25
    for X, th in ((0.003, 0.15), (-0.002, -0.1)):
        cam = RE.camera_in_plate(np.array([0.5]), (np.array([0.0, 1.0]), np.full(2, X), np.full(2, th)), off, H)
        row = np.zeros(15)
        row[0], row[3] = X, th
        pp, Rp, vp, wp = np.empty(3), np.empty((3, 3)), np.empty(3), np.empty(3)
        K.plate_frame(row, pp, Rp, vp, wp)
        assert np.allclose(cam[0], Rp.T @ (np.array([off[0], off[1], H]) - pp), atol=1e-15)
    # the mask's centroid: a highlight wholly on the sheet removes a disc of area a about its centre p from the sheet
    # of area A and centroid c, (A c - a p) / (A - a); one off the sheet removes nothing
    xy, _ = tile_layout(ObjectConfig())
    P = xy[None]
    foot, r = np.array([[0.012, -0.007]]), 0.006
    cen = RE.glare_centroid(P, np.zeros(1), 0.01, foot, np.array([r]))
    A, a = len(xy) * 1e-4, math.pi * r * r
    want = (A * xy.mean(axis=0) - a * foot[0]) / (A - a)
    assert np.linalg.norm(cen[0] - want) < 0.03e-3 and np.linalg.norm(cen[0] - xy.mean(axis=0)) > 0.2e-3
    far = RE.glare_centroid(P, np.array([0.3]), 0.01, np.array([[0.1, 0.0]]), np.array([r]))
    assert np.allclose(far[0], xy.mean(axis=0), atol=1e-15)
    # observed: the yaw and the stamps as the base camera's; the position moved off only while the highlight is on
    # the sheet (the plate's roll sweeps it across, H sin Theta)
    rec_t, tiles, layout, Tr, (B, A_, w), plate, (st0, x0, y0, yaw0) = _plate_frame_scene()
    H = 0.35
    p = dict(fps=60.0, height_m=H, offset_m=list(off), lobe_deg=2.0)
    st, x, y, yaw = RE.observe("specular_glare_pose", p, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0),
                               pose_from_tiles, plate=plate)
    assert np.array_equal(st, st0) and np.allclose(yaw, yaw0, atol=1e-12)
    cam = RE.camera_in_plate(st, plate, off, H)
    rg = cam[:, 2] * math.tan(math.radians(2.0))
    ctr = np.column_stack([x0, y0])
    reach = np.linalg.norm(cam[:, :2] - ctr, axis=1)           # the highlight's centre from the sheet's
    clear = reach > 0.045 + rg
    on = (reach > 0.01) & (reach < 0.03)
    assert clear.sum() > 5 and on.sum() > 5
    assert np.allclose(x[clear], x0[clear], atol=1e-12) and np.allclose(y[clear], y0[clear], atol=1e-12)
    moved = np.hypot(x - x0, y - y0)
    assert np.all(moved[on] > 0.02e-3)
    # pushed away from the highlight
    assert np.all(np.sum((np.column_stack([x, y]) - ctr)[on] * (cam[on, :2] - ctr[on]), axis=1) < 0)
    for i in range(20):
        d = RE.draw_params("specular_glare_pose", np.random.default_rng(i))
        assert 0.18 <= d["height_m"] <= 0.3 and 1.0 <= d["lobe_deg"] <= 3.0 and max(map(abs, d["offset_m"])) <= 0.02


def test_fresh17_plane_parallax_moves_raised_points_along_their_rays():
    cam = np.array([[0.03, -0.02, 0.3]])
    P3 = np.array([[[0.0, 0.0, 0.0025], [0.02, 0.01, 0.001], [0.03, -0.02, 0.004], [0.01, 0.0, 0.001]]])
    for z_a in (0.0, 0.001):
        Q = RE.plane_parallax(P3, cam, z_a)
        for k in range(P3.shape[1]):
            p, q = P3[0, k], np.array([*Q[0, k], z_a])
            assert np.linalg.norm(np.cross(p - cam[0], q - cam[0])) < 1e-15       # on the point's viewing ray
            # similar triangles about the camera's foot: (p - foot) (H - z_a) / (H - z)
            want = cam[0, :2] + (p[:2] - cam[0, :2]) * (0.3 - z_a) / (0.3 - p[2])
            assert np.allclose(Q[0, k], want, atol=1e-15)
        assert np.allclose(Q[0, 2], cam[0, :2], atol=1e-15)        # below the camera: no displacement
    assert np.allclose(RE.plane_parallax(P3, cam, 0.001)[0, 1], P3[0, 1, :2], atol=1e-15)   # at the assumed height
    # observed: a rigid layout at one height is seen scaled about the camera's foot by (H - z_a) / (H - z), its yaw
    # kept (a homothety)
    rec_t, tiles, layout, Tr, _, plate, (st0, x0, y0, yaw0) = _plate_frame_scene()
    p = dict(fps=60.0, height_m=0.25, offset_m=0.1, offset_angle_rad=0.7, assumed_m=0.001)
    st, x, y, yaw = RE.observe("plane_parallax_pose", p, rec_t, tiles, layout, 0.0, Tr, np.random.default_rng(0),
                               pose_from_tiles, plate=plate)
    assert np.array_equal(st, st0) and np.allclose(yaw, yaw0, atol=1e-9)
    off = (0.1 * math.cos(0.7), 0.1 * math.sin(0.7))
    cam = RE.camera_in_plate(st, plate, off, 0.25)
    z = 2 * 2e-3                                                      # the tiles 2 mm up, raised by their first height
    k = (cam[:, 2] - 0.001) / (cam[:, 2] - z)
    assert np.allclose(x, cam[:, 0] + k * (x0 - cam[:, 0]), atol=1e-9)
    assert np.allclose(y, cam[:, 1] + k * (y0 - cam[:, 1]), atol=1e-9)
    assert np.max(np.abs(y - y0)) > 0.3e-3
    for i in range(20):
        d = RE.draw_params("plane_parallax_pose", np.random.default_rng(i))
        assert 0.18 <= d["height_m"] <= 0.35 and d["offset_m"] <= 0.15 and 0.0 <= d["assumed_m"] <= 2e-3


def test_fresh17_cracked_sheet_carries_no_force_across_its_crack(monkeypatch):
    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import DivergedError, _pairs, crack_cut

    obj = ObjectConfig()
    xy, _ = tile_layout(obj)
    pi, pj, e = _pairs(obj)
    across = (xy[pi, 1] < 0) & (xy[pj, 1] > 0)      # the joints between the rows either side of the sheet's x axis
    # a crack along the x axis from beyond the rim: through the whole sheet, or from the rim to the centre
    assert np.array_equal(crack_cut(xy, pi, pj, 0.99, 0.0, 0.0), across)
    assert np.array_equal(crack_cut(xy, pi, pj, 0.5, 0.0, 0.0), across & (xy[pi, 0] > 0))
    assert np.array_equal(crack_cut(xy, pi, pj, 0.5, math.pi, 0.0), across & (xy[pi, 0] < 0))
    assert crack_cut(xy, pi, pj, 0.3, 1.0, 0.002).sum() < crack_cut(xy, pi, pj, 0.8, 1.0, 0.002).sum()
    # the floating sheet, its half y > 0 pulled apart by d: the joints across the crack held it by k_c d each; cut,
    # nothing holds it
    n = len(xy)
    f, prm = _tile_forces(ContactForms(), n)
    d = 1e-5
    up = xy[:, 1] > 0
    pos = np.column_stack([xy, np.full(n, 0.01)])
    pos[up, 1] += d
    for cut in (np.zeros(len(pi), bool), crack_cut(xy, pi, pj, 0.99, 0.0, 0.0)):
        F, _ = f(pos, np.zeros((n, 3)), pairs=(pi[~cut], pj[~cut], np.ascontiguousarray(e[~cut])))
        want = -prm[K.R_KC] * d * np.sum(across & ~cut)
        assert np.sum(F[up, 1]) == pytest.approx(want, rel=1e-6, abs=1e-12)
    d_ = RE.draw_params("cracked_sheet", np.random.default_rng(3))
    cf = contact_forms(dict(effects=[dict(form="cracked_sheet", params=d_)]))
    assert cf.crack == (d_["length"], d_["angle_rad"], d_["offset_m"])
    with pytest.raises(ValueError):
        simulate_reality(obj, _sinusoid_traj(2.0, dur=0.01)[1], cf=ContactForms(crack=(1.0, 0.0, 0.0)))
    # the reality's sheet is run with the cut joints left out
    seen = []
    monkeypatch.setattr(K, "run", lambda *a: seen.append((a[9].copy(), a[10].copy())) or -1)
    with pytest.raises(DivergedError):
        simulate_reality(obj, _sinusoid_traj(2.0, dur=0.01)[1], cf=ContactForms(crack=(0.5, 0.0, 0.0)))
    keep = ~(across & (xy[pi, 0] > 0))
    assert np.array_equal(seen[0][0], pi[keep]) and np.array_equal(seen[0][1], pj[keep])
    for i in range(20):
        d_ = RE.draw_params("cracked_sheet", np.random.default_rng(i))
        assert 0.3 <= d_["length"] <= 0.8 and abs(d_["offset_m"]) <= 0.005


def test_fresh17_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert "fresh17" in SPLITS and SPLITS[SPLITS.index("fresh17") + 1:] == ("fresh18", "fresh19", "fresh20")
    _check_split("fresh17", 17, {
        "regen_bus_servo": ("actuation", "actuation"), "gear_ratio_servo": ("actuation", "actuation"),
        "bell_bond_adhesion": ("adhesion", "object_dynamics"), "derjaguin_friction": ("friction", "object_dynamics"),
        "seal_drag_torsion": ("plate_compliance", "object_dynamics"), "specular_glare_pose": ("sensing", "sensing"),
        "plane_parallax_pose": ("sensing", "sensing"), "cracked_sheet": ("outside", "object_dynamics")},
        np.random.default_rng(1717))


def test_the_librarys_roll_form_takes_up_what_the_realitys_glare_and_parallax_do_to_the_cycle_motion():
    """The diagnosis' roll camera form (peel_ros.core.gap.sensing: l Theta_hat added across the bar, real, the same
    at every omega_p) against the reality's specular highlight and plane parallax, written apart from it: a sheet
    spinning at 250 deg/s whose centre moves in a cycle at f_p 8-14 Hz on a plate moving along the bar (B 3 mm) and
    rolling about it (A 8-12 deg, Theta = -A sin psi), seen through each drawn camera. Both put the plate's roll
    into the pose across the bar, in phase with it: the library's fit takes up most of the effect on the centre's
    fundamental where no other form of the family takes up much, and an overhead camera's parallax is the raised
    face's height over the assumed one, l = -(z - z_a)."""
    from peel_ros.core.gap import sensing as SN
    from peel_ros.core.physics.layout import tile_layout

    obj = ObjectConfig()
    xy, _ = tile_layout(obj)
    xy = xy - xy.mean(axis=0)
    rng = np.random.default_rng(18)

    def seen(form, p, f_p, A, C):
        w = 2 * math.pi * f_p
        rt, tiles = _spinning_sheet(xy, w, C, obj.thickness_m / 2)
        plate = (rt, 3e-3 * np.sin(w * rt), -A * np.sin(w * rt))
        st, x, y, yaw = RE.observe(form, p, rt, tiles, xy, 0.0, SPIN_T, np.random.default_rng(0), pose_from_tiles,
                                   plate=plate)
        assert np.polyfit(st, np.unwrap(yaw), 1)[0] == pytest.approx(SPIN_W_B, rel=1e-3)     # the yaw rate kept
        return _fundamentals_mm(st, w, x, y)

    for form in ("specular_glare_pose", "plane_parallax_pose"):
        for _ in range(3):
            p = RE.draw_params(form, rng)
            om = 2 * math.pi * np.array([8.0, 9.5, 11.0, 12.5, 14.0])
            A = np.radians(rng.uniform(8.0, 12.0, 5))
            C_ref = np.stack([2.0 * np.exp(1j * rng.uniform(0, 2 * np.pi, 5)),
                              1.0 * np.exp(1j * rng.uniform(0, 2 * np.pi, 5))], -1)
            C_obs = np.array([seen(form, p, w / (2 * math.pi), a, c) for w, a, c in zip(om, A, C_ref)])
            th = -A + 0j                                 # Theta's fundamental in X's phase reference
            W, Bx = np.ones(C_ref.shape), np.full(5, 3.0)
            before = np.sum(np.abs(C_obs - C_ref) ** 2)
            left = {}
            for f in (f for f in SN.FORMS if f != "marker"):   # the marker moves the drift alone
                ft = SN.fit_camera(f, om, C_obs, C_ref, W, 1 / p["fps"], plate_x_mm=Bx, plate_theta_rad=th)
                pred = np.array([C_ref[i] * SN.camera_H(om[i], ft) + SN.camera_added(om[i], ft, Bx[i], th[i])
                                 for i in range(5)])
                left[f] = np.sum(np.abs(C_obs - pred) ** 2) / before
            assert np.abs(C_obs - C_ref)[:, 1].max() > 0.1                # the effect: at least 0.1 mm across
            assert left["roll"] < 0.3, (left, p)
            assert min(v for f, v in left.items() if f != "roll") > 0.8, (left, p)
    # an overhead camera's parallax: the tiles' top 2.5 mm up (their centre at half the thickness, raised by it)
    for z_a in (0.0, 0.0015):
        p = dict(fps=120.0, height_m=0.25, offset_m=0.0, offset_angle_rad=0.0, assumed_m=z_a)
        C = np.array([2.0 + 0j, 1.0j])
        d = seen("plane_parallax_pose", p, 10.0, math.radians(10.0), C) - C
        ft = SN.fit_camera("roll", np.array([20 * math.pi]), d[None] + C[None], C[None], np.ones((1, 2)), 1 / 120,
                           plate_theta_rad=np.array([-math.radians(10.0) + 0j]))
        assert ft.roll_m == pytest.approx(-(obj.thickness_m - z_a), rel=0.05)


# ---- fresh18 --------------------------------------------------------------------------------------------------------

def _pure_x_command(duration_s: float, f_hz: float = 11.0, dt: float = 2.5e-5):
    """A joint command of the plate's X along the bar and its roll at f_hz, ramped up over 50 ms from rest at t = 0
    (joint 1 turning half as far as joint 2 the other way, joint 3 passive: -(q1 + q2)): grid, angular frequency,
    amplitudes, the command function and its samples."""
    t = -0.01 + np.arange(int(duration_s / dt) + 1) * dt
    w = 2 * math.pi * f_hz
    amps = np.array([-0.004, 0.008, -0.004, 0.17])
    env = lambda tq: 0.5 * (1 - np.cos(math.pi * np.clip(tq, 0, 0.05) / 0.05))
    cmd = lambda tq: np.outer(np.sin(w * np.clip(tq, 0, None)) * env(tq), amps)
    return t, w, amps, cmd, cmd(t)


def _phasor(t, y, w, late):
    """The fundamental of y at w over the samples late, as a complex amplitude (y = Im(C e^(i w t)))."""
    M = np.c_[np.sin(w * t[late]), np.cos(w * t[late]), np.ones(late.sum())]
    a = np.linalg.lstsq(M, y[late], rcond=None)[0]
    return complex(a[0], a[1])


def test_fresh18_independent_joint_servo_couples_joints_1_and_2_through_the_arms_inertia():
    t, w, amps, cmd, x = _pure_x_command(0.6)
    late = t > 0.3
    p = dict(l1_m=0.3, l2_m=0.3, q2_0_rad=-math.acos(0.125), m_link_kg=[0.6, 0.7], m_elbow_kg=0.5, m_wrist_kg=1.5,
             rotor_kg_m2=[0.05, 0.04], f_c_hz=20.0)
    # the mass matrix of a planar 2-link arm (rods, the elbow's drive and the wrist as point masses), from the bodies'
    # kinetic energy: sum m |J_c|^2 + I w^2 at the nominal pose, J_c the bodies' centres' Jacobians
    q1, q2 = math.acos(0.45 / 0.6), -math.acos(0.125)      # the wrist at 0.45 m on the x axis

    def centre_jac(l_a, l_b):   # the point l_a along link 1 (l_b = 0) or the point l_b along link 2 (l_a = 0.3)
        return np.array([[-l_a * math.sin(q1) - l_b * math.sin(q1 + q2), -l_b * math.sin(q1 + q2)],
                         [l_a * math.cos(q1) + l_b * math.cos(q1 + q2), l_b * math.cos(q1 + q2)]])
    J1c, Je, J2c, Jw = centre_jac(0.15, 0.0), centre_jac(0.3, 0.0), centre_jac(0.3, 0.15), centre_jac(0.3, 0.3)
    assert abs(Jw[1] @ amps[:2]) < 1e-15          # the command moves the wrist along the x axis only
    M = (0.6 * J1c.T @ J1c + 0.6 * 0.09 / 12 * np.array([[1.0, 0.0], [0.0, 0.0]]) + 0.5 * Je.T @ Je
         + 0.7 * J2c.T @ J2c + 0.7 * 0.09 / 12 * np.ones((2, 2)) + 1.5 * Jw.T @ Jw + np.diag([0.05, 0.04]))
    assert np.allclose(RE.arm_mass_matrix(p, q2), M, rtol=1e-12)
    assert M[0, 1] > 0.25 * M[1, 1]                       # the joints strongly coupled
    q = RE.actuate("independent_joint_servo", p, t, cmd)
    # joint 3 passive on the guide, joint 4 exact
    assert np.max(np.abs(q[:, 2] + q[:, 0] + q[:, 1])) < 1e-15 and np.array_equal(q[:, 3], x[:, 3])
    # the joints' fundamentals as the linearised loop says: (M s^2 + J^ K(s))^-1 J^ (s^2 + K(s)) x, J^ = diag(M)
    H = RE.independent_joint_H(w, p)
    got = np.array([_phasor(t, q[:, j], w, late) for j in range(2)])
    assert np.abs(got - H @ amps[:2]).max() < 2e-3 * np.abs(amps[:2]).max()
    assert abs(got[1] / amps[1] - 1.0) > 0.02                       # joint 2 (the plate's X) off by more than 2 %
    # joint 2 held still, joint 1 moved: joint 2 is still thrown by the coupling, as H[1, 0] says
    one = lambda tq: cmd(tq) * np.array([1.0, 0.0, 0.0, 0.0])
    q = RE.actuate("independent_joint_servo", p, t, one)
    e2 = _phasor(t, q[:, 1], w, late)
    assert abs(e2) > 0.1 * amps[0] and abs(e2 - H[1, 0] * amps[0]) < 2e-3 * abs(amps[0])
    # no coupling (the arm's off-diagonal inertia taken up by the loops: rotors dominating), no error
    big = dict(p, rotor_kg_m2=[1e3, 1e3])
    q = RE.actuate("independent_joint_servo", big, t, cmd)
    assert np.max(np.abs(q[:, :2] - x[:, :2])[late]) < 1e-3 * np.abs(amps[:2]).max()
    for i in range(20):
        d = RE.draw_params("independent_joint_servo", np.random.default_rng(i))
        assert d["q2_0_rad"] == pytest.approx(-math.acos(0.125), rel=1e-12) and 15.0 <= d["f_c_hz"] <= 30.0
        assert 0.8 <= d["m_wrist_kg"] <= 2.0 and all(0.02 <= j <= 0.12 for j in d["rotor_kg_m2"])


def _joint_ratios(form: str, p: dict, fs, duration_s: float = 0.5):
    """The reality's joint ratios (measured over commanded fundamental) of _pure_x_command at each f_hz: (omegas,
    H (runs, 4), the commanded amplitudes)."""
    om, H = [], []
    for f in fs:
        t, w, amps, cmd, x = _pure_x_command(duration_s, f_hz=f)
        late = t > duration_s / 2
        q = RE.actuate(form, p, t, cmd)
        om.append(w)
        H.append([_phasor(t, q[:, j], w, late) / amps[j] for j in range(4)])
    return np.array(om), np.array(H), amps


def test_the_librarys_feedforward_form_takes_up_what_the_realitys_coupled_joints_do():
    """Decentralised joint loops on an arm whose inertia couples joints 1 and 2 (the reality's time-domain arm,
    written apart from the library): at f_p 8-14 Hz joint 2 loses gain and leads. The family's choice, held out run
    by run, is the feed-forward form, at the scatter; the lag, lead-lag, second-order and rate-limit forms stay far
    off; at a frequency between the runs' the fit predicts the arm's ratios, and its discrete filter
    (ActuationFilter) moves the joints as the arm does."""
    from types import SimpleNamespace

    from peel_ros.core.gap import servo as SV
    from peel_ros.core.gap.config import GapConfig
    from peel_ros.core.gap.fit import _actuation_family

    sd = 0.002
    for seed in (0, 1, 2):
        p = RE.draw_params("independent_joint_servo", np.random.default_rng(300 + seed))
        om, H, amps = _joint_ratios("independent_joint_servo", p, (8.0, 9.5, 11.0, 12.5, 14.0))
        assert np.all(np.abs(H[:, 1]) < 0.99) and np.all(np.angle(H[:, 1]) > 0)     # gain down, phase ahead
        rng = np.random.default_rng(seed)
        Hn = H + sd * (rng.normal(size=H.shape) + 1j * rng.normal(size=H.shape))
        sig = np.full(H.shape, sd)
        R = len(om)
        runs = [SimpleNamespace(c_cmd=amps.astype(complex)) for _ in range(R)]
        boots = [np.random.default_rng(k).integers(0, R, R) for k in range(20)]
        act_z = lambda i, Hp: np.concatenate([((Hn[i] - Hp) / sig[i]).real, ((Hn[i] - Hp) / sig[i]).imag])
        fam = _actuation_family(runs, om, Hn, sig, boots, GapConfig(), act_z)
        assert SV.servo_kind(fam["servo_form"]) == "feedforward", (seed, fam["servo_form"])
        ms = {f: fam["forms"][f]["ms"] for f in SV.FORMS}
        assert ms[fam["servo_form"]] < 3.0, (seed, ms)
        others = [f for f in SV.FORMS if SV.servo_kind(f) != "feedforward"]
        assert min(ms[f] for f in others) > 10 * ms[fam["servo_form"]], (seed, ms)
        m = fam["forms"][fam["servo_form"]]["full"]["model"]
        # between the runs' frequencies: the fit's ratio against the arm's
        om2, H2, _ = _joint_ratios("independent_joint_servo", p, (10.3,))
        assert np.abs(m.H(om2[0], np.abs(amps)) - H2[0]).max() < 4 * sd, seed
        # the fitted filter at 1 kHz in the time domain against the arm's own joints
        dt = 1e-3
        t, w, a, cmd, x = _pure_x_command(0.5, f_hz=10.3, dt=dt)
        q = RE.actuate("independent_joint_servo", p, t, cmd)
        filt = SV.ActuationFilter(m, dt, np.zeros(4))
        y = np.array([filt.step(xi) for xi in x])
        late = t > 0.25
        err = np.abs(y[late, :2] - q[late, :2]).max()
        assert err < 0.01 * np.abs(a[:2]).max() + 4 * sd * np.abs(a[:2]).max(), (seed, err)


def test_fresh18_gain_switching_servo_switches_its_gain_by_the_commanded_speed():
    t, w, amps, cmd, x = _pure_x_command(0.6)
    dt = t[1] - t[0]
    late = t > 0.3
    p = dict(f_v_hz=[80.0, 120.0], n_p=[4.0, 4.0], low_ratio=[0.4, 0.4], v_th_rad_s=[0.0, 0.0], switch_s=5e-3)
    k_hi = [2 * math.pi * f / 4.0 for f in p["f_v_hz"]]
    for v_th, gain in ((0.0, 1.0), (1e9, 0.4)):      # always the high gain (after the switching time), always the low
        q = RE.actuate("gain_switching_servo", dict(p, v_th_rad_s=[v_th, v_th]), t, cmd)
        for j, g in ((1, 0), (3, 1)):
            H = RE.gain_switching_H(w, p["f_v_hz"][g], gain * k_hi[g])
            assert abs(_phasor(t, q[:, j], w, late) / amps[j] - H) < 1e-4, (v_th, j)
    # in between: the gain relaxes to k_hi while |x'| >= v_th, to k_lo below, over the switching time
    xd = np.gradient(x[:, 3], dt)
    v_th = 0.5 * np.abs(xd).max()
    wv = 2 * math.pi * 120.0
    q, k = RE._gain_switching(x[:, 3].copy(), xd, dt, wv, k_hi[1], 0.4 * k_hi[1], v_th, 5e-3)
    target = np.where(np.abs(xd[:-1]) >= v_th, k_hi[1], 0.4 * k_hi[1])
    assert np.allclose(k[1:], target + (k[:-1] - target) * math.exp(-dt / 5e-3), rtol=1e-12)
    assert k.max() > 0.95 * k_hi[1] and k[late].min() < 0.45 * k_hi[1]
    H_hi, H_lo = (RE.gain_switching_H(w, 120.0, g * k_hi[1]) for g in (1.0, 0.4))
    got = _phasor(t, q, w, late) / amps[3]
    assert abs(got - H_hi) > 0.1 * abs(H_lo - H_hi) and abs(got - H_lo) > 0.1 * abs(H_lo - H_hi)
    # a nonlinear loop: the error has a third harmonic, which neither fixed gain has
    e = q - x[:, 3]
    M3 = np.c_[np.sin(3 * w * t[late]), np.cos(3 * w * t[late])]
    assert np.hypot(*np.linalg.lstsq(M3, e[late], rcond=None)[0]) > 0.05 * np.abs(e[late]).max()
    for i in range(20):
        d = RE.draw_params("gain_switching_servo", np.random.default_rng(i))
        assert 0.2 <= min(d["low_ratio"]) and max(d["low_ratio"]) <= 0.5 and 2e-3 <= d["switch_s"] <= 10e-3
        assert 0.05 <= d["v_th_rad_s"][0] <= 0.3 and 1.0 <= d["v_th_rad_s"][1] <= 4.0


def test_fresh18_edge_meniscus_pulls_the_sheets_edge_down_as_it_rises_out_of_it(monkeypatch):
    from peel_ros.core.physics.layout import tile_grid_indices
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.sheet import DivergedError, _pairs, edge_pulls, reality_params

    obj = ObjectConfig()
    idx = tile_grid_indices(obj)
    pull = 1e-3
    pf = edge_pulls(idx, pull)
    pi, _, _ = _pairs(obj)
    # the line force on every exposed tile side (4 n sides less two per joint), nothing inside the sheet
    assert pf.sum() == pytest.approx(pull * (4 * len(idx) - 2 * len(pi)), rel=1e-12)
    inner = np.array([all((ix + dx, iy + dy) in {tuple(c) for c in idx.tolist()}
                          for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))) for ix, iy in idx.tolist()])
    assert np.all(pf.reshape(-1, 4)[inner] == 0.0) and np.all(pf.reshape(-1, 4)[~inner].sum(axis=1) > 0)
    # a tile on its own (four exposed sides, each point on two of them): its edge pulled by 4 x pull at contact,
    # shrinking linearly as it rises out of the meniscus, nothing beyond its reach
    h_m = 2e-3
    cf = ContactForms(adhesion="edge", adhesion_n=pull, adhesion_len_m=h_m)
    prm = reality_params(obj, RealityNumerics(), cf)
    prm0 = reality_params(obj, RealityNumerics())
    one = edge_pulls(np.array([[0, 0]]), pull)
    assert np.allclose(one, pull)
    e = np.zeros((0, 3))
    ii = np.zeros(0, np.int64)

    def fz(gap, pr, pfs):
        F, T, Rt = np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3, 3))
        st = [np.zeros((4, 2)), np.zeros(4, np.int64), np.zeros(4, np.int64), np.zeros(4)]
        K.forces(np.array([[0.0, 0.0, obj.thickness_m / 2 + gap]]), np.zeros((1, 3)), np.array([[1.0, 0, 0, 0]]),
                 np.zeros((1, 3)), *st, pr, ii, ii, e, np.zeros(15), F, T, Rt, None, None, pfs)
        return F[0, 2]
    for gap in (-1e-5, 0.0, 5e-4, 1.5e-3, 2.5e-3):
        want = -4 * pull * max(0.0, 1 - max(gap, 0.0) / h_m)
        assert fz(gap, prm, one) - fz(gap, prm0, None) == pytest.approx(want, rel=1e-9, abs=1e-15), gap
    assert fz(5e-4, prm, None) == fz(5e-4, prm0, None)           # no per-point pulls given: none
    with pytest.raises(ValueError):
        reality_params(obj, RealityNumerics(), ContactForms(adhesion="edge", adhesion_n=pull))
    # the reality's run gets the sheet's edge pulls
    seen = []
    monkeypatch.setattr(K, "run", lambda *a: seen.append(a) or -1)
    with pytest.raises(DivergedError):
        simulate_reality(obj, _sinusoid_traj(2.0, dur=0.01)[1], cf=cf)
    assert seen[0][20] is None and np.array_equal(seen[0][21], pf)
    for i in range(20):
        d = RE.draw_params("edge_meniscus_adhesion", np.random.default_rng(i))
        g, th = d["gamma_n_m"], d["contact_angle_rad"]
        assert 0.04 <= g <= 0.07 and math.radians(30) <= th <= math.radians(70)
        assert d["force_n"] == pytest.approx(g * (1 + math.cos(th)) * 0.01, rel=1e-12)
        assert d["length_m"] == pytest.approx(math.sqrt(2 * g / 9810 * (1 - math.sin(th))), rel=1e-12)
        assert 0.2 <= d["force_n"] / RE.TILE_WEIGHT_N <= 0.52 and 0.7e-3 <= d["length_m"] <= 2.7e-3


def test_fresh18_hysteresis_friction_peaks_at_its_slip_speed():
    from peel_ros.core.reality import kernel as K

    obj = ObjectConfig()
    m = obj.mass_kg / 52
    rise, v_p, wd = 0.25, 0.03, 0.8
    cf = ContactForms(friction="hysteresis", friction_a=rise, friction_b=v_p, friction_width_dec=wd)
    assert _tile_forces(cf)[1][K.R_FRIC_MODE] == 17
    d0 = (m * 9.81 / obj.k_contact_si) ** (1.0 / obj.contact_exponent)   # a tile's static overlap
    mus = []
    for v in (1e-4, 3e-3, v_p, v_p * 10 ** wd, 0.3, 3.0):
        f, _ = _tile_forces(cf)
        f([[0.0, 0.0, -d0]], [[0.0, 0.0, 0.0]])              # touch down: the bristles anchored
        F, _ = f([[1e-3, 0.0, -d0]], [[v, 0.0, 0.0]])         # 1 mm on, sliding along +x at v
        mus.append(-F[0, 0] / F[0, 2])
        want = obj.mu_k + rise * math.exp(-math.log10(v / v_p) ** 2 / (2 * wd * wd))
        assert -F[0, 0] / F[0, 2] == pytest.approx(want, rel=1e-6), v
    assert mus[2] == pytest.approx(obj.mu_k + rise, rel=1e-6) and mus[3] == pytest.approx(
        obj.mu_k + rise * math.exp(-0.5), rel=1e-6)
    assert mus[0] < mus[1] < mus[2] > mus[4] > mus[5] and mus[5] - obj.mu_k < 0.02   # a bell in log speed
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(friction="hysteresis", friction_a=rise, friction_b=v_p))
    for i in range(20):
        d = RE.draw_params("hysteresis_friction", np.random.default_rng(i))
        assert 0.1 <= d["rise"] <= 0.3 and 0.01 <= d["v_peak_m_s"] <= 0.1 and 0.6 <= d["width_dec"] <= 1.0


def test_fresh18_slack_belt_torsion_halves_its_stiffness_beyond_the_slack():
    dt = 2.5e-5
    wn, zeta, phi_s = 2 * math.pi * 30.0, 0.05, 0.01
    # within the slack twist: the linear torsional mode
    t = np.arange(0, 0.5, dt)
    th = 0.02 * np.sin(2 * math.pi * 10 * t) * np.minimum(t / 0.2, 1.0)
    ddth = np.gradient(np.gradient(th, dt), dt)
    phi, _, _ = RE._belt_mode(np.ascontiguousarray(-ddth), dt, wn, zeta, phi_s, 0.0)
    lin, _, _ = RE._mode(np.ascontiguousarray(-ddth), dt, wn, zeta)
    assert np.max(np.abs(phi)) < phi_s and np.max(np.abs(phi - lin)) < 1e-6 * np.max(np.abs(lin))
    # free vibration, undamped, beyond the slack: the bilinear oscillator's period (inner quarter (1 / w) asin(phi_s w /
    # sqrt(2 E)), outer quarter on half the stiffness about -phi_s), its energy kept
    for A in (0.005, 0.02, 0.05):
        phi, dphi, _ = RE._belt_mode(np.zeros(int(0.4 / dt)), dt, wn, 0.0, phi_s, A)
        tt = np.arange(len(phi)) * dt
        if A <= phi_s:
            T = 2 * math.pi / wn
        else:
            Psi = A + phi_s
            E = wn ** 2 * Psi ** 2 / 4 - wn ** 2 * phi_s ** 2 / 2
            T = 4 * (math.asin(phi_s * wn / math.sqrt(2 * E)) / wn
                     + math.sqrt(2) / wn * (math.pi / 2 - math.asin(2 * phi_s / Psi)))
        assert 1.0 / _crossing_hz(tt, phi) == pytest.approx(T, rel=2e-3), A
        V = np.where(np.abs(phi) <= phi_s, wn ** 2 * phi ** 2 / 2,
                     wn ** 2 * (np.abs(phi) + phi_s) ** 2 / 4 - wn ** 2 * phi_s ** 2 / 2)
        assert np.ptp(dphi ** 2 / 2 + V) < 1e-4 * V[0]
    assert 1.0 / _crossing_hz(tt, phi) > 1.2 * 2 * math.pi / wn          # softer, the larger the twist
    # on the plate: the twist added to the joint's roll
    t = np.arange(0, 0.6, dt)
    th = 0.17 * np.sin(2 * math.pi * 10 * t) * np.minimum(t / 0.2, 1.0)
    base = RE.plate_trajectory(t, np.zeros_like(t), th)
    p = dict(f_0_hz=30.0, zeta=zeta, phi_s_rad=phi_s)
    tr = RE.plate_trajectory(t, np.zeros_like(t), th, "slack_belt_torsion", p)
    phi, _, _ = RE._belt_mode(np.ascontiguousarray(-base[:, 13]), dt, wn, zeta, phi_s, 0.0)
    assert np.allclose(tr[:, 3] - base[:, 3], phi) and np.max(np.abs(phi)) > 1.5 * phi_s
    assert np.max(np.abs(tr[:, 8] - np.gradient(tr[:, 3], dt))) < 2e-3 * np.max(np.abs(tr[:, 8]))
    for i in range(20):
        d = RE.draw_params("slack_belt_torsion", np.random.default_rng(i))
        assert 30 <= d["f_0_hz"] <= 50 and 0.04 <= d["zeta"] <= 0.1 and 0.002 <= d["phi_s_rad"] <= 0.015


def test_fresh18_offset_tag_reports_the_tags_pose_carried_by_the_tiles_under_it():
    from peel_ros.core.physics.layout import tile_layout

    xy, _ = tile_layout(ObjectConfig())
    # the tag's share on each tile: its area there (a 15 mm tag centred at (3, -2) mm)
    w = RE.tag_weights(xy, 0.01, (0.003, -0.002), 0.015)
    cover = lambda lo, hi: max(0.0, min(hi[0], 0.0105) - max(lo[0], -0.0045)) * max(0.0, min(hi[1], 0.0055)
                                                                                      - max(lo[1], -0.0095))
    want = np.array([cover(c - 0.005, c + 0.005) for c in xy])
    assert np.allclose(w, want / want.sum(), atol=1e-15) and (w > 0).sum() == 6
    # a rigid sheet turning and moving: the tag's centre and its axes turned, exactly
    rt = np.arange(0, 1.0, 1e-3)
    yaw = 2.2 * rt + 0.1 * np.sin(2 * math.pi * 10 * rt)
    c, s_ = np.cos(yaw), np.sin(yaw)
    ctr = np.column_stack([0.003 * np.sin(2 * math.pi * 10 * rt), 0.001 * np.cos(2 * math.pi * 10 * rt) + 0.002])
    tiles = np.zeros((len(rt), len(xy), 3))
    tiles[..., 0] = c[:, None] * xy[:, 0] - s_[:, None] * xy[:, 1] + ctr[:, :1]
    tiles[..., 1] = s_[:, None] * xy[:, 0] + c[:, None] * xy[:, 1] + ctr[:, 1:]
    p = dict(fps=60.0, offset_m=0.006, offset_angle_rad=2.0, tag_m=0.018, turn_deg=-3.0)   # the base's frames
    st, x, y, ya = RE.observe("offset_tag_pose", p, rt, tiles, xy, 0.0, 1.0, np.random.default_rng(0), pose_from_tiles)
    st0, x0, y0, ya0 = RE.observe(None, None, rt, tiles, xy, 0.0, 1.0, np.random.default_rng(0), pose_from_tiles)
    assert np.array_equal(st, st0) and np.diff(st).mean() == pytest.approx(1 / 60, rel=1e-6)
    d = 0.006 * np.array([math.cos(2.0), math.sin(2.0)])
    # (to the records' linear interpolation of the turning tiles: 0.1 um)
    assert np.allclose(x, x0 + np.cos(ya0) * d[0] - np.sin(ya0) * d[1], atol=1e-7)
    assert np.allclose(y, y0 + np.sin(ya0) * d[0] + np.cos(ya0) * d[1], atol=1e-7)
    assert np.allclose(ya, ya0 - math.radians(3.0), atol=1e-6)
    # the tag follows the tiles under it: a lifted, slid rim far from it moves the sheet's fit, not the tag
    far = np.linalg.norm(xy - d, axis=1) > 0.02
    bent = tiles.copy()
    bent[:, far, 0] += 1e-3
    _, x1, _, _ = RE.observe("offset_tag_pose", p, rt, bent, xy, 0.0, 1.0, np.random.default_rng(0), pose_from_tiles)
    _, xb, _, _ = RE.observe(None, None, rt, bent, xy, 0.0, 1.0, np.random.default_rng(0), pose_from_tiles)
    assert np.allclose(x1, x, atol=1e-12) and np.min(xb - x0) > 0.5e-3
    for i in range(20):
        d_ = RE.draw_params("offset_tag_pose", np.random.default_rng(i))
        assert 0.002 <= d_["offset_m"] <= 0.008 and 0.015 <= d_["tag_m"] <= 0.02 and 1.0 <= abs(d_["turn_deg"]) <= 5.0


def test_fresh18_coarse_clock_stamps_each_frame_at_its_clocks_last_tick():
    v = 0.05
    rt, tiles, xy = _moving_tiles(v)
    st0, x0, y0, yaw0 = RE.observe(None, None, rt, tiles, xy, 0.1, 0.9, np.random.default_rng(3), pose_from_tiles)
    for tick in RE.CLOCK_TICKS_S:
        p = dict(fps=60.0, tick_s=tick, tick_phase=0.37, latency_s=0.006)
        st, x, y, yaw = RE.observe("coarse_clock_pose", p, rt, tiles, xy, 0.1, 0.9, np.random.default_rng(3),
                                   pose_from_tiles)
        assert np.array_equal(x, x0) and np.array_equal(yaw, yaw0)     # the poses of the same exposures
        k = st / tick - 0.37
        assert np.allclose(k, np.round(k), atol=1e-6)                   # on the clock's ticks
        lag = x / v + 0.006 - st                                        # arrival (exposure + latency) - stamp
        assert lag.min() >= -1e-9 and lag.max() < tick and np.all(np.diff(st) > 0)
        if tick > 0.01:
            assert lag.max() > 0.8 * tick and lag.min() < 0.2 * tick   # the stamp error sweeps the whole tick
    for i in range(20):
        d = RE.draw_params("coarse_clock_pose", np.random.default_rng(i))
        assert d["tick_s"] in RE.CLOCK_TICKS_S and d["tick_s"] < 1 / d["fps"] and 0 <= d["latency_s"] <= 0.01


def test_fresh18_crusted_sheet_is_heavier_and_stiffer_at_its_rim(monkeypatch):
    from peel_ros.core.physics.layout import tile_grid_indices, tile_layout
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import DivergedError, _pairs, crust_scales, reality_params, rim_tiles

    obj = ObjectConfig()
    xy, _ = tile_layout(obj)
    rim = rim_tiles(tile_grid_indices(obj))
    r = np.linalg.norm(xy, axis=1)
    assert rim.sum() == 20 and r[rim].min() > 0.035 and r[~rim].max() < 0.03      # the outer ring, 10 mm wide
    pi, pj, e = _pairs(obj)
    c = 1.0
    ms, js = crust_scales(rim, pi, pj, c)
    assert ms.sum() == pytest.approx(len(xy), rel=1e-12) and np.allclose(ms[rim] / ms[~rim][0], 1 + c)
    both, one = rim[pi] & rim[pj], rim[pi] ^ rim[pj]
    assert np.allclose(js[both], [2.0, 8.0]) and np.allclose(js[~rim[pi] & ~rim[pj]], 1.0)
    assert np.allclose(js[one], [2 * 2 / 3, 2 * 8 / 9])             # half-length springs in series
    # the kernel: the same stretch between two rim tiles pulls back 2 x, the same bend 8 x (crust 1: t, t^3)
    prm = reality_params(obj, RealityNumerics())
    n = len(xy)
    k = int(np.flatnonzero(both & (e[:, 0] == 1.0))[0])      # two rim tiles side by side along x
    i, j = pi[k], pj[k]
    sel = np.array([k])
    h = obj.tile_m / 2

    def joint_ft(pos, qa, scales):
        F, T, Rt = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3))
        st = [np.zeros((4 * n, 2)), np.zeros(4 * n, np.int64), np.zeros(4 * n, np.int64), np.zeros(4 * n)]
        K.forces(pos, np.zeros((n, 3)), qa, np.zeros((n, 3)), *st, prm, pi[sel], pj[sel], np.ascontiguousarray(e[sel]),
                 np.zeros(15), F, T, Rt, None, np.ascontiguousarray(scales))
        return F[j] + np.array([0.0, 0.0, prm[K.R_M] * 9.81]), T[j]
    pos = np.column_stack([xy, np.full(n, 0.01)])
    flat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    pos[j, 0] += 3e-5                                          # stretched along the joint
    F1, _ = joint_ft(pos, flat, np.ones((1, 2)))
    F2, _ = joint_ft(pos, flat, js[sel])
    assert F1[0] == pytest.approx(-prm[K.R_KC] * 3e-5, rel=1e-6) and np.allclose(F2, 2.0 * F1, rtol=1e-9)
    # bent about y at the joint's point (both tiles turned by -+ th / 2 about it: no stretch, no shear)
    th = 0.05
    J = np.array([*(0.5 * (xy[i] + xy[j])), 0.01])
    pos = np.column_stack([xy, np.full(n, 0.01)])
    qa = flat.copy()
    for tile, ang, sg in ((i, -th / 2, -1.0), (j, th / 2, 1.0)):
        pos[tile] = J + sg * h * np.array([math.cos(ang), 0.0, -math.sin(ang)])
        qa[tile] = [math.cos(ang / 2), 0.0, math.sin(ang / 2), 0.0]
    (F1, T1), (F2, T2) = joint_ft(pos, qa, np.ones((1, 2))), joint_ft(pos, qa, js[sel])
    assert abs(T1[1]) == pytest.approx(prm[K.R_KB] * th, rel=1e-6) and np.abs(F1).max() < 1e-9
    assert np.allclose(T2, 8.0 * T1, rtol=1e-9, atol=1e-15)
    # the case's forms: the crust reaches the kernel's run; without it the base reality, exactly
    d_ = RE.draw_params("crusted_sheet", np.random.default_rng(3))
    assert contact_forms(dict(effects=[dict(form="crusted_sheet", params=d_)])).crust == d_["crust"]
    traj = _sinusoid_traj(2.0, dur=0.02)[1]
    a = simulate_reality(obj, traj, cf=ContactForms(crust=0.0), seed=5)
    b = simulate_reality(obj, traj, seed=5)
    assert np.array_equal(a["tiles"], b["tiles"])
    seen = []
    monkeypatch.setattr(K, "run", lambda *a: seen.append(a) or -1)
    with pytest.raises(DivergedError):
        simulate_reality(obj, traj, cf=ContactForms(crust=c))
    assert np.allclose(seen[0][19], ms) and np.allclose(seen[0][20], js)
    with pytest.raises(ValueError):
        simulate_reality(obj, traj, cf=ContactForms(crust=-0.1))
    for i in range(20):
        assert 0.5 <= RE.draw_params("crusted_sheet", np.random.default_rng(i))["crust"] <= 1.5


def test_fresh18_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert SPLITS[SPLITS.index("fresh18") + 1:] == ("fresh19", "fresh20")
    _check_split("fresh18", 18, {
        "independent_joint_servo": ("actuation", "actuation"), "gain_switching_servo": ("actuation", "actuation"),
        "edge_meniscus_adhesion": ("adhesion", "object_dynamics"),
        "hysteresis_friction": ("friction", "object_dynamics"),
        "slack_belt_torsion": ("plate_compliance", "object_dynamics"), "offset_tag_pose": ("sensing", "sensing"),
        "coarse_clock_pose": ("sensing", "sensing"), "crusted_sheet": ("outside", "object_dynamics")},
        np.random.default_rng(1818))


# ---- fresh19 --------------------------------------------------------------------------------------------------------

def _ramp_command(duration_s: float, a: float, dt: float = 2.5e-5):
    """Every joint on a parabola a t^2 / 2 from rest at t = 0 (rad): the grid from -10 ms, the command function and
    its samples."""
    t = -0.01 + np.arange(int(duration_s / dt) + 1) * dt
    cmd = lambda tq: np.outer(0.5 * a * np.clip(tq, 0, None) ** 2, np.ones(4))
    return t, cmd, cmd(t)


def test_fresh19_feedforward_filter_servo_lags_its_feed_forwards_through_their_filters():
    t, w, amps, cmd, x = _pure_x_command(0.6)
    late = t > 0.3
    p = dict(f_c_hz=[12.0, 18.0], t_v_s=[1e-3, 1.5e-3], t_a_s=[3e-3, 2e-3])
    # unfiltered, the fed-forward cascade tracks exactly
    q = RE.actuate("feedforward_filter_servo", dict(p, t_v_s=[0.0, 0.0], t_a_s=[0.0, 0.0]), t, cmd)
    assert np.max(np.abs(q - x)) < 1e-9 * np.abs(amps).max()
    # filtered: the fundamentals as the cascade with its feed-forwards through 1 / (1 + s T) says (q'' = a_f + 2 w_c
    # (v_f - q') + w_c^2 (x - q)); a late acceleration feed-forward overshoots
    q = RE.actuate("feedforward_filter_servo", p, t, cmd)
    s = 1j * w
    for j, g in ((1, 0), (3, 1)):
        wc, tv, ta = 2 * math.pi * p["f_c_hz"][g], p["t_v_s"][g], p["t_a_s"][g]
        H = (s * s / (1 + s * ta) + 2 * wc * s / (1 + s * tv) + wc * wc) / (s * s + 2 * wc * s + wc * wc)
        got = _phasor(t, q[:, j], w, late) / amps[j]
        assert abs(got - H) < 2e-3 and abs(got) > 1.04 and np.angle(got) < -0.02, j
    # a parabola a t^2 / 2: the filtered acceleration settles on a, the velocity's lags by T_v: a steady lag of
    # 2 a T_v / w_c whatever T_a
    a = 40.0
    t2, cmd2, x2 = _ramp_command(0.3, a)
    for ta in (1e-3, 4e-3):
        q = RE.actuate("feedforward_filter_servo", dict(p, t_a_s=[ta, ta]), t2, cmd2)
        for j, g in ((1, 0), (3, 1)):
            want = 2 * a * p["t_v_s"][g] / (2 * math.pi * p["f_c_hz"][g])
            assert (x2 - q)[-1, j] == pytest.approx(want, rel=1e-3), (ta, j)
    for i in range(20):
        d = RE.draw_params("feedforward_filter_servo", np.random.default_rng(i))
        assert all(10 <= f <= 20 for f in d["f_c_hz"]) and all(0.5e-3 <= v <= 2e-3 for v in d["t_v_s"])
        assert all(1e-3 <= v <= 4e-3 for v in d["t_a_s"])


def test_fresh19_viscous_gear_servo_leaves_the_cascade_a_velocity_proportional_error():
    t, w, amps, cmd, x = _pure_x_command(0.6)
    late = t > 0.3
    p = dict(f_c_hz=[12.0, 18.0], b_per_s=[20.0, 9.0])
    q = RE.actuate("viscous_gear_servo", dict(p, b_per_s=[0.0, 0.0]), t, cmd)
    assert np.max(np.abs(q - x)) < 1e-9 * np.abs(amps).max()
    # q'' = x'' + 2 w_c (x' - q') + w_c^2 (x - q) - b q': the fundamentals fall short
    q = RE.actuate("viscous_gear_servo", p, t, cmd)
    s = 1j * w
    for j, g in ((1, 0), (3, 1)):
        wc, b = 2 * math.pi * p["f_c_hz"][g], p["b_per_s"][g]
        H = (s * s + 2 * wc * s + wc * wc) / (s * s + (2 * wc + b) * s + wc * wc)
        got = _phasor(t, q[:, j], w, late) / amps[j]
        assert abs(got - H) < 2e-3 and abs(got) < 0.98, j
    # at a constant speed v the friction b v is held by the position error alone: e = b v / w_c^2
    v = 2.0
    tr = -0.01 + np.arange(int(0.5 / 2.5e-5) + 1) * 2.5e-5
    ramp = lambda tq: np.outer(v * np.clip(tq, 0, None), np.ones(4))
    q = RE.actuate("viscous_gear_servo", p, tr, ramp)
    for j, g in ((1, 0), (3, 1)):
        wc = 2 * math.pi * p["f_c_hz"][g]
        assert (ramp(tr) - q)[-1, j] == pytest.approx(p["b_per_s"][g] * v / wc ** 2, rel=1e-3), j
    for i in range(20):
        d = RE.draw_params("viscous_gear_servo", np.random.default_rng(i))
        assert 8 <= d["b_per_s"][0] <= 25 and 4 <= d["b_per_s"][1] <= 12 and all(10 <= f <= 20 for f in d["f_c_hz"])


def test_fresh19_pinned_bridge_pulls_harder_receding_than_advancing():
    from peel_ros.core.reality import kernel as K

    W = ObjectConfig().mass_kg / 52 * 9.81
    F0, c_a, pin, h_r = 1.0 * W, 0.3, 2e-5, 3e-4
    cf = ContactForms(adhesion="pinned", adhesion_n=F0, adhesion_len_m=h_r, adhesion_pin_m=pin, adhesion_advancing=c_a)
    f, prm = _tile_forces(cf)
    f0, _ = _tile_forces(ContactForms())
    assert prm[K.R_ADH_MODE] == 18
    dt = RealityNumerics().dt_s

    def pull(gap, u):   # the bridge's pull on the tile at a gap of its lower face, moving up at u
        return f0([[0.0, 0.0, gap]], [[0.0, 0.0, u]])[0][0, 2] - f([[0.0, 0.0, gap]], [[0.0, 0.0, u]])[0][0, 2]
    assert pull(1e-3, 0.0) == 0.0                                   # no bridge before the tile touches
    assert pull(-1e-6, 0.0) == pytest.approx(F0 * c_a, rel=1e-9)     # touching: a bridge, its line advancing
    assert pull(-1e-6, 0.0) == pytest.approx(F0 * c_a, rel=1e-9)     # at rest it keeps its angle
    # lifted at u: the pinned line recedes over a separation of pin, the pull rising to the receding one's
    u, h, s_, up = 0.01, -1e-6, 0.0, []
    for _ in range(200):
        h += u * dt
        s_ = min(s_ + u * dt / pin, 1.0)
        got = pull(h, u)
        assert got == pytest.approx(F0 * (c_a + (1 - c_a) * s_) * (1 - max(h, 0.0) / h_r), rel=1e-9)
        up.append((h, got))
    assert s_ == 1.0
    # back down: the line advances again, the pull at the same gap lower on the way down (a hysteresis loop)
    down = []
    for _ in range(200):
        h -= u * dt
        s_ = max(s_ - u * dt / pin, 0.0)
        got = pull(h, -u)
        assert got == pytest.approx(F0 * (c_a + (1 - c_a) * s_) * (1 - max(h, 0.0) / h_r), rel=1e-9)
        down.append((h, got))
    # at a gap passed both ways with the line turned (pin above the touch, pin below the top): the pull opening
    # exceeds the one closing by the receding and advancing pulls' difference
    (gu, pu), (gd, pd) = np.array(up).T, np.array(down[::-1]).T
    sel = (gu > pin) & (gu < gu.max() - pin)
    assert sel.sum() > 20
    assert np.allclose(pu[sel] - np.interp(gu[sel], gd, pd), F0 * (1 - c_a) * (1 - gu[sel] / h_r), rtol=1e-6)
    # ruptured at h_r: no pull back below it until the tile touches again, then a fresh (advancing) bridge
    assert pull(1.01 * h_r, u) == 0.0 and pull(0.5 * h_r, -u) == 0.0
    assert pull(-1e-6, 0.0) == pytest.approx(F0 * c_a, rel=1e-9)
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(adhesion="pinned", adhesion_n=F0, adhesion_len_m=h_r))
    for i in range(20):
        d = RE.draw_params("pinned_bridge_adhesion", np.random.default_rng(i))
        assert d["advancing"] == pytest.approx(math.cos(math.radians(d["advancing_deg"]))
                                               / math.cos(math.radians(d["receding_deg"])), rel=1e-12)
        assert 0.08 < d["advancing"] < 0.66 and 0.4 <= d["force_n"] / RE.TILE_WEIGHT_N <= 1.2
        assert 1e-5 <= d["pin_m"] <= 4e-5 and 1e-4 <= d["length_m"] <= 4e-4


def test_fresh19_hersey_friction_falls_with_the_speed_over_the_load():
    from peel_ros.core.reality import kernel as K

    obj = ObjectConfig()
    m = obj.mass_kg / 52
    r, v_t = 0.45, 0.03
    cf = ContactForms(friction="hersey", friction_a=r, friction_b=v_t)
    assert _tile_forces(cf)[1][K.R_FRIC_MODE] == 18
    d0 = (m * 9.81 / obj.k_contact_si) ** (1.0 / obj.contact_exponent)   # a tile's static overlap
    N0 = m * 9.81 / 4                                                   # a contact point's resting load

    def mu(v, press):       # slid along +x at v, pressed to press x the static overlap: mu and a point's load
        f, _ = _tile_forces(cf)
        f([[0.0, 0.0, -press * d0]], [[0.0, 0.0, 0.0]])
        F, _ = f([[1e-3, 0.0, -press * d0]], [[v, 0.0, 0.0]])
        return -F[0, 0] / F[0, 2], F[0, 2] / 4
    for v in (1e-3, 0.01, 0.03, 0.1, 0.3):
        for press in (1.0, 2.0):
            got, N = mu(v, press)
            assert got == pytest.approx(obj.mu_k * (1 - r * (1 - math.exp(-v * N0 / (v_t * N)))), rel=1e-6), (v, press)
    # the same mu at the same Hersey number (slip speed over load), lower at a larger one
    (m1, N1), (m2, N2) = mu(0.02, 1.0), mu(0.02, 2.0)
    assert N2 > 2 * N1 and m2 > m1
    assert mu(0.02 * N2 / N1, 2.0)[0] == pytest.approx(m1, rel=1e-6)
    assert mu(3.0, 1.0)[0] == pytest.approx((1 - r) * obj.mu_k, rel=1e-3)      # the full film
    with pytest.raises(ValueError):
        _tile_forces(ContactForms(friction="hersey", friction_a=r))
    for i in range(20):
        d = RE.draw_params("hersey_friction", np.random.default_rng(i))
        assert 0.3 <= d["share"] <= 0.6 and 0.01 <= d["v_t_m_s"] <= 0.06


def test_fresh19_hub_end_float_slides_in_its_float_and_rebounds_off_its_stops():
    dt = 2.5e-5
    wn, gap = 2 * math.pi * 300.0, 2e-4
    for e in (0.3, 0.7):
        zeta = -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)
        # thrown at a stop (a short push, then free): the linear contact's rebound e = exp(-zeta pi / sqrt(1 -
        # zeta^2)), free flight at a constant speed inside the float
        acc = np.zeros(int(0.03 / dt))
        acc[:40] = 50.0
        u, du, ddu = RE._end_float(acc, dt, gap, wn, zeta, 0.0)
        v_in = du[41]
        hit = np.flatnonzero(u > gap)
        assert len(hit) and np.allclose(du[41:hit[0]], v_in) and np.all(ddu[41:hit[0]] == 0.0)
        out = hit[-1] + 1
        back = out + 5 + np.append(np.flatnonzero(u[out + 5:] < -gap), len(u))[0]    # at the other stop
        assert -du[out + 5] / v_in == pytest.approx(e, rel=0.02) and np.allclose(du[out + 5:back], du[out + 5])
    # the bore's friction a_f: a drive within it never moves the hub; beyond it, the hub slides against it, rests on
    # its stops at the motion's turning points and stays within its float (but the stops' give)
    t = np.arange(0.0, 0.5, dt)
    w = 2 * math.pi * 10
    a_f = 0.2 * 9.81
    ddX = lambda B: -B * w * w * np.sin(w * t) * np.minimum(t / 0.1, 1.0)
    u, _, _ = RE._end_float(-ddX(0.9 * a_f / w ** 2), dt, gap, wn, 0.2, a_f)
    assert np.all(u == 0.0)
    u, du, ddu = RE._end_float(-ddX(3e-3), dt, gap, wn, 0.2, a_f)
    assert np.abs(u).max() < gap + np.abs(du).max() / wn + 3e-3 * w * w / wn ** 2     # an impact's and a push's give
    late = t > 0.2
    sn, cs = np.sin(w * t), np.cos(w * t)
    # past X's maximum its acceleration towards -x has thrown the hub onto the +x stop, where it rests (the stop's give
    # under the push within 3 %) until the acceleration turns; past the minimum onto the other
    assert np.allclose(u[late & (cs < 0) & (sn > 0.2) & (sn < 0.9)], gap, rtol=0.03)
    assert np.allclose(u[late & (cs > 0) & (sn < -0.2) & (sn > -0.9)], -gap, rtol=0.03)
    free = (np.abs(u) < gap) & (du != 0.0)
    free[1:] &= free[:-1]
    free[:-1] &= free[1:]
    assert free.sum() > 500
    assert np.allclose(ddu[free], (-ddX(3e-3) - a_f * np.sign(du))[free], atol=0.05 * a_f)
    # on the plate: the hub's slide added to X along the bar, the rest the bar's
    Xb = 3e-3 * np.sin(w * t) * np.minimum(t / 0.1, 1.0)
    th = 0.17 * np.sin(w * t) * np.minimum(t / 0.1, 1.0)
    base = RE.plate_trajectory(t, Xb, th)
    p = dict(gap_m=gap, mu_bore=0.2, f_s_hz=300.0, zeta=0.2)
    tr = RE.plate_trajectory(t, Xb, th, "hub_end_float", p)
    u, du, _ = RE._end_float(np.ascontiguousarray(-base[:, 10]), dt, gap, wn, 0.2, p["mu_bore"] * 9.81)
    assert np.array_equal(tr[:, 0], base[:, 0] + u) and np.array_equal(tr[:, 5], base[:, 5] + du)
    assert np.array_equal(tr[:, 1:5], base[:, 1:5]) and np.abs(u).max() > 0.9 * gap
    for i in range(20):
        d = RE.draw_params("hub_end_float", np.random.default_rng(i))
        e = math.exp(-d["zeta"] * math.pi / math.sqrt(1 - d["zeta"] ** 2))
        assert e == pytest.approx(d["restitution"], rel=1e-9) and 0.3 <= e <= 0.7
        assert 1e-4 <= d["gap_m"] <= 3e-4 and 0.1 <= d["mu_bore"] <= 0.3 and 300 <= d["f_s_hz"] <= 800


def test_fresh19_frame_counter_stamps_the_frames_at_their_nominal_rate():
    v = 0.05
    rt, tiles, xy = _moving_tiles(v, T=1.6)
    st0, x0, _, yaw0 = RE.observe(None, None, rt, tiles, xy, 0.1, 1.5, np.random.default_rng(4), pose_from_tiles)
    for fps, eps in ((60.0, 0.015), (120.0, -0.004)):
        p = dict(fps=fps, rate_error=eps, latency_s=0.012)
        st, x, _, yaw = RE.observe("frame_counter_pose", p, rt, tiles, xy, 0.1, 1.5, np.random.default_rng(4),
                                   pose_from_tiles)
        t_exp = x / v                                   # each frame's true exposure (the tiles move at v)
        assert np.allclose(np.diff(t_exp), 1 / (fps * (1 + eps)), rtol=1e-6)      # the camera's true rate
        assert np.allclose(st - st[0], np.arange(len(st)) / fps, atol=1e-12)      # stamped at the nominal one
        assert st[0] - t_exp[0] == pytest.approx(0.012, abs=1e-6)                 # from the first arrival
        lag = st - t_exp
        assert np.polyfit(t_exp, lag, 1)[0] == pytest.approx(eps, rel=1e-4)     # a stamp error growing as eps t
        assert np.allclose(yaw, 0.0, atol=1e-12) and len(st) == pytest.approx(1.4 * fps * (1 + eps), abs=1.5)
    assert np.allclose(x0 / v, st0, atol=1e-9)
    for i in range(20):
        d = RE.draw_params("frame_counter_pose", np.random.default_rng(i))
        assert 0.003 <= abs(d["rate_error"]) <= 0.015 and 0.005 <= d["latency_s"] <= 0.02 and d["fps"] >= 60


def test_fresh19_detect_track_tracks_scaled_increments_between_its_detections():
    from peel_ros.core.physics.layout import tile_layout

    xy, _ = tile_layout(ObjectConfig())
    rt = np.arange(0, 1.0, 1e-3)
    yaw = 2.0 * rt + 0.1 * np.sin(2 * math.pi * 10 * rt)
    c, s_ = np.cos(yaw), np.sin(yaw)
    ctr = np.column_stack([0.003 * np.sin(2 * math.pi * 10 * rt), 0.02 * rt])
    tiles = np.zeros((len(rt), len(xy), 3))
    tiles[..., 0] = c[:, None] * xy[:, 0] - s_[:, None] * xy[:, 1] + ctr[:, :1]
    tiles[..., 1] = s_[:, None] * xy[:, 0] + c[:, None] * xy[:, 1] + ctr[:, 1:]
    st0, x0, y0, ya0 = RE.observe(None, None, rt, tiles, xy, 0.1, 0.9, np.random.default_rng(2), pose_from_tiles)
    p = dict(fps=60.0, detect_hz=10.0, detect_phase=0.5, flow_gain=0.9)
    st, x, y, ya = RE.observe("detect_track_pose", p, rt, tiles, xy, 0.1, 0.9, np.random.default_rng(2),
                              pose_from_tiles)
    assert np.array_equal(st, st0)
    k = np.arange(len(st))
    det = ((k + 3) % 6 == 0) | (k == 0)             # every 6th frame (60 fps / 10 Hz), from its phase
    for got, true in ((x, x0), (y, y0), (ya, ya0)):
        assert np.allclose(got[det], true[det], atol=1e-12)                       # a detection: the pose itself
        inc, tinc = np.diff(got), np.diff(true)
        assert np.allclose(inc[~det[1:]], 0.9 * tinc[~det[1:]], atol=1e-12)     # tracked: 0.9 x each increment
    assert np.abs(ya - ya0).max() > 0.1 * 2.0 * 5 / 60                            # the yaw's drift between detections
    same = RE.observe("detect_track_pose", dict(p, flow_gain=1.0), rt, tiles, xy, 0.1, 0.9, np.random.default_rng(2),
                      pose_from_tiles)
    assert all(np.allclose(a, b, atol=1e-12) for a, b in zip(same, (st0, x0, y0, ya0)))
    for i in range(20):
        d = RE.draw_params("detect_track_pose", np.random.default_rng(i))
        assert 5 <= d["detect_hz"] <= 15 and 0.9 <= d["flow_gain"] <= 0.98 and d["fps"] in (60.0, 90.0, 120.0)


def test_fresh19_plastic_sheet_yields_beyond_its_elastic_angle_and_keeps_a_set(monkeypatch):
    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import DivergedError, _pairs, reality_params

    obj = ObjectConfig()
    xy, _ = tile_layout(obj)
    n = len(xy)
    pi, pj, e = _pairs(obj)
    k = int(np.flatnonzero(e[:, 0] == 1.0)[0])       # two tiles side by side along x
    i, j = pi[k], pj[k]
    sel = np.array([k])
    h = obj.tile_m / 2
    phi_y = 0.1
    prm = reality_params(obj, RealityNumerics(), ContactForms(bending_yield_rad=phi_y))
    assert prm[K.R_KB_YIELD] == phi_y

    def torque(th, jp):     # the joint bent about y by th (both tiles turned by -+ th / 2 about it): tile j's torque
        J = np.array([*(0.5 * (xy[i] + xy[j])), 0.01])
        pos = np.column_stack([xy, np.full(n, 0.01)])
        qa = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        for tile, ang, sg in ((i, -th / 2, -1.0), (j, th / 2, 1.0)):
            pos[tile] = J + sg * h * np.array([math.cos(ang), 0.0, -math.sin(ang)])
            qa[tile] = [math.cos(ang / 2), 0.0, math.sin(ang / 2), 0.0]
        F, T, Rt = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3))
        st = [np.zeros((4 * n, 2)), np.zeros(4 * n, np.int64), np.zeros(4 * n, np.int64), np.zeros(4 * n)]
        K.forces(pos, np.zeros((n, 3)), qa, np.zeros((n, 3)), *st, prm, pi[sel], pj[sel], np.ascontiguousarray(e[sel]),
                 np.zeros(15), F, T, Rt, np.ones(n), None, None, jp)    # (the signature the run uses)
        return T[j, 1]
    sign = torque(0.05, None) / (prm[K.R_KB] * 0.05)             # elastic (no set given): k_b th
    assert abs(sign) == pytest.approx(1.0, rel=1e-6)
    # an elastic-perfectly plastic spring: the set follows the bend where the elastic part would pass phi_y
    jp, setp = np.zeros(1), 0.0
    for th in (0.05, 0.15, 0.25, 0.1, 0.0, -0.1, -0.2, 0.0):
        setp = min(max(setp, th - phi_y), th + phi_y)
        got = torque(th, jp)
        assert got == pytest.approx(sign * prm[K.R_KB] * (th - setp), rel=1e-6, abs=1e-12), th
        assert abs(jp[0]) == pytest.approx(abs(setp), rel=1e-6, abs=1e-12)
    assert abs(torque(0.25, np.zeros(1))) == pytest.approx(prm[K.R_KB] * phi_y, rel=1e-6)   # the yield moment
    # the case's form reaches the kernel's run with a flat set for every joint; without it the elastic reality
    d = RE.draw_params("plastic_sheet", np.random.default_rng(5))
    assert contact_forms(dict(effects=[dict(form="plastic_sheet", params=d)])).bending_yield_rad == d["yield_rad"]
    seen = []
    monkeypatch.setattr(K, "run", lambda *a: seen.append(a) or -1)
    traj = _sinusoid_traj(2.0, dur=0.01)[1]
    for cf in (ContactForms(bending_yield_rad=phi_y), ContactForms()):
        with pytest.raises(DivergedError):
            simulate_reality(obj, traj, cf=cf)
    assert len(seen[0]) == 23 and np.array_equal(seen[0][22], np.zeros(len(pi))) and len(seen[1]) == 20
    for bad in (ContactForms(bending_yield_rad=-0.1), ContactForms(bending_yield_rad=0.1, bending_skin=0.3)):
        with pytest.raises(ValueError):
            reality_params(obj, RealityNumerics(), bad)
    for i in range(20):
        assert 0.08 <= RE.draw_params("plastic_sheet", np.random.default_rng(i))["yield_rad"] <= 0.2


def test_fresh19_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert SPLITS[SPLITS.index("fresh19") + 1:] == ("fresh20",)
    _check_split("fresh19", 19, {
        "feedforward_filter_servo": ("actuation", "actuation"), "viscous_gear_servo": ("actuation", "actuation"),
        "pinned_bridge_adhesion": ("adhesion", "object_dynamics"), "hersey_friction": ("friction", "object_dynamics"),
        "hub_end_float": ("plate_compliance", "object_dynamics"), "frame_counter_pose": ("sensing", "sensing"),
        "detect_track_pose": ("sensing", "sensing"), "plastic_sheet": ("outside", "object_dynamics")},
        np.random.default_rng(1919))


# ---- fresh20 --------------------------------------------------------------------------------------------------------

def test_fresh20_chord_waypoint_servo_joins_its_waypoints_by_straight_lines_without_delay():
    t, w, amps, cmd, x = _pure_x_command(1.0)
    late = t > 0.3
    hz, ph = 50.0, 0.3
    ref = RE.chord_reference(t, cmd, hz, ph)
    tk = (np.arange(-2, 60) + ph) / hz
    on = tk[(tk > t[0]) & (tk < t[-1])]
    # through every waypoint, straight between two
    assert np.allclose(np.column_stack([np.interp(on, t, ref[:, j]) for j in range(4)]), cmd(on), atol=1e-9)
    mid = 0.5 * (on[:-1] + on[1:])
    assert np.allclose(np.column_stack([np.interp(mid, t, ref[:, j]) for j in range(4)]),
                       0.5 * (cmd(on[:-1]) + cmd(on[1:])), atol=1e-9)
    # the chords' fundamental: sinc^2(w T / 2), no phase (the points known ahead); then the first-order loop
    for j in (1, 3):
        got = _phasor(t, ref[:, j], w, late) / amps[j]
        assert abs(got - (math.sin(w / (2 * hz)) / (w / (2 * hz))) ** 2) < 2e-3 and abs(np.angle(got)) < 2e-3, j
    p = dict(waypoint_hz=hz, waypoint_phase=ph, tau_s=[2e-3, 1e-3])
    q = RE.actuate("chord_waypoint_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        x_ = w / (2 * hz)
        want = (math.sin(x_) / x_) ** 2 / (1 + 1j * w * p["tau_s"][g])
        got = _phasor(t, q[:, j], w, late) / amps[j]
        assert abs(got - want) < 3e-3 and abs(got - RE.chord_H(w, hz, p["tau_s"][g])) < 3e-3, j
    # a ramp's chords are the ramp itself: only the loop's lag v tau remains
    v = 1.5
    ramp = lambda tq: np.outer(v * (tq + 0.02), np.ones(4))
    q = RE.actuate("chord_waypoint_servo", p, t, ramp)
    assert (ramp(t) - q)[-1, 1] == pytest.approx(v * 2e-3, rel=1e-3)
    assert (ramp(t) - q)[-1, 3] == pytest.approx(v * 1e-3, rel=1e-3)
    for i in range(20):
        d = RE.draw_params("chord_waypoint_servo", np.random.default_rng(i))
        assert 40 <= d["waypoint_hz"] <= 100 and all(1e-3 <= v_ <= 3e-3 for v_ in d["tau_s"])


def test_fresh20_dual_loop_servo_closes_its_position_loop_on_the_load_behind_the_gear():
    t, w, amps, cmd, x = _pure_x_command(0.6)
    late = t > 0.3
    p = dict(f_a_hz=[35.0, 90.0], f_v_ratio=[0.7, 0.9], n_p=[5.0, 6.0], inertia_ratio=[1.5, 0.8], zeta_g=[0.05, 0.03])

    def ss(p, g):   # the equations as a state space (q_m, q_m', q_l, q_l'), driven by (x, x')
        wa = 2 * math.pi * p["f_a_hz"][g]
        wv, r, z = p["f_v_ratio"][g] * wa, p["inertia_ratio"][g], p["zeta_g"][g]
        tau = p["n_p"][g] / wv
        A = np.array([[0, 1, 0, 0],
                      [-r * wa ** 2, -(1 + r) * wv - 2 * r * z * wa, r * wa ** 2 - (1 + r) * wv / tau, 2 * r * z * wa],
                      [0, 0, 0, 1],
                      [wa ** 2, 2 * z * wa, -wa ** 2, -2 * z * wa]], float)
        return A, (1 + r) * wv / tau, (1 + r) * wv
    q = RE.actuate("dual_loop_servo", p, t, cmd)
    for j, g in ((1, 0), (3, 1)):
        A, bx, bv = ss(p, g)
        H = complex(np.linalg.solve(1j * w * np.eye(4) - A, np.array([0, bx + 1j * w * bv, 0, 0]))[2])
        got = _phasor(t, q[:, j], w, late) / amps[j]
        assert abs(got - H) < 2e-3, (j, got, H)
        assert np.allclose(RE.dual_loop_matrices(p, g)[0], A)
    # the load's own encoder in the loop (two_mass_servo's is on the motor) and the velocity fed forward: no error at a
    # constant speed
    v = 0.8
    tr = -0.01 + np.arange(int(0.6 / 2.5e-5) + 1) * 2.5e-5
    ramp = lambda tq: np.outer(v * np.clip(tq, 0, None), np.ones(4))
    q = RE.actuate("dual_loop_servo", p, tr, ramp)
    assert np.abs(ramp(tr) - q)[-1].max() < 1e-6 * v
    # a rigid gear: the cascade with the velocity fed forward on the joint's whole inertia (the drive's J_m + J_l), w_v
    # (s + 1 / tau) / (s^2 + w_v (s + 1 / tau))
    stiff = dict(p, f_a_hz=[1500.0, 1500.0], f_v_ratio=[0.02, 0.02], zeta_g=[0.7, 0.7])
    q = RE.actuate("dual_loop_servo", stiff, t, cmd)
    wv = 2 * math.pi * 30.0
    tau = 5.0 / wv
    H = wv * (1j * w + 1 / tau) / (-w * w + wv * (1j * w + 1 / tau))
    assert abs(_phasor(t, q[:, 1], w, late) / amps[1] - H) < 3e-3
    # every draw stable (the load's loop is non-collocated: its gains are set against the anti-resonance)
    for i in range(200):
        d = RE.draw_params("dual_loop_servo", np.random.default_rng(i))
        assert 25 <= d["f_a_hz"][0] <= 50 and 50 <= d["f_a_hz"][1] <= 150
        assert all(0.5 <= k <= 1.0 for k in d["f_v_ratio"]) and all(4 <= n <= 8 for n in d["n_p"])
        assert all(0.5 <= r_ <= 3 for r_ in d["inertia_ratio"]) and all(0.02 <= z <= 0.1 for z in d["zeta_g"])
        for g in (0, 1):
            ev = np.linalg.eigvals(ss(d, g)[0])
            assert np.max(ev.real / np.abs(ev)) < -0.05


def _kernel_tiles(prm, n, ms=None, pf=None, mf=None):
    """n tiles (no joints) over a plate at rest through the kernel's forces with per-tile or per-point arrays: f(x, v)
    -> F (n, 3) with the weight taken out (the contact's memory carried from call to call); x[:, 2] the lower face's
    gap."""
    from peel_ros.core.reality import kernel as K

    obj = ObjectConfig()
    st = [np.zeros((4 * n, 2)), np.zeros(4 * n, np.int64), np.zeros(4 * n, np.int64), np.zeros(4 * n)]
    ms = np.ones(n) if ms is None else ms

    def f(x, v):
        x = np.array(x, float) + np.array([0.0, 0.0, obj.thickness_m / 2])
        F, T, Rt = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3))
        K.forces(x, np.array(v, float), np.tile([1.0, 0, 0, 0], (n, 1)), np.zeros((n, 3)), *st, prm,
                 np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(15), F, T, Rt, ms, None, pf,
                 None, mf)
        F[:, 2] += prm[K.R_M] * ms * 9.81
        return F
    return f


def _captured_run(monkeypatch, cf):
    """simulate_reality's call of the kernel's run for the contact forms cf (the run itself replaced)."""
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.sheet import DivergedError

    seen = []
    monkeypatch.setattr(K, "run", lambda *a: seen.append(a) or -1)
    with pytest.raises(DivergedError):
        simulate_reality(ObjectConfig(), _sinusoid_traj(2.0, dur=0.01)[1], cf=cf)
    return seen[0]


def test_fresh20_smear_patch_pulls_only_the_smeared_tiles_down(monkeypatch):
    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality import kernel as K
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import reality_params

    W = ObjectConfig().mass_kg / 52 * 9.81
    F0, h_b = 1.2 * W, 1e-4
    cf = ContactForms(adhesion="sheet_patch", adhesion_n=F0, adhesion_len_m=h_b, sheet_patch_m=(0.01, 0.0, 0.015))
    prm = reality_params(ObjectConfig(), RealityNumerics(), cf)
    assert prm[K.R_ADH_MODE] == 19
    # two tiles, the first smeared (a quarter of F0 at each of its points), the second not
    f = _kernel_tiles(prm, 2, pf=np.repeat([0.25 * F0, 0.0], 4))
    for gap in (5e-6, 0.5 * h_b, 0.99 * h_b):
        Fz = f([[0.0, 0.0, gap], [0.02, 0.0, gap]], np.zeros((2, 3)))[:, 2]
        assert Fz[0] == pytest.approx(-F0, rel=1e-9) and Fz[1] == 0.0, gap
    assert np.all(f([[0.0, 0.0, 1.01 * h_b], [0.02, 0.0, 1.01 * h_b]], np.zeros((2, 3)))[:, 2] == 0.0)
    # touching: the pull adds to the load the contact carries
    f0 = _kernel_tiles(reality_params(ObjectConfig(), RealityNumerics(), ContactForms()), 2)
    on = [[0.0, 0.0, -1e-5], [0.02, 0.0, -1e-5]]
    d = f(on, np.zeros((2, 3)))[:, 2] - f0(on, np.zeros((2, 3)))[:, 2]
    assert d[0] == pytest.approx(-F0, rel=1e-9) and d[1] == 0.0
    # the whole sheet: the tiles whose centres lie in the smear's disc (the sheet's frame) pull, none elsewhere
    xy, _ = tile_layout(ObjectConfig())
    c = xy - xy.mean(axis=0)
    a = _captured_run(monkeypatch, cf)
    inside = np.hypot(c[:, 0] - 0.01, c[:, 1]) <= 0.015
    assert 3 <= inside.sum() <= 12 and len(a) == 22 and a[20] is None
    assert np.array_equal(a[21], np.repeat(np.where(inside, 0.25 * F0, 0.0), 4))
    dr = RE.draw_params("smear_patch_adhesion", np.random.default_rng(3))
    got = contact_forms(dict(effects=[dict(form="smear_patch_adhesion", params=dr)]))
    assert got.adhesion == "sheet_patch" and got.sheet_patch_m == (*dr["centre_m"], dr["radius_m"])
    with pytest.raises(ValueError):
        reality_params(ObjectConfig(), RealityNumerics(), ContactForms(adhesion="sheet_patch", adhesion_n=F0,
                                                                       adhesion_len_m=h_b))
    for i in range(20):
        dr = RE.draw_params("smear_patch_adhesion", np.random.default_rng(i))
        assert 0.5 <= dr["force_n"] / RE.TILE_WEIGHT_N <= 2 and 5e-5 <= dr["length_m"] <= 3e-4
        assert 0.012 <= dr["radius_m"] <= 0.022 and math.hypot(*dr["centre_m"]) <= 0.015


def test_fresh20_oily_patch_lowers_the_friction_of_its_own_tiles(monkeypatch):
    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import reality_params

    obj = ObjectConfig()
    prm = reality_params(obj, RealityNumerics(), ContactForms())
    fac = 0.55
    f = _kernel_tiles(prm, 2, mf=np.array([fac, 1.0]))
    f0 = _kernel_tiles(prm, 2)
    press = [[0.0, 0.0, -1.5e-5], [0.02, 0.0, -1.5e-5]]
    for fn in (f, f0):
        fn(press, np.zeros((2, 3)))
    # sliding: mu_k f on the oily tile, mu_k on the other
    for fn, want in ((f, (fac, 1.0)), (f0, (1.0, 1.0))):
        F = fn([[1e-3, 0.0, -1.5e-5], [0.021, 0.0, -1.5e-5]], [[0.05, 0.0, 0.0], [0.05, 0.0, 0.0]])
        assert np.allclose(-F[:, 0] / F[:, 2], obj.mu_k * np.array(want), rtol=1e-6)
    # sticking: the stick spring's force held until mu_s f of the load (the cap), then sliding
    g = _kernel_tiles(prm, 1, mf=np.array([fac]))
    g([[0.0, 0.0, -1.5e-5]], np.zeros((1, 3)))
    N = g([[0.0, 0.0, -1.5e-5]], np.zeros((1, 3)))[0, 2]
    kt = prm[RE_K().R_KT]
    dx_cap = fac * obj.mu_s * N / (4 * kt)   # the displacement at which each point's stick spring reaches its cap
    F = g([[0.9 * dx_cap, 0.0, -1.5e-5]], np.zeros((1, 3)))
    assert -F[0, 0] == pytest.approx(4 * kt * 0.9 * dx_cap, rel=1e-6)
    F = g([[1.2 * dx_cap, 0.0, -1.5e-5]], np.zeros((1, 3)))
    assert -F[0, 0] / F[0, 2] == pytest.approx(fac * obj.mu_k, rel=1e-6)
    # the whole sheet: its tiles in the patch's disc (the sheet's frame) at the factor, the run given them
    xy, _ = tile_layout(obj)
    c = xy - xy.mean(axis=0)
    cf = ContactForms(oil_patch_m=(0.0, -0.01, 0.018), oil_factor=fac)
    a = _captured_run(monkeypatch, cf)
    inside = np.hypot(c[:, 0], c[:, 1] + 0.01) <= 0.018
    assert len(a) == 24 and a[20] is None and a[21] is None and a[22] is None and 5 <= inside.sum() <= 20
    assert np.array_equal(a[23], np.where(inside, fac, 1.0))
    assert len(_captured_run(monkeypatch, ContactForms())) == 20
    dr = RE.draw_params("oily_patch_friction", np.random.default_rng(4))
    got = contact_forms(dict(effects=[dict(form="oily_patch_friction", params=dr)]))
    assert got.oil_factor == dr["factor"] and got.oil_patch_m == (*dr["centre_m"], dr["radius_m"])
    for i in range(20):
        dr = RE.draw_params("oily_patch_friction", np.random.default_rng(i))
        assert 0.4 <= dr["factor"] <= 0.7 and 0.012 <= dr["radius_m"] <= 0.022 and math.hypot(*dr["centre_m"]) <= 0.015


def RE_K():
    from peel_ros.core.reality import kernel as K
    return K


def test_fresh20_coupling_torsion_chain_twists_the_plate_through_two_modes_in_series():
    dt = 2.5e-5
    t = -0.05 + np.arange(int(1.2 / dt)) * dt
    w = 2 * math.pi * 11.0
    th = -0.17 * envelope(t, 0.2, 100.0) * np.sin(w * t)
    X = 3e-3 * envelope(t, 0.2, 100.0) * np.sin(w * t)
    base = RE.plate_trajectory(t, X, th)
    p = dict(f_c_hz=28.0, f_b_hz=60.0, inertia_ratio=0.6, zeta_c=0.1, zeta_b=0.02)
    tr = RE.plate_trajectory(t, X, th, "coupling_torsion_chain", p)
    # the chain from its inertias and springs: I1 = r, I2 = 1, k1 = w_c^2 (1 + r), k2 = w_b^2, c1 = 2 zeta_c w_c (1 +
    # r), c2 = 2 zeta_b w_b; absolute angles, the motor (joint) side driven: the plate's twist over the joint's roll
    r, wc, wb = 0.6, 2 * math.pi * 28.0, 2 * math.pi * 60.0
    k1, k2, c1, c2 = wc * wc * (1 + r), wb * wb, 2 * 0.1 * wc * (1 + r), 2 * 0.02 * wb
    s = 1j * w
    Z = np.array([[r * s * s + k1 + k2 + (c1 + c2) * s, -(k2 + c2 * s)], [-(k2 + c2 * s), s * s + k2 + c2 * s]])
    hub, plate = np.linalg.solve(Z, np.array([k1 + c1 * s, 0.0]))     # absolute angles per unit joint angle
    late = t > 0.8
    assert abs(_ratio(t, tr[:, 3], th, w, t_from=0.8) - plate) < 2e-3 * abs(plate)
    assert abs(plate) > 1.05
    assert np.array_equal(tr[:, :3], base[:, :3]) and np.array_equal(tr[:, 4], base[:, 4])
    mid = late & (t < t[-1] - 0.01)
    assert np.allclose(tr[mid, 13], np.gradient(np.gradient(tr[:, 3], dt), dt)[mid], atol=0.02 * np.abs(tr[mid, 13]).max())
    # a bar much stiffer than the coupling: one mode, torsion_kv's, at w_c with zeta_c
    one = RE.plate_trajectory(t, X, th, "coupling_torsion_chain", dict(p, f_b_hz=3000.0, zeta_b=0.3))
    kv = RE.plate_trajectory(t, X, th, "torsion_kv", dict(f_c_hz=28.0, zeta=0.1))
    assert np.abs(one[late, 3] - kv[late, 3]).max() < 0.01 * np.abs(kv[late, 3] - th[late]).max()
    # the chain's two modes: below the coupling's own frequency and above the bar's
    lam = np.linalg.eigvals(RE.coupling_chain_matrices(dict(p, zeta_c=0.0, zeta_b=0.0))[0])
    f_modes = np.sort(np.sqrt(lam.real)) / (2 * math.pi)
    assert f_modes[0] < 28.0 and f_modes[1] > 60.0
    for i in range(20):
        d = RE.draw_params("coupling_torsion_chain", np.random.default_rng(i))
        assert 28 <= d["f_c_hz"] <= 45 and 60 <= d["f_b_hz"] <= 100 and 0.3 <= d["inertia_ratio"] <= 1
        assert 0.05 <= d["zeta_c"] <= 0.15 and 0.01 <= d["zeta_b"] <= 0.04


def test_fresh20_camera_mount_sway_shifts_the_pose_by_its_mounts_response_to_the_recoil():
    rt, tiles, xy = _moving_tiles(0.0, T=1.6)
    dt = 2.5e-5
    tp = -0.05 + np.arange(int(1.7 / dt)) * dt
    w = 2 * math.pi * 12.0
    Xp = 3e-3 * envelope(tp, 0.2, 100.0) * np.sin(w * tp)
    plate = (tp, Xp, np.zeros_like(tp))
    st0, x0, y0, ya0 = RE.observe(None, None, rt, tiles, xy, 0.1, 1.5, np.random.default_rng(6), pose_from_tiles)
    p = dict(fps=60.0, f_m_hz=22.0, zeta=0.03, kappa=0.2)
    st, x, y, ya = RE.observe("camera_mount_sway", p, rt, tiles, xy, 0.1, 1.5, np.random.default_rng(6),
                              pose_from_tiles, plate=plate)
    assert np.array_equal(st, st0) and np.array_equal(y, y0) and np.array_equal(ya, ya0)
    # the mount's steady response to kappa X'': U / X = -kappa w^2 / (w_m^2 - w^2 + 2 i zeta w_m w); the scene is seen
    # shifted against it
    wm = 2 * math.pi * 22.0
    H = -0.2 * w * w / (wm * wm - w * w + 2j * 0.03 * wm * w)
    late = st > 0.9
    got = _phasor(st, x - x0, w, late) / 3e-3
    assert abs(got + H) < 0.01 * abs(H)
    # an independent integration (scipy's lsim of kappa s^2 / (s^2 + 2 zeta w_m s + w_m^2) on X)
    from scipy import signal

    _, u, _ = signal.lsim(([0.2, 0.0, 0.0], [1.0, 2 * 0.03 * wm, wm * wm]), Xp, tp - tp[0])
    assert np.allclose(x0 - x, np.interp(st, tp, u), atol=2e-3 * np.abs(u).max())
    same = RE.observe("camera_mount_sway", dict(p, kappa=0.0), rt, tiles, xy, 0.1, 1.5, np.random.default_rng(6),
                      pose_from_tiles, plate=plate)
    assert all(np.array_equal(a, b) for a, b in zip(same, (st0, x0, y0, ya0)))
    for i in range(20):
        d = RE.draw_params("camera_mount_sway", np.random.default_rng(i))
        assert 18 <= d["f_m_hz"] <= 30 and 0.01 <= d["zeta"] <= 0.05 and 0.1 <= d["kappa"] <= 0.25
        assert d["fps"] in (60.0, 90.0, 120.0)


def test_fresh20_oblique_view_foreshortens_the_plate_along_its_tilt():
    from peel_ros.core.physics.layout import tile_layout

    xy, _ = tile_layout(ObjectConfig())
    xy = xy - xy.mean(axis=0)
    rt = np.arange(0, 1.0, 1e-3)
    psi = 3.0 * rt + 0.2
    c, s_ = np.cos(psi), np.sin(psi)
    ctr = np.column_stack([0.004 * np.sin(2 * math.pi * 10 * rt), 0.002 + 0.001 * rt])
    tiles = np.zeros((len(rt), len(xy), 3))
    tiles[..., 0] = c[:, None] * xy[:, 0] - s_[:, None] * xy[:, 1] + ctr[:, :1]
    tiles[..., 1] = s_[:, None] * xy[:, 0] + c[:, None] * xy[:, 1] + ctr[:, 1:]
    st0, x0, y0, ya0 = RE.observe(None, None, rt, tiles, xy, 0.1, 0.9, np.random.default_rng(8), pose_from_tiles)
    for tilt, az in ((20.0, 0.0), (15.0, 1.1)):
        p = dict(fps=60.0, tilt_deg=tilt, azimuth_rad=az)
        st, x, y, ya = RE.observe("oblique_view_pose", p, rt, tiles, xy, 0.1, 0.9, np.random.default_rng(8),
                                  pose_from_tiles)
        assert np.array_equal(st, st0)
        # the map: cos(tilt) along the azimuth, 1 across
        k, ca, sa = math.cos(math.radians(tilt)), math.cos(az), math.sin(az)
        M = np.array([[ca * ca * k + sa * sa, ca * sa * (k - 1)], [ca * sa * (k - 1), sa * sa * k + ca * ca]])
        assert np.allclose(RE.oblique_map(p), M, atol=1e-12)
        # the layout's second moments are isotropic (a square grid in a disc): the centre seen at M c, the yaw the
        # rotation part of M R(psi), atan2(N21 - N12, N11 + N22): for a symmetric M the sheet's own angle
        pos = M @ np.vstack([x0, y0])
        assert np.allclose(x, pos[0], atol=1e-9) and np.allclose(y, pos[1], atol=1e-9)
        cs, sn = np.cos(ya0), np.sin(ya0)
        N = np.einsum("ij,jkf->ikf", M, np.array([[cs, -sn], [sn, cs]]))
        want = np.unwrap(np.arctan2(N[1, 0] - N[0, 1], N[0, 0] + N[1, 1]))
        assert np.allclose(ya, want, atol=1e-9)
        assert np.allclose(ya, ya0, atol=1e-9)
        # the sheet's offset seen short along the azimuth only
        d = np.vstack([x - x0, y - y0])
        along = np.array([ca, sa]) @ np.vstack([x0, y0])
        assert np.allclose(np.array([ca, sa]) @ d, (k - 1) * along, atol=1e-12)
        assert np.allclose(np.array([-sa, ca]) @ d, 0.0, atol=1e-12) and np.abs(along).max() > 3e-3
    same = RE.observe("oblique_view_pose", dict(fps=60.0, tilt_deg=0.0, azimuth_rad=0.4), rt, tiles, xy, 0.1, 0.9,
                      np.random.default_rng(8), pose_from_tiles)
    assert all(np.allclose(a, b, atol=1e-12) for a, b in zip(same, (st0, x0, y0, ya0)))
    for i in range(20):
        d = RE.draw_params("oblique_view_pose", np.random.default_rng(i))
        assert 10 <= d["tilt_deg"] <= 25 and 0 <= d["azimuth_rad"] <= 2 * math.pi and d["fps"] in (60.0, 90.0, 120.0)


def test_fresh20_topped_sheet_carries_the_toppings_mass_on_the_tiles_under_it(monkeypatch):
    from peel_ros.core.physics.layout import tile_layout
    from peel_ros.core.reality.cases import contact_forms
    from peel_ros.core.reality.sheet import reality_params

    obj = ObjectConfig()
    xy, _ = tile_layout(obj)
    c = xy - xy.mean(axis=0)
    m_t, ctr, rad = 3e-3, (0.012, -0.006), 0.014
    cf = ContactForms(topping=(m_t, *ctr, rad))
    a = _captured_run(monkeypatch, cf)
    ms, prm = a[19], a[8]
    under = np.hypot(c[:, 0] - ctr[0], c[:, 1] - ctr[1]) <= rad
    assert 4 <= under.sum() <= 12 and len(a) == 20
    # the mass: the sheet's plus the topping's, the topping's evenly on the tiles under it, its centre of mass there
    tile_kg = obj.mass_kg / 52
    assert np.allclose(ms[~under], 1.0) and np.allclose(ms[under], 1.0 + m_t / (under.sum() * tile_kg))
    assert ms.sum() * tile_kg == pytest.approx(obj.mass_kg + m_t, rel=1e-12)
    com = (ms[:, None] * c).sum(axis=0) / ms.sum()
    assert np.allclose(com, m_t * c[under].mean(axis=0) / (obj.mass_kg + m_t), atol=1e-12)
    # each tile laid at its own static overlap (the run's initial heights)
    z = a[0][:, 2] - a[0][:, 2].max()
    a0 = (tile_kg * ms * 9.81 / obj.k_contact_si) ** (1.0 / obj.contact_exponent)
    assert np.allclose(z, -(a0 - a0.min()), atol=1e-12)
    # the kernel's gravity on them: the whole weight (tiles held off the plate)
    f = _kernel_tiles(reality_params(obj, RealityNumerics(), cf), 52, ms=ms)
    from peel_ros.core.reality import kernel as K

    F = f(np.column_stack([c, np.full(52, 1e-3)]), np.zeros((52, 3)))   # (the weight taken out again)
    assert np.allclose(F, 0.0)
    assert np.sum(-prm[K.R_M] * ms * 9.81) == pytest.approx(-(obj.mass_kg + m_t) * 9.81, rel=1e-12)
    dr = RE.draw_params("topped_sheet", np.random.default_rng(2))
    got = contact_forms(dict(effects=[dict(form="topped_sheet", params=dr)]))
    assert got.topping == (dr["mass_kg"], *dr["centre_m"], dr["radius_m"])
    for i in range(20):
        dr = RE.draw_params("topped_sheet", np.random.default_rng(i))
        assert 1e-3 <= dr["mass_kg"] <= 3e-3 and 0.012 <= dr["radius_m"] <= 0.018
        assert math.hypot(*dr["centre_m"]) <= 0.01


def test_fresh20_split_its_cases_and_a_short_run_of_every_form():
    from peel_ros.core.reality import SPLITS

    assert SPLITS[-1] == "fresh20"
    _check_split("fresh20", 20, {
        "chord_waypoint_servo": ("actuation", "actuation"), "dual_loop_servo": ("actuation", "actuation"),
        "smear_patch_adhesion": ("adhesion", "object_dynamics"), "oily_patch_friction": ("friction", "object_dynamics"),
        "coupling_torsion_chain": ("plate_compliance", "object_dynamics"),
        "camera_mount_sway": ("sensing", "sensing"), "oblique_view_pose": ("sensing", "sensing"),
        "topped_sheet": ("outside", "object_dynamics")}, np.random.default_rng(2020))
