"""The diagnosis: simulations of every run (seeded starts), stage statistics, leave-one-out fits of each
candidate effect, held-out ranking with bootstrap uncertainty, and the verdict.

Statistics are compared as z-scores: z = (real - mean over seeds) / sqrt(var over seeds (1 + 1/S) + floor^2),
so a difference counts only where it stands clear of the simulator's own scatter (chaotic above
omega_p/omega_n ~ 2.4) plus a floor for the measurement noise and the nominal parameters' uncertainty.
The gap of a model is G = RMS of all its z (actuation 8 per run, object dynamics 6, sensing 5 with truth).
Every candidate is scored on held-out runs only (leave-one-out: fitted on the other runs).
"""
from __future__ import annotations

import math
import warnings
from collections import Counter
from dataclasses import asdict, dataclass, replace

import numpy as np

from peel_ros.core.gap import effects as E
from peel_ros.core.gap import stages as S
from peel_ros.core.gap.bags import RunData
from peel_ros.core.sweep import run_tasks
from peel_ros.core.params import ObjectConfig, PlateMotion, SheetEffects, SimConfig


# ---- simulations -----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class SimTask:
    run: int
    obj: ObjectConfig
    omega: float
    ramp_s: float
    plate: E.Plate
    effects: SheetEffects
    seed: int
    t_obs: tuple
    cfg: object

    @property
    def key(self):
        p = self.plate
        return (self.run, round(p.amplitude_deg, 4), round(p.linear_amplitude_mm, 4), round(p.x_phase_deg, 3),
                tuple(round(v, 9) for v in asdict(self.effects).values()), self.seed)


def sim_worker(task: SimTask) -> dict:
    """One seeded simulation of one run's window -> object-stage statistics at the vision stamps."""
    from peel_ros.core.simulation import simulate

    cfg = task.cfg
    sim = SimConfig(dt_s=cfg.sim_dt_s, duration_s=cfg.sim_duration_s, settle_s=cfg.settle_s, stop_on_failure=False,
                    seed=task.seed)
    m = PlateMotion(amplitude_deg=task.plate.amplitude_deg, linear_amplitude_mm=task.plate.linear_amplitude_mm,
                    omega_p_rad_s=task.omega, ramp_s=task.ramp_s)
    fx = replace(task.effects, x_phase_deg=task.plate.x_phase_deg)
    r = simulate(task.obj, m, sim, seed=task.seed, omega_n_rad_s=cfg.omega_n_rad_s, record=True, effects=fx)
    if r.failure == "diverged" or len(r.samples.get("t", ())) < 10:
        return dict(ok=False, phase=r.phase)
    st = S.sim_object_stats(r.samples, np.asarray(task.t_obs), task.omega, math.radians(task.plate.x_phase_deg), cfg)
    st.update(ok=True, phase=r.phase, wall_s=r.wall_s, max_slip_mm=r.max_center_slip_mm)
    return st


