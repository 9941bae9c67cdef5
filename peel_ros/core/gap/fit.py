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
from peel_ros.core.gap import sensing as SN
from peel_ros.core.gap import servo as SV
from peel_ros.core.gap import stages as S
from peel_ros.core.gap.bags import RunData
from peel_ros.core.gap.report import OFF_MODEL, attributed_note, fmt_share, parameter_check_note
from peel_ros.core.report.numbers import sig as fmt_sig
from peel_ros.core.studies.sweep import run_tasks
from peel_ros.core.physics.params import ObjectConfig, PlateMotion, SheetEffects, SimConfig


# ---- simulations -----------------------------------------------------------------------------------------------

LATER_EFFECT_FIELDS = ("adhesion_load", "film_n_s_per_m", "film_range_m", "lateral_amplitude_m", "lateral_phase_deg")
SHEET_DEFAULTS = asdict(SheetEffects())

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
    contact: str = "node"   # SimConfig.contact_point: the nominal discretisation, or the structural check's

    @property
    def key(self):
        p = self.plate
        fx = asdict(self.effects)
        # fields added to SheetEffects later enter the key only when set (older caches stay valid)
        later = {f: fx.pop(f) for f in LATER_EFFECT_FIELDS}
        extra = tuple((f, v) for f, v in later.items() if v != SHEET_DEFAULTS[f])
        k = (self.run, round(p.amplitude_deg, 4), round(p.linear_amplitude_mm, 4), round(p.x_phase_deg, 3),
             tuple(round(v, 9) for v in fx.values()), self.seed)
        k = k + extra + (() if self.contact == "node" else (self.contact,))
        if p.lateral_amplitude_mm != 0.0:   # only a swaying plate has it (older caches stay valid)
            k = k + (("lateral", round(p.lateral_amplitude_mm, 5), round(p.lateral_phase_deg, 3)),)
        return k + ((("residual", p.residual.digest),) if p.residual is not None else ())


def sim_worker(task: SimTask) -> dict:
    """One seeded simulation of one run's window -> object-stage statistics at the vision stamps."""
    from peel_ros.core.physics.simulation import simulate

    cfg = task.cfg
    sim = SimConfig(dt_s=cfg.sim_dt_s, duration_s=cfg.sim_duration_s, settle_s=cfg.settle_s, stop_on_failure=False,
                    seed=task.seed, contact_point=task.contact)
    m = PlateMotion(amplitude_deg=task.plate.amplitude_deg, linear_amplitude_mm=task.plate.linear_amplitude_mm,
                    omega_p_rad_s=task.omega, ramp_s=task.ramp_s)
    fx = task.plate.sheet_effects(task.effects)
    r = simulate(task.obj, m, sim, seed=task.seed, omega_n_rad_s=cfg.omega_n_rad_s, record=True, effects=fx,
                 plate_residual=task.plate.residual)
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

    def request(self, r: int, plate: E.Plate, fx: SheetEffects = SheetEffects(), contact: str = "node",
                obj: ObjectConfig | None = None, variant: tuple = ()) -> tuple:
        """Keys of the run's seeded simulations (missing ones queued). ``obj``: another object than the bank's,
        named by ``variant`` (e.g. ("bending_stiffness_scale", 0.7)), which prefixes its keys (a task's key holds
        no object)."""
        run = self.runs[r]
        keys = []
        for s in range(self.cfg.seeds):
            t = SimTask(r, self.obj if obj is None else obj, run.omega_p_rad_s, run.ramp_s, plate, fx, s,
                        tuple(run.pose[:, 0]), self.cfg, contact)
            k = (("object",) + tuple(variant),) + t.key if variant else t.key
            if k not in self.done:
                self.pending[k] = t
            keys.append(k)
        return tuple(keys)

    def run(self, desc="simulations") -> None:
        if not self.pending:
            return
        items = list(self.pending.items())
        res = run_tasks(sim_worker, [t for _, t in items], workers=self.workers, scheduler=self.scheduler,
                        progress=self.progress, desc=desc)
        for (k, _), v in zip(items, res):
            self.done[k] = v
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
        # share of the seeds whose object left the plate (centre beyond thrown_off_mm from its start)
        out["thrown"] = float(np.mean([v["drift_mm"] > self.cfg.thrown_off_mm for v in vals]))
        # share of the seeds that fail the paper's criterion (slip > 10 mm, turned over, thrown) in the window
        out["failed"] = float(np.mean([v["phase"] == "failure" for v in vals]))
        with warnings.catch_warnings():  # a phase bin without vision samples stays NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            out["prof_rate"] = np.nanmean([v["prof_rate"] for v in vals], axis=0).tolist()
            out["prof_x"] = np.nanmean([v["prof_x"] for v in vals], axis=0).tolist()
        out["phase"] = Counter(v["phase"] for v in vals).most_common(1)[0][0]
        return out


# ---- z-scores ------------------------------------------------------------------------------------------------

def object_z(real: dict, model: dict, cfg, nseeds: int) -> np.ndarray:
    """z of the object-stage statistics (6,) of one run against a model summary.

    The variance is the seeds' scatter (1 + 1/S) + the floor^2 + the structural part real["struct"] (the
    difference between two admissible discretisations of the paper's model at this run, see
    structural_sd). A run whose object left the plate in reality (drift > thrown_off_mm) agrees with a model
    that throws it off, or fails the paper's criterion, in some of its seeds: nothing after the throw is
    comparable, so its z is 0 (cfg.thrown_runs "agree"), or it has none (empty: "omit", the run is left out of
    the stage's mean). Where the model's sheet runs (its seeds' commonest phase), the drift is no prediction: its
    z is 0 (cfg.running_drift "agree"; a failing sheet's seeds spread as widely as its parameters do)."""
    k = 1.0 + 1.0 / max(nseeds, 1)
    if real["drift_mm"] > cfg.thrown_off_mm and (model.get("thrown", 0.0) > 0.0 or model.get("failed", 0.0) > 0.0):
        return np.zeros(0 if cfg.thrown_runs == "omit" else len(S.OBJ_STATS))
    st = real.get("struct") or {}
    z = []
    for s in S.OBJ_STATS:
        if s == "omega_deg_s":
            fl = max(cfg.floor_omega_deg_s, cfg.floor_omega_frac * abs(model[s]))
        elif s == "drift_mm":
            fl = max(cfg.floor_drift_mm, cfg.floor_drift_frac * abs(model[s]))
        else:
            c = "cx" if s.startswith("cx") else "cy"
            fl = max(cfg.floor_cyc_mm, cfg.floor_cyc_frac * abs(complex(model[c + "_re"], model[c + "_im"])))
        z.append((real[s] - model[s]) / math.sqrt(model[s + "_var"] * k + fl * fl + st.get(s, 0.0) ** 2))
    if cfg.running_drift == "agree" and model.get("phase") == "running":
        z[S.OBJ_STATS.index("drift_mm")] = 0.0
    return np.array(z)


def structural_sd(nom: dict, alt: dict, factor: float) -> dict:
    """Per-statistic SD of the model's structural uncertainty at one run: factor x |nominal - alternative| (seed
    means; the centre's fundamental as |dc| / sqrt 2 on each component). The paper does not pin the contact
    discretisation down; where two admissible ones disagree, a gap of that size is not evidence of an effect."""
    out = {s: factor * abs(nom[s] - alt[s]) for s in ("omega_deg_s", "drift_mm")}
    for c in ("cx", "cy"):
        d = abs(complex(nom[c + "_re"], nom[c + "_im"]) - complex(alt[c + "_re"], alt[c + "_im"]))
        out[c + "_re"] = out[c + "_im"] = factor * d / math.sqrt(2.0)
    return out


def shifted(model: dict, omega: float, d: float, plate_x_mm: float, plate_theta_rad: complex = 0j,
            drift_turn: tuple = (0j, 0j)) -> dict:
    """Model summary with the centre fundamental seen through the fitted camera d (a delay in s or a
    sensing.CameraFit; plate_x_mm: the run's measured plate X amplitude, which a transform form adds a share of;
    plate_theta_rad: its measured Theta fundamental, which the roll form adds a length times). A scale form scales
    the drift as well, a marker form adds its offset's turn (drift_turn: the run's measured drift vector and turn,
    sensing.drift_turn; sensing.camera_drift)."""
    m = dict(model)
    if SN.camera_scale(d) != 1.0 or SN.marker_offset(d) is not None:
        dr, var = SN.camera_drift(d, m["drift_mm"], m.get("drift_mm_var", 0.0), *drift_turn)
        m["drift_mm"], m["drift_mm_var"] = float(dr), float(var)
    rot = SN.camera_H(omega, d)
    add = SN.camera_added(omega, d, plate_x_mm, plate_theta_rad)
    for k, c in enumerate(("cx", "cy")):
        v = complex(m[c + "_re"], m[c + "_im"]) * rot + add[k]
        m[c + "_re"], m[c + "_im"] = v.real, v.imag
    return m


def sensing_z(sens: dict | None, omega: float, d: float, cfg, plate_x_mm: float,
              plate_theta_rad: complex = 0j) -> np.ndarray:
    if sens is None:
        return np.zeros(0)
    g = sens["truth"]
    rot = SN.camera_H(omega, d) - 1.0
    add = SN.camera_added(omega, d, plate_x_mm, plate_theta_rad)
    pred = {"d_omega_deg_s": 0.0}
    for k, c in enumerate(("cx", "cy")):
        v = complex(g[c + "_re"], g[c + "_im"]) * rot + add[k]
        pred["d" + c + "_re"], pred["d" + c + "_im"] = v.real, v.imag
    z = [(sens["d_omega_deg_s"] - 0.0) / cfg.floor_sensing_omega_deg_s]
    for s in S.SENS_STATS[1:]:
        z.append((sens[s] - pred[s]) / cfg.floor_sensing_mm)
    return np.array(z)


def interp_model(models: list[dict], nodes: np.ndarray, u: float) -> dict:
    """Linear interpolation of model summaries between strength nodes (clamped to the grid); the nodes run
    monotonically either way (a scan towards a softer sheet runs 1.0, 0.7, 0.5)."""
    nodes = np.asarray(nodes, dtype=float)
    if nodes[-1] < nodes[0]:
        nodes, models = nodes[::-1], models[::-1]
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
    out["thrown"] = (1 - a) * m0.get("thrown", 0.0) + a * m1.get("thrown", 0.0)
    out["failed"] = (1 - a) * m0.get("failed", 0.0) + a * m1.get("failed", 0.0)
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
    form: str | None = None
    plates: list | None = None   # actuation: the held-out predicted plate motion per run
    forms_tried: list | None = None
    with_camera: "Candidate | None" = None   # the parameter check's: with a camera fitted on top


