"""Sheet-on-plate physics: the paper's laws hold, the integrator is sound, bad input is named.

Short simulated times keep this file fast; the long runs and the paper comparisons live in bench/.
"""
import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from peel_ros.config import ConfigError, from_dict, load_yaml
from peel_ros.core.physics.layout import tile_layout
from peel_ros.core.physics.params import ObjectConfig, PlateMotion, SheetEffects, SimConfig, load_object
from peel_ros.core.physics.sheet import DivergenceError, PlateState, SheetSim, plate_state_sinusoid, resting_overlap_m
from peel_ros.core.physics.simulation import simulate

CHEESE = ObjectConfig()
QUIET = replace(SimConfig(), perturb_position_mm=0.0, perturb_yaw_deg=0.0)
STILL = PlateMotion(amplitude_deg=0.0, linear_amplitude_mm=0.0)


def _incline(beta_deg):
    b = math.radians(beta_deg)
    R = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
    return PlateState(rotation=R)


SMALL = replace(CHEESE, radius_mm=7.5, mass_g=4 * CHEESE.mass_g / 52, mark_tiles=())  # 2 x 2 tiles


# ---- model and configuration -------------------------------------------------------------------------------

def test_cheese_has_52_tiles_of_the_paper():
    xy, mark = tile_layout(CHEESE)
    assert len(xy) == 52
    assert set(np.round(np.abs(xy).ravel() * 1e3, 6)) == {5.0, 15.0, 25.0, 35.0}
    assert 0 < mark.sum() < 52
    assert load_object("cheese") == CHEESE  # config/objects/cheese.yaml holds the paper's values


def test_unit_conversions_follow_the_paper():
    assert CHEESE.k_b_si == pytest.approx(2.72e-3 * 1e-3 * 180 / math.pi)
    assert CHEESE.k_c_si == pytest.approx(790.0)
    assert CHEESE.c_c_si == pytest.approx(0.49)
    # eq. (1) with a in mm and f in N: 1 mm of overlap gives 11.86 N
    assert CHEESE.k_contact_si * (1e-3) ** CHEESE.contact_exponent == pytest.approx(11.86)


@pytest.mark.parametrize("data,field", [
    ({"mass_g": -1.0}, "mass_g"),
    ({"mu_k": 0.9}, "mu_k"),
    ({"k_b_nmm_per_deg": float("nan")}, "k_b_nmm_per_deg"),
    ({"thickness_mm": "thin"}, "thickness_mm"),
    ({"radius_mn": 40.0}, "radius_mn"),
])
def test_bad_object_config_names_the_field(data, field):
    with pytest.raises(ConfigError, match=field):
        from_dict(ObjectConfig, data, where="test.yaml")