class SimBank:
    """Cache of seeded simulations keyed by (run, plate, effects, seed); run() computes the missing ones."""

    def __init__(self, obj, runs, cfg, workers=None, scheduler=None, progress=True):
        self.obj, self.runs, self.cfg = obj, runs, cfg
        self.workers, self.scheduler, self.progress = workers, scheduler, progress
        self.done: dict = {}
        self.pending: dict = {}
        self.wall_s = 0.0

    def request(self, r: int, plate: E.Plate, fx: SheetEffects = SheetEffects()) -> tuple:
        run = self.runs[r]
        keys = []
        for s in range(self.cfg.seeds):
            t = SimTask(r, self.obj, run.omega_p_rad_s, run.ramp_s, plate, fx, s, tuple(run.pose[:, 0]), self.cfg)
            if t.key not in self.done:
                self.pending[t.key] = t
            keys.append(t.key)
        return tuple(keys)

    def run(self, desc="simulations") -> None:
        if not self.pending:
            return
        tasks = list(self.pending.values())
        res = run_tasks(sim_worker, tasks, workers=self.workers, scheduler=self.scheduler, progress=self.progress,
                        desc=desc)
        for t, v in zip(tasks, res):
            self.done[t.key] = v
            self.wall_s += v.get("wall_s", 0.0)
        self.pending.clear()

    def summary(self, keys: tuple) -> dict:
        """Mean / variance over seeds of the object statistics (failed seeds dropped)."""
        vals = [self.done[k] for k in keys if self.done[k].get("ok")]
        if not vals:
            raise RuntimeError("every seeded simulation of a run diverged")
        out = {"n": len(vals)}
        for s in S.OBJ_STATS:
            a = np.array([v[s] for v in vals])
            out[s] = float(a.mean())
            out[s + "_var"] = float(a.var(ddof=1)) if len(a) > 1 else 0.0
        out["omega_sd"] = math.sqrt(out["omega_deg_s_var"])
        with warnings.catch_warnings():  # a phase bin without vision samples stays NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            out["prof_rate"] = np.nanmean([v["prof_rate"] for v in vals], axis=0).tolist()
            out["prof_x"] = np.nanmean([v["prof_x"] for v in vals], axis=0).tolist()
        out["phase"] = Counter(v["phase"] for v in vals).most_common(1)[0][0]
        return out


# ---- z-scores ------------------------------------------------------------------------------------------------

def object_z(real: dict, model: dict, cfg, nseeds: int) -> np.ndarray:
    """z of the object-stage statistics (6,) of one run against a model summary."""
    k = 1.0 + 1.0 / max(nseeds, 1)
    z = []
    for s in S.OBJ_STATS:
        if s == "omega_deg_s":
            fl = max(cfg.floor_omega_deg_s, cfg.floor_omega_frac * abs(model[s]))
        elif s == "drift_mm":
            fl = max(cfg.floor_drift_mm, cfg.floor_drift_frac * abs(model[s]))
        else:
            c = "cx" if s.startswith("cx") else "cy"
            fl = max(cfg.floor_cyc_mm, cfg.floor_cyc_frac * abs(complex(model[c + "_re"], model[c + "_im"])))
        z.append((real[s] - model[s]) / math.sqrt(model[s + "_var"] * k + fl * fl))
    return np.array(z)


def shifted(model: dict, omega: float, d: float) -> dict:
    """Model summary with the centre fundamental delayed by d (camera latency)."""
    m = dict(model)
    rot = np.exp(-1j * omega * d)
    for c in ("cx", "cy"):
        v = complex(m[c + "_re"], m[c + "_im"]) * rot
        m[c + "_re"], m[c + "_im"] = v.real, v.imag
    return m


def sensing_z(sens: dict | None, omega: float, d: float, cfg) -> np.ndarray:
    if sens is None:
        return np.zeros(0)
    g = sens["truth"]
    rot = np.exp(-1j * omega * d) - 1.0
    pred = {"d_omega_deg_s": 0.0}
    for c in ("cx", "cy"):
        v = complex(g[c + "_re"], g[c + "_im"]) * rot
        pred["d" + c + "_re"], pred["d" + c + "_im"] = v.real, v.imag
    z = [(sens["d_omega_deg_s"] - 0.0) / cfg.floor_sensing_omega_deg_s]
    for s in S.SENS_STATS[1:]:
        z.append((sens[s] - pred[s]) / cfg.floor_sensing_mm)
    return np.array(z)


