"""Blind validation of the gap diagnosis.

``run_validation`` (``peel gap validate``) draws its cases from the independent reality
(``peel_ros.core.reality``: its own sheet simulator and its own effect forms, none of them the library's),
writes them as bags, diagnoses them blind and scores the verdicts per split (calibration forms vs held-out
forms, see ``reality.effects.FORMS``). The held-out forms are never used to set any threshold.

``draw_case`` / ``write_case_bag`` below are the older generator that draws each effect from the library's own
forms (used by the tests to make bags with a known library effect; it cannot fail on a form mismatch).

Per case of the older generator (all drawn from the seed, none fixed in the code): an effect (a library one with probability 0.6,
none 0.2, an out-of-library one 0.2: lower friction coefficients or a softer sheet), its strength, the
runs' conditions (omega_p/omega_n stratified in [1.0, 2.4], A_p in [10, 13] deg), the real object's
parameters (nominal +-3 %: mu_s, mu_k, k_b, c_b, k_c, mass), sensor noise, and the real run's seed.
"""
from __future__ import annotations

import json
import math
import shutil
import tempfile
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np
import yaml

from peel_ros.core.gap import effects as E
from peel_ros.core.gap.bags import BagWriter
from peel_ros.core.arm.kinematics import ik, nominal_q
from peel_ros.core.physics.params import DEG, ObjectConfig, PlateMotion, SheetEffects, SimConfig
from peel_ros.core.reality import SPLITS

OUTSIDE = ("friction_decrease", "softer_sheet")
# strength ranges of the generator (the library's fit grids span them; see docs/gap.md)
RANGES = {
    "actuator_lag": (0.003, 0.010),        # tau (s), drawn per joint group (joints 1-3, joint 4)
    "command_latency": (0.010, 0.040),     # s
    "adhesion": (0.0015, 0.004),           # N per tile
    "air_drag": (0.008, 0.025),            # N s/m per tile
    "viscous_friction": (0.004, 0.012),    # N s/m per tile
    "plate_compliance": (22.0, 32.0),      # f_c (Hz), damping ratio 0.1
    "camera_latency": (0.015, 0.060),      # s
    "friction_decrease": (0.65, 0.8),      # mu_s, mu_k scale (no library effect lowers friction)
    "softer_sheet": (0.25, 0.4),           # k_b scale (omega_n x 0.5-0.63: the whole response curve moves)
}
JOINT_NOISE_RAD = 1e-4
VISION_POS_NOISE_M = 3e-4
VISION_YAW_NOISE_RAD = 0.3 * DEG
VISION_HZ = 60.0
JS_HZ = 500.0


def draw_case(rng: np.random.Generator, n_runs: int, effects=E.EFFECTS) -> dict:
    u = rng.random()
    if u < 0.6:
        eff = str(rng.choice(list(effects)))
    elif u < 0.8:
        eff = "none"
    else:
        eff = str(rng.choice(OUTSIDE))
    strength = None
    if eff == "actuator_lag":
        lo, hi = RANGES[eff]
        a, b = rng.uniform(lo, hi, 2)
        strength = [float(a)] * 3 + [float(b)]
    elif eff in RANGES:
        lo, hi = RANGES[eff]
        strength = float(rng.uniform(lo, hi))
    edges = np.linspace(1.0, 2.4, n_runs + 1)
    ratios = [float(rng.uniform(edges[i], edges[i + 1])) for i in range(n_runs)]
    amps = [float(rng.uniform(10.0, 13.0)) for _ in range(n_runs)]
    perturb = {k: float(rng.uniform(-0.03, 0.03)) for k in ("mu_s", "mu_k", "k_b_nmm_per_deg", "c_b_nmm_s_per_deg",
                                                             "k_c_n_per_mm", "mass_g")}
    return dict(effect=eff, strength=strength, ratios=ratios, amplitudes_deg=amps, linear_amplitude_mm=3.0,
                perturb=perturb, run_seeds=[int(s) for s in rng.integers(100, 10 ** 6, n_runs)],
                noise_seed=int(rng.integers(0, 2 ** 31)))


def real_object(nominal: ObjectConfig, case: dict) -> ObjectConfig:
    kw = {k: getattr(nominal, k) * (1.0 + v) for k, v in case["perturb"].items()}
    kw["mu_k"] = min(kw["mu_k"], kw["mu_s"])
    obj = replace(nominal, **kw)
    if case["effect"] == "friction_decrease":
        s = case["strength"]
        obj = replace(obj, mu_s=obj.mu_s * s, mu_k=obj.mu_k * s)
    elif case["effect"] == "softer_sheet":
        obj = replace(obj, bending_stiffness_scale=obj.bending_stiffness_scale * case["strength"])
    return obj


def _joint_H(case: dict, w: float) -> np.ndarray:
    if case["effect"] == "actuator_lag":
        return E.lag_H(w, case["strength"])
    if case["effect"] == "command_latency":
        return E.delay_H(w, case["strength"])
    return np.ones(4, complex)


def _envelope(t: np.ndarray, ramp: float, t_end: float) -> np.ndarray:
    e = np.where(t < ramp, 0.5 * (1 - np.cos(np.pi * np.clip(t, 0, ramp) / ramp)), 1.0)
    down = t > t_end
    e[down] = np.where(t[down] < t_end + ramp, 0.5 * (1 + np.cos(np.pi * (t[down] - t_end) / ramp)), 0.0)
    return np.where(t < 0, 0.0, e)


