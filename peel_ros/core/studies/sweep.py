"""Parameter sweeps over the plate motion and the object (paper Fig. 11-13), in parallel.

A sweep is a list of independent runs (object variant x A_p x omega_p/omega_n x seed). Runs execute on local
processes by default (one per core) or on a Dask distributed cluster given its scheduler address. Each grid
point reports the mean and spread of omega_B over its seeded, slightly perturbed starts (above
omega_p/omega_n ~ 2.4 the motion is chaotic and single runs scatter), the failure rate and the phase
distribution.
"""
from __future__ import annotations

import csv
import json
import math
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from peel_ros.config import ConfigError
from peel_ros.core.physics.params import ObjectConfig, PlateMotion, SimConfig, load_object

OMEGA_N_CHEESE_PAPER = 10 * math.pi  # paper VI-A
OMEGA_N_VARIANTS_PI = (3.5, 10.0, 33.0, 320.0)  # paper Fig. 13 (a)-(d), in units of pi rad/s


def parse_range(text: str, name: str) -> list[float]:
    """'1.0:4.0:0.2' (inclusive) or '1,2.4,3' -> list of floats; errors name the option."""
    try:
        if ":" in text:
            parts = [float(p) for p in text.split(":")]
            if len(parts) != 3 or parts[2] <= 0 or parts[1] < parts[0]:
                raise ValueError
            n = int(math.floor((parts[1] - parts[0]) / parts[2] + 1e-9)) + 1
            vals = [round(parts[0] + k * parts[2], 10) for k in range(n)]
        else:
            vals = [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise ConfigError(f"{name}: expected START:STOP:STEP or a comma list of numbers, got {text!r}") from None
    if not vals or not all(math.isfinite(v) for v in vals):
        raise ConfigError(f"{name}: no finite values in {text!r}")
    return vals


@dataclass(frozen=True)
class Task:
    """One run of a sweep (picklable; the worker rebuilds the configs)."""

    object_name: str
    obj: dict
    omega_n_rad_s: float
    amplitude_deg: float
    linear_amplitude_mm: float
    ratio: float
    seed: int
    sim: dict
    window_start_s: float | None = None   # pre-failure window start (None: simulation.WINDOW_START_S)
    window_stop_s: float | None = None
    path_dt_s: float | None = None        # keep the centre's path in the row (key "path")
    effects: dict | None = None           # an effects file in dict form (peel_ros.core.gap.effects_file)
    arm_path: str | None = None           # arm YAML the effects' actuation is mapped through (None: config/arm.yaml)


def run_task(task: Task) -> dict:
    """Worker: one simulation -> a flat result row (never raises for a physical failure)."""
    from peel_ros.core.physics.simulation import simulate

    obj = ObjectConfig(**{k: (tuple(tuple(x) for x in v) if k == "mark_tiles" else v) for k, v in task.obj.items()})
    sim = SimConfig(**task.sim)
    motion = PlateMotion(amplitude_deg=task.amplitude_deg, linear_amplitude_mm=task.linear_amplitude_mm,
                         omega_p_rad_s=task.ratio * task.omega_n_rad_s)
    from peel_ros.core.physics.simulation import FAILURE_KINDS, WINDOW_START_S

    fx, seen = None, None
    if task.effects is not None:  # the fitted effects: the plate motion the object sees and the sheet's additions
        from peel_ros.core.gap.effects_file import parse_effects
        from peel_ros.core.arm.kinematics import load_arm

        ef = parse_effects(task.effects)
        seen, fx = ef.for_simulation(motion, load_arm(task.arm_path))
    r = simulate(obj, seen or motion, sim, seed=task.seed, omega_n_rad_s=task.omega_n_rad_s,
                 window_start_s=WINDOW_START_S if task.window_start_s is None else task.window_start_s,
                 window_stop_s=task.window_stop_s, path_dt_s=task.path_dt_s, effects=fx)
    row = r.to_json()
    if seen is not None:  # the plate motion the object saw
        row.update(effects=ef.names(), effects_amplitude_deg=seen.amplitude_deg,
                   effects_linear_amplitude_mm=seen.linear_amplitude_mm, effects_x_phase_deg=fx.x_phase_deg,
                   effects_lateral_amplitude_mm=fx.lateral_amplitude_m * 1e3,
                   effects_lateral_phase_deg=fx.lateral_phase_deg)
    # flat columns for the CSV: per-cycle lists summarised, the failure kinds one column each
    times = row.pop("failure_times_s")
    for k in FAILURE_KINDS:
        row[f"t_{k}_s"] = times.get(k)
    row["window_start_s"], row["window_stop_s"] = row.pop("window_s")
    cyc = np.array(row.pop("omega_b_cycles_deg_s"), float)
    fh = np.array(row.pop("flight_height_cycles_mm"), float)
    cl = np.array(row.pop("clearance_cycles_mm"), float)
    starts = np.array(row.pop("cycle_start_s"), float)
    row["cycles"] = len(cyc)
    # heights while the object is on the plate: cycles that end before it is thrown off or turns over
    t_on = min([v for k, v in times.items() if k in ("thrown_off", "turned_over", "diverged")] + [math.inf])
    on = starts + (row["cycle_period_s"] or 0.0) <= t_on
    row["flight_height_max_mm"] = float(np.nanmax(fh[on])) if on.any() and np.isfinite(fh[on]).any() else None
    row["clearance_max_mm"] = float(np.nanmax(cl[on])) if on.any() and np.isfinite(cl[on]).any() else None
    row["variant"] = task.object_name
    row["sim_duration_s"] = sim.duration_s  # the run's set length (duration_s: the time it actually ran)
    row["variant_omega_n_pi"] = _nominal_omega_n_pi(obj)
    row["ratio"] = task.ratio
    row["angular_acceleration_rad_s2"] = motion.angular_acceleration_rad_s2
    fr = row.pop("phase_fractions")
    for k, v in fr.items():
        row[f"frac_{k}"] = v
    return row


def _nominal_omega_n_pi(obj: ObjectConfig) -> float:
    """The nominal omega_n of an object, in units of pi: 10 (the paper's cheese) x sqrt(bending scale)."""
    return 10.0 * math.sqrt(obj.bending_stiffness_scale)


def _exit_with_parent(parent_pid: int) -> None:
    """A pool worker's initializer: the worker exits once the process that started it is gone (killed with no
    time to shut its pool down: SIGKILL, or SIGTERM's default), instead of running on as an orphan on a core."""
    import threading
    import time

    def watch():
        while os.getppid() == parent_pid:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def run_tasks(fn: Callable, tasks: Sequence, workers: int | None = None, scheduler=None,
              progress: bool = True, desc: str = "runs") -> list:
    """[fn(t) for t in tasks], in order: on local processes (default one per core; workers=1 in-process) or on a
    Dask distributed cluster (``scheduler``: an address, a Client or a LocalCluster)."""
    import sys

    from tqdm import tqdm

    tasks = list(tasks)
    if not tasks:
        return []
    results = [None] * len(tasks)
    bar = tqdm(total=len(tasks), desc=desc, disable=not progress, file=sys.stderr, leave=False)
    try:
        if scheduler is not None:
            from distributed import Client, as_completed as das_completed

            own = not hasattr(scheduler, "submit")
            client = Client(scheduler) if own else scheduler
            try:
                futs = {client.submit(fn, t, pure=False): k for k, t in enumerate(tasks)}
                for f in das_completed(futs):
                    results[futs[f]] = f.result()
                    bar.update(1)
            finally:
                if own:
                    client.close()
        elif (workers or os.cpu_count() or 1) == 1 or len(tasks) == 1:
            for k, t in enumerate(tasks):
                results[k] = fn(t)
                bar.update(1)
        else:
            import multiprocessing as mp

            with ProcessPoolExecutor(max_workers=workers or os.cpu_count(), mp_context=mp.get_context("spawn"),
                                     initializer=_exit_with_parent, initargs=(os.getpid(),)) as ex:
                futs = {ex.submit(fn, t): k for k, t in enumerate(tasks)}
                for f in as_completed(futs):
                    results[futs[f]] = f.result()
                    bar.update(1)
    finally:
        bar.close()
    return results


def object_variants(base: str, omega_n_variants_pi: Iterable[float] | None) -> list[tuple[str, ObjectConfig, float]]:
    """(name, ObjectConfig, omega_n used to normalise omega_p) for the sweep.

    The cheese is normalised by the paper's omega_n = 10 pi; the Fig. 13 variants scale k_b by
    (omega_n / 10 pi)^2 (the paper changes "the elasticity of the object for the same mass") and all see the
    SAME plate motions (omega_p = ratio x 10 pi), since Fig. 13 compares them over A_p omega_p^2; their own
    omega_n is recorded per row (variant_omega_n_rad_s). Other objects are normalised by their modal omega_n."""
    obj = load_object(base)
    if omega_n_variants_pi:
        out = []
        for w in omega_n_variants_pi:
            if w <= 0:
                raise ConfigError(f"--omega-n-variants: {w} must be > 0")
            o = obj.with_omega_n(OMEGA_N_CHEESE_PAPER, w * math.pi)
            out.append((f"wn{w:g}pi", o, OMEGA_N_CHEESE_PAPER))
        return out
    if obj.name == "cheese" and obj.bending_stiffness_scale == 1.0:
        return [(obj.name, obj, OMEGA_N_CHEESE_PAPER)]
    from peel_ros.core.physics.modal import modal_omega_n

    return [(obj.name, obj, modal_omega_n(obj))]


def build_tasks(variants, amplitudes_deg, ratios, seeds: int, linear_amplitude_mm: float, sim: SimConfig,
                window_start_s: float | None = None, window_stop_s: float | None = None,
                path_dt_s: float | None = None) -> list[Task]:
    tasks = []
    simd = asdict(sim)
    for name, obj, wn in variants:
        objd = asdict(obj)
        for a in amplitudes_deg:
            for r in ratios:
                if r <= 0:
                    raise ConfigError(f"--ratios: omega_p/omega_n must be > 0, got {r}")
                for s in range(seeds):
                    tasks.append(Task(name, objd, wn, a, linear_amplitude_mm, r, sim.seed + s, simd,
                                      window_start_s, window_stop_s, path_dt_s))
    return tasks


def aggregate(rows: list[dict]) -> list[dict]:
    """Per grid point (variant, A_p, ratio): mean/std/min/max omega_B, failure rate, majority phase."""
    groups: dict = {}
    for row in rows:
        groups.setdefault((row["variant"], row["amplitude_deg"], row["ratio"]), []).append(row)
    out = []
    for (variant, a, r), g in sorted(groups.items()):
        w = np.array([x["omega_b_deg_s"] for x in g if x["omega_b_deg_s"] is not None], float)
        ok = np.array([x["omega_b_deg_s"] for x in g if x["omega_b_deg_s"] is not None and not x["failed"]], float)
        phases = [x["phase"] for x in g]
        before = [x["phase_before_failure"] for x in g]
        out.append(dict(
            variant=variant, variant_omega_n_pi=g[0].get("variant_omega_n_pi"), amplitude_deg=a, ratio=r,
            omega_p_rad_s=g[0]["omega_p_rad_s"],
            omega_n_rad_s=g[0]["omega_n_rad_s"], angular_acceleration_rad_s2=g[0]["angular_acceleration_rad_s2"],
            n=len(g), duration_s=float(g[0]["sim_duration_s"]) if "sim_duration_s" in g[0] else None,
            omega_b_mean=float(w.mean()) if len(w) else None, omega_b_std=float(w.std(ddof=1)) if len(w) > 1 else 0.0,
            omega_b_min=float(w.min()) if len(w) else None, omega_b_max=float(w.max()) if len(w) else None,
            omega_b_ok_mean=float(ok.mean()) if len(ok) else None,
            failure_rate=float(np.mean([x["failed"] for x in g])),
            diverged=int(sum(x["phase"] == "diverged" for x in g)),
            phase=max(set(phases), key=phases.count),
            phase_counts={p: phases.count(p) for p in sorted(set(phases))},
            phase_before_failure=max(set(before), key=before.count),
            running_frac=float(np.mean([x["frac_running"] for x in g])),
            walking_frac=float(np.mean([x["frac_walking"] for x in g])),
            sliding_frac=float(np.mean([x["frac_sliding"] for x in g])),
            max_center_slip_mm=float(np.mean([x["max_center_slip_mm"] for x in g])),
            realtime_factor=float(np.mean([x["realtime_factor"] for x in g])),
            **_pre_failure_stats(g),
        ))
    return out


def _pre_failure_stats(g: list[dict]) -> dict:
    """The pre-failure omega_B over the seeds (each seed: the mean per-cycle rate over its window), the share of
    seeds that failed by kind (the first kind to trip), and the flight height."""
    from peel_ros.core.physics.simulation import FAILURE_KINDS

    pre = np.array([x["omega_b_window_deg_s"] for x in g if x.get("omega_b_window_deg_s") is not None], float)
    fh = np.array([x["flight_height_window_mm"] for x in g if x.get("flight_height_window_mm") is not None], float)
    tf = np.array([x["failure_time_s"] for x in g if x.get("failure_time_s") is not None], float)
    cl = np.array([x["clearance_max_mm"] for x in g if x.get("clearance_max_mm") is not None], float)
    d = dict(omega_b_pre_n=int(len(pre)),
             omega_b_pre_mean=float(pre.mean()) if len(pre) else None,
             omega_b_pre_std=float(pre.std(ddof=1)) if len(pre) > 1 else (0.0 if len(pre) else None),
             omega_b_pre_min=float(pre.min()) if len(pre) else None,
             omega_b_pre_max=float(pre.max()) if len(pre) else None,
             omega_b_pre_seeds=[float(v) for v in pre],
             window_start_s=g[0].get("window_start_s"),
             window_stop_mean_s=float(np.mean([x["window_stop_s"] for x in g])) if "window_stop_s" in g[0] else None,
             failure_time_median_s=float(np.median(tf)) if len(tf) else None,
             flight_height_mm=float(fh.mean()) if len(fh) else None,
             clearance_max_mm=float(np.mean(cl)) if len(cl) else None)
    for k in FAILURE_KINDS:
        d[f"failure_share_{k}"] = float(np.mean([x.get("failure") == k for x in g]))
    return d


def counts_for_peak(p: dict, min_seeds: int = 2, min_share: float = 0.5) -> bool:
    """A grid point enters the peak search when at least min_seeds and more than min_share of its seeds have a
    pre-failure value: where most seeds fail before 3 cycles, the few that last are a biased sample."""
    n_pre = len(p.get("omega_b_pre_seeds") or [])
    return n_pre >= min_seeds and n_pre > min_share * p.get("n", n_pre)


def locate_peak(points: list[dict], n_boot: int = 2000, seed: int = 0, min_seeds: int = 2,
                min_share: float = 0.5) -> dict | None:
    """Where the pre-failure omega_B curve peaks, with an uncertainty: resample each ratio's seeds with
    replacement, take the ratio of the largest mean and refine it by the vertex of the parabola through it and
    its two neighbours (kept within them); the 2.5/50/97.5 % quantiles over n_boot resamples. Only the points
    that pass counts_for_peak enter (a single seed has no spread to resample; a minority of surviving seeds is a
    biased sample); the others are listed; a peak on the grid's edge is reported as such."""
    pts = sorted([p for p in points if counts_for_peak(p, min_seeds, min_share)], key=lambda p: p["ratio"])
    left_out = sorted(p["ratio"] for p in points if not counts_for_peak(p, min_seeds, min_share))
    if len(pts) < 3:
        return None
    r = np.array([p["ratio"] for p in pts])
    seeds = [np.array(p["omega_b_pre_seeds"], float) for p in pts]
    rng = np.random.default_rng(seed)

    def argmax_ratio(means):
        j = int(np.argmax(means))
        if j == 0 or j == len(means) - 1:
            return float(r[j])
        x, y = r[j - 1:j + 2], means[j - 1:j + 2]
        a, b, _ = np.polyfit(x, y, 2)
        return float(np.clip(-b / (2 * a), x[0], x[2])) if a < 0 else float(r[j])

    means = np.array([s.mean() for s in seeds])
    best = argmax_ratio(means)
    boot = np.array([argmax_ratio(np.array([rng.choice(s, len(s)).mean() for s in seeds])) for _ in range(n_boot)])
    lo, med, hi = np.quantile(boot, [0.025, 0.5, 0.975])
    j = int(np.argmax(means))
    return dict(ratio=best, ratio_grid=float(r[j]), omega_b_deg_s=float(means[j]), ci95=[float(lo), float(hi)],
                bootstrap_median=float(med), n_boot=n_boot, on_edge=bool(j in (0, len(r) - 1)),
                ratio_range=[float(r[0]), float(r[-1])],
                share_on_edge=float(np.mean((boot <= r[0] + 1e-12) | (boot >= r[-1] - 1e-12))),
                ratios_left_out=left_out, min_seeds=min_seeds, min_share=min_share,
                method="bootstrap over seeds of the parabolic-vertex argmax of the seed-mean pre-failure omega_B")


def locate_peaks(points: list[dict], **kw) -> list[dict]:
    """locate_peak per (variant, A_p)."""
    groups: dict = {}
    for p in points:
        groups.setdefault((p["variant"], p["amplitude_deg"]), []).append(p)
    out = []
    for (v, a), g in groups.items():
        pk = locate_peak(g, **kw)
        if pk is not None:
            pk_all = locate_peak(g, **{**kw, "min_share": 0.0})
            out.append(dict(variant=v, amplitude_deg=a, **pk,
                            every_point=None if pk_all is None else
                            {k: pk_all[k] for k in ("ratio", "ci95", "omega_b_deg_s", "on_edge", "ratios_left_out")}))
    return out


def write_outputs(out_dir: Path, rows: list[dict], points: list[dict], meta: dict) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    keys = sorted({k for r in rows for k in r})
    with open(out_dir / "sweep.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow(r)
    with open(out_dir / "sweep.json", "w") as fh:
        json.dump(dict(meta=meta, points=points), fh, indent=2, default=float)