def interp_model(models: list[dict], nodes: np.ndarray, u: float) -> dict:
    """Linear interpolation of model summaries between strength nodes (clamped to the grid)."""
    u = float(np.clip(u, nodes[0], nodes[-1]))
    k = int(np.clip(np.searchsorted(nodes, u, side="right") - 1, 0, len(nodes) - 2))
    a = (u - nodes[k]) / (nodes[k + 1] - nodes[k])
    m0, m1 = models[k], models[k + 1]
    out = {}
    for s in S.OBJ_STATS:
        out[s] = (1 - a) * m0[s] + a * m1[s]
        out[s + "_var"] = (1 - a) * m0[s + "_var"] + a * m1[s + "_var"]
    out["prof_rate"] = ((1 - a) * np.array(m0["prof_rate"]) + a * np.array(m1["prof_rate"])).tolist()
    out["prof_x"] = ((1 - a) * np.array(m0["prof_x"]) + a * np.array(m1["prof_x"])).tolist()
    out["phase"] = m0["phase"] if a < 0.5 else m1["phase"]
    out["n"] = min(m0["n"], m1["n"])
    return out


def fine_grid(nodes: np.ndarray, per: int) -> np.ndarray:
    parts = [np.linspace(nodes[i], nodes[i + 1], per, endpoint=False) for i in range(len(nodes) - 1)]
    return np.concatenate(parts + [nodes[-1:]])


# ---- the diagnosis ------------------------------------------------------------------------------------------

@dataclass
class Candidate:
    name: str
    stage: str
    z: list            # per run: dict stage -> z array (held-out)
    pred: list         # per run: object-stage model summary used for the held-out prediction
    params_all: object  # fitted on all runs
    params_loo: list   # per held-out run
    params_boot: list


