#!/usr/bin/env python3
"""Physics benchmarks and paper comparisons. Long runs: not part of the test suite.

    .venv/bin/python bench/bench_physics.py speed        # real-time factor on one core, where the time goes
    .venv/bin/python bench/bench_physics.py parallel     # sweep throughput, 2 workers vs 1
    .venv/bin/python bench/bench_physics.py convergence  # halve dt: omega_B change
    .venv/bin/python bench/bench_physics.py paper        # Fig. 11 curve, rigid/pancake/cheese, Fig. 13 variants
    .venv/bin/python bench/bench_physics.py msd          # the centre's wander against the ratio (8 seeds, 3 s)
    .venv/bin/python bench/bench_physics.py spinup       # per-cycle omega_B of the first cycles (window start)
    .venv/bin/python bench/bench_physics.py all          # everything but msd (~15-25 min on 2 cores)

Figures are printed; ratios are measured within one run (these machines are noisy).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from peel_ros.core.physics.params import ObjectConfig, PlateMotion, SimConfig, load_object  # noqa: E402
from peel_ros.core.physics.simulation import simulate  # noqa: E402

WN = 10 * math.pi
CHEESE = ObjectConfig()


def speed(args) -> dict:
    from peel_ros.sim.bullet_sheet import BulletSheet as BulletSheetSim
    from peel_ros.core.physics.sheet import SheetSim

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

    class NumpyObserved(SheetSim):
        """The same sheet observed through the NumPy forms (what simulate() did before the compiled call)."""

        def observe(self):
            return self.tiles_in_plate(), self.object_pose_in_plate(), self.object_normal_z()

    t0 = time.perf_counter()
    r_np = simulate(CHEESE, m, cfg, sheet_factory=lambda o, c, seed=None, effects=None: NumpyObserved(
        o, c, seed=seed, effects=effects))
    t_sim_np = time.perf_counter() - t0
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
               omega_b_deg_s=r.omega_b_deg_s, simulate_numpy_observation_rtf=3.0 / t_sim_np,
               compiled_observation_saves=1 - t_sim / t_sim_np, omega_b_numpy_observation_deg_s=r_np.omega_b_deg_s)
    print(f"[speed] 52 tiles, dt = {cfg.dt_s:g} s, ratio 2.4, one core:")
    print(f"  kernel alone      {out['kernel_rtf']:.2f}x real time ({out['kernel_us_per_substep']:.1f} us/substep)")
    print(f"  simulate()        {out['simulate_rtf']:.2f}x real time (measurements at 1 kHz: "
          f"{out['python_share']:.0%} of the time in Python)")
    print(f"  the same, observed through the NumPy forms: {out['simulate_numpy_observation_rtf']:.2f}x real time "
          f"(the compiled observation saves {out['compiled_observation_saves']:.0%}; omega_B "
          f"{r.omega_b_deg_s:.1f} vs {r_np.omega_b_deg_s:.1f} deg/s)")
    print(f"  per-body PyBullet {out['bullet_rtf']:.3f}x real time ({out['bullet_us_per_substep']:.0f} us/substep, "
          f"{out['bullet_over_kernel']:.0f}x the kernel)")
    return out


def parallel(args) -> dict:
    from peel_ros.core.studies.sweep import build_tasks, run_task, run_tasks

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
    from peel_ros.core.physics.omega_n import measured_omega_n
    from peel_ros.core.studies.sweep import aggregate, build_tasks, object_variants, run_task, run_tasks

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


def msd(args) -> dict:
    """The centre's wander: MSD growth (mm^2/s) and the time to the paper's 10 mm rule against the ratio.

    Runs go on after the 10 mm rule (stop_on_failure off) for duration_s; the path counts up to the object
    leaving the plate or turning over. Per run: the time-averaged MSD(lag) of the centre over
    [window start, path end], its slope over lags 0.1-1.0 s and its log-log exponent. Per ratio: the same from
    the ensemble <|r(t) - r(window start)|^2> over the seeds (slope by least squares over the time the seeds are all
    still on the plate)."""
    from peel_ros.core.physics.simulation import WINDOW_START_S
    from peel_ros.core.studies.sweep import build_tasks, parse_range, run_task, run_tasks

    ratios = parse_range(args.ratios, "--ratios")
    cfg = replace(SimConfig(), duration_s=args.duration_s, settle_s=min(1.0, args.duration_s / 3),
                  stop_on_failure=False)
    n = max(args.seeds, 1)
    tasks = build_tasks([("cheese", CHEESE, WN)], [12.0], ratios, n, 3.0, cfg, path_dt_s=0.01)
    rows = run_tasks(run_task, tasks, workers=args.workers, desc="msd")
    table = []
    print(f"[msd] cheese, A_p 12 deg, B_p 3 mm, {n} seeds x {args.duration_s:g} s per ratio, no stop at the 10 mm "
          f"rule; path from {WINDOW_START_S} s to thrown-off/turned-over/end")
    print("  ratio | MSD slope mm^2/s: median [min, max] | exponent median | ensemble <r^2> slope mm^2/s (span s) "
          "| t(10 mm) s: median [min, max] (reached) | thrown off (n) | pre-failure omega_B deg/s")
    for r in ratios:
        g = [x for x in rows if abs(x["ratio"] - r) < 1e-9]
        sl = np.array([x["msd_slope_mm2_s"] for x in g if x["msd_slope_mm2_s"] is not None], float)
        ex = np.array([x["msd_exponent"] for x in g if x["msd_exponent"] is not None], float)
        t10 = np.array([x["t_slip_s"] for x in g if x["t_slip_s"] is not None], float)
        thrown = sum(x["t_thrown_off_s"] is not None for x in g)
        wb = np.array([x["omega_b_window_deg_s"] for x in g if x["omega_b_window_deg_s"] is not None], float)
        # ensemble: displacement from the position at the window start, up to the earliest path end
        ends = [min([v for v in (x["t_thrown_off_s"], x["t_turned_over_s"]) if v is not None] + [x["duration_s"]])
                for x in g]
        t_end = min(ends)
        ens_slope, span = None, 0.0
        pts = []
        for x in g:
            tt = np.array(x["path"]["t_s"])
            xy = np.column_stack([x["path"]["x_mm"], x["path"]["y_mm"]])
            sel = (tt >= WINDOW_START_S - 1e-9) & (tt <= t_end + 1e-9)
            if sel.sum() >= 3:
                d = xy[sel] - xy[sel][0]
                pts.append((tt[sel], (d ** 2).sum(axis=1)))
        if pts:
            m = min(len(p[0]) for p in pts)
            r2 = np.mean([p[1][:m] for p in pts], axis=0)
            tt = pts[0][0][:m]
            if m >= 5:
                ens_slope = float(np.polyfit(tt - tt[0], r2, 1)[0])
                span = float(tt[-1] - tt[0])
        row = dict(ratio=r, seeds=len(g), msd_slope_median_mm2_s=float(np.median(sl)) if len(sl) else None,
                   msd_slope_min_mm2_s=float(sl.min()) if len(sl) else None,
                   msd_slope_max_mm2_s=float(sl.max()) if len(sl) else None,
                   msd_exponent_median=float(np.median(ex)) if len(ex) else None,
                   ensemble_r2_slope_mm2_s=ens_slope, ensemble_span_s=span,
                   t10_median_s=float(np.median(t10)) if len(t10) else None,
                   t10_min_s=float(t10.min()) if len(t10) else None, t10_max_s=float(t10.max()) if len(t10) else None,
                   t10_reached=len(t10), thrown_off=thrown,
                   omega_b_window_mean_deg_s=float(wb.mean()) if len(wb) else None,
                   omega_b_window_sd_deg_s=float(wb.std(ddof=1)) if len(wb) > 1 else None,
                   runs=[{k: x[k] for k in ("seed", "msd_slope_mm2_s", "msd_exponent", "t_slip_s", "t_thrown_off_s",
                                            "t_turned_over_s", "omega_b_window_deg_s", "flight_height_max_mm",
                                            "clearance_max_mm", "max_center_slip_mm")} for x in g])
        table.append(row)

        def f(v, fmt):
            return "n/a" if v is None else format(v, fmt)

        print(f"  {r:5.2f} | {f(row['msd_slope_median_mm2_s'], '8.0f')} [{f(row['msd_slope_min_mm2_s'], '.0f')}, "
              f"{f(row['msd_slope_max_mm2_s'], '.0f')}] ({len(sl)} runs with >= 1 s on the plate) | "
              f"{f(row['msd_exponent_median'], '.2f')} | "
              f"{f(ens_slope, '8.0f')} ({span:.2f}) | {f(row['t10_median_s'], '.2f')} [{f(row['t10_min_s'], '.2f')}, "
              f"{f(row['t10_max_s'], '.2f')}] ({len(t10)}/{len(g)}) | {thrown}/{len(g)} | "
              f"{f(row['omega_b_window_mean_deg_s'], '.0f')} +- {f(row['omega_b_window_sd_deg_s'], '.0f')}",
              flush=True)
    return dict(table=table)


def spinup(args) -> dict:
    """Where the pre-failure window may start: the per-cycle omega_B of the first plate cycles (4 seeds, 1 s,
    ratios 2.0-3.2), with the 0.2 s amplitude ramp."""
    cfg = replace(SimConfig(), duration_s=1.0, settle_s=0.3, stop_on_failure=False)
    out = {}
    print("[spinup] per-cycle omega_B [deg/s], seed mean (min..max over 4 seeds), cycles starting before 0.45 s; "
          "the ramp ends at 0.2 s")
    for ratio in (2.0, 2.4, 2.8, 3.2):
        rs = [simulate(CHEESE, PlateMotion(omega_p_rad_s=ratio * WN), cfg, seed=k) for k in range(4)]
        n = min(len(r.omega_b_cycles_deg_s) for r in rs)
        w = np.array([r.omega_b_cycles_deg_s[:n] for r in rs])
        starts = rs[0].cycle_start_s[:n]
        out[str(ratio)] = dict(cycle_start_s=starts, omega_b_cycles_deg_s=w.tolist())
        later = w[:, [k for k, a in enumerate(starts) if a >= 0.3]].mean()
        cells = "  ".join(f"{a:.2f}s: {w[:, k].mean():.0f} ({w[:, k].min():.0f}..{w[:, k].max():.0f})"
                          for k, a in enumerate(starts) if a < 0.45)
        print(f"  ratio {ratio}: {cells}  | mean over the cycles from 0.3 s to 1 s: {later:.0f}", flush=True)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("what", nargs="*", default=["all"], choices=["speed", "parallel", "convergence", "paper", "msd", "spinup", "all"])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--ratios", default="1.6:3.2:0.4", help="msd: omega_p/omega_n range or list")
    ap.add_argument("--duration-s", type=float, default=3.0, help="msd: simulated time per run [s]")
    ap.add_argument("--workers", type=int, default=None, help="msd: local processes (default one per core)")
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