def residual_driven(r: RunData, cfg) -> bool:
    """Whether the run's object stage is driven by its measured plate's motion beyond the sinusoid."""
    h = r.plate_harmonic_accel
    return (cfg.drive_plate_residual_above > 0 and r.plate_residual is not None and math.isfinite(h)
            and h > cfg.drive_plate_residual_above)


def plate_off_model(r: RunData, cfg) -> list[str]:
    """How the run's measured plate moves otherwise than the object stage simulates it (keys of
    report.OFF_MODEL):
    acceleration beyond the sinusoid above max_plate_harmonic_accel (simulated only below the cutoff, and only
    in Theta), a mean Theta, a yaw or a motion across the bar (not simulated at all) beyond the tolerances at
    which a measured plate counts as the commanded one (snap_amplitude_frac of A_p, of B_p + 0.1 mm across the
    bar, as E.Plate.close_to). Empty: the stage simulates the plate as measured. NaN (too few samples) is not
    flagged."""
    a = cfg.snap_amplitude_frac * r.amplitude_deg
    out = []
    for key, v, lim in (("harmonics", r.plate_harmonic_accel, cfg.max_plate_harmonic_accel),
                        ("theta_offset", abs(r.plate_theta_offset_deg), a), ("yaw", r.plate_yaw_deg, a),
                        ("lateral", r.plate_lateral_mm,
                         cfg.snap_amplitude_frac * max(r.linear_amplitude_mm, 1.0) + 0.1)):
        if math.isfinite(v) and v > lim:
            out.append(key)
    return out