def diagnose(runs: list[RunData], obj: ObjectConfig, cfg, arm, workers=None, scheduler=None, progress=True,
             effects: tuple = E.EFFECTS, rng_seed: int = 0, sim_cache: dict | None = None) -> dict:
    """Diagnose the gap of the runs (bags already split); returns the report dict (see docs/gap.md).

    sim_cache: a dict of finished simulations (updated in place) to reuse between calls on the same runs and
    simulation settings (recalibrating thresholds needs no new simulations)."""
    R = len(runs)
    if R < 3:
        raise ValueError(f"need >= 3 runs to fit on some and hold out others, got {R}")
    omegas = np.array([r.omega_p_rad_s for r in runs])
    ratios = omegas / cfg.omega_n_rad_s
    real = [S.real_object_stats(r, cfg) for r in runs]
    sens = [S.sensing_stats(r, cfg) for r in runs]
    H = np.array([S.actuation_ratios(r) for r in runs])
    Hsig = np.array([S.actuation_sigma(r, cfg) for r in runs])
    gx = E.x_gradient(arm)
    p_cmd = [E.Plate(*r.plate_cmd) for r in runs]
    p_meas = [E.Plate(*r.plate_meas) for r in runs]
    p_obj = [pc if pm.close_to(pc, cfg.snap_amplitude_frac, cfg.snap_phase_deg) else pm
             for pc, pm in zip(p_cmd, p_meas)]
    bank = SimBank(obj, runs, cfg, workers, scheduler, progress)
    if sim_cache is not None:
        bank.done = sim_cache
    k_nom = [bank.request(i, p_obj[i]) for i in range(R)]
    k_cmd = [bank.request(i, p_cmd[i]) for i in range(R)]
    grid_keys = {}
    for name in E.GRID_EFFECTS:
        if name not in effects:
            continue
        nodes = E.grid(cfg, name)
        grid_keys[name] = [[k_nom[i]] + [bank.request(i, E.apply_plate_effect(name, u, p_obj[i], omegas[i], cfg),
                                                      E.sheet_effects(name, u)) for u in nodes[1:]]
                           for i in range(R)]
    bank.run("gap: simulations")
    nom = [bank.summary(k) for k in k_nom]
    cmd = [bank.summary(k) for k in k_cmd]
    S_ = cfg.seeds
    rng = np.random.default_rng(rng_seed)
    boots = [rng.integers(0, R, R) for _ in range(cfg.bootstrap)]

    def act_z(i, Hp):
        e = (H[i] - Hp) / Hsig[i]
        return np.concatenate([e.real, e.imag])

    def base_z(i, model=None, Hp=None, d_cam=0.0):
        model = nom[i] if model is None else model
        return {"actuation": act_z(i, np.ones(4) if Hp is None else Hp),
                "object_dynamics": object_z(real[i], model, cfg, S_),
                "sensing": sensing_z(sens[i], omegas[i], d_cam, cfg)}

    cands: dict[str, Candidate] = {}
    # paper's model: object stage driven by the measured plate motion
    cands["none"] = Candidate("none", "-", [base_z(i) for i in range(R)], nom, None, [None] * R, [])
    W = 1.0 / Hsig ** 2

    # actuation effects (closed form on the joints)
    phase2 = {}
    for name in ("actuator_lag", "command_latency"):
        if name not in effects:
            continue
        fitf = (lambda idx: E.fit_lag(omegas[idx], H[idx], W[idx])) if name == "actuator_lag" else \
            (lambda idx: E.fit_delay(omegas[idx], H[idx], W[idx]))
        Hf = (lambda w, p: E.lag_H(w, p)) if name == "actuator_lag" else (lambda w, p: E.delay_H(w, p))
        loo = [fitf(np.array([j for j in range(R) if j != i])) for i in range(R)]
        zs, preds = [], []
        for i in range(R):
            Hp = Hf(omegas[i], loo[i])
            zs.append(base_z(i, Hp=Hp))
            pp = _predicted_plate(p_cmd[i], runs[i].c_cmd, Hp, gx)
            if pp.close_to(p_obj[i], cfg.snap_amplitude_frac, cfg.snap_phase_deg):
                preds.append(("nom", i))
            elif pp.close_to(p_cmd[i], cfg.snap_amplitude_frac, cfg.snap_phase_deg):
                preds.append(("cmd", i))
            else:
                preds.append(("new", bank.request(i, pp)))
        phase2[name] = preds
        pb = [fitf(b) for b in boots[:100]]
        cands[name] = Candidate(name, "actuation", zs, None, fitf(np.arange(R)), loo, pb)
    bank.run("gap: actuation predictions")
    for name, preds in phase2.items():
        cands[name].pred = [nom[i] if kind == "nom" else cmd[i] if kind == "cmd" else bank.summary(i)
                            for kind, i in preds]

    # camera latency (closed form against the simulation, or against the truth when there is one)
    if "camera_latency" in effects:
        has_truth = all(s is not None for s in sens)
        if has_truth:
            C_obs = np.array([[complex(s["vision"][c + "_re"], s["vision"][c + "_im"]) for c in ("cx", "cy")] for s in sens])
            C_ref = np.array([[complex(s["truth"][c + "_re"], s["truth"][c + "_im"]) for c in ("cx", "cy")] for s in sens])
            Wc = np.ones_like(C_obs.real)
        else:
            C_obs = np.array([[complex(rr[c + "_re"], rr[c + "_im"]) for c in ("cx", "cy")] for rr in real])
            C_ref = np.array([[complex(m[c + "_re"], m[c + "_im"]) for c in ("cx", "cy")] for m in nom])
            Wc = 1.0 / np.array([[m[c + "_re_var"] + m[c + "_im_var"] + cfg.floor_cyc_mm ** 2 for c in ("cx", "cy")]
                                 for m in nom])
        fitc = lambda idx: E.fit_camera_delay(omegas[idx], C_obs[idx], C_ref[idx], Wc[idx])
        loo = [fitc(np.array([j for j in range(R) if j != i])) for i in range(R)]
        zs = [base_z(i, model=shifted(nom[i], omegas[i], loo[i]), d_cam=loo[i]) for i in range(R)]
        preds = [shifted(nom[i], omegas[i], loo[i]) for i in range(R)]
        cands["camera_latency"] = Candidate("camera_latency", "sensing", zs, preds, fitc(np.arange(R)), loo,
                                            [fitc(b) for b in boots[:100]])

    # object-stage grid effects: 1-D scan, interpolated
    for name, keys in grid_keys.items():
        nodes = np.array(E.grid(cfg, name))
        models = [[bank.summary(k) for k in keys[i]] for i in range(R)]
        fine = fine_grid(nodes, max(2, cfg.fine_points // (len(nodes) - 1)))
        Z2 = np.array([[float(np.sum(object_z(real[i], interp_model(models[i], nodes, u), cfg, S_) ** 2))
                        for u in fine] for i in range(R)])
        tot = Z2.sum(axis=0)
        loo_u = [float(fine[int(np.argmin(tot - Z2[i]))]) for i in range(R)]
        preds = [interp_model(models[i], nodes, loo_u[i]) for i in range(R)]
        zs = [base_z(i, model=preds[i]) for i in range(R)]
        pb = [float(fine[int(np.argmin(Z2[b].sum(axis=0)))]) for b in boots[:100]]
        cands[name] = Candidate(name, "object_dynamics", zs, preds, float(fine[int(np.argmin(tot))]), loo_u, pb)

    return _assemble(runs, cfg, cands, real, sens, nom, cmd, H, ratios, boots, bank)


def _predicted_plate(pc: E.Plate, c_cmd: np.ndarray, Hp: np.ndarray, gx: np.ndarray) -> E.Plate:
    """The commanded plate motion through joint transfer functions Hp (ratios applied to the FK plate)."""
    cx0 = complex(np.dot(gx, c_cmd))
    hx = complex(np.dot(gx, c_cmd * Hp)) / cx0 if abs(cx0) > 1e-12 else 1.0
    h4 = complex(Hp[3])
    return E.Plate(pc.amplitude_deg * abs(h4), pc.linear_amplitude_mm * abs(hx),
                   pc.x_phase_deg + math.degrees(np.angle(hx / h4)))


# ---- assembling the verdict ---------------------------------------------------------------------------------

def _stage_ms(zs: list, idx=None) -> dict:
    """Mean z^2 per stage over runs idx (stages without statistics are left out)."""
    idx = range(len(zs)) if idx is None else idx
    ss: dict = {}
    for i in idx:
        for st, z in zs[i].items():
            if len(z):
                a = ss.setdefault(st, [0.0, 0])
                a[0] += float(np.sum(z ** 2))
                a[1] += len(z)
    return {st: v[0] / v[1] for st, v in ss.items()}


def _gap(zs: list, idx=None, stage=None) -> float:
    """RMS z of one stage, or of the worst stage (stage=None): the gap in "standard deviations of the scatter"."""
    ms = _stage_ms(zs, idx)
    if stage is not None:
        return math.sqrt(ms[stage]) if stage in ms else 0.0
    return math.sqrt(max(ms.values())) if ms else 0.0


def _excess(zs: list, idx=None) -> float:
    """Sum over stages of the mean z^2 in excess of the null's 1: what a model leaves unexplained."""
    return float(sum(max(v - 1.0, 0.0) for v in _stage_ms(zs, idx).values()))


def _rms(a) -> float:
    a = np.asarray(a, float)
    return float(math.sqrt(np.mean(a ** 2))) if len(a) else 0.0


def _phase_err_deg(real: dict, model: dict) -> float:
    a = complex(real["cx_re"], real["cx_im"])
    b = complex(model["cx_re"], model["cx_im"])
    return abs(math.degrees(np.angle(a / b))) if abs(a) > 1e-9 and abs(b) > 1e-9 else 0.0


CYCLE_PARTS = ["X rising through centre, decelerating", "approaching +X extreme (reversal)",
               "leaving +X extreme, accelerating", "X falling toward centre, accelerating",
               "X falling through centre, decelerating", "approaching -X extreme (reversal)",
               "leaving -X extreme, accelerating", "X rising toward centre, accelerating"]


def cycle_part(b: int) -> str:
    """What the plate does in phase bin b of 8 (psi = phase of X = B_p sin psi; Theta = -A_p sin psi)."""
    return CYCLE_PARTS[b % 8]


def _assemble(runs, cfg, cands, real, sens, nom, cmd, H, ratios, boots, bank) -> dict:
    R = len(runs)
    names = list(cands)
    G = {n: _gap(cands[n].z) for n in names}
    Gb = {n: np.array([_gap(cands[n].z, b) for b in boots]) for n in names}
    X = {n: _excess(cands[n].z) for n in names}
    Xb = {n: np.array([_excess(cands[n].z, b) for b in boots]) for n in names}
    MS = {n: float(sum(_stage_ms(cands[n].z).values())) for n in names}
    G0 = G["none"]
    order = sorted([n for n in names if n != "none"], key=lambda n: (X[n], MS[n]))
    best = order[0] if order else None
    # held-out improvement of the best candidate (sum over stages of the drop in mean z^2)
    improvement = (MS["none"] - MS[best]) if best else 0.0
    significant = G0 > cfg.significant_gap or improvement >= cfg.min_heldout_improvement
    red = {n: (1.0 - X[n] / X["none"]) if X["none"] > 0 else 0.0 for n in names}
    red_b = {n: 1.0 - Xb[n] / np.maximum(Xb["none"], 1e-12) for n in names}
    ties = []
    if best is not None:
        for n in order[1:]:
            d = Xb[n] - Xb[best]
            se = float(d.std()) or 1e-12
            if X[n] - X[best] < cfg.ambiguity_se * se:
                ties.append(n)
    explained = (best is not None and red[best] >= cfg.min_reduction
                 and G[best] <= cfg.max_after_factor * cfg.significant_gap)
    if not significant:
        effect = "none"
    elif explained:
        effect = best
    else:
        effect = "unexplained"

    # user-unit gaps (held-out): omega_B RMS, drift RMS, cycle-phase error
    real_w = np.array([r["omega_deg_s"] for r in real])
    real_d = np.array([r["drift_mm"] for r in real])

    def units(models):
        return dict(omega_rms_deg_s=_rms(real_w - np.array([m["omega_deg_s"] for m in models])),
                    drift_rms_mm=_rms(real_d - np.array([m["drift_mm"] for m in models])),
                    cycle_phase_err_deg=float(np.mean([_phase_err_deg(r, m) for r, m in zip(real, models)])))

    before = units(cmd)
    cand_out = []
    for n in order:
        c = cands[n]
        after = units(c.pred)
        pa = c.params_all
        pb = c.params_boot
        unc = None
        if pb:
            arr = np.array(pb, float)
            unc = np.std(arr, axis=0).tolist() if arr.ndim > 1 else float(np.std(arr))
        cand_out.append(dict(
            effect=n, stage=c.stage, params=E.params_of(n, pa if not isinstance(pa, np.ndarray) else pa.tolist()),
            raw_param=pa.tolist() if isinstance(pa, np.ndarray) else pa, raw_param_sd=unc,
            loo_params=[p.tolist() if isinstance(p, np.ndarray) else p for p in c.params_loo],
            heldout_gap=G[n], heldout_gap_sd=float(Gb[n].std()), heldout_excess=X[n], reduction=red[n],
            reduction_ci90=[float(np.percentile(red_b[n], 5)), float(np.percentile(red_b[n], 95))],
            heldout_stage_gap={st: _gap(c.z, stage=st) for st in ("actuation", "object_dynamics", "sensing")},
            heldout_omega_rms_deg_s=after["omega_rms_deg_s"], heldout_drift_rms_mm=after["drift_rms_mm"],
            heldout_cycle_phase_err_deg=after["cycle_phase_err_deg"]))
    if best is not None and effect not in ("none", "unexplained"):
        after_best = units(cands[best].pred)
        zs_after = cands[best].z
    else:
        after_best = before if effect != "none" or best is None else units(cands[best].pred)
        zs_after = cands["none"].z
    if effect == "none":
        after_best = before
    # per-run, per-stage table
    per_run = []
    for i, r in enumerate(runs):
        amp, ph = S.amp_phase(H[i])
        zr = cands["none"].z[i]
        per_run.append(dict(
            run=r.label, ratio=float(ratios[i]), omega_p_rad_s=r.omega_p_rad_s, amplitude_deg=r.amplitude_deg,
            linear_amplitude_mm=r.linear_amplitude_mm,
            plate_measured=dict(zip(("amplitude_deg", "linear_amplitude_mm", "x_phase_deg"), r.plate_meas)),
            actuation=dict(amplitude_err_pct=amp.tolist(), phase_err_deg=ph.tolist(),
                           gap=_rms(zr["actuation"]),
                           significant=bool(_rms(zr["actuation"]) > cfg.run_significant_z)),
            object_dynamics=dict(
                real_omega_deg_s=real[i]["omega_deg_s"], sim_omega_deg_s=nom[i]["omega_deg_s"],
                sim_omega_sd_deg_s=nom[i]["omega_sd"], real_drift_mm=real[i]["drift_mm"],
                sim_drift_mm=nom[i]["drift_mm"], cycle_phase_err_deg=_phase_err_deg(real[i], nom[i]),
                sim_locomotion_phase=nom[i]["phase"], gap=_rms(zr["object_dynamics"]),
                z=zr["object_dynamics"].tolist(),
                significant=bool(_rms(zr["object_dynamics"]) > cfg.run_significant_z),
                residual_rate_profile=(np.array(real[i]["prof_rate"]) - np.array(nom[i]["prof_rate"])).tolist(),
                residual_x_profile=(np.array(real[i]["prof_x"]) - np.array(nom[i]["prof_x"])).tolist(),
                real_rate_profile=real[i]["prof_rate"], sim_rate_profile=nom[i]["prof_rate"],
                real_x_profile=real[i]["prof_x"], sim_x_profile=nom[i]["prof_x"]),
            sensing=(None if sens[i] is None else dict(
                omega_err_deg_s=sens[i]["d_omega_deg_s"], gap=_rms(zr["sensing"]),
                significant=bool(_rms(zr["sensing"]) > cfg.run_significant_z))),
            after=dict(omega_deg_s=(cands[best].pred[i]["omega_deg_s"] if best else None),
                       gap=_gap(zs_after, [i])),
            omega_cmd_sim_deg_s=cmd[i]["omega_deg_s"]))
    where = _where(per_run, cfg)
    stages = {}
    for st in ("actuation", "object_dynamics", "sensing"):
        stages[st] = dict(gap_before=_gap(cands["none"].z, stage=st),
                          gap_after=_gap(zs_after, stage=st),
                          significant=bool(_gap(cands["none"].z, stage=st) > cfg.significant_gap),
                          runs_significant=[p["run"] for p in per_run if (p[st] or {}).get("significant")])
    stages["object_dynamics"].update(omega_rms_before_deg_s=units(nom)["omega_rms_deg_s"],
                                     omega_rms_after_deg_s=after_best["omega_rms_deg_s"])
    stages["sensing"]["has_ground_truth"] = all(s is not None for s in sens)
    verdict = dict(
        effect=effect, best_candidate=best, equally_well=ties if effect not in ("none", "unexplained") else [],
        significant_gap=bool(significant), gap_before=G0, excess_before=X['none'], heldout_improvement=improvement, gap_after=(G[best] if effect not in ("none", "unexplained") else G0),
        gap_reduction=(red[best] if best else 0.0),
        heldout_gap_before=before["omega_rms_deg_s"], heldout_gap_after=after_best["omega_rms_deg_s"],
        heldout_drift_before_mm=before["drift_rms_mm"], heldout_drift_after_mm=after_best["drift_rms_mm"],
        heldout_cycle_phase_err_before_deg=before["cycle_phase_err_deg"],
        heldout_cycle_phase_err_after_deg=after_best["cycle_phase_err_deg"],
        summary=_summary(effect, best, ties, G0, G, red, cands, where, before, after_best, cfg))
    return dict(schema="peel_ros/gap-report/1", verdict=verdict, candidates=cand_out, stages=stages, runs=per_run,
                where=where, config=asdict(cfg),
                compute=dict(simulations=len(bank.done), sim_wall_s=bank.wall_s, seeds=cfg.seeds, runs=R))


def _where(per_run: list, cfg) -> dict:
    out = {}
    for st in ("actuation", "object_dynamics"):
        rs = sorted(per_run, key=lambda p: p["ratio"])
        flags = [bool(p[st]["significant"]) for p in rs]
        sig_r = [p["ratio"] for p, f in zip(rs, flags) if f]
        # onset: the lowest ratio from which every run stands clear of the scatter (None if the top ones do not)
        onset = next((rs[k]["ratio"] for k in range(len(rs)) if all(flags[k:]) and any(flags[k:])), None)
        out[st] = dict(runs=[p["run"] for p, f in zip(rs, flags) if f], ratios=sig_r, onset_ratio=onset,
                       ratio_range=[min(sig_r), max(sig_r)] if sig_r else None, n_runs=len(rs))
    sig = [p for p in per_run if p["object_dynamics"]["significant"]] or per_run
    with warnings.catch_warnings():  # phase bins without samples stay NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        prof = np.nanmean([p["object_dynamics"]["residual_rate_profile"] for p in sig], axis=0)
        profx = np.nanmean([p["object_dynamics"]["residual_x_profile"] for p in sig], axis=0)
    b = int(np.nanargmax(np.abs(prof))) if np.any(np.isfinite(prof)) else 0
    bx = int(np.nanargmax(np.abs(profx))) if np.any(np.isfinite(profx)) else 0
    out["cycle"] = dict(rate_residual_profile_deg_s=prof.tolist(), x_residual_profile_mm=profx.tolist(),
                        peak_rate_bin=b, peak_rate_part=cycle_part(b), peak_x_bin=bx, peak_x_part=cycle_part(bx),
                        bins_deg=[k * 360 / S.N_BINS for k in range(S.N_BINS)])
    return out


def _summary(effect, best, ties, G0, G, red, cands, where, before, after, cfg) -> str:
    parts = []
    od = where["object_dynamics"]
    if od["onset_ratio"] is not None:
        parts.append(f"the object dynamics gap appears from omega_p/omega_n = {od['onset_ratio']:.2f} "
                     f"(largest omega_B residual where the plate is {where['cycle']['peak_rate_part']})")
    elif od["ratio_range"] is not None:
        parts.append(f"the object dynamics gap stands clear of the scatter in {len(od['runs'])} of {od['n_runs']} runs, "
                     f"omega_p/omega_n {od['ratio_range'][0]:.2f}-{od['ratio_range'][1]:.2f} (largest omega_B residual "
                     f"where the plate is {where['cycle']['peak_rate_part']})")
    if where["actuation"]["runs"]:
        parts.append(f"actuation differs from the command in {len(where['actuation']['runs'])} run(s)")
    if effect == "none":
        head = (f"no significant gap (worst-stage RMS z {G0:.2f} <= {cfg.significant_gap}, and no effect improves "
                f"the held-out runs by >= {cfg.min_heldout_improvement} in mean z^2)")
    elif effect == "unexplained":
        head = (f"gap (worst stage RMS z {G0:.2f}) unexplained by the library: the best, {best}, removes "
                f"{red[best]:.0%} of the held-out excess and leaves RMS z {G[best]:.2f} (needs >= "
                f"{cfg.min_reduction:.0%} and <= {cfg.max_after_factor * cfg.significant_gap:.1f})")
    else:
        head = (f"{effect} explains the gap: held-out worst-stage RMS z {G0:.2f} -> {G[effect]:.2f} "
                f"({red[effect]:.0%} of the excess removed), "
                f"omega_B RMS {before['omega_rms_deg_s']:.1f} -> {after['omega_rms_deg_s']:.1f} deg/s")
        if ties:
            head += f"; {', '.join(ties)} explain(s) it equally well (within 1 bootstrap SE)"
    return "; ".join([head] + parts)