def write_case_bag(path: Path, case: dict, nominal: ObjectConfig, arm, cfg, storage: str = "sqlite3",
                   ground_truth: bool = False, workers=None, progress=False) -> None:
    """Simulate the case's real runs (with the withheld effect) and write them, one after the other, to one bag."""
    from peel_ros.core.studies.sweep import run_tasks

    obj = real_object(nominal, case)
    dur = cfg.sim_duration_s + 0.25
    tasks = []
    for k, (ratio, A) in enumerate(zip(case["ratios"], case["amplitudes_deg"])):
        tasks.append((obj, case, ratio, A, dur, cfg.sim_dt_s, cfg.omega_n_rad_s, k))
    res = run_tasks(_real_run, tasks, workers=workers, progress=progress, desc="blind: real runs")
    rng = np.random.default_rng(case["noise_seed"])
    q0 = nominal_q(arm)
    bw = BagWriter(path, storage, ground_truth)
    try:
        t_run = 1.0
        for k, (samples, w, A, B, phi_th) in enumerate(res):
            ramp = 0.2
            t_stop = dur
            total = dur + ramp + 0.5
            # commanded trajectory (cosine ramp, eqs. 10-11), chunks of 0.25 s at 1 kHz
            tc = np.arange(0.0, dur + ramp + 1e-9, 1e-3)
            env = _envelope(tc, ramp, t_stop)
            qc = ik(arm, B * 1e-3 * env * np.sin(w * tc), -A * DEG * env * np.sin(w * tc))
            for c0 in range(0, len(tc), 250):
                sl = slice(c0, min(c0 + 251, len(tc)))
                bw.trajectory(t_run + tc[sl][0], tc[sl] - tc[sl][0], qc[sl])
            # measured joints: the command through the actuation effect, plus noise
            tj = np.arange(-0.5, total, 1.0 / JS_HZ)
            qj = _actuate(case, tc, qc, tj, q0, w)
            qj += rng.normal(0, JOINT_NOISE_RAD, qj.shape)
            for ti, qi in zip(tj, qj):
                bw.joint_state(t_run + ti, qi)
            # vision: the object's pose at (t - camera latency), mapped to the simulator's time
            d_cam = case["strength"] if case["effect"] == "camera_latency" else 0.0
            tv = np.arange(-0.4, dur, 1.0 / VISION_HZ) + rng.uniform(0, 1.0 / VISION_HZ)
            st = samples["t"]
            tau = tv - d_cam + phi_th / w  # simulator time of the seen state
            xs = np.interp(tau, st, samples["x"], left=samples["x"][0])
            ys = np.interp(tau, st, samples["y"], left=samples["y"][0])
            yaws = np.interp(tau, st, samples["yaw"], left=samples["yaw"][0])
            tauq = tv + phi_th / w
            xt = np.interp(tauq, st, samples["x"], left=samples["x"][0])
            yt = np.interp(tauq, st, samples["y"], left=samples["y"][0])
            yawt = np.interp(tauq, st, samples["yaw"], left=samples["yaw"][0])
            xn = xs + rng.normal(0, VISION_POS_NOISE_M, len(tv))
            yn = ys + rng.normal(0, VISION_POS_NOISE_M, len(tv))
            yawn = yaws + rng.normal(0, VISION_YAW_NOISE_RAD, len(tv))
            wz = np.gradient(np.unwrap(yawn), tv)
            for i in range(len(tv)):
                bw.pose(t_run + tv[i], xn[i], yn[i], yawn[i])
                bw.velocity(t_run + tv[i], 0.0, 0.0, wz[i])
                if ground_truth:
                    bw.pose(t_run + tv[i], xt[i], yt[i], yawt[i], truth=True)
            t_run += total + 0.6
    finally:
        bw.close()


def _actuate(case, tc, qc, tj, q0, w) -> np.ndarray:
    """Joint positions the arm reaches: a first-order lag per joint (bilinear discretisation on a 0.25 ms grid,
    phase-exact to < 0.01 deg at these frequencies) or a pure delay."""
    dq = qc - q0
    src = tj - case["strength"] if case["effect"] == "command_latency" else tj
    out = np.empty((len(tj), 4))
    for j in range(4):
        if case["effect"] == "actuator_lag":
            dt = 2.5e-4
            tf = np.arange(tj[0], tj[-1] + dt, dt)
            x = np.interp(tf, tc, dq[:, j], left=0.0, right=dq[-1, j])
            k = 2.0 * case["strength"][j] / dt
            y = np.zeros_like(x)
            for i in range(1, len(x)):
                y[i] = ((k - 1.0) * y[i - 1] + x[i] + x[i - 1]) / (k + 1.0)
            out[:, j] = q0[j] + np.interp(tj, tf, y)
        else:
            out[:, j] = q0[j] + np.interp(src, tc, dq[:, j], left=0.0, right=dq[-1, j])
    return out