def test_yaml_with_a_typo_is_rejected(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("dt_s: 2.0e-5\nduraton_s: 3.0\n")
    with pytest.raises(ConfigError, match="duraton_s"):
        load_yaml(SimConfig, p)
    with pytest.raises(ConfigError, match="output_dt_s"):
        SimConfig(dt_s=3e-5, output_dt_s=1e-3)


@pytest.mark.parametrize("argv,needle", [
    (["simulate", "--ratio", "0"], "--ratio"),
    (["simulate", "--object", "banana"], "--object"),
    (["simulate", "--amplitude-deg", "-3"], "--amplitude-deg"),
    (["sweep", "--ratios", "1:x", "--out", "/tmp/peel-never"], "--ratios"),
])
def test_cli_bad_input_is_one_clear_line(argv, needle):
    r = subprocess.run([sys.executable, "-m", "peel_ros.cli", *argv], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert needle in r.stderr and "Traceback" not in r.stderr


# ---- the paper's contact and friction laws ----------------------------------------------------------------

def test_resting_sheet_sits_at_the_eq1_overlap_and_stays_put():
    s = SheetSim(CHEESE, QUIET)
    s.step_sinusoid(STILL, 300)
    loc = s.tiles_in_plate()
    a = CHEESE.thickness_m / 2 - loc[:, 2]
    m = CHEESE.mass_kg / 52
    # k a^2.2 = m g per tile (eq. 1 at rest)
    assert np.allclose(CHEESE.k_contact_si * a ** 2.2, m * 9.81, rtol=1e-3)
    assert a.mean() == pytest.approx(resting_overlap_m(CHEESE), rel=1e-3)
    x, y, yaw = s.object_pose_in_plate()
    assert math.hypot(x, y) < 1e-9 and abs(yaw) < 1e-9
    assert s.phase_flags()[2] == 52


@pytest.mark.parametrize("beta_deg", [20.0, 35.0, 36.5])
def test_tile_sticks_below_atan_mu_s(beta_deg):
    p = _incline(beta_deg)
    s = SheetSim(SMALL, QUIET, plate=p)
    for _ in range(300):
        s.step_plate(p, p, 1e-3)
    assert abs(s.tiles_in_plate()[:, 1].mean()) < 1e-8  # no creep at all


@pytest.mark.parametrize("beta_deg", [37.5, 45.0, 60.0])
def test_tile_slides_with_mu_k_above_atan_mu_s(beta_deg):
    p = _incline(beta_deg)
    s = SheetSim(SMALL, QUIET, plate=p)
    ys = []
    for _ in range(100):
        s.step_plate(p, p, 1e-3)
        ys.append(s.tiles_in_plate()[:, 1].mean())
    t = np.arange(1, 101) * 1e-3
    acc = 2 * np.polyfit(t[20:], np.array(ys)[20:], 2)[0]
    b = math.radians(beta_deg)
    assert acc == pytest.approx(-9.81 * (math.sin(b) - 0.4 * math.cos(b)), rel=2e-3)


@pytest.mark.parametrize("load,sticks", [(True, True), (False, False)])
def test_adhesion_load_form_loads_the_friction_derjaguin(load, sticks):
    """Load form: the pull A acts on the touching tile, so the contact carries m g cos b + A and static friction
    holds up to mu_s (m g cos b + A) (Derjaguin). On a 45 deg incline (tan 45 > mu_s 0.75) with A = m g:
    0.75 (0.707 + 1) m g = 1.28 m g > m g sin 45 = 0.707 m g, so it sticks; the tensile-cap form slides."""
    w = SMALL.mass_kg / 4 * 9.81
    p = _incline(45.0)
    s = SheetSim(SMALL, QUIET, plate=p, effects=SheetEffects(adhesion_n=w, adhesion_load=load))
    for _ in range(200):
        s.step_plate(p, p, 1e-3)
    creep = abs(s.tiles_in_plate()[:, 1].mean())
    assert (creep < 1e-7) == sticks, creep
    # the contact now carries weight + pull: its overlap is eq. (1)'s for m g cos b + A
    if load:
        a = SMALL.thickness_m / 2 - s.tiles_in_plate()[:, 2]
        assert np.allclose(SMALL.k_contact_si * a ** 2.2, w * math.cos(math.radians(45)) + w, rtol=2e-3)


def test_adhesion_load_form_is_refused_off_the_node_contact():
    with pytest.raises(ValueError, match="adhesion_load"):
        SheetSim(SMALL, replace(QUIET, contact_point="corners"), effects=SheetEffects(adhesion_n=1e-3, adhesion_load=True))


def _drop_away(s, steps=40):
    """Step the sheet while the plate drops away at 3 g (1 ms steps); yields after each step."""
    for k in range(steps):
        t0, t1 = k * 1e-3, (k + 1) * 1e-3
        pa = PlateState(position=np.array([0, 0, -0.5 * 30 * t0 ** 2]), velocity=np.array([0, 0, -30 * t0]),
                        acceleration=np.array([0, 0, -30.0]))
        pb = PlateState(position=np.array([0, 0, -0.5 * 30 * t1 ** 2]), velocity=np.array([0, 0, -30 * t1]),
                        acceleration=np.array([0, 0, -30.0]))
        s.step_plate(pa, pb, 1e-3)
        yield k


def test_contact_never_pulls_without_adhesion_and_pulls_with_it():
    """Eq. (1) is clamped at f >= 0; the adhesion effect (gap library) lets it pull, bounded."""
    for adh, expect_pull in ((0.0, False), (2e-2, True)):  # 2e-2 N > the 5.3e-3 N a tile needs at 3 g
        s = SheetSim(SMALL, QUIET, effects=SheetEffects(adhesion_n=adh))
        pulled = False
        for _ in _drop_away(s):  # the plate drops away at 3 g: the tiles must leave it unless adhesion holds them
            f, _ = s.plate_reaction()
            pulled |= f[2] > 1e-6  # the sheet pulls the plate up
        assert pulled == expect_pull
        assert (s.tiles_in_plate()[:, 2].mean() > SMALL.thickness_m) == (not expect_pull)


def test_squeeze_film_resists_separation_and_fades_with_the_gap():
    """Film form of air drag: -c exp(-gap / range) v_n on the plate-relative normal velocity. With the plate
    dropping away at 3 g, the film pulls the tiles after it (the plate feels a pull, like adhesion) but, unlike
    adhesion, only while they separate, and it fades within a few ranges: the tiles still leave the plate."""
    out = {}
    for c in (0.0, 0.3):
        s = SheetSim(SMALL, QUIET, effects=SheetEffects(film_n_s_per_m=c, film_range_m=1e-4))
        pulled, gaps = False, []
        for _ in _drop_away(s):
            f, _ = s.plate_reaction()
            pulled |= f[2] > 1e-6
            gaps.append(s.tiles_in_plate()[:, 2].mean() - SMALL.thickness_m / 2)
        out[c] = (pulled, np.array(gaps))
    assert not out[0.0][0] and out[0.3][0]
    g0, g1 = out[0.0][1], out[0.3][1]
    assert g1[10] < g0[10]                # held back while close to the plate
    assert g1[-1] > 8 * 1e-4              # ... and gone beyond a few ranges: the tiles leave anyway
    assert np.all(np.diff(g1[5:]) > 0)


# ---- integrator: determinism, independence, modes, convergence -----------------------------------------------

def test_same_seed_same_result_and_instances_independent():
    m = PlateMotion(omega_p_rad_s=16 * math.pi)
    a, b = SheetSim(CHEESE, SimConfig(), seed=3), SheetSim(CHEESE, SimConfig(), seed=3)
    c = SheetSim(CHEESE, SimConfig(), seed=4)
    for _ in range(150):  # interleaved: one instance must not disturb the other
        a.step_sinusoid(m, 1)
        c.step_sinusoid(m, 1)
        b.step_sinusoid(m, 1)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.q, b.q)
    assert not np.allclose(a.x, c.x)


def _qmul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def test_compiled_observation_equals_the_numpy_forms():
    """SheetSim.observe (one compiled call per recorded sample) gives what tiles_in_plate, object_pose_in_plate
    (unwrapped through +-180 deg) and object_normal_z give: on a tilted, moving plate, with the sheet bent and
    then turned about the plate normal in 40 deg steps through 480 deg."""
    m = PlateMotion(omega_p_rad_s=16 * math.pi)
    a, b = SheetSim(CHEESE, SimConfig(), seed=5), SheetSim(CHEESE, SimConfig(), seed=5)
    for _ in range(600):  # shaken until the plate is tilted by more than 3 deg
        a.step_sinusoid(m, 1)
        b.step_sinusoid(m, 1)
        Rp, pp = a.plate.rotation, a.plate.position
        if a.time_s > 0.2 and abs(math.degrees(math.atan2(Rp[2, 1], Rp[1, 1]))) > 3.0:
            break
    assert abs(math.degrees(math.atan2(Rp[2, 1], Rp[1, 1]))) > 3.0
    turn = math.radians(40.0)
    n = Rp[:, 2]
    c, s_ = math.cos(turn), math.sin(turn)
    K_ = np.array([[0, -n[2], n[1]], [n[2], 0, -n[0]], [-n[1], n[0], 0]])
    R_turn = np.eye(3) + s_ * K_ + (1 - c) * K_ @ K_   # Rodrigues: 40 deg about the plate normal
    q_turn = np.concatenate([[math.cos(turn / 2)], math.sin(turn / 2) * n])
    yaws = []
    for _ in range(12):
        loc, pose, nz = a.observe()
        assert np.allclose(loc, b.tiles_in_plate(), rtol=0, atol=1e-15)
        assert np.allclose(pose, b.object_pose_in_plate(), rtol=0, atol=1e-12)
        assert nz == pytest.approx(b.object_normal_z(), abs=1e-12) and 0.5 < nz < 1.0
        yaws.append(pose[2])
        for sh in (a, b):
            sh.x = np.ascontiguousarray((sh.x - pp) @ R_turn.T + pp)
            sh.q = np.ascontiguousarray([_qmul(q_turn, q) for q in sh.q])
    assert np.allclose(np.diff(yaws), turn, atol=1e-9)  # unwrapped past +-180 deg, as the NumPy form


def test_step_plate_matches_the_analytic_plate_motion():
    """Driving the sheet by sampled plate states (the arm path) agrees with the analytic eqs. (10)-(11) path."""
    m = PlateMotion(omega_p_rad_s=16 * math.pi)
    a, b = SheetSim(CHEESE, QUIET), SheetSim(CHEESE, QUIET)
    for k in range(200):
        a.step_sinusoid(m, 1)
        b.step_plate(plate_state_sinusoid(m, k * 1e-3), plate_state_sinusoid(m, (k + 1) * 1e-3), 1e-3)
    assert np.abs(a.x - b.x).max() < 2e-4  # 0.2 mm after 0.2 s of 8 Hz shaking
    assert abs(a.object_pose_in_plate()[2] - b.object_pose_in_plate()[2]) < math.radians(1.0)


def test_omega_n_of_the_cheese_model_is_the_papers_within_20_percent():
    from peel_ros.core.physics.modal import modal_analysis, modal_omega_n, ringdown_omega_n

    wn = modal_omega_n(CHEESE)
    assert abs(wn / (10 * math.pi) - 1) < 0.20
    # the time-domain ring-down of the free sheet measures the same frequency
    assert ringdown_omega_n(CHEESE, duration_s=0.8) == pytest.approx(wn, rel=0.02)
    # omega_n ~ sqrt(k_b) (how the Fig. 13 variants are made)
    stiff = CHEESE.with_omega_n(10 * math.pi, 33 * math.pi)
    assert modal_omega_n(stiff) == pytest.approx(wn * 3.3, rel=0.02)
    w, _, share = modal_analysis(CHEESE)
    assert np.sum(w < 1e-3 * w.max()) >= 6  # 6 rigid-body modes (+ free-torsion mechanisms)


def test_divergence_is_reported_not_returned_as_a_number():
    bad = replace(SimConfig(), dt_s=1e-3, output_dt_s=1e-3, duration_s=0.5, settle_s=0.1, stop_on_failure=False)
    with pytest.raises(DivergenceError):
        s = SheetSim(CHEESE, bad)
        s.step_sinusoid(PlateMotion(), 500)
    r = simulate(CHEESE, PlateMotion(), bad)
    assert r.phase == "diverged" and r.omega_b_deg_s is None and r.failed


def test_halving_dt_keeps_omega_b_within_5_percent():
    m = PlateMotion(omega_p_rad_s=16 * math.pi)
    base = replace(SimConfig(), duration_s=1.2, settle_s=0.4)
    r1 = simulate(CHEESE, m, base)
    r2 = simulate(CHEESE, m, replace(base, dt_s=base.dt_s / 2))
    assert r1.omega_b_deg_s > 20
    assert abs(r2.omega_b_deg_s / r1.omega_b_deg_s - 1) < 0.05
    assert abs(r2.omega_b_window_deg_s / r1.omega_b_window_deg_s - 1) < 0.05  # the pre-failure measure too


def test_rigid_directions_do_not_matter():
    """The joint's shear/yaw directions are 'rigid' in the paper; our stiff springs: 3x stiffer, same answer."""
    m = PlateMotion(omega_p_rad_s=16 * math.pi)
    base = replace(SimConfig(), duration_s=1.2, settle_s=0.4)
    r1 = simulate(CHEESE, m, base)
    r2 = simulate(replace(CHEESE, shear_stiffness_factor=30.0), m, replace(base, dt_s=1e-5))
    assert abs(r2.omega_b_deg_s / r1.omega_b_deg_s - 1) < 0.05


# ---- behaviour the paper reports ----------------------------------------------------------------------------

def test_phase_goes_sliding_to_walking_or_running_as_the_ratio_rises():
    cfg = replace(SimConfig(), duration_s=1.5, settle_s=0.5)
    low = simulate(CHEESE, PlateMotion(omega_p_rad_s=1.2 * 10 * math.pi), cfg)
    high = simulate(CHEESE, PlateMotion(omega_p_rad_s=2.4 * 10 * math.pi), cfg)
    assert low.phase == "sliding" and not low.failed
    assert high.phase_fractions["running"] > 0.5 or high.phase in ("running", "failure")
    assert abs(high.omega_b_deg_s) > 5 * abs(low.omega_b_deg_s)


def test_rigid_disk_keeps_full_contact_and_is_slower_than_the_cheese():
    """Paper III: rigid disk at A_p = 16 deg, X = 2 sin(14 pi t) mm: slow rotation, full contact (sliding)."""
    m = PlateMotion(amplitude_deg=16.0, linear_amplitude_mm=2.0, omega_p_rad_s=14 * math.pi)
    cfg = replace(SimConfig(), duration_s=1.5, settle_s=0.5)
    rigid = simulate(load_object("rigid"), m, replace(cfg, dt_s=1e-5))
    cheese = simulate(CHEESE, m, cfg)
    # "full contact" as the paper's photos can show it: both halves touch at every instant (sliding) and nothing
    # lifts visibly. Strictly, ~20% of the tiles unload at times: following 540 rad/s^2 takes a torque (2.9e-3 N m)
    # above what a pressure that stays >= 0 everywhere can give (N R / 4 = 1.3e-3 N m), so the light edge rocks.
    assert rigid.phase == "sliding" and rigid.phase_fractions["sliding"] == 1.0 and not rigid.failed
    assert rigid.max_height_mm < 0.5 and rigid.contact_fraction > 0.7
    assert abs(cheese.omega_b_deg_s) > abs(rigid.omega_b_deg_s)


# ---- what a run measures: per cycle, before the failure, the kinds of failure, the wander ---------------------

def test_per_cycle_omega_b_of_a_kinematically_rotating_object_is_its_rate():
    """The tiles turned rigidly at 600 deg/s (through +-180 deg several times) with a wobble at the plate
    frequency: the yaw from the best-fit pose, unwrapped, gives per-cycle omega_B = 600 deg/s in every cycle."""
    from peel_ros.core.physics.layout import kabsch_2d
    from peel_ros.core.physics.simulation import per_cycle

    xy, _ = tile_layout(CHEESE)
    omega_p = 2.4 * 10 * math.pi
    rate = math.radians(600.0)
    t = np.arange(1, 1501) * 1e-3
    yaw, last = [], None
    for tk in t:
        th = rate * tk + 0.3 * math.sin(omega_p * tk)
        c, s = math.cos(th), math.sin(th)
        moved = xy @ np.array([[c, s], [-s, c]]) + [0.004 * math.sin(omega_p * tk), 0.0]
        y = kabsch_2d(xy, moved)[2]
        last = y if last is None else last + (y - last + math.pi) % (2 * math.pi) - math.pi
        yaw.append(last)
    starts, w = per_cycle(t, np.array(yaw), omega_p)
    period = 2 * math.pi / omega_p
    assert len(starts) == int(t[-1] / period) - 1  # complete cycles after the first sample
    assert np.degrees(w) == pytest.approx(600.0, rel=1e-3)


def test_failure_kinds_are_classified_apart():
    from peel_ros.core.physics.simulation import FailureTracker

    xy, _ = tile_layout(CHEESE)
    on = np.column_stack([xy, np.zeros(len(xy))])
    period, dt = 1 / 12, 1e-3
    # slip only: the centre walks 12 mm but stays on the plate, touching it
    f = FailureTracker(10.0, 0.05, period)
    for k in range(1, 200):
        f.update(k * dt, dt, 0.012 * k / 199, 1.0, on + [0.012 * k / 199, 0, 0], 30)
    assert set(f.times) == {"slip"} and f.first()[0] == "slip"
    assert f.times["slip"] == pytest.approx(166 * dt)  # first sample beyond 10 mm
    # turned over on the plate
    f = FailureTracker(10.0, 0.05, period)
    f.update(0.1, dt, 0.001, -0.2, on, 30)
    assert f.first() == ("turned_over", 0.1)
    # a flight shorter than one plate period is running, not a failure; longer is thrown off
    f = FailureTracker(10.0, 0.05, period)
    for k in range(1, 401):
        tk = k * dt
        contacts = 0 if (0.1 < tk <= 0.17 or 0.25 < tk) else 30
        f.update(tk, dt, 0.002, 1.0, on, contacts)
    assert f.first()[0] == "thrown_off" and f.times["thrown_off"] == pytest.approx(0.25 + period, abs=1.5 * dt)
    # most tiles beyond the plate's edge: thrown off at once
    f = FailureTracker(10.0, 0.05, period)
    f.update(0.2, dt, 0.06, 1.0, on + [0.06, 0, 0], 10)
    assert set(f.times) == {"slip", "thrown_off"} and f.first() == ("slip", 0.2)  # same sample: slip first


def test_centre_msd_growth_of_a_random_walk_and_of_a_drift():
    from peel_ros.core.physics.simulation import centre_msd, msd_growth

    rng = np.random.default_rng(1)
    dt, n, D = 1e-3, 20000, 50e-6  # D = 50 mm^2/s: MSD = 4 D lag in 2-D
    steps = rng.normal(0.0, math.sqrt(2 * D * dt), (n, 2))
    x, y = np.cumsum(steps, axis=0).T
    t = np.arange(n) * dt
    slope, expo = msd_growth(*centre_msd(t, x, y))
    assert slope == pytest.approx(4 * 50.0, rel=0.15) and expo == pytest.approx(1.0, abs=0.15)
    v = 0.02  # 20 mm/s drift: MSD = v^2 lag^2
    slope, expo = msd_growth(*centre_msd(t[:3000], v * t[:3000], 0 * t[:3000]))
    assert expo == pytest.approx(2.0, abs=0.02)


def test_run_reports_its_window_cycles_and_keeps_the_older_keys():
    from peel_ros.core.physics.simulation import RunResult, WINDOW_START_S

    m = PlateMotion(omega_p_rad_s=1.6 * 10 * math.pi)
    r = simulate(CHEESE, m, replace(SimConfig(), duration_s=1.0, settle_s=0.4), path_dt_s=0.02)
    period = 2 * math.pi / m.omega_p_rad_s
    assert r.window_s == [WINDOW_START_S, pytest.approx(1.0)] and not r.failed
    assert period == pytest.approx(0.125) and WINDOW_START_S == 0.3
    assert r.window_cycles == 5  # the complete cycles in [0.3, 1.0] s start at 0.375, 0.5, 0.625, 0.75, 0.875
    assert len(r.omega_b_cycles_deg_s) == len(r.flight_height_cycles_mm) == len(r.cycle_start_s) == 8
    # the window mean of the per-cycle rates against the least-squares slope of the yaw (the older measure)
    assert r.omega_b_window_deg_s == pytest.approx(r.omega_b_deg_s, rel=0.03)
    assert all(h > 0 for h in r.flight_height_cycles_mm[2:])  # a tile edge lifts in every cycle after the ramp
    assert len(r.path["t_s"]) == len(r.path["x_mm"]) == 51 and r.path["dt_s"] == pytest.approx(0.02)
    d = r.to_json()
    older = {"object", "amplitude_deg", "linear_amplitude_mm", "omega_p_rad_s", "ratio", "omega_n_rad_s", "seed",
             "dt_s", "duration_s", "omega_b_deg_s", "phase", "phase_fractions", "phase_before_failure", "failed",
             "failure", "failure_time_s", "center_slip_mm", "max_center_slip_mm", "turned_over",
             "contact_fraction", "max_height_mm", "wall_s", "realtime_factor"}
    assert older <= set(d) and "samples" not in d
    RunResult(*[d[k] for k in list(RunResult.__dataclass_fields__)[:23]])  # the older positional form still builds
    with pytest.raises(ValueError, match="window_stop_s"):
        simulate(CHEESE, m, SimConfig(), window_start_s=0.5, window_stop_s=0.4)
