#!/usr/bin/env python3
"""Why the faithful model misses the paper's 350 deg/s at omega_p/omega_n = 2.4: a sensitivity study.

Each variant changes ONE modelling choice or parameter and reports omega_B (mean +- std over seeds), the time
to the paper's failure (slip > 10 mm), the contact fraction and the drift. The variants are for attribution
only: the defaults stay the paper's values (the brief forbids tuning a physical parameter to hit a target).

    .venv/bin/python bench/bench_sensitivity.py [--seeds 3] [--duration-s 2.5] [--out F.json]
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict, replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

from peel_ros.core.physics.params import ObjectConfig, PlateMotion, SheetEffects, SimConfig  # noqa: E402
from peel_ros.core.studies.sweep import run_tasks  # noqa: E402

WN = 10 * math.pi
C = ObjectConfig()


def variants():
    """(name, object, plate motion, sim-config overrides, effects) — one change each."""
    m = PlateMotion(omega_p_rad_s=2.4 * WN)
    return [
        ("baseline (paper values, overlap under the node)", C, m, {}, None),
        ("overlap at the lowest corner, force at the node (not conservative)", C, m, {"contact_point": "lowest_point"}, None),
        ("4 corner contact points (k/4, c/4 each)", C, m, {"contact_point": "corners"}, None),
        ("ramp-in 1.0 s instead of 0.2 s", C, replace(m, ramp_s=1.0), {}, None),
        ("mass 0.285 g/tile (paper's test link, 14.8 g)", replace(C, mass_g=0.285 * 52), m, {}, None),
        ("k_b x 0.5 (omega_n / sqrt 2)", replace(C, bending_stiffness_scale=0.5), m, {}, None),
        ("k_b x 2 (omega_n * sqrt 2)", replace(C, bending_stiffness_scale=2.0), m, {}, None),
        ("c_contact x 0.1 (bouncier landings)", replace(C, c_contact_n_s_per_mm=C.c_contact_n_s_per_mm * 0.1), m, {}, None),
        ("mu_s = mu_k = 0.4", replace(C, mu_s=0.4), m, {}, None),
        ("mu_k = mu_s = 0.75", replace(C, mu_k=0.75), m, {}, None),
        ("B_p 2 mm", C, replace(m, linear_amplitude_mm=2.0), {}, None),
        ("B_p 4 mm", C, replace(m, linear_amplitude_mm=4.0), {}, None),
        ("A_p 10 deg", C, replace(m, amplitude_deg=10.0), {}, None),
        ("A_p 14 deg", C, replace(m, amplitude_deg=14.0), {}, None),
        ("X leads Theta by 20 deg", C, m, {}, SheetEffects(x_phase_deg=20.0)),
        ("X lags Theta by 20 deg", C, m, {}, SheetEffects(x_phase_deg=-20.0)),
        ("air drag (flat plate, Cd 1.2, rho 1.2)", C, m, {}, SheetEffects(drag_quad_n_s2_per_m2=0.5 * 1.2 * 1.2 * 1e-4)),
        ("adhesion 1 mN per tile", C, m, {}, SheetEffects(adhesion_n=1e-3)),
    ]


def _run(task):
    from peel_ros.core.physics.simulation import simulate

    name, objd, md, simd, fxd, seed = task
    obj = ObjectConfig(**{k: (tuple(tuple(x) for x in v) if k == "mark_tiles" else v) for k, v in objd.items()})
    r = simulate(obj, PlateMotion(**md), SimConfig(**simd), seed=seed,
                 effects=SheetEffects(**fxd) if fxd else None, record=True)
    t = r.samples["t"]
    slip = np.hypot(r.samples["x"] - r.samples["x"][0], r.samples["y"] - r.samples["y"][0]) * 1e3
    k = min(np.searchsorted(t, 1.5), len(t) - 1)
    return dict(name=name, seed=seed, omega_b=r.omega_b_deg_s, failure_time=r.failure_time_s,
                contact=r.contact_fraction, slip_1p5=float(slip[k]), running=r.phase_fractions["running"])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--duration-s", type=float, default=2.5)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    cfg = replace(SimConfig(), duration_s=a.duration_s, settle_s=0.7, stop_on_failure=False)
    tasks = []
    for name, obj, m, over, fx in variants():
        for s in range(a.seeds):
            tasks.append((name, asdict(obj), asdict(m), asdict(replace(cfg, **over)), asdict(fx) if fx else None, s))
    rows = run_tasks(_run, tasks, desc="sensitivity")
    print(f"omega_p/omega_n = 2.4 unless stated; {a.seeds} seeds x {a.duration_s} s; omega_B over [0.7 s, end]")
    print(f"{'variant':<48} {'omega_B deg/s':>16} {'t_fail s':>9} {'slip@1.5s':>9} {'contact':>8} {'running':>8}")
    summary = []
    for name, *_ in variants():
        g = [r for r in rows if r["name"] == name]
        w = np.array([r["omega_b"] for r in g], float)
        tf = [r["failure_time"] for r in g if r["failure_time"] is not None]
        srow = dict(name=name, omega_b_mean=float(w.mean()), omega_b_std=float(w.std()),
                    failure_time_mean=float(np.mean(tf)) if tf else None, failures=len(tf),
                    slip_1p5_mm=float(np.mean([r["slip_1p5"] for r in g])),
                    contact=float(np.mean([r["contact"] for r in g])),
                    running=float(np.mean([r["running"] for r in g])))
        summary.append(srow)
        tfs = "never" if not tf else f"{srow['failure_time_mean']:.2f}({len(tf)})"
        print(f"{name:<48} {w.mean():8.1f} +- {w.std():5.1f} {tfs:>9} {srow['slip_1p5_mm']:9.1f} "
              f"{srow['contact']:8.2f} {srow['running']:8.2f}")
    if a.out:
        Path(a.out).write_text(json.dumps(dict(rows=rows, summary=summary), indent=2, default=float))
    return 0


if __name__ == "__main__":
    sys.exit(main())