def _real_run(task):
    """One real run: the simulator with the case's effect (steady-state plate transfer for plate-side effects)."""
    from peel_ros.core.physics.simulation import simulate

    obj, case, ratio, A, dur, dt, wn, k = task
    w = ratio * wn
    B = case["linear_amplitude_mm"]
    eff = case["effect"]
    Hj = _joint_H(case, w)
    h4 = complex(Hj[3])
    hx = complex(Hj[0])  # joints 1-3 share tau in the generator; X follows them
    A_eff, B_eff = A * abs(h4), B * abs(hx)
    xph = math.degrees(np.angle(hx / h4))
    phi_th = float(np.angle(h4))
    fx = SheetEffects()
    if eff == "adhesion":
        fx = SheetEffects(adhesion_n=case["strength"])
    elif eff == "air_drag":
        fx = SheetEffects(drag_lin_n_s_per_m=case["strength"])
    elif eff == "viscous_friction":
        fx = SheetEffects(viscous_n_s_per_m=case["strength"])
    elif eff == "plate_compliance":
        Hc = E.compliance_H(w, (E.COMPLIANCE_REF_HZ / case["strength"]) ** 2, 0.1)
        A_eff *= abs(Hc)
        xph -= math.degrees(np.angle(Hc))
        phi_th += float(np.angle(Hc))
    sim = SimConfig(dt_s=dt, duration_s=dur, settle_s=min(0.5, dur / 2), stop_on_failure=False,
                    seed=case["run_seeds"][k])
    m = PlateMotion(amplitude_deg=A_eff, linear_amplitude_mm=B_eff, omega_p_rad_s=w, ramp_s=0.2)
    r = simulate(obj, m, sim, seed=case["run_seeds"][k], record=True, effects=replace(fx, x_phase_deg=xph))
    s = {k2: np.asarray(v) for k2, v in r.samples.items() if k2 in ("t", "x", "y", "yaw")}
    # the simulator's time 0 is the plate's (Theta) phase 0: shift so that its start matches the bag's
    return s, w, A, B, (phi_th if eff != "command_latency" else -w * case["strength"])



# ---- scoring of the reality cases ---------------------------------------------------------------------------

# which reality family each library effect name belongs to (names the diagnosis may add are classified by
# their words, see family_of)
LIBRARY_FAMILY = {"actuator_lag": "actuation", "command_latency": "actuation", "adhesion": "adhesion",
                  "air_drag": "air_drag", "viscous_friction": "friction", "plate_compliance": "plate_compliance",
                  "camera_latency": "sensing"}
FAMILY_STAGE = {"actuation": "actuation", "adhesion": "object_dynamics", "air_drag": "object_dynamics",
                "friction": "object_dynamics", "plate_compliance": "object_dynamics", "sensing": "sensing",
                "outside": "object_dynamics"}
NOT_NAMES = ("none", "unexplained", None)


def family_of(name: str | None) -> str | None:
    """Family of an effect name in a report (None for none/unexplained)."""
    if name in NOT_NAMES:
        return None
    if name in LIBRARY_FAMILY:
        return LIBRARY_FAMILY[name]
    n = name.lower()
    for words, fam in ((("camera", "vision", "sensing"), "sensing"), (("friction", "stribeck"), "friction"),
                       (("adhesion",), "adhesion"), (("compliance", "bending", "torsion", "resonance"),
                                                      "plate_compliance"),
                       (("drag", "air"), "air_drag"), (("servo", "actuat", "lag", "latency", "delay"), "actuation")):
        if any(w in n for w in words):
            return fam
    return "unknown:" + name


def read_report(rep: dict) -> dict:
    """What a report says, in one shape: the overall effect, the names it gives (per stage when the report has
    per-stage verdicts, ``verdict.stages.<stage>.effect``), the stages it flags, and per stage the shrinkage.

    Today's reports (no ``verdict.stages``): one name (``verdict.effect``), flagged stage = that effect's stage,
    or the significant stages (``stages.<stage>.significant``) when the verdict is ``unexplained``."""
    v = rep["verdict"]
    overall = v.get("effect")
    per = v.get("stages")
    out = dict(overall=overall, per_stage=None, names=set(), flagged=set(), shrinkage={})
    if isinstance(per, dict) and per and all(isinstance(x, dict) and "effect" in x for x in per.values()):
        # per-stage verdicts (docs/gap.md, STAGE_VERDICT): effect, effects [names], gap_before/gap_after (held-out
        # RMS z of the stage); the stage's shrinkage here is 1 - gap_after / gap_before of a stage that names one
        out["per_stage"] = {st: x["effect"] for st, x in per.items()}
        for st, x in per.items():
            if x["effect"] not in ("none", None):
                out["flagged"].add(st)
            if x["effect"] not in NOT_NAMES:
                out["names"].update(n for n in (x.get("effects") or [x["effect"]]) if n not in NOT_NAMES)
                b, a = x.get("gap_before"), x.get("gap_after")
                if isinstance(b, (int, float)) and isinstance(a, (int, float)) and b > 0:
                    out["shrinkage"][st] = float(1.0 - a / b)
        return out
    cands = {c["effect"]: c for c in rep.get("candidates", [])}
    if overall not in NOT_NAMES:
        out["names"].add(overall)
        st = cands.get(overall, {}).get("stage") or FAMILY_STAGE.get(family_of(overall) or "", None)
        if st:
            out["flagged"].add(st)
    elif overall == "unexplained":
        out["flagged"] = {st for st, x in rep.get("stages", {}).items() if x.get("significant")}
    return out


