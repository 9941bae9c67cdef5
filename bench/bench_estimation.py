"""Recovery errors of peel estimate on the PyBullet rigs (paper cheese parameters), over noise seeds.

    .venv/bin/python bench/bench_estimation.py [--seeds 10]

Prints, per case, the mean and max |relative error| of each parameter and how often the 95% interval covers truth.
"""
from __future__ import annotations

import argparse
import contextlib
import os
import time
from dataclasses import replace

import numpy as np

from peel_ros.core.estimation import viscoelastic as E
from peel_ros.sim import rigs


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=10)
    a = ap.parse_args()
    br, cr, noise = rigs.load_rig_configs()
    kb, cb = br.k_b_nmm_per_deg, br.c_b_nmm_s_per_deg
    ks, cs = cr.k_s_n_per_mm, cr.c_s_n_s_per_mm
    M, L, D, P = br.mass_g * 1e-3, br.link_mm * 1e-3, cr.thickness_mm * 1e-3, cr.plate_mass_g * 1e-3

    def bend(rig, cfg, nz):
        r = E.estimate_bending(rigs.simulate_bending(rig, nz), M, L, cfg).to_json()
        return {"k_b": (r["k_b_nmm_per_deg"], kb, r["k_b_nmm_per_deg_ci"]),
                "c_b": (r["c_b_nmm_s_per_deg"], cb, r["c_b_nmm_s_per_deg_ci"])}

    def comp(rig, plate, nz):
        r = E.estimate_compression(rigs.simulate_compression(rig, nz), L, D, plate_mass_kg=plate).to_json()
        return {"k_s": (r["k_s_n_per_mm"], ks, r["k_s_n_per_mm_ci"]),
                "c_s": (r["c_s_n_s_per_mm"], cs, r["c_s_n_s_per_mm_ci"])}

    oe, ls = E.EstimationConfig(), E.EstimationConfig(bending_method="least_squares")
    cases = [
        ("bending clean, output error", lambda s: bend(br, oe, None), 1),
        ("bending clean, eq.(5) least squares only", lambda s: bend(br, ls, None), 1),
        ("bending noisy, output error", lambda s: bend(br, oe, replace(noise, seed=s)), a.seeds),
        ("bending noisy, eq.(5) least squares only", lambda s: bend(br, ls, replace(noise, seed=s)), a.seeds),
        ("bending compliant clamp clean, measured phi1",
         lambda s: bend(replace(br, compliant_clamp=True, clamp_deg=-5.0), replace(oe, phi1_input="measured"), None), 1),
        ("bending compliant clamp noisy, measured phi1",
         lambda s: bend(replace(br, compliant_clamp=True, clamp_deg=-5.0), replace(oe, phi1_input="measured"),
                        replace(noise, seed=s)), a.seeds),
        ("compression clean, plate mass given", lambda s: comp(cr, P, None), 1),
        ("compression clean, eq.(6) as printed (plate inertia ignored)", lambda s: comp(cr, 0.0, None), 1),
        ("compression clean, rig dt 1e-4 s", lambda s: comp(replace(cr, dt_s=1e-4), P, None), 1),
        ("compression noisy, plate mass given", lambda s: comp(cr, P, replace(noise, seed=s)), a.seeds),
        ("compression noisy, eq.(6) as printed", lambda s: comp(cr, 0.0, replace(noise, seed=s)), a.seeds),
    ]
    print(f"{'case':62s} {'param':5s} {'mean|err|':>9s} {'max|err|':>9s} {'CI cover':>8s}  runs  s/run")
    for name, fn, n in cases:
        t0 = time.perf_counter()
        rows = []
        for s in range(n):
            try:
                with open(os.devnull, "w") as dn, contextlib.redirect_stderr(dn):
                    rows.append(fn(s))
            except E.EstimationError as e:
                rows.append({"rejected": str(e)})
        dt = (time.perf_counter() - t0) / n
        ok = [r for r in rows if "rejected" not in r]
        if not ok:
            print(f"{name:62s} all {n} runs rejected: {rows[0]['rejected']}")
            continue
        for p in ok[0]:
            err = np.array([abs(r[p][0] / r[p][1] - 1) for r in ok])
            cover = np.mean([r[p][2][0] <= r[p][1] <= r[p][2][1] for r in ok])
            print(f"{name:62s} {p:5s} {100 * err.mean():8.2f}% {100 * err.max():8.2f}% {100 * cover:7.0f}%  "
                  f"{len(ok):2d}/{n:<2d} {dt:5.2f}")


if __name__ == "__main__":
    main()