def object_plates(runs: list[RunData], cfg, residual: bool = True) -> list[E.Plate]:
    """The plate motion the object stage is simulated with, per run: the measured one (with its motion beyond
    the sinusoid where that is above the encoder's noise, ``residual_driven``, unless residual is False), or
    the commanded one where the two agree within the snap tolerances (the same simulation then serves both)."""
    out = []
    for r in runs:
        pc, pm = E.Plate(*r.plate_cmd), E.Plate(*r.plate_meas)
        if residual and residual_driven(r, cfg):
            out.append(replace(pm, residual=r.plate_residual))
        else:
            out.append(pc if pm.close_to(pc, cfg.snap_amplitude_frac, cfg.snap_phase_deg) else pm)
    return out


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
    # the object statistics of the vision, with its drift's vector, the turn that adds a marker's offset to it and the
    # part of its path that turns with the yaw (the marker's measure)
    real = [dict(S.real_object_stats(r, cfg), drift_turn=SN.drift_turn(*r.pose[:, :4].T, cfg.sim_duration_s,
                                                                      cfg.drift_tail_s),
                 path_terms=SN.path_terms(*r.pose[:, :4].T, r.omega_p_rad_s, cfg.settle_s, cfg.sim_duration_s))
            for r in runs]
    sens = [S.sensing_stats(r, cfg) for r in runs]
    frame_s = SN.frame_period([r.pose[:, 0] for r in runs])
    plate_x = np.array([r.plate_meas[1] for r in runs])   # the measured plate's X amplitude (mm)
    plate_th = np.array([SN.plate_theta_hat(r.plate_meas) for r in runs])   # its Theta fundamental (rad)
    H = np.array([S.actuation_ratios(r) for r in runs])
    Hsig = np.array([S.actuation_sigma(r, cfg) for r in runs])
    gx = E.x_gradient(arm)
    p_cmd = [E.Plate(*r.plate_cmd) for r in runs]
    p_obj = object_plates(runs, cfg)
    bank = SimBank(obj, runs, cfg, workers, scheduler, progress)
    if sim_cache is not None:
        bank.done = sim_cache
    k_nom = [bank.request(i, p_obj[i]) for i in range(R)]
    k_cmd = [bank.request(i, p_cmd[i]) for i in range(R)]
    k_alt = [bank.request(i, p_obj[i], contact=cfg.structural_contact) for i in range(R)] \
        if cfg.floor_structural_factor > 0 else None
    # the same runs without the measured plate's residual: how much the object depends on that shaking
    p_plain = object_plates(runs, cfg, residual=False)
    k_plain = [bank.request(i, p_plain[i]) if p_obj[i].residual is not None and cfg.floor_plate_residual_factor > 0
               else None for i in range(R)]
    # the paper's model with another bending stiffness (omega_n): does a plain parameter error explain the gap?
    par_keys = {side: [[k_nom[i]] + [bank.request(i, p_obj[i], obj=replace(
        obj, bending_stiffness_scale=obj.bending_stiffness_scale * v), variant=("bending_stiffness_scale", v))
        for v in vals] for i in range(R)] for side, vals in _parameter_scans(cfg).items()}
    grid_keys = {}
    for name in E.GRID_EFFECTS:
        if name not in effects:
            continue
        for form in E.FORMS[name]:
            nodes = E.grid(cfg, form)
            grid_keys[form] = [[k_nom[i]] + [bank.request(i, E.apply_plate_effect(form, u, p_obj[i], omegas[i], cfg),
                                                          E.sheet_effects(form, u, cfg)) for u in nodes[1:]]
                               for i in range(R)]
    bank.run("gap: simulations")
    nom = [bank.summary(k) for k in k_nom]
    cmd = [bank.summary(k) for k in k_cmd]
    alt = [bank.summary(k) for k in k_alt] if k_alt else None
    for i in range(R):
        real[i]["struct"] = structural_sd(nom[i], alt[i], cfg.floor_structural_factor) if alt else {}
        if k_plain[i] is not None:
            # the residual is measured below its cutoff only (and Theta's part only): the model is uncertain
            # about the plate's excitation by as much as the measured part moves the object
            sp = structural_sd(nom[i], bank.summary(k_plain[i]), cfg.floor_plate_residual_factor)
            st = real[i]["struct"]
            real[i]["struct"] = {s: math.hypot(st.get(s, 0.0), v) for s, v in sp.items()}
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
                "sensing": sensing_z(sens[i], omegas[i], d_cam, cfg, plate_x[i], plate_th[i])}

    cd = CameraData(real, sens, omegas, frame_s, plate_x, plate_th, boots, base_z, cfg)

    cands: dict[str, Candidate] = {}
    # paper's model: object stage driven by the measured plate motion
    cands["none"] = Candidate("none", "-", [base_z(i) for i in range(R)], nom, None, [None] * R, [])

    # actuation family (servo up to second order + delay, fitted on the joint ratios of all runs together)
    act_fam = _actuation_family(runs, omegas, H, Hsig, boots, cfg, act_z) if (
        "actuator_lag" in effects or "command_latency" in effects) else None
    phase2 = {}
    for name in ("command_latency", "actuator_lag"):
        if act_fam is None or name not in effects:
            continue
        form = "delay" if name == "command_latency" else act_fam["servo_form"]
        f = act_fam["forms"][form]
        zs, preds, plates = [], [], []
        for i in range(R):
            Hp = f["loo"][i].H(omegas[i], runs[i].c_cmd)
            zs.append(base_z(i, Hp=Hp))
            pp = _predicted_plate(p_cmd[i], runs[i].c_cmd, Hp, gx)
            plates.append(pp)
            if pp.close_to(p_obj[i], cfg.snap_amplitude_frac, cfg.snap_phase_deg):
                preds.append(("nom", i))
            elif pp.close_to(p_cmd[i], cfg.snap_amplitude_frac, cfg.snap_phase_deg):
                preds.append(("cmd", i))
            else:
                preds.append(("new", bank.request(i, pp)))
        phase2[name] = preds
        c = Candidate(name, "actuation", zs, None, f["full"]["model"], [m for m in f["loo"]], f["boot"])
        c.form = form
        c.plates = plates
        cands[name] = c
    bank.run("gap: actuation predictions")
    for name, preds in phase2.items():
        cands[name].pred = [nom[i] if kind == "nom" else cmd[i] if kind == "cmd" else bank.summary(i)
                            for kind, i in preds]

    # camera latency (closed form against the simulation, or against the truth when there is one)
    if "camera_latency" in effects:
        cam = _camera_family(nom, cd)
        c = Candidate("camera_latency", "sensing", cam["z"], cam["pred"], cam["full"], cam["loo"], cam["boot"])
        c.form = cam["form"]
        c.forms_tried = cam["forms"]
        cands["camera_latency"] = c

    def scan(name, form, nodes, keys):
        """A 1-D scan between simulated nodes, interpolated, fitted leave-one-run-out on the object statistics."""
        models = [[bank.summary(k) for k in keys[i]] for i in range(R)]
        fine = fine_grid(nodes, max(2, cfg.fine_points // (len(nodes) - 1)))
        Z2 = np.array([[float(np.sum(object_z(real[i], interp_model(models[i], nodes, u), cfg, S_) ** 2))
                        for u in fine] for i in range(R)])
        tot = Z2.sum(axis=0)
        loo_u = [float(fine[int(np.argmin(tot - Z2[i]))]) for i in range(R)]
        preds = [interp_model(models[i], nodes, loo_u[i]) for i in range(R)]
        zs = [base_z(i, model=preds[i]) for i in range(R)]
        pb = [float(fine[int(np.argmin(Z2[b].sum(axis=0)))]) for b in boots[:100]]
        c = Candidate(name, "object_dynamics", zs, preds, float(fine[int(np.argmin(tot))]), loo_u, pb)
        c.form = form
        return c

    # object-stage families: a 1-D scan per form, interpolated; the form with the smaller held-out object error
    forms_obj = {}
    for name, keys in grid_keys.items():
        c = scan(E.FORM_EFFECT[name], name, np.array(E.grid(cfg, name)), keys)
        forms_obj.setdefault(E.FORM_EFFECT[name], []).append(c)
    for eff, cs in forms_obj.items():
        best_c = min(cs, key=_side_ms)
        best_c.forms_tried = [dict(form=c.form, heldout_gap=math.sqrt(_stage_ms(c.z).get("object_dynamics", 0.0)),
                                   value=c.params_all) for c in cs]
        cands[eff] = best_c

    # object side: an object effect with a camera latency fitted on top of it (closed form, no new simulations)
    combos = {}
    if "camera_latency" in effects:
        for name in [n for n in cands if cands[n].stage == "object_dynamics"]:
            combos[name + "+camera_latency"] = _with_camera(cands[name], cd)
    # the parameter check: the scan of the bending stiffness with the smaller held-out object error (the node
    # coordinate is the scale itself, so that the fitted value reads as the factor on k_b)
    par = [scan("object_parameters", side, np.array([1.0] + list(vals)), par_keys[side])
           for side, vals in _parameter_scans(cfg).items()]
    par_c = min(par, key=_side_ms) if par else None
    if par_c is not None and "camera_latency" in effects:
        par_c.with_camera = _with_camera(par_c, cd)
    off = [plate_off_model(r, cfg) for r in runs]
    stage_v = _stage_verdicts(cands, combos, cfg, act_fam, runs, omegas, off, par_c)
    # end to end: the commanded motion through the fitted actuation, with the object effect (new simulations)
    e2e_keys = {}
    obj_name = stage_v["object_dynamics"]["effect"]
    if obj_name in cands and cands[obj_name].form in grid_keys:
        gform = cands[obj_name].form
        for an in ("command_latency", "actuator_lag"):
            if an in cands and stage_v["actuation"]["significant"]:
                nodes = E.grid(cfg, gform)
                e2e_keys[an] = [[bank.request(i, E.apply_plate_effect(gform, u, cands[an].plates[i], omegas[i], cfg),
                                              E.sheet_effects(gform, u, cfg)) for u in nodes] for i in range(R)]
    bank.run("gap: end-to-end predictions")
    e2e_models = {an: [[bank.summary(k) for k in ks[i]] for i in range(R)] for an, ks in e2e_keys.items()}
    overall = _overall(cands, combos, stage_v, e2e_models, cfg, real, cmd, R, cd)
    extra = dict(act_fam=act_fam, stage_v=stage_v, overall=overall, combos=combos, cfg=cfg, alt=alt, off=off,
                 cd=cd)
    return _assemble(runs, cfg, cands, real, sens, nom, cmd, H, ratios, boots, bank, extra)


@dataclass(frozen=True)
class CameraData:
    """What the sensing family is fitted on, the same for every model it is fitted on top of: each run's measured
    object and sensing statistics, omega_p, the frames' period, the measured plate's X amplitude (mm, which the
    transform forms add a share of) and Theta fundamental (rad, which the roll form adds a length times), the
    bootstrap draws of the runs and the runs' z function."""
    real: list
    sens: list
    omegas: np.ndarray
    frame_s: float
    plate_x_mm: np.ndarray
    plate_theta_rad: np.ndarray
    boots: list
    base_z: object
    cfg: object

    def fit(self, form: str, idx, C_obs, C_ref, Wc) -> SN.CameraFit:
        """The form fitted on runs idx (the marker form measured on their paths, the same on top of any model)."""
        if form == "marker":
            return SN.fit_marker([r.get("path_terms", (0j, 0.0)) for r in self.real], idx)
        return SN.fit_camera(form, self.omegas[idx], C_obs[idx], C_ref[idx], Wc[idx], self.frame_s,
                             plate_x_mm=self.plate_x_mm[idx], plate_theta_rad=self.plate_theta_rad[idx])

    def shifted(self, i: int, model: dict, fit) -> dict:
        """Run i's model as the camera fit would show it (shifted)."""
        return shifted(model, self.omegas[i], fit, self.plate_x_mm[i], self.plate_theta_rad[i], self.turn(i))

    def turn(self, i: int) -> tuple:
        """Run i's measured drift vector and the turn of its yaw between the drift's windows (sensing.drift_turn)."""
        return self.real[i].get("drift_turn", (0j, 0j))


def _camera_family(models, cd: CameraData) -> dict:
    """The sensing family (peel_ros.core.gap.sensing) fitted on top of the models' predictions: every form
    leave-one-run-out, the form kept by sensing.choose_form; its fit on all runs and on bootstrap draws, and each
    form's held-out gap (on the sensing statistics with ground truth, else on the object's)."""
    R = len(models)
    C_obs, C_ref, Wc = _camera_arrays(cd.real, cd.sens, models, cd.cfg)
    fits = {}
    for form in SN.FORMS:
        loo = [cd.fit(form, idx, C_obs, C_ref, Wc)
               for idx in (np.array([j for j in range(R) if j != i]) for i in range(R))]
        preds = [cd.shifted(i, models[i], loo[i]) for i in range(R)]
        zs = [cd.base_z(i, model=preds[i], d_cam=loo[i]) for i in range(R)]
        per = np.array([sum(float(np.sum(z ** 2)) for k, z in zs[i].items() if k != "actuation") for i in range(R)])
        fits[form] = dict(loo=loo, pred=preds, z=zs, per=per)
    form = SN.choose_form({f: v["per"] for f, v in fits.items()}, cd.cfg)
    fit = lambda idx: cd.fit(form, idx, C_obs, C_ref, Wc)
    boots = cd.boots
    st = "sensing" if all(x is not None for x in cd.sens) else "object_dynamics"
    return dict(fits[form], form=form, full=fit(np.arange(R)), boot=[fit(b) for b in boots[:50]],
                forms=[dict(form=f, heldout_gap=math.sqrt(_stage_ms(v["z"]).get(st, 0.0)), value=None)
                       for f, v in fits.items()])


def _with_camera(c: "Candidate", cd: CameraData) -> "Candidate":
    """Candidate c with the camera family fitted on top of its held-out predictions (the camera form chosen on
    them, as on the paper's model)."""
    cam = _camera_family(c.pred, cd)
    out = Candidate(c.name + "+camera_latency", "object_dynamics+sensing", cam["z"], cam["pred"],
                    (c.params_all, cam["full"]), list(zip(c.params_loo, cam["loo"])), [])
    out.form = c.form
    out.camera_boot, out.camera_forms = cam["boot"], cam["forms"]   # its form: params_all[1].form
    return out


def _camera_arrays(real, sens, models, cfg) -> tuple:
    """The centre fundamentals (runs, 2: cx, cy) a camera delay is fitted on, and their weights: vision against the
    ground truth when every run has it (unit weights), else the measured object against the models, weighted by
    1 / (the models' seed variance + floor^2 + structural variance)."""
    if all(s is not None for s in sens):
        C_obs = np.array([[complex(s["vision"][k + "_re"], s["vision"][k + "_im"]) for k in ("cx", "cy")] for s in sens])
        C_ref = np.array([[complex(s["truth"][k + "_re"], s["truth"][k + "_im"]) for k in ("cx", "cy")] for s in sens])
        return C_obs, C_ref, np.ones_like(C_obs.real)
    C_obs = np.array([[complex(rr[k + "_re"], rr[k + "_im"]) for k in ("cx", "cy")] for rr in real])
    C_ref = np.array([[complex(m[k + "_re"], m[k + "_im"]) for k in ("cx", "cy")] for m in models])
    Wc = 1.0 / np.array([[m[k + "_re_var"] + m[k + "_im_var"] + cfg.floor_cyc_mm ** 2 + _struct2(rr, k)
                          for k in ("cx", "cy")] for m, rr in zip(models, real)])
    return C_obs, C_ref, Wc


def _struct2(real: dict, c: str) -> float:
    """The structural variance of the centre fundamental c ('cx' or 'cy') of one run (both components)."""
    st = real.get("struct") or {}
    return st.get(c + "_re", 0.0) ** 2 + st.get(c + "_im", 0.0) ** 2


def _stage_test(zs0, zs1, stage, cfg) -> dict:
    """Held-out significance and explanation of one stage: paper's model zs0 vs candidate zs1."""
    ms0 = _stage_ms(zs0).get(stage, 0.0)
    ms1 = _stage_ms(zs1).get(stage, 0.0) if zs1 is not None else ms0
    g0, g1 = math.sqrt(ms0), math.sqrt(ms1)
    x0, x1 = max(ms0 - 1.0, 0.0), max(ms1 - 1.0, 0.0)
    red = (1.0 - x1 / x0) if x0 > 0 else 0.0
    sig = g0 > cfg.significant_gap or (ms0 - ms1) >= cfg.min_heldout_improvement
    expl = red >= cfg.min_reduction and g1 <= cfg.max_after_factor * cfg.significant_gap
    return dict(gap_before=g0, gap_after=g1, reduction=red, significant=bool(sig), explained=bool(expl),
                ms_before=ms0, ms_after=ms1)


def _parameter_scans(cfg) -> dict:
    """The parameter check's scans of the bending stiffness: {"softer": scales < 1, "stiffer": scales > 1}, each
    from the nearest to 1 outwards (empty sides left out)."""
    v = sorted(cfg.parameter_check_k_b_scales, key=lambda x: abs(math.log(x)))
    out = {"softer": tuple(x for x in v if x < 1.0), "stiffer": tuple(x for x in v if x > 1.0)}
    return {k: x for k, x in out.items() if x}


def _stage_verdicts(cands: dict, combos: dict, cfg, act_fam, runs, omegas, off, par=None) -> dict:
    """One verdict per stage. Actuation: the family's chosen form (named by which end dominates). Object side:
    object effects, camera latency and their pairs compete on the object (+ sensing) statistics; a pair must
    beat the best single by min_heldout_improvement. par: the parameter check's candidate (the paper's model with
    another bending stiffness, fitted like an effect): a named object effect that does not beat it (and it with
    a camera fitted on top) on the held-out object statistics by ambiguity_se paired SE is not named. off: each
    run's plate_off_model."""
    none_z = cands["none"].z
    out = {}
    # actuation
    st = dict(effect="none", effects=[], dominant=None, form=None, best_candidate=None, candidate=None)
    if act_fam is not None:
        form = act_fam["chosen"]
        cname = "command_latency" if form == "delay" else "actuator_lag"
        if cname not in cands:
            cname = next(n for n in ("command_latency", "actuator_lag") if n in cands)
            form = cands[cname].form
        t = _stage_test(none_z, cands[cname].z, "actuation", cfg)
        model = act_fam["forms"][form]["full"]["model"]
        share = 1.0 if form == "delay" else SV.delay_share(model, omegas, np.array([r.c_cmd for r in runs]))
        dom = "delay" if share >= 0.75 else "bandwidth" if share <= 0.25 else "both"
        if "command_latency" in cands and "actuator_lag" in cands:
            # both ends named: the first is the candidate with the smaller held-out actuation error (a lead-lag's
            # lead may cancel its delay's lag, so that the phase shares say little about which end fits)
            delay_first = (_stage_ms(cands["command_latency"].z)["actuation"]
                           <= _stage_ms(cands["actuator_lag"].z)["actuation"])
        else:
            delay_first = share >= 0.5
        names = {"delay": ["command_latency"], "bandwidth": ["actuator_lag"],
                 "both": ["command_latency", "actuator_lag"] if delay_first else ["actuator_lag", "command_latency"]}[dom]
        st.update(t, best_candidate=names[0], candidate=cname, form=form, delay_share=share, form_residual=False)
        if t["significant"] and t["explained"]:
            st.update(effect=names[0], effects=names, dominant=dom)
        elif t["significant"] and t["reduction"] >= cfg.min_reduction:
            # the joints are measured to encoder precision, so a real servo whose form lies outside the linear
            # family (a rate limit, a play) leaves a residual far above the scatter even where the family removes
            # nearly all of the excess; the stage has no other family to blame, so it is named, residual stated
            st.update(effect=names[0], effects=names, dominant=dom, form_residual=True)
        elif t["significant"]:
            st.update(effect="unexplained")
    else:
        st.update(_stage_test(none_z, None, "actuation", cfg))
    out["actuation"] = st
    # object side
    pool = {n: c for n, c in cands.items() if c.stage in ("object_dynamics", "sensing")}

    def side_runs(c):
        return np.array([sum(float(np.sum(z ** 2)) for k, z in c.z[i].items() if k != "actuation")
                         for i in range(len(c.z))])

    best = min(pool, key=lambda n: _side_ms(pool[n])) if pool else None
    chosen = best
    if best is not None and combos:
        cb = min(combos, key=lambda n: _side_ms(combos[n]))
        single_ms = _side_ms(pool[best])
        d = side_runs(combos[cb]) - side_runs(pool[best])
        se = float(d.std(ddof=1) / math.sqrt(len(d))) if len(d) > 1 else 0.0
        if single_ms - _side_ms(combos[cb]) >= cfg.min_heldout_improvement and d.mean() < -cfg.ambiguity_se * se:
            chosen = cb
    cc = (combos.get(chosen) or pool.get(chosen)) if chosen else None
    parts = chosen.split("+") if chosen else []
    obj_part = next((n for n in parts if n != "camera_latency"), None)
    cam_part = "camera_latency" in parts
    act_named = out["actuation"]["effect"] not in ("none", "unexplained")
    for stage, part, cand_names in (("object_dynamics", obj_part, [n for n in pool if pool[n].stage == "object_dynamics"]),
                                    ("sensing", "camera_latency" if cam_part else None, ["camera_latency"])):
        t = _stage_test(none_z, cc.z if cc is not None else None, stage, cfg)
        sv = dict(effect="none", effects=[], dominant=None, form=None, best_candidate=None, candidate=None)
        has_stats = any(len(z.get(stage, ())) for z in none_z)
        if stage == "sensing" and not has_stats:
            # without ground truth the camera's delay is seen only in the object statistics
            t = _stage_test(none_z, cc.z if cc is not None else None, "object_dynamics", cfg)
        if act_named and not cfg.object_improvement_beside_actuation and t["gap_before"] <= cfg.significant_gap \
                and (stage == "object_dynamics" or not has_stats):
            # beside a servo that moves the plate otherwise than commanded, the object is simulated on a plate
            # measured only to the joint states' rate and noise: an object gap below significance that a candidate
            # lowers on the held-out runs is no evidence of an object effect
            t = dict(t, significant=False)
        if stage == "sensing" and not has_stats and cam_part and cfg.camera_on_cycle_statistics \
                and t["significant"] and not t["explained"]:
            # the camera's own part, where the object side's rest is not explained: a stamp offset moves only the
            # cycle statistics, so it is tested there against the same choice without the camera
            base = cands["none"] if obj_part is None else pool[obj_part]   # every pair is a pool effect + camera
            ct = _stage_test(_cycle_z(base.z), _cycle_z(cc.z), "object_dynamics", cfg)
            if ct["gap_before"] > cfg.significant_gap and ct["explained"]:
                t = dict(ct, significant=True, tested_on="cycle statistics")
        sv.update(t)
        best_in = [n for n in cand_names if n in pool]
        if best_in:
            sv["best_candidate"] = min(best_in, key=lambda n: _side_ms(pool[n]))
        if part is not None and t["significant"] and t["explained"]:
            sv.update(effect=part, effects=[part], candidate=chosen, form=pool[part].form or _obj_form(part),
                      best_candidate=part)
        elif stage == "object_dynamics" and t["significant"] and not (cam_part and t["explained"]):
            sv.update(effect="unexplained", candidate=chosen)
        elif stage == "sensing" and has_stats and t["significant"] and part is None and \
                _stage_test(none_z, None, "sensing", cfg)["gap_before"] > cfg.significant_gap:
            sv.update(effect="unexplained", candidate=chosen)
        if stage == "object_dynamics" and part is None and sv["best_candidate"]:
            sv["candidate"] = sv["best_candidate"] if sv["effect"] == "unexplained" else sv["candidate"]
        out[stage] = sv
    od = out["object_dynamics"]
    od["parameter_check"] = None
    if par is not None and cc is not None:
        # a plain error of the object's stiffness (omega_n) that explains the object statistics as well as the
        # named effect leaves the effect unsupported: the verdict says so instead of naming it
        alt = min([a for a in (par, par.with_camera) if a is not None], key=_side_ms)
        d = side_runs(cc) - side_runs(alt)
        se = float(d.std(ddof=1) / math.sqrt(len(d))) if len(d) > 1 else 0.0
        clear = bool(d.mean() < -cfg.ambiguity_se * se)
        od["parameter_check"] = dict(k_b_scale=float(par.params_all), with_camera=alt is not par,
                                     heldout_gap=math.sqrt(_side_ms(alt)), effect=chosen,
                                     effect_heldout_gap=math.sqrt(_side_ms(cc)), effect_clear=clear)
        if od["effect"] not in ("none", "unexplained") and not clear:
            od.update(effect="unexplained", effects=[], ambiguous_with="object_parameters")
    # the object stage is simulated on the measured plate's fundamentals along and about the bar and its Theta
    # beyond them up to a cutoff: where the measured plate moves otherwise (a sampled command's staircase, a
    # tilt or a yaw of joints that do not follow alike) and the runs whose plate it does simulate carry no
    # object gap, a gap no object effect explains is the actuation's
    on = [i for i, o in enumerate(off) if not o]
    # the runs on the model, with a camera the sensing stage names taken out (without ground truth its stamp
    # offset or transform shows in the object statistics too)
    ref_z = cands["camera_latency"].z if out["sensing"]["effect"] == "camera_latency" and "camera_latency" in cands \
        else none_z
    od["attributed_to"] = None
    if cfg.attribute_plate_harmonics and od["effect"] == "unexplained" and act_named and len(on) < len(runs) \
            and math.sqrt(_stage_ms([ref_z[i] for i in on]).get("object_dynamics", 0.0)) <= cfg.significant_gap:
        od.update(effect="none", attributed_to="actuation",
                  attributed_because=[k for k in OFF_MODEL if any(k in o for o in off)],
                  attributed_runs=[runs[i].label for i, o in enumerate(off) if o])
    out["_object_side"] = dict(chosen=chosen, cand=cc)
    return out


CYCLE_STATS = np.array([i for i, s in enumerate(S.OBJ_STATS) if s.startswith(("cx", "cy"))])


def _cycle_z(zs: list) -> list:
    """Each run's object-stage z restricted to the centre's cycle fundamental (cx, cy), the only object statistics
    a camera's stamp offset, filter or jitter moves; a run without statistics (omitted throw) stays empty."""
    return [{"object_dynamics": z["object_dynamics"][CYCLE_STATS] if len(z["object_dynamics"])
             else z["object_dynamics"]} for z in zs]


def _obj_form(name: str) -> str:
    return {"adhesion": "adhesion", "air_drag": "air_drag", "viscous_friction": "viscous",
            "plate_compliance": "compliance", "camera_latency": "delay"}.get(name, name)


def _units(real, models) -> dict:
    rw = np.array([r["omega_deg_s"] for r in real])
    rd = np.array([r["drift_mm"] for r in real])
    return dict(omega_B_deg_s=_rms(rw - np.array([m["omega_deg_s"] for m in models])),
                drift_mm=_rms(rd - np.array([m["drift_mm"] for m in models])),
                cycle_phase_deg=float(np.mean([_phase_err_deg(r, m) for r, m in zip(real, models)])))


def _overall(cands, combos, stage_v, e2e_models, cfg, real, cmd, R, cd: CameraData) -> dict:
    """End to end: every combination of an actuation option (none / each end of the family) and the object-side
    choice, its held-out predictions of the measured object from the COMMANDED motion; the best by object excess."""
    side = stage_v["_object_side"]
    obj = stage_v["object_dynamics"]["effect"]
    cam = stage_v["sensing"]["effect"] == "camera_latency"
    act_named = stage_v["actuation"]["effect"] not in ("none", "unexplained")
    obj_named = obj not in ("none", "unexplained")
    S_ = cfg.seeds

    def cam_shift(models, names):
        if not cam:
            return models
        c = side["cand"]
        loo = [p[1] if isinstance(p, tuple) else p for p in c.params_loo]
        return [cd.shifted(i, m, loo[i]) for i, m in enumerate(models)], names + ["camera_latency"]

    opts = []
    act_opts = [None] + [n for n in ("command_latency", "actuator_lag") if n in cands and cands[n].pred is not None]
    for a in act_opts:
        names = [] if a is None else [a]
        if obj_named:
            oc = cands[obj]
            if a is None:
                if stage_v["actuation"]["significant"]:
                    continue  # the object effect alone would be driven by the measured, not the commanded, plate
                models = list(oc.pred)
            elif a in e2e_models:
                nodes = np.array(E.grid(cfg, oc.form))
                models = [interp_model(e2e_models[a][i], nodes, oc.params_loo[i]) for i in range(R)]
            else:
                continue
            names = names + [obj]
        else:
            models = list(cmd) if a is None else list(cands[a].pred)
        if cam:
            models, names = cam_shift(models, names)
        z2 = np.array([float(np.mean(object_z(real[i], models[i], cfg, S_) ** 2)) for i in range(R)])
        opts.append(dict(effects=names, models=models, ms=float(z2.mean()), per_run=z2, **_units(real, models)))
    # the per-stage choice first; another actuation end replaces it only when it is clearly better end to end
    want = ([stage_v["actuation"]["candidate"]] if act_named else []) + ([obj] if obj_named else []) + \
           (["camera_latency"] if cam else [])
    base = next((o for o in opts if o["effects"] == want), None)
    if base is None:
        base = next((o for o in opts if set(o["effects"]) >= set(want) - {"command_latency", "actuator_lag"}), opts[0])
    chosen = base
    if act_named:
        for o in opts:
            if o is base or not any(n in o["effects"] for n in ("command_latency", "actuator_lag")):
                continue
            d = o["per_run"] - base["per_run"]
            se = float(d.std(ddof=1) / math.sqrt(R)) if R > 1 else 0.0
            if d.mean() < -max(cfg.ambiguity_se * se, 0.1 * base["ms"]):
                chosen = o
    before = _units(real, cmd)
    combos_out = sorted([dict(effects=o["effects"], omega_B_deg_s=o["omega_B_deg_s"], drift_mm=o["drift_mm"],
                              cycle_phase_deg=o["cycle_phase_deg"], object_gap=math.sqrt(o["ms"])) for o in opts],
                        key=lambda o: o["object_gap"])
    names = chosen["effects"]
    # the actuation end that is named end to end is the one the stage verdict calls dominant when both fit
    if act_named:
        act_in = [n for n in names if n in ("command_latency", "actuator_lag")]
        effs = stage_v["actuation"]["effects"]
        if act_in and act_in[0] not in effs:
            effs = act_in
        names = effs + [n for n in names if n not in ("command_latency", "actuator_lag")]
    else:  # an actuation fit may drive the object end to end, but the stage did not name it
        names = [n for n in names if n not in ("command_latency", "actuator_lag")]
    return dict(effects=names if (act_named or obj_named or cam) else [],
                end_to_end={k: {"before": before[k], "after": chosen[k]} for k in before},
                combinations=combos_out, models=chosen["models"])


def _distinct(omegas, rel=0.01) -> int:
    o = np.sort(np.asarray(omegas, float))
    return int(1 + np.sum(np.diff(o) > rel * o[1:])) if len(o) else 0


def _actuation_family(runs, omegas, H, Hsig, boots, cfg, act_z, servo_forms=None) -> dict:
    """Every form of the servo family (or of ``servo_forms``, default servo.FORMS): fit on all runs,
    leave-one-run-out fits and z, AIC, bootstrap (of the forms used; ``bootstrap(form)`` makes another's); the
    form chosen by held-out actuation error (fewer parameters when within 1 SE of the best)."""
    servo_forms = SV.FORMS if servo_forms is None else tuple(servo_forms)
    R = len(runs)
    A = np.abs(np.array([r.c_cmd for r in runs]))
    mv = SV.moving_joints(A)
    nf = _distinct(omegas)
    forms = {}
    for form in servo_forms:
        full = SV.fit_servo(form, omegas, H, Hsig, mv, amps=A)
        x0 = full.get("x")
        loo = []
        for i in range(R):
            idx = np.array([j for j in range(R) if j != i])
            loo.append(SV.fit_servo(form, omegas[idx], H[idx], Hsig[idx], mv, start=x0, amps=A[idx])["model"])
        zs = [act_z(i, loo[i].H(omegas[i], runs[i].c_cmd)) for i in range(R)]
        per_run = np.array([float(np.mean(z ** 2)) for z in zs])
        forms[form] = dict(full=full, loo=loo, z=zs, per_run=per_run, ms=float(per_run.mean()),
                           aic=full["chi2"] + 2 * full["n_par"], boot=None,
                           fitted=full["n_par"] <= full["n_res"]
                           and not (len(SV.joint_params(form)) >= 2 and nf < 2))

    def choose(names):
        names = [n for n in names if forms[n]["fitted"]] or list(names)
        best = min(names, key=lambda n: forms[n]["ms"])
        for n in sorted(names, key=lambda n: forms[n]["full"]["n_par"]):
            d = forms[n]["per_run"] - forms[best]["per_run"]
            se = float(d.std(ddof=1) / math.sqrt(R)) if R > 1 else 0.0
            if forms[n]["ms"] - forms[best]["ms"] <= cfg.ambiguity_se * se:
                return n
        return best

    def bootstrap(form):
        """The form's bootstrap fits (its parameters' uncertainty), made when first asked for: only the forms a
        candidate or the report uses need them."""
        f = forms[form]
        if f["boot"] is None:
            x0 = f["full"].get("x")
            f["boot"] = [SV.fit_servo(form, omegas[b], H[b], Hsig[b], mv, start=x0, amps=A[b])["model"]
                         for b in boots[:50]] if f["full"]["n_par"] else []
        return f["boot"]

    servo_form = choose([f for f in servo_forms if f != "delay"])
    chosen = choose(["delay", servo_form])
    for form in {servo_form, chosen} | ({"delay"} & set(forms)):
        bootstrap(form)
    return dict(forms=forms, servo_form=servo_form, chosen=chosen, moving=mv, n_freq=nf, bootstrap=bootstrap,
                peak_speed=np.max(A * np.asarray(omegas, float)[:, None], axis=0))


def _servo_parameters(fam: dict, form: str) -> dict:
    """{param: {value, uncertainty, unit, identifiable, note}} of a fitted form (display units: ms, Hz)."""
    f = fam["forms"][form]
    m = f["full"]["model"]
    mv = fam["moving"]
    out = {}
    boot = fam["bootstrap"](form)

    def put(key, name, j, val, bvals, scale, unit):
        se = f["full"]["se"].get((name, j), float("inf"))
        peak = fam.get("peak_speed")
        boot_sd = float(np.std(bvals)) if len(bvals) > 1 else None
        ok, note = SV.identifiable(name, val, se, None if j is None or peak is None else float(peak[j]), boot_sd)
        if len(SV.joint_params(form)) >= 2 and fam["n_freq"] < 2 and name != "delay_s":
            ns = [SV.DISPLAY[n][0].replace("damping_ratio", "damping ratio").replace("ff_miss", "feed-forward miss")
                  for n in SV.joint_params(form)]
            ok, note = False, f"one frequency point: {', '.join(ns[:-1])} and {ns[-1]} are not separable"
        unc = boot_sd * scale if boot_sd is not None else None
        out[key] = dict(value=val * scale if ok else None, uncertainty=unc if ok else None, unit=unit,
                        identifiable=bool(ok), note=note, fitted_value=val * scale,
                        se=se * scale if math.isfinite(se) else None)

    if SV.has_delay(form):
        put("delay", "delay_s", None, m.delay_s, [b.delay_s for b in boot], 1e3, "ms")
    for j in range(len(mv)):
        if not SV.joint_params(form):
            break
        if not mv[j]:
            out[f"joint{j + 1}"] = dict(value=None, uncertainty=None, unit="", identifiable=False,
                                        note="the joint does not move in these runs", fitted_value=None)
            continue
        for k, name in enumerate(SV.joint_params(form)):
            key, unit, scale = SV.DISPLAY[name]
            put(f"{key}_joint{j + 1}", name, j, m.joints[j][k], [b.joints[j][k] for b in boot], scale, unit)
        if SV.servo_kind(form) == "feedforward":
            # a loop fed its whole load forward tracks exactly whatever its f_n and damping: where the miss is not
            # told from 0, the loop is not seen
            miss = out[f"ff_miss_joint{j + 1}"]
            se = miss.get("se")
            if se is None or abs(miss["fitted_value"]) < 2 * se:
                for name in ("f_n", "damping_ratio"):
                    out[f"{name}_joint{j + 1}"].update(value=None, uncertainty=None, identifiable=False,
                                                       note="the feed-forward misses nothing measurable: the loop "
                                                            "behind it is not seen")
        if SV.servo_kind(form) == "lead_lag":
            # the phase a lead-lag (+ delay) gives at low frequency is w (T_z - tau - delay): that net lead may be
            # determined where its three terms are not
            coef = {("t_z_s", j): 1.0, ("tau_s", j): -1.0, ("delay_s", None): -1.0}
            lead = lambda mm: mm.joints[j][1] - mm.joints[j][0] - mm.delay_s
            se = SV.combination_se(f["full"], coef)
            ok, note = SV.identifiable("net_lead_s", lead(m), se)
            bv = [lead(b) for b in boot]
            unc = float(np.std(bv)) * 1e3 if len(bv) > 1 else None
            out[f"net_lead_joint{j + 1}"] = dict(value=lead(m) * 1e3 if ok else None, uncertainty=unc if ok else None,
                                                 unit="ms", identifiable=bool(ok), note=note, fitted_value=lead(m) * 1e3,
                                                 se=se * 1e3 if math.isfinite(se) else None)
    return out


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


def _side_ms(c) -> float:
    """A candidate's held-out mean z^2 on the object side (object dynamics + sensing): what the object-side
    choices (form in a family, parameter check, object effect vs combination) minimise."""
    ms = _stage_ms(c.z)
    return ms.get("object_dynamics", 0.0) + ms.get("sensing", 0.0)


def _gap(zs: list, idx=None, stage=None) -> float:
    """RMS z of one stage, or of the worst stage (stage=None): the gap in "standard deviations of the scatter"."""
    ms = _stage_ms(zs, idx)
    if stage is not None:
        return math.sqrt(ms[stage]) if stage in ms else 0.0
    return math.sqrt(max(ms.values())) if ms else 0.0


def _excess(zs: list, idx=None) -> float:
    """Sum over stages of the mean z^2 in excess of the null's 1: what a model leaves unexplained."""
    return float(sum(max(v - 1.0, 0.0) for v in _stage_ms(zs, idx).values()))


def _excesses(zs: dict, boots) -> tuple[dict, dict]:
    """Each candidate's (name -> held-out z) held-out excess, and its values over the bootstrap draws."""
    return ({n: _excess(z) for n, z in zs.items()},
            {n: np.array([_excess(z, b) for b in boots]) for n, z in zs.items()})


def _ties(X: dict, Xb: dict, ref: str, among: list, cfg) -> list:
    """The candidates of ``among`` (in its order) whose held-out excess X lies within ambiguity_se bootstrap SE
    (from Xb, ``_excesses``) of ref's: the effects that explain the gap as well as ref does."""
    return [n for n in among if n != ref and
            X[n] - X[ref] < cfg.ambiguity_se * (float((Xb[n] - Xb[ref]).std()) or 1e-12)]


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


def _assemble(runs, cfg, cands, real, sens, nom, cmd, H, ratios, boots, bank, extra) -> dict:
    R = len(runs)
    names = list(cands)
    G = {n: _gap(cands[n].z) for n in names}
    Gb = {n: np.array([_gap(cands[n].z, b) for b in boots]) for n in names}
    X, Xb = _excesses({n: cands[n].z for n in names}, boots)
    MS = {n: float(sum(_stage_ms(cands[n].z).values())) for n in names}
    G0 = G["none"]
    order = sorted([n for n in names if n != "none"], key=lambda n: (X[n], MS[n]))
    best = order[0] if order else None
    # held-out improvement of the best candidate (sum over stages of the drop in mean z^2)
    improvement = (MS["none"] - MS[best]) if best else 0.0
    significant = G0 > cfg.significant_gap or improvement >= cfg.min_heldout_improvement
    red = {n: (1.0 - X[n] / X["none"]) if X["none"] > 0 else 0.0 for n in names}
    red_b = {n: 1.0 - Xb[n] / np.maximum(Xb["none"], 1e-12) for n in names}
    stage_v, overall = extra["stage_v"], extra["overall"]
    st_names = ("actuation", "object_dynamics", "sensing")
    named_st = [st for st in st_names if stage_v[st]["effect"] not in ("none", "unexplained")]
    any_sig = significant or any(stage_v[st]["significant"] for st in st_names)
    if named_st:
        lead = max(named_st, key=lambda st: stage_v[st]["gap_before"])
        effect = stage_v[lead]["effect"]
        if overall["effects"] and effect not in overall["effects"]:
            effect = overall["effects"][0]
    elif any_sig:
        effect = "unexplained"
    else:
        effect = "none"
    significant = bool(any_sig)
    if named_st and stage_v[lead].get("tested_on") == "cycle statistics" and effect in cands:
        # a camera named on the cycle statistics alone ties only with what explains those as well: a rival that
        # matched it over the whole object side (where neither explains the rest) is no alternative to it
        ties = _ties(*_excesses({n: _cycle_z(cands[n].z) for n in order}, boots), effect, order, cfg)
    else:
        ties = _ties(X, Xb, best, order, cfg) if best is not None else []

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
        if isinstance(pa, SV.ServoModel):
            pb = [_servo_raw(m) for m in pb]
            loo_p = [_servo_raw(m) for m in c.params_loo]
            pa = _servo_raw(pa)
            parameters = _servo_parameters(extra["act_fam"], c.form)
        else:
            loo_p = [p.tolist() if isinstance(p, np.ndarray) else p for p in c.params_loo]
            parameters = _grid_parameters(n, pa, pb, c.form, cfg)
        unc = None
        if pb and not isinstance(pb[0], dict):
            arr = np.array(pb, float)
            unc = np.std(arr, axis=0).tolist() if arr.ndim > 1 else float(np.std(arr))
        named = E.params_of(n, pa, c.form, cfg) if not isinstance(pa, dict) else {k: v["fitted_value"] for k, v in parameters.items()}
        cand_out.append(dict(
            effect=n, stage=c.stage, form=c.form or _obj_form(n), params=named, parameters=parameters,
            raw_param=pa.tolist() if isinstance(pa, np.ndarray) else pa, raw_param_sd=unc,
            loo_params=loo_p,
            end_to_end_omega_rms_deg_s=(after["omega_rms_deg_s"] if c.stage == "actuation" else None),
            heldout_gap=G[n], heldout_gap_sd=float(Gb[n].std()), heldout_excess=X[n], reduction=red[n],
            reduction_ci90=[float(np.percentile(red_b[n], 5)), float(np.percentile(red_b[n], 95))],
            heldout_stage_gap={st: _gap(c.z, stage=st) for st in ("actuation", "object_dynamics", "sensing")},
            heldout_omega_rms_deg_s=after["omega_rms_deg_s"], heldout_drift_rms_mm=after["drift_rms_mm"],
            heldout_cycle_phase_err_deg=after["cycle_phase_err_deg"]))
    # after: each stage with its own named effect (the paper's model where a stage names none)
    side_c = stage_v["_object_side"]["cand"]
    act_c = cands.get(stage_v["actuation"].get("candidate") or "")
    zs_after = []
    for i in range(R):
        zi = dict(cands["none"].z[i])
        if "actuation" in named_st and act_c is not None:
            zi["actuation"] = act_c.z[i]["actuation"]
        if ("object_dynamics" in named_st or "sensing" in named_st) and side_c is not None:
            zi["object_dynamics"] = side_c.z[i]["object_dynamics"]
            zi["sensing"] = side_c.z[i]["sensing"]
        zs_after.append(zi)
    e2e = overall["models"] if overall["effects"] else None
    after_best = units(e2e) if e2e is not None else before
    best_models = e2e if e2e is not None else (cands[best].pred if best else None)
    stage_out = _stage_out(stage_v, extra, cands, runs, H, real, sens, nom, R)
    # per-run, per-stage table
    per_run = []
    for i, r in enumerate(runs):
        amp, ph = S.amp_phase(H[i])
        zr = cands["none"].z[i]
        per_run.append(dict(
            run=r.label, ratio=float(ratios[i]), omega_p_rad_s=r.omega_p_rad_s, amplitude_deg=r.amplitude_deg,
            linear_amplitude_mm=r.linear_amplitude_mm,
            plate_measured=dict(zip(("amplitude_deg", "linear_amplitude_mm", "x_phase_deg"), r.plate_meas),
                                harmonic_accel_ratio=float(r.plate_harmonic_accel),
                                driven_by_residual=residual_driven(r, cfg),
                                theta_offset_deg=float(r.plate_theta_offset_deg), yaw_deg=float(r.plate_yaw_deg),
                                lateral_mm=float(r.plate_lateral_mm), off_model=extra["off"][i]),
            actuation=dict(amplitude_err_pct=amp.tolist(), phase_err_deg=ph.tolist(),
                           gap=_rms(zr["actuation"]),
                           significant=bool(_rms(zr["actuation"]) > cfg.run_significant_z)),
            object_dynamics=dict(
                real_omega_deg_s=real[i]["omega_deg_s"], sim_omega_deg_s=nom[i]["omega_deg_s"],
                sim_omega_sd_deg_s=nom[i]["omega_sd"], real_drift_mm=real[i]["drift_mm"],
                sim_alt_omega_deg_s=(extra["alt"][i]["omega_deg_s"] if extra.get("alt") else None),
                structural_sd_omega_deg_s=(real[i].get("struct") or {}).get("omega_deg_s"),
                real_thrown_off=bool(real[i]["drift_mm"] > cfg.thrown_off_mm),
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
            after=dict(omega_deg_s=(e2e[i]["omega_deg_s"] if e2e is not None else None),
                       omega_best_deg_s=(best_models[i]["omega_deg_s"] if best_models is not None else None),
                       end_to_end_object_gap=(_rms(object_z(real[i], e2e[i], cfg, cfg.seeds))
                                              if e2e is not None else None),
                       end_to_end_object_gap_before=_rms(object_z(real[i], cmd[i], cfg, cfg.seeds)),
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
        effects=overall["effects"], stages=stage_out,
        overall=dict(effects=overall["effects"], end_to_end=overall["end_to_end"],
                     combinations=overall["combinations"]),
        significant_gap=bool(significant), gap_before=G0, excess_before=X['none'], heldout_improvement=improvement,
        gap_after=(_gap(zs_after) if named_st else G0),
        gap_reduction=(red[best] if best else 0.0),
        heldout_gap_before=before["omega_rms_deg_s"], heldout_gap_after=after_best["omega_rms_deg_s"],
        heldout_drift_before_mm=before["drift_rms_mm"], heldout_drift_after_mm=after_best["drift_rms_mm"],
        heldout_cycle_phase_err_before_deg=before["cycle_phase_err_deg"],
        heldout_cycle_phase_err_after_deg=after_best["cycle_phase_err_deg"],
        summary=_summary(effect, best, ties, G0, G, red, cands, where, before, after_best, cfg, stage_out,
                         overall, _gap(zs_after)))
    rep = dict(schema="peel_ros/gap-report/2", verdict=verdict)
    fam = extra["act_fam"]
    fits = {"actuation": (fam["forms"][stage_v["actuation"]["form"]]["full"]["model"]
                          if fam is not None and stage_v["actuation"].get("form") else None)}
    on = stage_v["object_dynamics"]["effect"]
    fits["object_dynamics"] = (cands[on].params_all, cfg, cands[on].form) if on in cands else None
    sc = stage_v["_object_side"]["cand"]
    if stage_v["sensing"]["effect"] == "camera_latency" and sc is not None:
        fits["sensing"] = sc.params_all[1] if isinstance(sc.params_all, tuple) else sc.params_all
    from peel_ros.core.gap.effects_file import effects_from_report, effects_to_dict

    effects_dict = effects_to_dict(effects_from_report(rep, fits))
    return dict(schema="peel_ros/gap-report/2", verdict=verdict, candidates=cand_out, stages=stages, runs=per_run,
                where=where, config=asdict(cfg), effects=effects_dict, effects_file="effects.yaml",
                compute=dict(simulations=len(bank.done), sim_wall_s=bank.wall_s, seeds=cfg.seeds, runs=R))


def _servo_raw(m: "SV.ServoModel"):
    """The old raw parameter of an actuation candidate: delay d (s); per-joint tau (s) for a first-order lag;
    else {form, delay_s, joints}."""
    if m.form == "delay":
        return float(m.delay_s)
    if m.form == "first_order":
        return [float(p[0]) if p is not None else 0.0 for p in m.joints]
    return dict(form=m.form, delay_s=float(m.delay_s), joints=[list(p) if p is not None else None for p in m.joints])


FIXED_BY_FORM = "fixed by the chosen form, not fitted"   # a parameter the family's forms fix, one value each
GRID_UNITS = {"adhesion": ("adhesion", 1e3, "mN per tile"), "air_drag": ("drag", 1.0, "N s/m per tile"),
              "viscous_friction": ("viscous", 1.0, "N s/m per tile")}


def _log_scale_parameter(value: float, draws: list, factor: float, unit: str) -> dict:
    """A parameter whose bootstrap spread is judged on a log scale: identifiable when the SD of log10 of its
    draws (None and 0 left out) is below log10(factor); its value and SD (of the draws) are given only then."""
    lg = np.log10([x for x in draws if x]) if draws else []
    sd_log = float(np.std(lg)) if len(lg) > 1 else None
    ok = sd_log is not None and sd_log < math.log10(factor)
    return dict(value=value if ok else None, uncertainty=float(np.std(10 ** np.asarray(lg))) if ok else None,
                unit=unit, identifiable=bool(ok), fitted_value=value,
                note="" if ok else f"bootstrap spread exceeds a factor {factor:g}")


def _linear_parameter(value: float, draws, unit: str, floor: float = 0.0, keep_value: bool = False) -> dict:
    """A parameter whose bootstrap SD (of the draws, None left out) is judged against half its value (or floor,
    whichever is larger): identifiable below it. Its value and SD are given only then, or always with keep_value
    (a stamp offset's or a jitter's, which read as the fit's best figure either way)."""
    b = np.asarray([x for x in draws if x is not None], float)
    sd = float(b.std()) if len(b) > 1 else None
    ok = sd is not None and sd < max(0.5 * abs(value), floor)
    shown = ok or keep_value
    return dict(value=value if shown else None, uncertainty=sd if shown else None, unit=unit, identifiable=bool(ok),
                fitted_value=value, note="" if ok else "bootstrap SD exceeds half the value")


MARKER_ANGLE_SD_DEG = 30.0   # a marker's direction is known when its bootstrap SD is below a twelfth of a turn


def _grid_parameters(name: str, val, boot, form: str | None = None, cfg=None) -> dict:
    """{param: {value, uncertainty, unit, identifiable, note}} of an object/sensing candidate."""
    if name == "camera_latency":
        out = {}
        boot = boot or []
        ms = lambda attr: [None if getattr(x, attr, None) is None else getattr(x, attr) * 1e3 for x in boot]
        if form not in ("tracker", "predictor", "transform", "interpolated", "scale", "roll", "marker"):  # at exposure
            out["delay"] = _linear_parameter(val * 1e3, [float(x) * 1e3 for x in boot], "ms", 2.0, keep_value=True)
        lam = getattr(val, "tracking_index", None)
        if lam is not None:
            # the tracking index spans four decades: its spread is judged on a log scale (a factor 2 is "known")
            out["tracking_index"] = _log_scale_parameter(lam, [getattr(x, "tracking_index", None) for x in boot],
                                                         2.0, "")
            okl = out["tracking_index"]["identifiable"]
            a, bb = val.gains()
            for k, g in (("alpha", a), ("beta", bb)):
                out[k] = dict(value=g if okl else None, uncertainty=None, unit="", identifiable=bool(okl),
                              fitted_value=g, note="" if okl else "follows the tracking index")
        hz = getattr(val, "horizon_s", None)
        if hz is not None:
            out["horizon"] = _linear_parameter(hz * 1e3, ms("horizon_s"), "ms", 2.0)
        tr = getattr(val, "transform_s", None)
        if tr is not None:
            out["transform_lead"] = _linear_parameter(tr * 1e3, ms("transform_s"), "ms", 2.0, keep_value=True)
        fr = getattr(val, "tf_rate_hz", None)
        if fr is not None:
            # a rate spanning two decades: its spread is judged on a log scale, as the tracking index's
            out["transform_rate"] = _log_scale_parameter(fr, [getattr(x, "tf_rate_hz", None) for x in boot],
                                                         1.5, "Hz")
        sc = getattr(val, "scale", None)
        if sc is not None:
            # as the error in %
            out["image_scale_error"] = _linear_parameter(
                100.0 * (sc - 1.0), [None if getattr(x, "scale", None) is None else 100.0 * (x.scale - 1.0)
                                     for x in boot], "%")
        lr = getattr(val, "roll_m", None)
        if lr is not None:
            # the pose's shift across the bar per degree of the plate's roll
            k = SN.ROLL_MM_PER_DEG
            out["roll_leak"] = _linear_parameter(k * lr, [None if getattr(x, "roll_m", None) is None else k * x.roll_m
                                                          for x in boot], "mm/deg")
        mk = getattr(val, "marker_m", None)
        if mk is not None:
            # the marker's distance from the object's centre and its direction in the frame of the measured yaw (the
            # draws' angles taken within half a turn of the fit's)
            bm = [x for x in boot if getattr(x, "marker_m", None) is not None]
            out["marker_offset"] = _linear_parameter(1e3 * mk, [1e3 * x.marker_m for x in bm], "mm")
            a = math.degrees(val.marker_angle_rad)
            a = a - 360.0 if a > 180.0 else a
            da = [(math.degrees(x.marker_angle_rad) - a + 180.0) % 360.0 - 180.0 for x in bm]
            sd = float(np.std(da)) if len(da) > 1 else None
            ok = sd is not None and sd < MARKER_ANGLE_SD_DEG
            out["marker_angle"] = dict(value=a if ok else None, uncertainty=sd if ok else None, unit="deg",
                                       identifiable=bool(ok), fitted_value=a,
                                       note="" if ok else f"bootstrap SD exceeds {MARKER_ANGLE_SD_DEG:g} deg")
        if lam is not None or hz is not None:
            out["frame_rate"] = dict(value=1.0 / val.frame_s, uncertainty=None, unit="Hz", identifiable=True,
                                     fitted_value=1.0 / val.frame_s, note="")
        sg = getattr(val, "sigma", None)
        if sg is not None and sg > 0:
            out["jitter"] = _linear_parameter(sg * 1e3, [getattr(x, "sigma", 0.0) * 1e3 for x in boot], "ms (SD)",
                                              keep_value=True)
        return out
    if name == "plate_compliance":
        f = E.COMPLIANCE_REF_HZ / math.sqrt(val) if val > 0 else None
        fb = [E.COMPLIANCE_REF_HZ / math.sqrt(u) for u in boot if u > 0]
        unc = float(np.std(fb)) if len(fb) > 1 else None
        z = E.form_damping(cfg, form or "compliance") if cfg is not None else None
        out = {"f_n": dict(value=f, uncertainty=unc, unit="Hz", identifiable=f is not None, fitted_value=f,
                           note="" if f is not None else "no compliance fitted")}
        if form in E.SWAY_FORMS and f is not None:   # an unfitted mode has no lever or damping to report
            lev = E.sway_lever_mm(cfg, form) if cfg is not None else None
            out["lever"] = dict(value=lev, uncertainty=None, unit="mm", identifiable=False, fitted_value=lev,
                                fixed=True, note="fixed by the form: below the resonance the runs see h / f_n^2, so "
                                                 "another lever reads as another f_n")
        if f is not None:
            out["damping_ratio"] = dict(value=z, uncertainty=None, unit="1", identifiable=False, fitted_value=z,
                                        fixed=True, note=FIXED_BY_FORM)
        out["mode"] = dict(value=None, uncertainty=None, unit="", identifiable=True, fitted_value=None,
                           note="bending, driven by the linear acceleration (X)" if form == "bending" else
                           "lateral sway of the bar (Y), driven by the angular acceleration" if form in E.SWAY_FORMS else
                           "torsional, driven by the angular acceleration (Theta)")
        return out
    if form == "stribeck":
        b = np.array(boot, float) * 1e3 if boot else np.zeros(0)
        unc = float(b.std()) if len(b) > 1 else None
        ok = val > 0 and unc is not None and unc < 0.5 * val * 1e3
        return {"stribeck_velocity": dict(value=val * 1e3, uncertainty=unc, unit="mm/s", identifiable=bool(ok),
                                          fitted_value=val * 1e3,
                                          note="" if ok else "bootstrap SD exceeds half the value")}
    key, sc, unit = GRID_UNITS[name]
    if form == "film":
        key, unit = "film", "N s/m per tile at contact"
    b = np.array(boot, float) * sc if boot else np.zeros(0)
    unc = float(b.std()) if len(b) > 1 else None
    ok = val > 0 and unc is not None and unc < 0.5 * val * sc
    out = {key: dict(value=val * sc, uncertainty=unc, unit=unit, identifiable=bool(ok), fitted_value=val * sc,
                     fixed=bool(val <= 0),
                     note="" if ok else ("zero: the paper's model" if val <= 0 else "bootstrap SD exceeds half the value"))}
    if form in ("adhesion_range", "adhesion_load") and cfg is not None:
        rng = cfg.adhesion_range_mm if form == "adhesion_range" else cfg.adhesion_load_range_mm
        out["range"] = dict(value=rng, uncertainty=None, unit="mm", identifiable=False, fitted_value=rng,
                            fixed=True, note=FIXED_BY_FORM)
    if form == "film" and cfg is not None:
        out["range"] = dict(value=cfg.film_range_mm, uncertainty=None, unit="mm", identifiable=False,
                            fitted_value=cfg.film_range_mm, fixed=True, note=FIXED_BY_FORM)
    return out


def _timing_ms(real_or_vis: list, models: list, omegas) -> float:
    """RMS over runs of the time shift (ms, + = observed late) of the centre's x cycle motion against models."""
    v = []
    for r, m, w in zip(real_or_vis, models, omegas):
        a, b = complex(r["cx_re"], r["cx_im"]), complex(m["cx_re"], m["cx_im"])
        if abs(a) > 1e-9 and abs(b) > 1e-9:
            v.append(-float(np.angle(a / b)) / w * 1e3)
    return _rms(v)


def _amplitude_pct(real_or_vis: list, models: list) -> float:
    """RMS over runs of the centre's x cycle amplitude error (%, observed against models): what a camera that
    filters the motion or adds the plate's own to it changes, where a stamp offset changes the timing."""
    v = []
    for r, m in zip(real_or_vis, models):
        a, b = complex(r["cx_re"], r["cx_im"]), complex(m["cx_re"], m["cx_im"])
        if abs(b) > 1e-9:
            v.append(100.0 * (abs(a) / abs(b) - 1.0))
    return _rms(v)


def _across_mm(real_or_vis: list, models: list) -> float:
    """RMS over runs of the error (mm) of the centre's cycle motion across the bar (the fundamental's modulus of the
    difference, observed against models): what a camera that moves the pose with the plate's roll changes."""
    return _rms([abs(complex(r["cy_re"], r["cy_im"]) - complex(m["cy_re"], m["cy_im"]))
                 for r, m in zip(real_or_vis, models)])


def _stage_out(stage_v, extra, cands, runs, H, real, sens, nom, R) -> dict:
    """verdict.stages: per stage effect, form, parameters, shrinkage in the stage's units (docs/gap.md)."""
    omegas = np.array([r.omega_p_rad_s for r in runs])
    out = {}
    keys = ("effect", "effects", "dominant", "form", "best_candidate", "significant", "gap_before", "gap_after",
            "reduction")
    # actuation
    a = stage_v["actuation"]
    fam = extra["act_fam"]
    st = {k: a.get(k) for k in keys}
    st["form_residual"] = bool(a.get("form_residual", False))
    amp0, ph0 = S.amp_phase(H)
    sh = dict(amplitude_err_pct=dict(before=np.sqrt(np.mean(amp0 ** 2, axis=0)).tolist(), after=None),
              phase_err_deg=dict(before=np.sqrt(np.mean(ph0 ** 2, axis=0)).tolist(), after=None))
    if fam is not None and a.get("form"):
        f = fam["forms"][a["form"]]
        Hr = np.array([H[i] / f["loo"][i].H(omegas[i], runs[i].c_cmd) for i in range(R)])
        amp1, ph1 = S.amp_phase(Hr)
        sh["amplitude_err_pct"]["after"] = np.sqrt(np.mean(amp1 ** 2, axis=0)).tolist()
        sh["phase_err_deg"]["after"] = np.sqrt(np.mean(ph1 ** 2, axis=0)).tolist()
        st["parameters"] = _servo_parameters(fam, a["form"])
        st["delay_share"] = a.get("delay_share")
        st["forms"] = [dict(form=fm, heldout_gap=math.sqrt(v["ms"]), heldout_excess=max(v["ms"] - 1.0, 0.0),
                            n_params=v["full"]["n_par"], aic=v["aic"], fitted=bool(v["fitted"]),
                            note="" if v["fitted"] else "more parameters than the runs' frequency points determine")
                       for fm, v in fam["forms"].items()]
        st["n_frequencies"] = fam["n_freq"]
        st["moving_joints"] = [int(j + 1) for j in np.flatnonzero(fam["moving"])]
    else:
        st["parameters"] = {}
    if st["effect"] in ("none", "unexplained"):
        st["form"] = None if st["effect"] == "none" else st["form"]
    st["shrinkage"] = sh
    out["actuation"] = st
    # object dynamics and sensing
    side = stage_v["_object_side"]["cand"]
    for stage in ("object_dynamics", "sensing"):
        v = stage_v[stage]
        st = {k: v.get(k) for k in keys}
        if stage == "object_dynamics":
            st["attributed_to"] = v.get("attributed_to")
            st["attributed_because"] = v.get("attributed_because")
            st["attributed_runs"] = v.get("attributed_runs")
            st["ambiguous_with"] = v.get("ambiguous_with")
            st["parameter_check"] = v.get("parameter_check")
        name = v["effect"] if v["effect"] not in ("none", "unexplained") else v.get("best_candidate")
        c = cands.get(name) if name else None
        st["parameters"] = (_grid_parameters(name, c.params_all, c.params_boot, c.form, extra.get("cfg"))
                            if c is not None else {})
        if c is not None and c.forms_tried:
            st["forms"] = [dict(form=f["form"], heldout_gap=f["heldout_gap"]) for f in c.forms_tried]
        if stage == "sensing" and v["effect"] == "camera_latency" and getattr(side, "camera_forms", None):
            # named on top of an object effect: the camera fitted (and its form chosen) on that effect's predictions
            cf = side.params_all[1]
            st.update(form=cf.form, forms=[dict(form=f["form"], heldout_gap=f["heldout_gap"])
                                           for f in side.camera_forms],
                      parameters=_grid_parameters("camera_latency", cf, side.camera_boot, cf.form))
        side_named = any(stage_v[x]["effect"] not in ("none", "unexplained") for x in ("object_dynamics", "sensing"))
        pred = side.pred if (side is not None and side_named) else None
        if stage == "object_dynamics":
            b = _units(real, nom)
            aft = _units(real, pred) if pred is not None else (_units(real, c.pred) if c is not None else None)
            st["shrinkage"] = {k: dict(before=b[k], after=(aft[k] if aft else None)) for k in b}
        else:
            truth = all(x is not None for x in sens)
            if truth:
                vis = [x["vision"] for x in sens]
                ref = [x["truth"] for x in sens]
                d = (c.params_loo if c is not None else [0.0] * R)
                d = [p[1] if isinstance(p, tuple) else p for p in d]
                aft = [extra["cd"].shifted(i, ref[i], d[i]) for i in range(R)]
                obs, bef = vis, ref
            else:
                aft = pred if pred is not None else (c.pred if c is not None else None)
                obs, bef = real, nom
            st["shrinkage"] = dict(timing_ms=dict(before=_timing_ms(obs, bef, omegas),
                                                  after=_timing_ms(obs, aft, omegas) if aft else None),
                                   amplitude_pct=dict(before=_amplitude_pct(obs, bef),
                                                      after=_amplitude_pct(obs, aft) if aft else None),
                                   across_mm=dict(before=_across_mm(obs, bef),
                                                  after=_across_mm(obs, aft) if aft else None))
            st["has_ground_truth"] = truth
            st["tested_on"] = v.get("tested_on") or ("sensing statistics" if truth else "object statistics")
        out[stage] = st
    return out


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
    harm = [(p["run"], p["plate_measured"]["harmonic_accel_ratio"]) for p in per_run
            if p["plate_measured"]["harmonic_accel_ratio"] > cfg.max_plate_harmonic_accel]  # NaN: not flagged
    out["plate_not_sinusoidal"] = (dict(runs=[r for r, _ in harm], max_ratio=max(v for _, v in harm))
                                   if harm else None)
    off = [p for p in per_run if set(p["plate_measured"]["off_model"]) - {"harmonics"}]
    pm = [p["plate_measured"] for p in off]
    out["plate_off_axes"] = (dict(runs=[p["run"] for p in off],
                                  max_theta_offset_deg=max(abs(m["theta_offset_deg"]) for m in pm),
                                  max_yaw_deg=max(m["yaw_deg"] for m in pm),
                                  max_lateral_mm=max(m["lateral_mm"] for m in pm)) if off else None)
    return out


def _summary(effect, best, ties, G0, G, red, cands, where, before, after, cfg, stage_out=None, overall=None,
             g_after=None) -> str:
    parts = []
    if stage_out is not None:
        per = [f"{st}: {stage_out[st]['effect']}" + (f" ({stage_out[st]['form']})" if stage_out[st].get("form") and
                                                      stage_out[st]["effect"] not in ("none",) else "") +
               (f" ({attributed_note(stage_out[st])})"
                if stage_out[st].get("attributed_to") == "actuation" else "") +
               (f" ({parameter_check_note(stage_out[st].get('parameter_check'), True)})"
                if stage_out[st].get("ambiguous_with") else "") +
               (f" with a form residual (held-out RMS z {stage_out[st]['gap_after']:.1f} left after "
                f"{fmt_share(stage_out[st]['reduction'])} of the excess removed: the servo's form lies outside the "
                f"linear family)"
                if stage_out[st].get("form_residual") else "")
               for st in ("actuation", "object_dynamics", "sensing")]
        parts.append("; ".join(per))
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
    if where.get("plate_not_sinusoidal"):
        nn = where["plate_not_sinusoidal"]
        parts.append(f"the measured plate motion is not a sinusoid in {len(nn['runs'])} run(s) (acceleration beyond "
                     f"the fundamental up to {nn['max_ratio']:.1f}x the fundamental's, e.g. a command held at a low "
                     f"update rate): the object stage is driven there by the measured Theta beyond its sinusoid up "
                     f"to {cfg.plate_residual_cutoff_hz:.0f} Hz, not by what lies above it nor by X's part, so an "
                     f"object gap there may still come from the actuation")
    if where.get("plate_off_axes"):
        nn = where["plate_off_axes"]
        parts.append(f"the measured plate moves where the object stage does not simulate it in {len(nn['runs'])} "
                     f"run(s) (mean Theta up to {fmt_sig(nn['max_theta_offset_deg'], 2)} deg, the bar's yaw up to "
                     f"{fmt_sig(nn['max_yaw_deg'], 2)} deg, across the bar up to "
                     f"{fmt_sig(nn['max_lateral_mm'], 2)} mm at omega_p): its joints do not follow their commands "
                     f"alike, so an object gap there may come from the actuation")
    if effect == "none":
        head = (f"no significant gap (worst-stage RMS z {G0:.2f} <= {cfg.significant_gap}, and no effect improves "
                f"the held-out runs by >= {cfg.min_heldout_improvement} in mean z^2)")
    elif effect == "unexplained":
        head = (f"gap (worst stage RMS z {G0:.2f}) unexplained by the library: the best, {best}, removes "
                f"{red[best]:.0%} of the held-out excess and leaves RMS z {G[best]:.2f} (needs >= "
                f"{cfg.min_reduction:.0%} and <= {cfg.max_after_factor * cfg.significant_gap:.1f})")
    else:
        names = overall["effects"] if overall and overall["effects"] else [effect]
        eff = " + ".join(names)
        od_st = (stage_out or {}).get("object_dynamics") or {}
        left = [st.replace("_", " ") for st in ("actuation", "object_dynamics", "sensing")
                if ((stage_out or {}).get(st) or {}).get("effect") == "unexplained"]
        verb = ("is named, the object stage's gap attributed to it, not removed by it (the object stage does not "
                "simulate the plate as measured)"
                if od_st.get("attributed_to") else ("explain" if len(names) > 1 else "explains")
                + (" part of the gap" if left else " the gap"))
        head = (f"{eff} {verb}: held-out worst-stage RMS z {G0:.2f} -> "
                f"{g_after if g_after is not None else G[effect]:.2f}, "
                f"end to end omega_B RMS {before['omega_rms_deg_s']:.1f} -> {after['omega_rms_deg_s']:.1f} deg/s")
        if ties:
            head += (f"; {', '.join(ties)} {'explain' if len(ties) > 1 else 'explains'} it equally well "
                     "(within 1 bootstrap SE)")
        if left:
            head += f"; the {' and the '.join(left)} stage's gap stays unexplained"
    return "; ".join([head] + parts)