def stage_shrinkage(rep: dict, family: str, stage: str, read: dict) -> float | None:
    """Held-out shrinkage of the stage's gap with the true family's effect: the per-stage verdict's figure when
    there is one, else 1 - (held-out stage RMS z of the family's best candidate) / (the paper model's)."""
    if stage in read["shrinkage"] and family_of(read["per_stage"].get(stage)) == family:
        # the stage names the true family's effect: its own held-out figure
        return read["shrinkage"][stage]
    before = rep.get("stages", {}).get(stage, {}).get("gap_before")
    cs = [c for c in rep.get("candidates", []) if family_of(c["effect"]) == family]
    if not cs or not before:
        return None
    after = min(c["heldout_stage_gap"][stage] for c in cs)
    return float(1.0 - after / before)


def _figures(rs: list[dict]) -> dict:
    """Figures of merit, 95 % intervals and confusion tables of a set of diagnosed reality cases."""
    conf_eff: dict = {}
    conf_stage: dict = {}
    top1, fa, outside_ok, stage_ok, shrink, both = [], [], [], [], [], []
    for r in rs:
        case, rd = r["case"], r["read"]
        true_forms = "+".join(e["form"] for e in case["effects"]) or "none"
        said = ("+".join(sorted(rd["names"])) if rd["names"] else rd["overall"]) or "none"
        conf_eff.setdefault(true_forms, {}).setdefault(said, 0)
        conf_eff[true_forms][said] += 1
        true_st = sorted({e["stage"] for e in case["effects"]})
        ts, fs = "+".join(true_st) or "none", "+".join(sorted(rd["flagged"])) or "none"
        conf_stage.setdefault(ts, {}).setdefault(fs, 0)
        conf_stage[ts][fs] += 1
        stage_ok.append(set(true_st) == rd["flagged"])
        fams = {family_of(n) for n in rd["names"]}
        if case["kind"] == "single":
            fam = case["effects"][0]["family"]
            top1.append(family_of(rd["overall"]) == fam)
            sh = r.get("shrink")
            if sh is not None:
                shrink.append(sh)
        elif case["kind"] == "none":
            fa.append(rd["overall"] != "none" or bool(rd["flagged"]))
        elif case["kind"] == "outside":
            outside_ok.append(not rd["names"])
        elif case["kind"] == "two":
            both.append(all(e["family"] in fams for e in case["effects"]))
    f = lambda a: (float(np.mean(a)) if a else None)
    ci = dict(top1_in_library=wilson_interval(top1), false_alarm_rate=wilson_interval(fa),
              outside_not_blamed=wilson_interval(outside_ok), right_stage=wilson_interval(stage_ok),
              median_stage_shrinkage=median_interval(shrink), both_named=wilson_interval(both))
    return dict(interval_95=ci, cases=len(rs), confusion_effect=conf_eff, confusion_stage=conf_stage,
                top1_in_library=f(top1), n_in_library=len(top1), false_alarm_rate=f(fa), n_none=len(fa),
                outside_not_blamed=f(outside_ok), n_outside=len(outside_ok), right_stage=f(stage_ok),
                n_stage=len(stage_ok), median_stage_shrinkage=(float(np.median(shrink)) if shrink else None),
                n_shrinkage=len(shrink), both_named=f(both), n_two=len(both))


def score_reality(results: list[dict], pools: dict[str, tuple[str, ...]] | None = None) -> dict:
    """Figures of merit and confusion tables of diagnosed reality cases (each: case, read, shrink), per split,
    and per pool (name -> splits; ``res[name]["pool"]`` lists them): splits diagnosed by the same code scored as
    one set, for narrower intervals.

    A case may carry ``stands_clear`` (True/False): whether each of its effects, on its own, puts more than
    ``significant_gap`` RMS z into the data (measured from the reality with and without it, never from the
    diagnosis; ``bench/bench_gap_effect_size.py``). Where every case of a split carries it, the split's figures
    are also given over the cases that stand clear and the no-effect cases (``stands_clear``), beside those over
    all cases: a diagnosis on this scale cannot see an effect below its threshold."""
    out = {}
    groups = [(split, (split,)) for split in SPLITS] + list((pools or {}).items())
    for name, splits in groups:
        unknown = set(splits) - set(SPLITS)
        if unknown or name in SPLITS and splits != (name,):
            raise ValueError(f"pool {name!r}: unknown split(s) {', '.join(sorted(unknown)) or name}")
        rs = [r for r in results if r["case"]["split"] in splits]
        out[name] = _figures(rs)
        if name not in SPLITS:
            out[name]["pool"] = list(splits)
        if rs and all(r.get("stands_clear") is not None for r in rs):
            clear = [r for r in rs if r["stands_clear"] or not r["case"]["effects"]]
            out[name]["stands_clear"] = dict(_figures(clear), left_out=len(rs) - len(clear))
    return out


def wilson_interval(outcomes, z: float = 1.96) -> tuple[float, float] | None:
    """95 % Wilson score interval of a rate from its 0/1 outcomes (None without outcomes): at n = 12 a measured
    67 % reads 39-86 %, which a target of 90 % lies outside but one of 80 % does not."""
    n = len(outcomes)
    if not n:
        return None
    p = float(np.mean(outcomes))
    c, h = (p + z * z / (2 * n)) / (1 + z * z / n), z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, c - h), min(1.0, c + h)


