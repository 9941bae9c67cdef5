"""Optimum plate motion (paper VI-B): the (A_p, omega_p) that maximises omega_B without failure under a robot
specification (max plate frequency, max plate angular acceleration A_p omega_p^2, the arm's joint limits).

Method: a coarse grid over A_p x omega_p/omega_n restricted to the feasible set, several seeded starts per
point (the objective is a statistic: the chaotic regime scatters), then one refinement grid of half the step
around the best point. A point counts only if none of its seeds failed (paper: slip > 10 mm or turned over).
Also reported: per A_p the best angular acceleration A_p omega_p^2 (the paper finds it "uniquely determined"
for an object, Fig. 13) and its spread across A_p.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peel_ros.core.physics.params import DEG
from peel_ros.core.studies.sweep import aggregate, build_tasks, run_task, run_tasks


@dataclass(frozen=True)
class RobotSpec:
    max_frequency_hz: float = 25.0
    max_angular_acceleration_rad_s2: float = 6000.0
    check_joint_limits: bool = True


def feasible(spec: RobotSpec, arm, amplitude_deg: float, linear_amplitude_mm: float, omega_p: float) -> tuple[bool, str]:
    if omega_p / (2 * math.pi) > spec.max_frequency_hz:
        return False, "frequency"
    if amplitude_deg * DEG * omega_p ** 2 > spec.max_angular_acceleration_rad_s2:
        return False, "angular_acceleration"
    if spec.check_joint_limits and arm is not None:
        from peel_ros.core.arm.trajectory import LimitError, Oscillation, check_oscillation

        try:
            check_oscillation(arm, Oscillation(amplitude_deg * DEG, linear_amplitude_mm * 1e-3, omega_p, 0.5), 500.0)
        except LimitError as e:
            return False, f"joint limits: {e}"
    return True, ""


def optimize(variant, spec: RobotSpec, arm, amplitudes, ratios, seeds: int, linear_amplitude_mm: float, sim,
             workers=None, scheduler=None, refine: bool = True) -> dict:
    name, obj, wn = variant

    def evaluate(amps, rats, desc):
        grid = [(a, r) for a in amps for r in rats]
        ok = {(a, r): feasible(spec, arm, a, linear_amplitude_mm, r * wn) for a, r in grid}
        feas_a = sorted({a for (a, r), (f, _) in ok.items() if f})
        tasks = [t for t in build_tasks([variant], feas_a, rats, seeds, linear_amplitude_mm, sim)
                 if ok[(t.amplitude_deg, t.ratio)][0]]
        rows = run_tasks(run_task, tasks, workers=workers, scheduler=scheduler, desc=desc) if tasks else []
        pts = aggregate(rows)
        infeasible = [dict(amplitude_deg=a, ratio=r, reason=why) for (a, r), (f, why) in ok.items() if not f]
        return pts, infeasible

    pts, infeasible = evaluate(amplitudes, ratios, "optimize (grid)")
    best = _best(pts)
    refined = []
    if refine and best is not None and len(amplitudes) > 1 and len(ratios) > 1:
        da = (amplitudes[1] - amplitudes[0]) / 2
        dr = (ratios[1] - ratios[0]) / 2
        amps2 = [a for a in (best["amplitude_deg"] - da, best["amplitude_deg"] + da) if a > 0]
        rats2 = [r for r in (best["ratio"] - dr, best["ratio"] + dr) if r > 0]
        refined, inf2 = evaluate(sorted(set(amps2 + [best["amplitude_deg"]])), sorted(set(rats2 + [best["ratio"]])),
                                 "optimize (refine)")
        refined = [p for p in refined if not any(abs(p["amplitude_deg"] - q["amplitude_deg"]) < 1e-9 and
                                                abs(p["ratio"] - q["ratio"]) < 1e-9 for q in pts)]
        infeasible += inf2
        best = _best(pts + refined) or best
    per_amp = []
    for a in sorted({p["amplitude_deg"] for p in pts + refined}):
        b = _best([p for p in pts + refined if p["amplitude_deg"] == a])
        if b is not None:
            per_amp.append(dict(amplitude_deg=a, ratio=b["ratio"], omega_b_deg_s=b["omega_b_mean"],
                                angular_acceleration_rad_s2=b["angular_acceleration_rad_s2"]))
    acc = np.array([p["angular_acceleration_rad_s2"] for p in per_amp])
    return dict(
        object=name, omega_n_rad_s=wn, spec=spec.__dict__,
        optimum=None if best is None else dict(
            amplitude_deg=best["amplitude_deg"], ratio=best["ratio"], omega_p_rad_s=best["omega_p_rad_s"],
            frequency_hz=best["omega_p_rad_s"] / (2 * math.pi), omega_b_deg_s=best["omega_b_mean"],
            omega_b_std_deg_s=best["omega_b_std"], phase=best["phase"],
            angular_acceleration_rad_s2=best["angular_acceleration_rad_s2"]),
        optimum_angular_acceleration_rad_s2=(float(np.median(acc)) if len(acc) else None),
        optimum_angular_acceleration_spread_rad_s2=(float(acc.std()) if len(acc) > 1 else 0.0),
        best_per_amplitude=per_amp, points=pts + refined, infeasible=infeasible)


def _best(points):
    ok = [p for p in points if p["failure_rate"] == 0 and p["omega_b_mean"] is not None]
    return max(ok, key=lambda p: abs(p["omega_b_mean"])) if ok else None
