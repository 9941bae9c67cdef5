"""Blind cases drawn from the reality: which effect(s) in which form, the runs' conditions, and their
recordings as rosbag2 bags in the contract's format (commanded trajectory, /joint_states through the
reality's actuation, /peel/object_pose and /peel/object_velocity from the reality's sensing; no ground truth
unless asked).

A case's runs: omega_p/omega_n stratified in [1.6, 2.8], A_p uniform in [8, 12] deg, B_p = 3 mm; the real
object is the nominal one with +-3 % on mu_s, mu_k, k_b, c_b, k_c and the mass (the nominal model is never
exactly right), plus an out-of-library change where the case has one.
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from peel_ros.core.arm.kinematics import ik, nominal_q, plate_xtheta
from peel_ros.core.physics.params import DEG, ObjectConfig
from peel_ros.core.reality import effects as RE
from peel_ros.core.reality.sheet import ContactForms, RealityNumerics, pose_from_tiles, simulate_reality

KINDS = ("single", "two", "none", "outside")
KIND_P = (0.45, 0.2, 0.15, 0.2)
RATIO_RANGE = (1.6, 2.8)
AMPLITUDE_RANGE_DEG = (8.0, 12.0)
LINEAR_AMPLITUDE_MM = 3.0
RAMP_S = 0.2
T_START_S = -0.45          # the reality starts at rest this long before the motion
JOINT_NOISE_RAD = 1e-4
VISION_POS_NOISE_M = 3e-4
VISION_YAW_NOISE_RAD = 0.3 * DEG
JS_HZ = 500.0


def draw_case(rng: np.random.Generator, split: str, n_runs: int = 5, kind: str | None = None) -> dict:
    """One blind case of the split (reality.effects.SPLITS); kind drawn with KIND_P unless given."""
    kind = kind or str(rng.choice(KINDS, p=KIND_P))
    eff = []
    if kind == "single":
        pool = [f for f in RE.forms(split=split) if RE.FORMS[f][0] != "outside"]
        eff = [str(rng.choice(pool))]
    elif kind == "two":
        # two of the stages the split has in-library forms for (every stage in the splits that have all three)
        have = [st for st in RE.STAGES if any(RE.FORMS[f][0] != "outside" for f in RE.forms(split=split, stage=st))]
        if len(have) < 2:
            raise ValueError(f"split {split}: kind 'two' needs in-library forms in two stages, has {have}")
        stages = list(rng.choice(RE.STAGES if len(have) == len(RE.STAGES) else have, 2, replace=False))
        for st in stages:
            pool = [f for f in RE.forms(split=split, stage=st) if RE.FORMS[f][0] != "outside"]
            eff.append(str(rng.choice(pool)))
    elif kind == "outside":
        eff = [str(rng.choice(RE.forms(split=split, family="outside")))]
    effects = [dict(form=f, family=RE.FORMS[f][0], stage=RE.FORMS[f][1], params=RE.draw_params(f, rng)) for f in eff]
    lo, hi = RATIO_RANGE
    edges = np.linspace(lo, hi, n_runs + 1)
    ratios = [float(rng.uniform(edges[i], edges[i + 1])) for i in range(n_runs)]
    amps = [float(rng.uniform(*AMPLITUDE_RANGE_DEG)) for _ in range(n_runs)]
    perturb = {k: float(rng.uniform(-0.03, 0.03)) for k in ("mu_s", "mu_k", "k_b_nmm_per_deg", "c_b_nmm_s_per_deg",
                                                             "k_c_n_per_mm", "mass_g")}
    return dict(split=split, kind=kind, effects=effects, ratios=ratios, amplitudes_deg=amps,
                linear_amplitude_mm=LINEAR_AMPLITUDE_MM, perturb=perturb,
                run_seeds=[int(s) for s in rng.integers(100, 10 ** 6, n_runs)],
                noise_seed=int(rng.integers(0, 2 ** 31)))


def _form(case: dict, stage_or_family: str):
    for e in case["effects"]:
        if e["family"] == stage_or_family or e["form"] == stage_or_family:
            return e["form"], e["params"]
    return None, None


def real_object(nominal: ObjectConfig, case: dict) -> ObjectConfig:
    kw = {k: getattr(nominal, k) * (1.0 + v) for k, v in case["perturb"].items()}
    obj = replace(nominal, **{k: v for k, v in kw.items() if k != "mu_k"}, mu_k=min(kw["mu_k"], kw["mu_s"]))
    for e in case["effects"]:
        p = e["params"]
        if e["form"] in ("softer_sheet", "stiffer_sheet"):
            obj = replace(obj, bending_stiffness_scale=obj.bending_stiffness_scale * p["k_b_scale"])
        elif e["form"] in ("heavier_sheet", "lighter_sheet"):
            obj = replace(obj, mass_g=obj.mass_g * p["mass_scale"])
        elif e["form"] == "viscous_sheet":
            obj = replace(obj, c_b_nmm_s_per_deg=obj.c_b_nmm_s_per_deg * p["c_b_scale"])
        elif e["form"] == "spongy_contact":
            obj = replace(obj, k_contact_n_per_mm_pow=obj.k_contact_n_per_mm_pow * p["contact_scale"],
                          c_contact_n_s_per_mm=obj.c_contact_n_s_per_mm * p["contact_scale"])
        elif e["form"] == "lower_mu_s":
            mus = obj.mu_s * p["mu_s_scale"]
            obj = replace(obj, mu_s=mus, mu_k=min(obj.mu_k, 0.95 * mus))
    return obj


def contact_forms(case: dict) -> ContactForms:
    cf = ContactForms()
    for e in case["effects"]:
        f, p = e["form"], e["params"]
        if f == "adhesion_exp":
            cf = replace(cf, adhesion="exp_decay", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"])
        elif f == "adhesion_breakoff":
            cf = replace(cf, adhesion="break_off", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"])
        elif f == "adhesion_meniscus":
            cf = replace(cf, adhesion="meniscus", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"])
        elif f == "adhesion_power":
            cf = replace(cf, adhesion="power_law", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"])
        elif f == "anisotropic_mu":
            cf = replace(cf, friction="anisotropic", friction_a=p["a"])
        elif f == "stribeck_exp":
            cf = replace(cf, friction="stribeck_exp", friction_a=p["v_s_m_s"], friction_b=p["delta"])
        elif f == "stribeck_lorentz":
            cf = replace(cf, friction="stribeck_lorentz", friction_a=p["v_s_m_s"])
        elif f == "log_strengthening":
            cf = replace(cf, friction="log_strengthening", friction_a=p["beta"], friction_b=p["v_ref_m_s"])
        elif f == "load_dependent_mu":
            cf = replace(cf, friction="load_dependent", friction_a=p["gamma"])
        elif f == "squeeze_film":
            cf = replace(cf, squeeze_c_n_s_per_m=p["c_n_s_per_m"])
        elif f == "adhesion_dwell":
            cf = replace(cf, adhesion="dwell", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"],
                         adhesion_tau_s=p["tau_s"])
        elif f == "fibrous_sheet":   # a sheet property ObjectConfig has no field for: the kernel takes it
            cf = replace(cf, bending_anisotropy=p["anisotropy"])
        elif f == "rate_dependent_adhesion":
            cf = replace(cf, adhesion="rate", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"],
                         adhesion_v0_m_s=p["v0_m_s"], adhesion_exp=p["exponent"])
        elif f == "dahl_friction":
            cf = replace(cf, friction="dahl", friction_a=p["presliding_m"])
        elif f == "warped_sheet":    # likewise: the sheet's rest curvature
            cf = replace(cf, bending_rest_rad=p["rest_angle_rad"])
        elif f == "patchy_adhesion":
            cf = replace(cf, adhesion="patch", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"],
                         adhesion_patch_m=(*p["centre_m"], p["radius_m"]))
        elif f == "slip_weakening_friction":
            cf = replace(cf, friction="slip_weakening", friction_a=p["weakening"], friction_b=p["slip_m"],
                         friction_heal_s=p["heal_s"])
        elif f == "torn_sheet":      # the sheet's layout: tiles missing
            cf = replace(cf, torn_tiles=p["n_torn"], torn_angle_rad=p["angle_rad"])
        elif f == "pressure_adhesion":
            cf = replace(cf, adhesion="pressure", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"],
                         adhesion_nsat_n=p["nsat_n"])
        elif f == "grain_friction":
            cf = replace(cf, friction="grain", friction_a=p["a"])
        elif f == "cohesive_adhesion":
            cf = replace(cf, adhesion="cohesive", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"],
                         adhesion_peak_m=p["peak_m"])
        elif f == "wet_film_friction":
            cf = replace(cf, friction="wet_film", friction_film_n_s_per_m=p["c_n_s_per_m"])
        elif f == "triboelectric_adhesion":
            cf = replace(cf, adhesion="triboelectric", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"],
                         adhesion_tau_s=p["leak_s"], adhesion_slip_m=p["slip_m"])
        elif f == "ratchet_friction":
            cf = replace(cf, friction="ratchet", friction_a=p["a"])
        elif f == "off_centre_sheet":  # where the sheet is laid
            cf = replace(cf, placement_m=(p["along_m"], p["across_m"]))
        elif f == "stefan_adhesion":
            cf = replace(cf, adhesion="stefan", adhesion_c_n_s_per_m=p["c_n_s_per_m"], adhesion_film_m=p["film_m"],
                         adhesion_len_m=p["rupture_m"])
        elif f == "rate_state_friction":
            cf = replace(cf, friction="rate_state", friction_a=p["a"], friction_b=p["d_c_m"])
        elif f == "dished_plate":      # the plate's surface curved (the kernel's contact takes it)
            cf = replace(cf, plate_curvature_per_m=1.0 / p["radius_m"])
        elif f == "skinned_sheet":     # a sheet property ObjectConfig has no field for
            cf = replace(cf, bending_skin=p["skin"])
        elif f == "yield_bridge_adhesion":
            cf = replace(cf, adhesion="yield_bridge", adhesion_n=p["force_n"], adhesion_make_n=p["make_n"],
                         adhesion_len_m=p["length_m"])
        elif f == "elliptic_friction":
            cf = replace(cf, friction="elliptic", friction_a=p["a"], friction_b=p["axis_rad"])
        elif f == "slotted_plate":     # the plate's surface cut by slots along the bar (the kernel's contact)
            cf = replace(cf, slots_m=(p["width_m"], p["pitch_m"], p["offset_m"]))
        elif f == "oval_sheet":        # the sheet's layout
            cf = replace(cf, oval=(p["aspect"], p["angle_rad"]))
        elif f == "wiped_film_adhesion":
            cf = replace(cf, adhesion="wiped_film", adhesion_n=p["force_n"], adhesion_slip_m=p["wipe_m"],
                         adhesion_tau_s=p["rewet_s"], adhesion_len_m=p["length_m"])
        elif f == "area_lag_friction":
            cf = replace(cf, friction="area_lag", friction_a=p["tau_s"], friction_b=p["share"])
        elif f == "ring_sheet":        # the sheet's layout: a hole at its centre
            cf = replace(cf, ring_hole=p["hole"])
        elif f == "wetting_adhesion":
            cf = replace(cf, adhesion="wetting", adhesion_n=p["force_n"], adhesion_tau_s=p["uptake_s"],
                         adhesion_dry_s=p["dry_s"], adhesion_len_m=p["length_m"])
        elif f == "nap_friction":
            cf = replace(cf, friction="nap", friction_a=p["a"], friction_b=p["angle_rad"])
        elif f == "lopsided_sheet":    # a sheet property ObjectConfig has no field for: the tiles' masses
            cf = replace(cf, mass_gradient=(p["gradient"], p["angle_rad"]))
        elif f == "pendular_bridge_adhesion":
            cf = replace(cf, adhesion="pendular", adhesion_n=p["force_n"], adhesion_volume_m=p["volume_m"],
                         adhesion_len_m=p["length_m"])
        elif f == "ploughing_friction":
            cf = replace(cf, friction="plough", friction_a=p["a"])
        elif f == "floured_plate":     # the plate's surface dusted in a disc (the kernel's friction caps)
            c = p["centre_m"]
            cf = replace(cf, flour_disc_m=(c * math.cos(p["centre_angle_rad"]), c * math.sin(p["centre_angle_rad"]),
                                           p["radius_m"]), flour_factor=p["factor"])
        elif f == "bell_bond_adhesion":
            cf = replace(cf, adhesion="bell", adhesion_n=p["force_n"], adhesion_len_m=p["stretch_m"],
                         adhesion_beta_m=p["beta_m"], adhesion_k0_per_s=p["k0_per_s"],
                         adhesion_kon_per_s=p["kon_per_s"])
        elif f == "derjaguin_friction":
            cf = replace(cf, friction="derjaguin", friction_a=p["share"])
        elif f == "cracked_sheet":     # the sheet's joints across its crack missing
            cf = replace(cf, crack=(p["length"], p["angle_rad"], p["offset_m"]))
        elif f == "edge_meniscus_adhesion":   # the pull on the sheet's edge (the kernel's per-point pulls)
            cf = replace(cf, adhesion="edge", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"])
        elif f == "hysteresis_friction":
            cf = replace(cf, friction="hysteresis", friction_a=p["rise"], friction_b=p["v_peak_m_s"],
                         friction_width_dec=p["width_dec"])
        elif f == "crusted_sheet":     # the sheet's rim thicker: its tiles' masses and its joints' stiffness
            cf = replace(cf, crust=p["crust"])
        elif f == "pinned_bridge_adhesion":
            cf = replace(cf, adhesion="pinned", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"],
                         adhesion_pin_m=p["pin_m"], adhesion_advancing=p["advancing"])
        elif f == "hersey_friction":
            cf = replace(cf, friction="hersey", friction_a=p["share"], friction_b=p["v_t_m_s"])
        elif f == "plastic_sheet":     # the sheet's bending joints yield (the kernel keeps their sets)
            cf = replace(cf, bending_yield_rad=p["yield_rad"])
        elif f == "smear_patch_adhesion":   # a sticky smear on the sheet's underside (its tiles' own pulls)
            cf = replace(cf, adhesion="sheet_patch", adhesion_n=p["force_n"], adhesion_len_m=p["length_m"],
                         sheet_patch_m=(*p["centre_m"], p["radius_m"]))
        elif f == "oily_patch_friction":    # an oily patch of the sheet's underside (its tiles' friction factor)
            cf = replace(cf, oil_patch_m=(*p["centre_m"], p["radius_m"]), oil_factor=p["factor"])
        elif f == "topped_sheet":      # a topping's mass on the sheet's tiles under it
            cf = replace(cf, topping=(p["mass_kg"], *p["centre_m"], p["radius_m"]))
    return cf


def envelope(t: np.ndarray, ramp: float, t_stop: float) -> np.ndarray:
    """Cosine ramp up over [0, ramp], hold, cosine ramp down over [t_stop, t_stop + ramp] (eqs. 10-11's amplitude)."""
    e = np.where(t < ramp, 0.5 * (1 - np.cos(np.pi * np.clip(t, 0, ramp) / ramp)), 1.0)
    down = t > t_stop
    e = np.where(down, np.where(t < t_stop + ramp, 0.5 * (1 + np.cos(np.pi * np.clip(t - t_stop, 0, ramp) / ramp)),
                                0.0), e)
    return np.where(t < 0, 0.0, e)


def simulate_run(task) -> dict:
    """One real run of a case: commanded motion -> reality's actuation -> plate (with its compliance) -> sheet ->
    reality's camera. Times are relative to the start of the commanded motion."""
    obj, case, k, arm, omega_n, dur, num = task
    num = num or RealityNumerics()
    w = case["ratios"][k] * omega_n
    A = case["amplitudes_deg"][k] * DEG
    B = case["linear_amplitude_mm"] * 1e-3
    q0 = nominal_q(arm)

    def cmd(tq):
        e = envelope(tq, RAMP_S, dur)
        return ik(arm, B * e * np.sin(w * tq), -A * e * np.sin(w * tq)) - q0

    t_end = dur + RAMP_S + 0.5
    t = T_START_S + np.arange(int(round((t_end - T_START_S) / num.dt_s)) + 1) * num.dt_s
    f_act, p_act = _form(case, "actuation")
    dq = RE.actuate(f_act, p_act, t, cmd)
    q = q0 + dq
    ns = int(round((dur - T_START_S) / num.dt_s)) + 1
    X, th = plate_xtheta(arm, q[:ns])
    f_c, p_c = _form(case, "plate_compliance")
    _, p_tilt = _form(case, "plate_tilt")
    _, p_vib = _form(case, "plate_vibration")      # an outside form: an external vibration of the plate
    _, p_raise = _form(case, "raised_plate")       # an outside form: the plate's top surface above the bar's axis
    _, p_zero = _form(case, "theta_zero_offset")   # an outside form: joint 4's zero off the plate's level
    traj = RE.plate_trajectory(t[:ns], X, th, f_c, p_c, arm.bar_length_m,
                               tilt_deg=p_tilt["tilt_deg"] if p_tilt else 0.0, vibration=p_vib,
                               raised_m=p_raise["offset_m"] if p_raise else 0.0,
                               roll_offset_rad=p_zero["offset_deg"] * DEG if p_zero else 0.0)
    r = simulate_reality(obj, traj, num, contact_forms(case), seed=case["run_seeds"][k])
    rec_t = r["t"] + T_START_S
    f_s, p_s = _form(case, "sensing")
    rng = np.random.default_rng(case["noise_seed"] + 7919 * k)
    stamps, x, y, yaw = RE.observe(f_s, p_s, rec_t, r["tiles"], r["layout"], -0.4, dur, rng, pose_from_tiles,
                                   plate=(t[:ns], traj[:, 0], traj[:, 3]))
    _, p_cam = _form(case, "camera_scale_error")   # an outside form of the sensing stage: after the camera's form
    if p_cam:
        x, y, yaw = RE.camera_error(p_cam, x, y, yaw)
    keep = stamps <= dur
    tj = np.arange(-0.4, t_end, 1.0 / JS_HZ)
    qj = np.column_stack([np.interp(tj, t, q[:, j]) for j in range(4)])
    # ground truth (exposure-time pose, for optional truth topics)
    gx, gy, gyaw = pose_from_tiles(r["layout"], np.stack([np.column_stack([np.interp(stamps[keep], rec_t,
                                                                                     r["tiles"][:, i, a])
                                                                           for a in range(2)])
                                                          for i in range(r["tiles"].shape[1])], axis=1))
    return dict(w=w, A=A, B=B, tj=tj, qj=qj, tv=stamps[keep], x=x[keep], y=y[keep], yaw=yaw[keep],
                gt=(gx, gy, gyaw), dur=dur)


def write_bag(path: Path, case: dict, runs: list[dict], arm, storage: str = "sqlite3", ground_truth: bool = False,
              writer_cls=None) -> None:
    """All runs of a case, one after the other, in one bag (the diagnosis splits it at the rests)."""
    rng = np.random.default_rng(case["noise_seed"])
    bw = writer_cls(path, storage, ground_truth)
    try:
        t_run = 1.0
        for r in runs:
            dur = r["dur"]
            w, A, B = r["w"], r["A"], r["B"]
            tc = np.arange(0.0, dur + RAMP_S + 1e-9, 1e-3)
            e = envelope(tc, RAMP_S, dur)
            qc = ik(arm, B * e * np.sin(w * tc), -A * e * np.sin(w * tc))
            for c0 in range(0, len(tc), 250):
                sl = slice(c0, min(c0 + 251, len(tc)))
                bw.trajectory(t_run + tc[sl][0], tc[sl] - tc[sl][0], qc[sl])
            qj = r["qj"] + rng.normal(0, JOINT_NOISE_RAD, r["qj"].shape)
            for ti, qi in zip(r["tj"], qj):
                bw.joint_state(t_run + ti, qi)
            tv = r["tv"]
            xn = r["x"] + rng.normal(0, VISION_POS_NOISE_M, len(tv))
            yn = r["y"] + rng.normal(0, VISION_POS_NOISE_M, len(tv))
            yawn = r["yaw"] + rng.normal(0, VISION_YAW_NOISE_RAD, len(tv))
            wz = np.gradient(np.unwrap(yawn), tv)
            gx, gy, gyaw = r["gt"]
            for i in range(len(tv)):
                bw.pose(t_run + tv[i], xn[i], yn[i], yawn[i])
                bw.velocity(t_run + tv[i], 0.0, 0.0, wz[i])
                if ground_truth:
                    bw.pose(t_run + tv[i], gx[i], gy[i], gyaw[i], truth=True)
            t_run += r["tj"][-1] + 1.0
    finally:
        bw.close()


def describe(case: dict) -> str:
    if not case["effects"]:
        return "none"
    return " + ".join(f"{e['form']}({', '.join(f'{k}={_r(v)}' for k, v in e['params'].items() if 'phase' not in k)})"
                      for e in case["effects"])


def _r(v):
    if isinstance(v, list):
        return "[" + ",".join(_r(x) for x in v) + "]"
    return f"{v:.3g}"