def median_interval(values, level: float = 0.95) -> tuple[float, float] | None:
    """Distribution-free interval of a median from order statistics (the binomial(n, 1/2) count below it):
    [x_(k), x_(n+1-k)] with the largest k whose coverage is still >= level; None below 6 values (no such k)."""
    x = np.sort(np.asarray(values, float))
    n = len(x)
    from math import comb

    cdf = np.cumsum([comb(n, i) for i in range(n + 1)]) / 2.0 ** n   # P(count <= i)
    ks = [k for k in range(1, n // 2 + 1) if 1 - 2 * cdf[k - 1] >= level]
    if not ks:
        return None
    k = max(ks)
    return float(x[k - 1]), float(x[n - k])


def target_reading(value, interval, op: str, target: float) -> str:
    """'met' when the whole 95 % interval is on the target's side, 'missed' when it is all on the other side,
    'undecided' when the interval straddles the target (or there are too few cases for one)."""
    if value is None:
        return "n/a"
    if interval is None:
        return "undecided"
    lo, hi = interval
    good_lo, good_hi = (lo >= target, hi < target) if op == ">=" else (hi <= target, lo > target)
    return "met" if good_lo else "missed" if good_hi else "undecided"


TARGETS = dict(top1_in_library=(">=", 0.90), false_alarm_rate=("<=", 0.10), outside_not_blamed=(">=", 0.80),
               right_stage=(">=", 0.95), median_stage_shrinkage=(">=", 0.70), both_named=(">=", 0.80))


# GapConfig fields that act only on finished simulations (scatter floors, thresholds, the bootstrap, fit-grid
# interpolation, the snapping of predicted plates): changing one re-scores a case from its cached simulations.
# Every other field, and any field added later, is taken to change what a simulation computes or which run a
# cached one belongs to (the bag checks decide which runs load), and invalidates the cache.
DECISION_FIELDS = frozenset({
    "floor_omega_deg_s", "floor_omega_frac", "floor_drift_mm", "floor_drift_frac", "floor_cyc_mm", "floor_cyc_frac",
    "floor_joint_ratio", "floor_sensing_mm", "floor_sensing_omega_deg_s", "floor_structural_factor",
    "floor_plate_residual_factor", "thrown_off_mm", "thrown_runs", "running_drift",
    "significant_gap", "run_significant_z", "min_heldout_improvement", "min_reduction", "max_after_factor",
    "ambiguity_se", "bootstrap", "snap_amplitude_frac", "snap_phase_deg", "fine_points", "attribute_plate_harmonics",
    "object_improvement_beside_actuation", "camera_on_cycle_statistics",
    # the parameter check's factors: each variant simulation is keyed by its own factor, so that changing them
    # requests new simulations beside the cached ones and changes none of them; the same holds for the sway
    # forms' frequencies and levers (each swaying plate is keyed by its own lateral amplitude and phase)
    "parameter_check_k_b_scales", "sway_grid_hz", "sway_lever_mm", "sway_high_lever_mm"})


def _source_digest(*objs) -> str:
    """SHA-256 of the source of modules, packages (every .py under them) or functions/classes."""
    import hashlib
    import inspect
    import types

    h = hashlib.sha256()
    for o in objs:
        if isinstance(o, types.ModuleType) and hasattr(o, "__path__"):
            for f in sorted(Path(next(iter(o.__path__))).rglob("*.py")):
                h.update(f.read_bytes())
        else:
            h.update(inspect.getsource(o).encode())
    return h.hexdigest()


def sim_cache_key(cfg, obj: ObjectConfig) -> dict:
    """What a cached simulation's statistics depend on besides its own key (run, plate, effects, seed, contact):
    every GapConfig field outside DECISION_FIELDS, the nominal object, and the source of the code that computes
    them (the physics package, the library's effects, the stage statistics, the simulation task)."""
    from peel_ros.core import physics
    from peel_ros.core.gap import fit as F
    from peel_ros.core.gap import stages as S

    return dict(config={k: v for k, v in asdict(cfg).items() if k not in DECISION_FIELDS}, object=asdict(obj),
                code=_source_digest(physics, E, S, F.SimTask, F.sim_worker))


def reality_key(arm) -> dict:
    """What a cached case's bag depends on besides the drawn case: the reality's source and the arm."""
    from peel_ros.core import reality

    return dict(code=_source_digest(reality), arm=json.loads(json.dumps(asdict(arm), default=str)))


def runs_digest(runs) -> str:
    """SHA-256 of everything the diagnosis reads from a bag's runs (every field of each RunData)."""
    import dataclasses
    import hashlib

    h = hashlib.sha256()
    for r in runs:
        for f in dataclasses.fields(r):
            v = getattr(r, f.name)
            if isinstance(v, np.ndarray):
                h.update(np.ascontiguousarray(v).tobytes())
            elif hasattr(v, "digest"):
                h.update(v.digest.encode())
            else:
                h.update(repr(v).encode())
    return h.hexdigest()


def _bag_runs_digest(bag: Path, arm, cfg) -> str | None:
    """runs_digest of a bag on disk, or None for a bag that does not load."""
    from peel_ros.core.gap.bags import BagError, load_runs

    try:
        return runs_digest(load_runs([bag], arm, cfg))
    except (BagError, OSError, ValueError):
        return None


def case_cache_dir(cache_dir: Path, split: str, seed: int, n_runs: int, index: int) -> Path:
    """Where run_validation keeps case ``index``'s bag, drawn case and simulations under cache_dir."""
    return Path(cache_dir) / f"{split}_s{seed}_r{n_runs}" / f"case_{index:03d}"


def case_splits(n_cases: int, split: str) -> list[str]:
    if split == "both":
        return [("calibration", "heldout")[i % 2] for i in range(n_cases)]
    return [split] * n_cases


def run_validation(n_cases: int, seed: int, nominal: ObjectConfig, arm, cfg, workdir: Path | None = None,
                   n_runs: int = 5, workers=None, scheduler=None, progress=True, keep: bool = False,
                   ground_truth: bool = False, log=None, split: str = "both", kinds=None,
                   sim_duration_s: float | None = None, first_case: int = 0, on_case=None,
                   diagnose_effects=None, cache_dir: Path | None = None) -> dict:
    """Draw n_cases from the reality (case i from the seed (seed, i): reproducible whatever n_cases), write each
    as one bag, diagnose it with only the bag and the nominal object YAML, then score (see score_reality).

    kinds: restrict the case kinds (e.g. ("single",)); sim_duration_s: shorter runs for smoke tests;
    first_case: index of the first case (a bench can run cases one by one); on_case(result): called after each
    case with its compact result (case, read, shrink, verdict); diagnose_effects: restrict the library (tests);
    cache_dir: keep each case's bag, drawn case and finished simulations there (case_NNN/): a later call with the
    same cache_dir re-diagnoses the same bags with the cached simulations (only new ones are computed), so a
    change to the diagnosis' decisions is re-scored in seconds per case. The cache is keyed by the case's seed,
    split and number of runs, its bag also by the source of the reality and the arm (reality_key), its simulations
    by sim_cache_key; a case drawn differently, or a changed key, is simulated anew."""
    import pickle
    import time

    from peel_ros.core.gap.bags import load_runs
    from peel_ros.core.gap.fit import diagnose
    from peel_ros.core.physics.params import load_object
    from peel_ros.core.reality import cases as RC
    from peel_ros.core.studies.sweep import run_tasks

    if sim_duration_s is not None:
        cfg = replace(cfg, sim_duration_s=sim_duration_s, settle_s=min(cfg.settle_s, 0.4 * sim_duration_s))
    base = Path(workdir) if workdir else Path(tempfile.mkdtemp(prefix="peel_gap_validate_"))
    base.mkdir(parents=True, exist_ok=True)
    obj_yaml = base / "object.yaml"
    with open(obj_yaml, "w") as fh:
        yaml.safe_dump({k: (list(map(list, v)) if k == "mark_tiles" else v) for k, v in asdict(nominal).items()}, fh)
    obj_for_diag = load_object(str(obj_yaml))
    results = []
    splits = case_splits(first_case + n_cases, split)[first_case:]
    sim_key = sim_cache_key(cfg, obj_for_diag) if cache_dir is not None else None
    real_key = reality_key(arm) if cache_dir is not None else None
    try:
        for ci, sp in enumerate(splits, start=first_case):
            t0 = time.perf_counter()
            rng = np.random.default_rng([seed, ci])
            kind = str(rng.choice(kinds)) if kinds else None
            case = RC.draw_case(rng, sp, n_runs, kind=kind)
            cdir = case_cache_dir(cache_dir, split, seed, n_runs, ci) if cache_dir else base / f"case_{ci:03d}"
            bag = cdir / "bag"
            cdir.mkdir(parents=True, exist_ok=True)
            stamp = dict(case=case, sim_duration_s=cfg.sim_duration_s, ground_truth=ground_truth, reality=real_key)
            cached = cache_dir is not None and bag.exists() and (cdir / "case.json").exists() and \
                json.loads((cdir / "case.json").read_text()) == json.loads(json.dumps(stamp, default=float))
            sim_cache: dict = {}
            stored = None
            if cache_dir is not None and (cdir / "sims.pkl").exists():
                with open(cdir / "sims.pkl", "rb") as fh:
                    stored = pickle.load(fh)
                if stored.get("sim_key") != sim_key:
                    stored = None
            if cached and stored is not None:
                sim_cache = stored["done"]
            if not cached:
                # a changed reality source may still draw this case's bag bit for bit (another form's code
                # changed): its simulations stand if the new bag's runs are the old one's
                old_runs = _bag_runs_digest(bag, arm, cfg) if stored is not None and bag.exists() else None
                if bag.exists():
                    shutil.rmtree(bag)
                obj = RC.real_object(nominal, case)
                tasks = [(obj, case, k, arm, cfg.omega_n_rad_s, cfg.sim_duration_s + 0.25, None)
                         for k in range(n_runs)]
                runs_sim = run_tasks(RC.simulate_run, tasks, workers=workers, scheduler=scheduler, progress=progress,
                                     desc=f"case {ci + 1}/{first_case + n_cases}: reality runs")
                RC.write_bag(bag, case, runs_sim, arm, ground_truth=ground_truth, writer_cls=BagWriter)
                if cache_dir is not None:
                    (cdir / "case.json").write_text(json.dumps(stamp, default=float))
            t_sim = time.perf_counter() - t0
            # the diagnosis sees only the bag and the object YAML; the truth is written after it
            runs = load_runs([bag], arm, cfg)
            if not cached and old_runs is not None and old_runs == runs_digest(runs):
                sim_cache = stored["done"]
            kw = {} if diagnose_effects is None else dict(effects=tuple(diagnose_effects))
            n_cached = len(sim_cache)
            rep = diagnose(runs, obj_for_diag, cfg, arm, workers=workers, scheduler=scheduler, progress=progress,
                           sim_cache=sim_cache, **kw)
            if cache_dir is not None and len(sim_cache) > n_cached:
                tmp = cdir / "sims.pkl.tmp"
                with open(tmp, "wb") as fh:
                    pickle.dump(dict(sim_key=sim_key, done=sim_cache), fh)
                tmp.replace(cdir / "sims.pkl")
            rd = read_report(rep)
            sh = None
            if case["kind"] == "single":
                sh = stage_shrinkage(rep, case["effects"][0]["family"], case["effects"][0]["stage"], rd)
            res_c = dict(index=ci, case=case, report=rep, read=rd, shrink=sh, wall_s=time.perf_counter() - t0)
            results.append(res_c)
            if on_case:
                on_case(res_c)
            (base / "truth").mkdir(exist_ok=True)
            with open(base / "truth" / f"case_{ci:03d}.json", "w") as fh:
                json.dump(dict(case=case, verdict=rep["verdict"], read={k: (sorted(v) if isinstance(v, set) else v)
                                                                        for k, v in rd.items()}),
                          fh, indent=1, default=float)
            if log:
                v = rep["verdict"]
                log(f"case {ci + 1}/{first_case + n_cases} [{sp}] truth {RC.describe(case)} -> {v['effect']} "
                    f"(names {sorted(rd['names']) or '-'}, stages {sorted(rd['flagged']) or '-'}; "
                    f"gap {v['gap_before']:.2f} -> {v['gap_after']:.2f}, best {v['best_candidate']}; "
                    f"{t_sim:.0f} s reality + {time.perf_counter() - t0 - t_sim:.0f} s diagnosis)")
            if not keep and cache_dir is None:
                shutil.rmtree(bag, ignore_errors=True)
    finally:
        if not keep and workdir is None:
            shutil.rmtree(base, ignore_errors=True)
    out = score_reality(results)
    out["seed"] = seed
    out["n_cases"] = n_cases
    out["runs_per_case"] = n_runs
    out["sim_duration_s"] = cfg.sim_duration_s
    out["per_case"] = [dict(case=r["index"], split=r["case"]["split"], kind=r["case"]["kind"],
                            truth=[e["form"] for e in r["case"]["effects"]],
                            truth_families=[e["family"] for e in r["case"]["effects"]],
                            params=[e["params"] for e in r["case"]["effects"]],
                            verdict=r["report"]["verdict"]["effect"], names=sorted(r["read"]["names"]),
                            flagged=sorted(r["read"]["flagged"]), best=r["report"]["verdict"]["best_candidate"],
                            gap_before=r["report"]["verdict"]["gap_before"],
                            gap_after=r["report"]["verdict"]["gap_after"])
                       for r in results]
    return out


def compact(res_c: dict) -> dict:
    """A JSON-able record of one diagnosed case, enough for score_reality (what a bench stores per line)."""
    rep = res_c["report"]
    return dict(index=res_c["index"], case=res_c["case"], shrink=res_c["shrink"], wall_s=res_c["wall_s"],
                read={k: (sorted(v) if isinstance(v, set) else v) for k, v in res_c["read"].items()},
                verdict={k: rep["verdict"].get(k) for k in ("effect", "best_candidate", "gap_before", "gap_after",
                                                            "gap_reduction", "equally_well", "stages")},
                candidates=[{k: c.get(k) for k in ("effect", "stage", "heldout_gap", "reduction", "heldout_stage_gap",
                                                   "params")} for c in rep.get("candidates", [])],
                stages={st: {k: x.get(k) for k in ("gap_before", "gap_after", "significant")}
                        for st, x in rep.get("stages", {}).items()},
                runs=[dict(ratio=r.get("ratio"), amplitude_deg=r.get("amplitude_deg"),
                           real_omega_deg_s=r.get("object_dynamics", {}).get("real_omega_deg_s"),
                           sim_omega_deg_s=r.get("object_dynamics", {}).get("sim_omega_deg_s"),
                           sim_omega_sd_deg_s=r.get("object_dynamics", {}).get("sim_omega_sd_deg_s"))
                      for r in rep.get("runs", [])])


def from_compact(rec: dict) -> dict:
    rd = dict(rec["read"])
    rd["names"], rd["flagged"] = set(rd["names"]), set(rd["flagged"])
    return dict(index=rec["index"], case=rec["case"], read=rd, shrink=rec["shrink"], wall_s=rec.get("wall_s"))


def _figure_rows(s: dict) -> list[str]:
    f = lambda v: "n/a" if v is None else f"{v:.0%}"
    rows = [("top-1 named (in-library, one effect)", "top1_in_library", "n_in_library"),
            ("false alarms (no effect)", "false_alarm_rate", "n_none"),
            ("out-of-library never blamed on a library effect", "outside_not_blamed", "n_outside"),
            ("right stage(s) flagged", "right_stage", "n_stage"),
            ("median held-out shrinkage of the true stage's gap", "median_stage_shrinkage", "n_shrinkage"),
            ("both named (two effects)", "both_named", "n_two")]
    lines = ["| figure | measured | 95 % interval | n | target | reading |", "|---|---|---|---|---|---|"]
    for label, k, nk in rows:
        op, tv = TARGETS[k]
        iv = s.get("interval_95", {}).get(k)
        ivs = "n/a" if iv is None else f"{iv[0]:.0%}-{iv[1]:.0%}"
        lines.append(f"| {label} | {f(s[k])} | {ivs} | {s[nk]} | {op} {tv:.0%} | {target_reading(s[k], iv, op, tv)} |")
    return lines


def format_tables(res: dict) -> str:
    """The per-split tables as Markdown (for people: the CLI and the bench print it)."""
    lines = []
    pools = [k for k, v in res.items() if k not in SPLITS and isinstance(v, dict) and "pool" in v]
    for split in list(SPLITS) + pools:
        s = res.get(split)
        if not s or not s["cases"]:
            continue
        if "pool" in s:
            lines.append(f"\n### {' + '.join(s['pool'])} pooled: {s['cases']} cases\n")
        else:
            lines += _split_head(split, s)
        lines += _figure_rows(s)
        sc = s.get("stands_clear")
        if sc:
            lines.append(f"\nOver the {sc['cases']} cases whose every effect stands clear of the scatter on its own "
                         f"(effect RMS z > significant_gap, measured from the reality with and without it) and the "
                         f"no-effect cases; {sc['left_out']} cases left out:\n")
            lines += _figure_rows(sc)
    return "\n".join(lines)


def _split_head(split: str, s: dict) -> list[str]:
    """A split's title and its confusion tables (Markdown lines)."""
    lines = []
    title = {"calibration": "calibration forms", "heldout": "held-out forms (never used for any threshold)",
             "fresh": "fresh forms (written after the library's latest forms; never seen by its design)",
             "fresh2": "fresh2 forms (written after the actuation form-residual rule; never seen by any "
                       "decision of the diagnosis)",
             "fresh3": "fresh3 forms (sampled and non-smooth servos, written after the third round; never seen "
                       "by any decision of the diagnosis)",
             "fresh4": "fresh4 forms (servos that shake the plate, written after the fourth round; never seen by "
                       "any decision of the diagnosis)",
             "fresh6": "fresh6 forms (written after the sixth round; never seen by any threshold)",
             "fresh7": "fresh7 forms (written after fresh6, by an author who had not seen the diagnosis' code; "
                       "never seen by any threshold)",
             "fresh8": "fresh8 forms (written after fresh7, by an author who had not seen the diagnosis' code; "
                       "never seen by any threshold)",
             "fresh9": "fresh9 forms (written after the eighth round, by an author who had not seen the "
                       "diagnosis' code; never seen by any threshold)",
             "fresh10": "fresh10 forms (written after the ninth round, by an author who had not seen the "
                        "diagnosis' code; never seen by any threshold)",
             "fresh11": "fresh11 forms (written after the tenth round, by an author who had not seen the "
                        "diagnosis' code; never seen by any threshold)",
             "fresh12": "fresh12 forms (written after the rate-limited servo and the pose predictor, by an author "
                        "who had not seen the diagnosis' code; never seen by any threshold)",
             "fresh13": "fresh13 forms (written after fresh12, with three speed-saturating servos, by an author "
                        "who had not seen the diagnosis' code; never seen by any threshold)",
             "fresh14": "fresh14 forms (written after the cycle-statistics camera rule, by an author who had not "
                        "seen the diagnosis' code; never seen by any threshold)",
             "fresh15": "fresh15 forms (written after the plate-off-the-model rule and the transform camera form, "
                        "by an author who had not seen the diagnosis' code; never seen by any threshold)",
             "fresh16": "fresh16 forms (written after the interpolated camera form, by an author who had not seen "
                        "the diagnosis' code; never seen by any threshold)",
             "fresh17": "fresh17 forms (written after the scale camera form, by an author who had not seen "
                        "the diagnosis' code; never seen by any threshold)",
             "fresh18": "fresh18 forms (written after the roll camera form, by an author who had not seen "
                        "the diagnosis' code; never seen by any threshold)",
             "fresh19": "fresh19 forms (written after the marker camera form, by an author who had not seen "
                        "the diagnosis' code; never seen by any threshold)",
             "fresh20": "fresh20 forms (written after the feed-forward servo form, by an author who had not seen "
                        "the diagnosis' code; never seen by any threshold)",
             "fresh5": "fresh5 forms (servos and object effects written after the fifth round; never seen by any "
                       "decision of the diagnosis)"}.get(
        split, f"{split} forms (written by an author who had not seen the diagnosis' code; never seen by any "
               f"threshold)")
    lines.append(f"\n### {title}: {s['cases']} cases\n")
    for key, head in (("confusion_effect", "true form(s) \\ named"), ("confusion_stage", "true stage \\ flagged")):
        conf = s[key]
        cols = sorted({p for row in conf.values() for p in row})
        lines.append("| " + head + " | " + " | ".join(cols) + " |")
        lines.append("|---" * (len(cols) + 1) + "|")
        for t in sorted(conf):
            lines.append(f"| {t} | " + " | ".join(str(conf[t].get(c, "")) for c in cols) + " |")
        lines.append("")
    return lines
