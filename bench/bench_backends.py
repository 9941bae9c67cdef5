#!/usr/bin/env python3
"""The sheet's integrators and discretisation choices compared at and above the peak (cheese, A_p 12 deg, B_p 3 mm).

    .venv/bin/python bench/bench_backends.py speed                      # kernel vs Bullet, one core
    .venv/bin/python bench/bench_backends.py compare --variants kernel,bullet --ratios 2.4,2.8 --seeds 6 \\
        --duration-s 1.5 --out F.json                                   # the dynamics, per variant
    .venv/bin/python bench/bench_backends.py table F.json [G.json ...]  # the summary table of saved runs

Per run (no stop at failure): omega_B (slope of the unwrapped yaw over [settle, first failure or end]), the
time of the paper's failure (centre slip > 10 mm) and of a throw-off (centre beyond the plate's edge, or
higher than 10 mm above it), and per plate cycle and per landing:
- flight height: the highest the object's centre rises above its resting height in the cycle (mm);
- landing: the first sample with a tile touching after >= 1 ms with none touching; the vertical kinetic energy
  of the centre relative to the plate just before, 0.5 M u_in^2, and the largest just after (the next 5 ms,
  upward only), 0.5 M u_out^2; their ratio is the landing's restitution squared (0: dead landing, 1: elastic,
  > 1: the contact injected energy);
- slip at landing: the centre's horizontal travel in the plate frame over the 5 ms after touch-down (mm).
Figures are noisy here (shared machine): compare within one invocation.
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

from peel_ros.core.physics.params import DEG, ObjectConfig, PlateMotion, SimConfig  # noqa: E402
from peel_ros.core.physics.sheet import DivergenceError, resting_overlap_m  # noqa: E402

WN = 10 * math.pi
CHEESE = ObjectConfig()

# variant name -> (backend, SimConfig overrides, PlateMotion overrides)
VARIANTS = {
    "kernel": ("kernel", {}, {}),
    "bullet": ("bullet", {}, {}),
    "kernel_dt1e-5": ("kernel", {"dt_s": 1e-5}, {}),
    "bullet_dt1e-5": ("bullet", {"dt_s": 1e-5}, {}),
    "node": ("kernel", {"contact_point": "node"}, {}),
    "lowest_point": ("kernel", {"contact_point": "lowest_point"}, {}),
    "corners": ("kernel", {"contact_point": "corners"}, {}),
    "ramp1s": ("kernel", {}, {"ramp_s": 1.0}),
}


def _variant(name: str):
    if name in VARIANTS:
        return VARIANTS[name]
    # "base+key=value+key=value": SimConfig overrides on a backend, e.g. kernel+contact_point=node+dt_s=1e-5
    parts = name.split("+")
    if parts[0] not in ("kernel", "bullet"):
        raise SystemExit(f"--variants: unknown variant {name!r}; known: {', '.join(VARIANTS)} or kernel+key=value")
    over = {}
    for p in parts[1:]:
        k, v = p.split("=", 1)
        f = SimConfig.__dataclass_fields__[k]
        over[k] = float(v) if f.type in ("float", float) else v
    return parts[0], over, {}


def run_diag(variant: str, ratio: float, seed: int, duration_s: float, settle_s: float, sample_dt_s: float) -> dict:
    from peel_ros.sim.sheet_backends import close_sheet, make_sheet

    backend, over, mover = _variant(variant)
    dt = over.get("dt_s", SimConfig().dt_s)
    nsub = max(1, round(sample_dt_s / dt))
    cfg = replace(SimConfig(), output_dt_s=nsub * dt, duration_s=duration_s, settle_s=settle_s,
                  stop_on_failure=False, **over)
    motion = replace(PlateMotion(omega_p_rad_s=ratio * WN), **mover)
    obj = CHEESE
    s = make_sheet(backend, obj, cfg, seed=seed)
    M = obj.mass_kg
    z_rest = obj.thickness_m / 2 - resting_overlap_m(obj)
    half_plate = cfg.plate_size_mm * 1e-3 / 2
    n_out = int(round(duration_s / cfg.output_dt_s))
    T = np.zeros(n_out)
    C = np.zeros((n_out, 3))
    U = np.zeros(n_out)
    YAW = np.zeros(n_out)
    NC = np.zeros(n_out, np.int64)
    k_end = n_out
    wall0 = time.perf_counter()
    diverged = False
    try:
        for k in range(n_out):
            try:
                s.step_sinusoid(motion, 1)
            except DivergenceError:
                diverged, k_end = True, k
                break
            loc = s.tiles_in_plate()
            p = s.plate
            vrel = s.v - p.velocity - np.cross(p.angular_velocity, s.x - p.position)
            T[k] = s.time_s
            C[k] = loc.mean(axis=0)
            U[k] = (vrel @ p.rotation[:, 2]).mean()
            YAW[k] = s.object_pose_in_plate()[2]
            NC[k] = s.phase_flags()[3]
    finally:
        wall = time.perf_counter() - wall0
        close_sheet(s)
    T, C, U, YAW, NC = T[:k_end], C[:k_end], U[:k_end], YAW[:k_end], NC[:k_end]
    slip = np.hypot(C[:, 0] - C[0, 0], C[:, 1] - C[0, 1]) if len(T) else np.zeros(1)
    i_slip = np.flatnonzero(slip > cfg.failure_slip_mm * 1e-3)
    t_slip = float(T[i_slip[0]]) if len(i_slip) else None
    off = (np.abs(C[:, 0]) > half_plate) | (np.abs(C[:, 1]) > half_plate) | (C[:, 2] - z_rest > 10e-3)
    i_off = np.flatnonzero(off)
    t_off = float(T[i_off[0]]) if len(i_off) else None
    t_stop = min([x for x in (t_slip, t_off) if x is not None], default=float(T[-1]) if len(T) else 0.0)
    sel = (T >= settle_s) & (T <= t_stop)
    wb = float(np.polyfit(T[sel], YAW[sel], 1)[0] / DEG) if sel.sum() >= 10 and not diverged else None
    sel_all = (T >= settle_s) & (T <= (t_off if t_off is not None else T[-1] + 1))
    wb_all = float(np.polyfit(T[sel_all], YAW[sel_all], 1)[0] / DEG) if sel_all.sum() >= 10 and not diverged else None
    # per plate cycle (before any throw-off)
    period = 2 * math.pi / motion.omega_p_rad_s
    t_end_valid = t_off if t_off is not None else (T[-1] if len(T) else 0.0)
    cycles = []
    kc = math.ceil(settle_s / period)
    while (kc + 1) * period <= t_end_valid:
        m = (T > kc * period) & (T <= (kc + 1) * period)
        if m.any():
            cycles.append(dict(t_s=kc * period, flight_mm=float((C[m, 2].max() - z_rest) * 1e3),
                               airborne_share=float((NC[m] == 0).mean())))
        kc += 1
    # landings
    landings = []
    w_air = max(1, round(1e-3 / cfg.output_dt_s))
    w_after = max(1, round(5e-3 / cfg.output_dt_s))
    air = 0
    for k in range(len(T)):
        if NC[k] == 0:
            air += 1
            continue
        if air >= w_air and k >= 1 and T[k] >= settle_s and T[k] <= t_end_valid and k + w_after < len(T):
            u_in = U[k - 1]
            u_out = max(0.0, float(U[k:k + w_after].max()))
            landings.append(dict(t_s=float(T[k]), u_in_m_s=float(u_in), u_out_m_s=u_out,
                                 ke_in_uj=0.5 * M * u_in ** 2 * 1e6, ke_out_uj=0.5 * M * u_out ** 2 * 1e6,
                                 slip_mm=float(np.hypot(*(C[k + w_after, :2] - C[k - 1, :2])) * 1e3)))
        air = 0
    return dict(variant=variant, backend=backend, ratio=ratio, seed=seed, dt_s=cfg.dt_s, duration_s=duration_s,
                settle_s=settle_s, omega_b_deg_s=wb, omega_b_to_throw_off_deg_s=wb_all, slip_time_s=t_slip,
                throw_off_time_s=t_off, diverged=diverged, max_slip_mm=float(slip.max() * 1e3),
                wall_s=wall, sim_s=float(T[-1]) if len(T) else 0.0, cycles=cycles, landings=landings)


def _task(a):
    return run_diag(*a)


def summarise(rows: list[dict]) -> list[dict]:
    keys = sorted({(r["variant"], r["ratio"]) for r in rows}, key=lambda k: (k[1], k[0]))
    out = []
    for v, ratio in keys:
        rr = [r for r in rows if r["variant"] == v and r["ratio"] == ratio]
        wb = [r["omega_b_deg_s"] for r in rr if r["omega_b_deg_s"] is not None]
        wba = [r["omega_b_to_throw_off_deg_s"] for r in rr if r["omega_b_to_throw_off_deg_s"] is not None]
        fl = [c["flight_mm"] for r in rr for c in r["cycles"]]
        la = [x for r in rr for x in r["landings"]]
        ke_in = np.array([x["ke_in_uj"] for x in la])
        ke_out = np.array([x["ke_out_uj"] for x in la])
        ts = [r["slip_time_s"] for r in rr]
        to = [r["throw_off_time_s"] for r in rr]
        out.append(dict(
            variant=v, ratio=ratio, seeds=len(rr),
            omega_b_mean=float(np.mean(wb)) if wb else None, omega_b_std=float(np.std(wb)) if wb else None,
            omega_b_to_throw_off_mean=float(np.mean(wba)) if wba else None,
            slipped=sum(t is not None for t in ts), slip_time_median_s=_median(ts),
            thrown_off=sum(t is not None for t in to), throw_off_time_median_s=_median(to),
            flight_mean_mm=float(np.mean(fl)) if fl else None, flight_p90_mm=float(np.percentile(fl, 90)) if fl else None,
            landings=len(la), ke_in_mean_uj=float(ke_in.mean()) if len(la) else None,
            ke_out_mean_uj=float(ke_out.mean()) if len(la) else None,
            ke_gain_share=float((ke_out > ke_in).mean()) if len(la) else None,
            slip_at_landing_mean_mm=float(np.mean([x["slip_mm"] for x in la])) if la else None,
            wall_s=float(sum(r["wall_s"] for r in rr)), sim_s=float(sum(r["sim_s"] for r in rr))))
    return out


def _median(ts):
    v = [t for t in ts if t is not None]
    return float(np.median(v)) if v else None


def _f(x, fmt):
    return "-" if x is None else format(x, fmt)


def print_table(summ: list[dict]) -> None:
    print("| variant | ratio | seeds | omega_B deg/s (to failure) | omega_B to throw-off | slip > 10 mm (median t s) "
          "| thrown off (median t s) | flight mean / p90 mm | landings | KE before / after uJ | gain share "
          "| slip at landing mm | wall / sim s |")
    print("|" + "---|" * 13)
    for p in summ:
        print(f"| {p['variant']} | {p['ratio']:.1f} | {p['seeds']} | {_f(p['omega_b_mean'], '.0f')} +- "
              f"{_f(p['omega_b_std'], '.0f')} | {_f(p['omega_b_to_throw_off_mean'], '.0f')} | "
              f"{p['slipped']} ({_f(p['slip_time_median_s'], '.2f')}) | {p['thrown_off']} "
              f"({_f(p['throw_off_time_median_s'], '.2f')}) | {_f(p['flight_mean_mm'], '.2f')} / "
              f"{_f(p['flight_p90_mm'], '.2f')} | {p['landings']} | {_f(p['ke_in_mean_uj'], '.2f')} / "
              f"{_f(p['ke_out_mean_uj'], '.2f')} | {_f(p['ke_gain_share'], '.2f')} | "
              f"{_f(p['slip_at_landing_mean_mm'], '.2f')} | {p['wall_s']:.0f} / {p['sim_s']:.1f} |")


def compare(a) -> int:
    from multiprocessing import Pool

    variants = a.variants.split(",")
    for v in variants:
        _variant(v)
    ratios = [float(r) for r in a.ratios.split(",")]
    tasks = [(v, r, s, a.duration_s, a.settle_s, a.sample_dt_s) for v in variants for r in ratios
             for s in range(a.seed0, a.seed0 + a.seeds)]
    rows = []
    t0 = time.perf_counter()
    with Pool(a.workers) as pool:
        for i, r in enumerate(pool.imap_unordered(_task, tasks)):
            rows.append(r)
            print(f"[{i + 1}/{len(tasks)}] {r['variant']} ratio {r['ratio']} seed {r['seed']}: omega_B "
                  f"{_f(r['omega_b_deg_s'], '.0f')} deg/s, slip@{_f(r['slip_time_s'], '.2f')} s, "
                  f"off@{_f(r['throw_off_time_s'], '.2f')} s ({r['wall_s']:.0f} s wall)", flush=True)
            if a.out:
                Path(a.out).write_text(json.dumps(dict(rows=rows), indent=1))
    summ = summarise(rows)
    if a.out:
        Path(a.out).write_text(json.dumps(dict(rows=rows, summary=summ, wall_s=time.perf_counter() - t0), indent=1))
    print_table(summ)
    return 0


def table(a) -> int:
    rows = []
    for f in a.files:
        rows += json.loads(Path(f).read_text())["rows"]
    print_table(summarise(rows))
    return 0


def speed(a) -> int:
    from peel_ros.sim.sheet_backends import close_sheet, make_sheet

    cfg = SimConfig()
    m = PlateMotion(omega_p_rad_s=2.4 * WN)
    res = {}
    for backend, n_ms in (("kernel", 2000), ("bullet", 100)):
        s = make_sheet(backend, CHEESE, cfg, seed=0)
        s.step_sinusoid(m, 1)  # compile / warm up
        t0 = time.perf_counter()
        s.step_sinusoid(m, n_ms)
        w = time.perf_counter() - t0
        close_sheet(s)
        res[backend] = dict(sim_s=n_ms * 1e-3, wall_s=w, rtf=n_ms * 1e-3 / w, us_per_substep=w / (n_ms * cfg.substeps) * 1e6)
        print(f"[speed] {backend:6s}: {res[backend]['rtf']:.3f}x real time ({res[backend]['us_per_substep']:.1f} us "
              f"per {cfg.dt_s:g} s substep)")
    print(f"[speed] bullet / kernel cost: {res['bullet']['us_per_substep'] / res['kernel']['us_per_substep']:.0f}x")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("compare")
    c.add_argument("--variants", default="kernel,bullet")
    c.add_argument("--ratios", default="2.4,2.8")
    c.add_argument("--seeds", type=int, default=6)
    c.add_argument("--seed0", type=int, default=0)
    c.add_argument("--duration-s", type=float, default=1.5)
    c.add_argument("--settle-s", type=float, default=0.5)
    c.add_argument("--sample-dt-s", type=float, default=2e-4)
    c.add_argument("--workers", type=int, default=1)
    c.add_argument("--out", default=None)
    c.set_defaults(func=compare)
    t = sub.add_parser("table")
    t.add_argument("files", nargs="+")
    t.set_defaults(func=table)
    s = sub.add_parser("speed")
    s.set_defaults(func=speed)
    a = ap.parse_args()
    return a.func(a)


if __name__ == "__main__":
    sys.exit(main())
