#!/usr/bin/env python3
"""Physics benchmarks and paper comparisons (issue #2). Long runs: not part of the test suite.

    .venv/bin/python bench/bench_physics.py speed        # real-time factor on one core, where the time goes
    .venv/bin/python bench/bench_physics.py parallel     # sweep throughput, 2 workers vs 1
    .venv/bin/python bench/bench_physics.py convergence  # halve dt: omega_B change
    .venv/bin/python bench/bench_physics.py paper        # Fig. 11 curve, rigid/pancake/cheese, Fig. 13 variants
    .venv/bin/python bench/bench_physics.py all          # everything (~15-25 min on 2 cores)

Figures are printed; ratios are measured within one run (these machines are noisy).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from peel_ros.core.params import ObjectConfig, PlateMotion, SimConfig, load_object  # noqa: E402
from peel_ros.core.simulation import simulate  # noqa: E402

WN = 10 * math.pi
CHEESE = ObjectConfig()


def speed(args) -> dict:
    from peel_ros.sim.bullet_sheet import BulletSheet as BulletSheetSim
    from peel_ros.core.sheet import SheetSim

    cfg = replace(SimConfig(), duration_s=3.0, stop_on_failure=False)
    m = PlateMotion(omega_p_rad_s=2.4 * WN)
    simulate(CHEESE, m, replace(cfg, duration_s=0.05, settle_s=0.01))  # compile / load the numba cache
    s = SheetSim(CHEESE, cfg)
    t0 = time.perf_counter()
    s.step_sinusoid(m, 3000)
    t_kernel = time.perf_counter() - t0
    t0 = time.perf_counter()
    r = simulate(CHEESE, m, cfg)
    t_sim = time.perf_counter() - t0
    # the per-body PyBullet design (tiles integrated by Bullet, forces applied per body), same forces
    b = BulletSheetSim(CHEESE, cfg)
    b.step_sinusoid(m, 1)
    t0 = time.perf_counter()
    b.step_sinusoid(m, 20)
    t_bullet = (time.perf_counter() - t0) / (20 * cfg.substeps)
    b.close()
    per_step_kernel = t_kernel / (3000 * cfg.substeps)
    out = dict(dt_s=cfg.dt_s, sim_s=3.0,
               kernel_rtf=3.0 / t_kernel, simulate_rtf=3.0 / t_sim, python_share=(t_sim - t_kernel) / t_sim,
               kernel_us_per_substep=per_step_kernel * 1e6, bullet_us_per_substep=t_bullet * 1e6,
               bullet_over_kernel=t_bullet / per_step_kernel, bullet_rtf=cfg.dt_s / t_bullet,
               omega_b_deg_s=r.omega_b_deg_s)
    print(f"[speed] 52 tiles, dt = {cfg.dt_s:g} s, ratio 2.4, one core:")
    print(f"  kernel alone      {out['kernel_rtf']:.2f}x real time ({out['kernel_us_per_substep']:.1f} us/substep)")
    print(f"  simulate()        {out['simulate_rtf']:.2f}x real time (measurements at 1 kHz: "
          f"{out['python_share']:.0%} of the time in Python)")
    print(f"  per-body PyBullet {out['bullet_rtf']:.3f}x real time ({out['bullet_us_per_substep']:.0f} us/substep, "
          f"{out['bullet_over_kernel']:.0f}x the kernel)")
    return out


def parallel(args) -> dict:
    from peel_ros.core.sweep import build_tasks, run_task, run_tasks

    cfg = replace(SimConfig(), duration_s=1.5, settle_s=0.5, stop_on_failure=False)
    tasks = build_tasks([("cheese", CHEESE, WN)], [12.0], [1.4, 1.8, 2.2, 2.6], 4, 3.0, cfg)  # 16 runs
    run_tasks(run_task, tasks[:1], workers=1, progress=False)
    t0 = time.perf_counter()
    run_tasks(run_task, tasks, workers=1, progress=False)
    t1 = time.perf_counter() - t0
    t0 = time.perf_counter()
    run_tasks(run_task, tasks, workers=2, progress=False)
    t2 = time.perf_counter() - t0
    out = dict(runs=len(tasks), serial_s=t1, two_workers_s=t2, throughput_ratio=t1 / t2)
    print(f"[parallel] {len(tasks)} runs: 1 worker {t1:.1f} s, 2 workers {t2:.1f} s -> throughput x{t1 / t2:.2f}")
    return out


def convergence(args) -> dict:
    """Halve dt. Below ratio 2.0 (sliding/walking, regular) one trajectory against the other; from 2.0 on the
    object runs and its motion is chaotic: the mean over seeded starts against the mean."""
    base = replace(SimConfig(), duration_s=3.0, settle_s=1.0, stop_on_failure=False)
    rows = []
    for ratio in (1.2, 1.6, 1.8):
        m = PlateMotion(omega_p_rad_s=ratio * WN)
        a = simulate(CHEESE, m, base)
        b = simulate(CHEESE, m, replace(base, dt_s=base.dt_s / 2))
        rows.append(dict(ratio=ratio, seeds=1, omega_b_dt=a.omega_b_deg_s, omega_b_half_dt=b.omega_b_deg_s,
                         change=b.omega_b_deg_s / a.omega_b_deg_s - 1))
        print(f"[convergence] ratio {ratio}: dt {base.dt_s:g}: {a.omega_b_deg_s:.1f}, dt/2: {b.omega_b_deg_s:.1f} deg/s "
              f"({rows[-1]['change']:+.1%})", flush=True)
    cfg = replace(base, duration_s=2.0, settle_s=0.7)
    n = max(args.seeds, 5)
    for ratio in (2.0, 2.4, 2.8):
        m = PlateMotion(omega_p_rad_s=ratio * WN)
        wa = [simulate(CHEESE, m, cfg, seed=k).omega_b_deg_s for k in range(n)]
        wb = [simulate(CHEESE, m, replace(cfg, dt_s=cfg.dt_s / 2), seed=k).omega_b_deg_s for k in range(n)]
        sem = math.hypot(np.std(wa, ddof=1), np.std(wb, ddof=1)) / math.sqrt(n) / np.mean(wa)
        rows.append(dict(ratio=ratio, seeds=n, omega_b_dt=float(np.mean(wa)), omega_b_half_dt=float(np.mean(wb)),
                         std_dt=float(np.std(wa, ddof=1)), std_half_dt=float(np.std(wb, ddof=1)),
                         change=float(np.mean(wb) / np.mean(wa) - 1), change_sem=float(sem)))
        print(f"[convergence] ratio {ratio} ({n} seeds): dt: {np.mean(wa):.1f} +- {np.std(wa, ddof=1):.1f}, dt/2: "
              f"{np.mean(wb):.1f} +- {np.std(wb, ddof=1):.1f} deg/s ({rows[-1]['change']:+.1%} +- {sem:.1%} s.e.)",
              flush=True)
    return dict(rows=rows)


def paper(args) -> dict:
    from peel_ros.core.omega_n import measured_omega_n
    from peel_ros.core.sweep import aggregate, build_tasks, object_variants, run_task, run_tasks

    out = {}
    cfg = replace(SimConfig(), duration_s=3.0, settle_s=1.0)
    # Fig. 11: cheese, A_p 12 deg, B_p 3 mm
    ratios = [round(1.0 + 0.2 * k, 2) for k in range(16)]
    rows = run_tasks(run_task, build_tasks([("cheese", CHEESE, WN)], [12.0], ratios, args.seeds, 3.0, cfg),
                     desc="Fig. 11")
    pts = aggregate(rows)
    out["fig11"] = pts
    print("[paper] Fig. 11, cheese A_p 12 deg, B_p 3 mm (mean +- std over seeds; failure = slip > 10 mm):")
    for p in pts:
        print(f"  ratio {p['ratio']:.1f}: omega_B {p['omega_b_mean']:6.1f} +- {p['omega_b_std']:5.1f} deg/s  "
              f"phase {p['phase']:<8} (run/walk/slide {p['running_frac']:.2f}/{p['walking_frac']:.2f}/"
              f"{p['sliding_frac']:.2f})  failure {p['failure_rate']:.0%}")
    print(f"  diverged runs on the grid: {sum(p['diverged'] for p in pts)} of {len(rows)}")
    p24 = next(p for p in pts if abs(p["ratio"] - 2.4) < 1e-9)
    peak = max(pts, key=lambda p: p["omega_b_mean"] or -1)
    print(f"  at 2.4: {p24['omega_b_mean']:.1f} deg/s vs paper 350 ({p24['omega_b_mean'] / 350 - 1:+.0%}); "
          f"peak at ratio {peak['ratio']} ({peak['omega_b_mean']:.1f} deg/s), paper 2.8")
    # Objects under the paper's experiment motion X = 2 sin(14 pi t) mm, A_p 16 deg (rigid) / 24 deg (pancake)
    objs = {"rigid": load_object("rigid"), "cheese": CHEESE, "pancake": load_object("pancake")}
    res = {}
    for a in (16.0, 24.0):
        for name, o in objs.items():
            m = PlateMotion(amplitude_deg=a, linear_amplitude_mm=2.0, omega_p_rad_s=14 * math.pi)
            c = replace(cfg, dt_s=1e-5) if name == "rigid" else cfg
            ws = [simulate(o, m, c, seed=k) for k in range(args.seeds)]
            res[(name, a)] = ws
            print(f"[paper] {name:>7} A_p {a:g} deg, X = 2 sin(14 pi t) mm: omega_B "
                  f"{np.mean([w.omega_b_deg_s for w in ws]):6.1f} deg/s, phases {[w.phase for w in ws]}, "
                  f"contact {np.mean([w.contact_fraction for w in ws]):.2f}")
    rig16 = np.mean([abs(w.omega_b_deg_s) for w in res[("rigid", 16.0)]])
    pan24 = np.mean([abs(w.omega_b_deg_s) for w in res[("pancake", 24.0)]])
    pan16 = np.mean([abs(w.omega_b_deg_s) for w in res[("pancake", 16.0)]])
    out["objects"] = {f"{k[0]}_{k[1]:g}": [w.to_json() for w in v] for k, v in res.items()}
    out["pancake24_over_rigid16"] = pan24 / rig16 if rig16 > 0 else float("inf")
    print(f"  rigid at 16 deg: {rig16:.1f} deg/s (paper experiment 15.7); pancake at 24 deg / rigid at 16 deg = "
          f"{out['pancake24_over_rigid16']:.1f}x (paper 16x); pancake/rigid at 16 deg = {pan16 / rig16:.1f}x")
    print(f"  omega_n (model, modal): cheese {measured_omega_n(CHEESE) / math.pi:.2f} pi, pancake "
          f"{measured_omega_n(objs['pancake']) / math.pi:.2f} pi, rigid {measured_omega_n(objs['rigid']) / math.pi:.1f} pi")
    # Fig. 13: omega_n variants, A_p 8..20, over the ratios (3 seeds is enough for the maxima ordering)
    variants = object_variants("cheese", [3.5, 10.0, 33.0, 320.0])
    # the same plate motions for every variant (omega_p = ratio x 10 pi): Fig. 13 compares over A_p omega_p^2
    rows = run_tasks(run_task, build_tasks(variants, [8.0, 16.0], [1.2, 1.8, 2.4, 3.0, 3.6], max(2, args.seeds - 1),
                                           3.0, replace(cfg, duration_s=2.0, settle_s=0.7)), desc="Fig. 13")
    pts13 = aggregate(rows)
    out["fig13"] = pts13
    for name, _, wn in variants:
        vp = [p for p in pts13 if p["variant"] == name and p["failure_rate"] < 1.0 and p["omega_b_mean"] is not None]
        best = max(vp, key=lambda p: abs(p["omega_b_mean"])) if vp else None
        if best is None:
            print(f"[paper] Fig. 13 {name:>9}: every grid point failed")
        else:
            print(f"[paper] Fig. 13 {name:>9}: max omega_B {abs(best['omega_b_mean']):6.1f} deg/s at A_p "
                  f"{best['amplitude_deg']:g}, ratio {best['ratio']}, A_p w^2 = {best['angular_acceleration_rad_s2']:.0f}")
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", nargs="*", default=["all"], choices=["speed", "parallel", "convergence", "paper", "all"])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--out", default=None, help="write the figures as JSON here")
    args = ap.parse_args()
    what = ["speed", "parallel", "convergence", "paper"] if "all" in args.what else args.what
    res = {}
    for w in what:
        res[w] = globals()[w](args)
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
