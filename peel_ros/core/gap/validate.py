"""Blind cases: "real" runs recorded with the simulator plus a withheld effect, written as bags, diagnosed
without being told (diagnose reads only the bags and the nominal object YAML).

Per case (all drawn from the seed, none fixed in the code): an effect (a library one with probability 0.6,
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
from peel_ros.core.kinematics import ik, nominal_q
from peel_ros.core.params import DEG, ObjectConfig, PlateMotion, SheetEffects, SimConfig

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
    from peel_ros.core.sweep import run_tasks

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
    from peel_ros.core.simulation import simulate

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


def score(cases: list[dict]) -> dict:
    """Confusion table and the figures of merit over diagnosed cases (each with 'truth' and 'report').

    Shrinkage with the right effect (held-out, that effect's candidate entry): of the worst-stage RMS z
    (1 - G_after / G_before), of the systematic part (the excess over the scatter), and of the RMS omega_B
    error (only where the effect changes omega_B: not for command/camera latency, a pure delay leaves it)."""
    conf: dict = {}
    inlib, none, out, shrink, shrink_x, shrink_w = [], [], [], [], [], []
    for c in cases:
        t, p = c["truth"]["effect"], c["report"]["verdict"]["effect"]
        conf.setdefault(t, {}).setdefault(p, 0)
        conf[t][p] += 1
        if t in E.EFFECTS:
            inlib.append(p == t)
            cand = next((x for x in c["report"]["candidates"] if x["effect"] == t), None)
            v = c["report"]["verdict"]
            if cand is not None and v["gap_before"] > 0:
                shrink.append(1.0 - cand["heldout_gap"] / v["gap_before"])
                shrink_x.append(cand["reduction"])
                if t not in ("command_latency", "camera_latency") and v["heldout_gap_before"] > 0:
                    shrink_w.append(1.0 - cand["heldout_omega_rms_deg_s"] / v["heldout_gap_before"])
        elif t == "none":
            none.append(p != "none")
        else:
            out.append(p == "unexplained")
    f = lambda a: (float(np.mean(a)) if a else None)
    m = lambda a: (float(np.median(a)) if a else None)
    return dict(cases=len(cases), confusion=conf, top1_in_library=f(inlib), n_in_library=len(inlib),
                false_alarm_rate=f(none), n_none=len(none), out_of_library_unexplained=f(out), n_out=len(out),
                median_shrinkage=m(shrink), median_shrinkage_excess=m(shrink_x), median_shrinkage_omega=m(shrink_w),
                n_shrinkage_omega=len(shrink_w))


def run_validation(n_cases: int, seed: int, nominal: ObjectConfig, arm, cfg, workdir: Path | None = None,
                   n_runs: int = 5, workers=None, scheduler=None, progress=True, keep: bool = False,
                   ground_truth: bool = False, log=None) -> dict:
    from peel_ros.core.gap.bags import load_runs
    from peel_ros.core.gap.fit import diagnose

    rng = np.random.default_rng(seed)
    base = Path(workdir) if workdir else Path(tempfile.mkdtemp(prefix="peel_gap_validate_"))
    base.mkdir(parents=True, exist_ok=True)
    obj_yaml = base / "object.yaml"
    with open(obj_yaml, "w") as fh:
        yaml.safe_dump({k: (list(map(list, v)) if k == "mark_tiles" else v) for k, v in asdict(nominal).items()}, fh)
    from peel_ros.core.params import load_object

    obj_for_diag = load_object(str(obj_yaml))
    results = []
    try:
        for ci in range(n_cases):
            case = draw_case(rng, n_runs)
            cdir = base / f"case_{ci:03d}"
            bag = cdir / "bag"
            cdir.mkdir(exist_ok=True)
            if bag.exists():
                shutil.rmtree(bag)
            write_case_bag(bag, case, nominal, arm, cfg, ground_truth=ground_truth, workers=workers)
            # the diagnosis sees only the bag and the object YAML
            runs = load_runs([bag], arm, cfg)
            cache: dict = {}
            rep = diagnose(runs, obj_for_diag, cfg, arm, workers=workers, scheduler=scheduler, progress=progress,
                           sim_cache=cache)
            if keep:
                import pickle

                with open(cdir / "sims.pkl", "wb") as fh:
                    pickle.dump(cache, fh)
            truth = dict(effect=case["effect"], strength=case["strength"], ratios=case["ratios"])
            results.append(dict(case=ci, truth=truth, report=rep))
            (base / "truth").mkdir(exist_ok=True)
            with open(base / "truth" / f"case_{ci:03d}.json", "w") as fh:
                json.dump(dict(truth=truth, verdict=rep["verdict"]), fh, indent=1, default=float)
            if log:
                v = rep["verdict"]
                log(f"case {ci}: truth {case['effect']} ({case['strength']}) -> {v['effect']} "
                    f"(gap {v['gap_before']:.2f} -> {v['gap_after']:.2f}; best {v['best_candidate']})")
            if not keep:
                shutil.rmtree(bag, ignore_errors=True)
    finally:
        if not keep and workdir is None:
            shutil.rmtree(base, ignore_errors=True)
    out = score(results)
    out["seed"] = seed
    out["per_case"] = [dict(case=r["case"], truth=r["truth"]["effect"], strength=r["truth"]["strength"],
                            verdict=r["report"]["verdict"]["effect"], best=r["report"]["verdict"]["best_candidate"],
                            gap_before=r["report"]["verdict"]["gap_before"],
                            candidates={c["effect"]: round(c["heldout_gap"], 3) for c in r["report"]["candidates"]})
                       for r in results]
    return out
