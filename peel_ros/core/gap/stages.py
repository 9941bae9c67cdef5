"""Per-run statistics of each stage of the chain, computed the same way on real data and on simulations.

- actuation: complex ratio H_j = measured / commanded joint amplitude at omega_p (amplitude and phase error).
- object dynamics: omega_B (slope of yaw over the measurement window, deg/s), centre drift (mm, end of window
  vs start), and the fundamental of the object's centre motion in the plate frame at omega_p (complex, mm,
  phase referred to the plate's X motion) -- the simulator is sampled at the vision's time stamps.
- sensing (only with ground truth): vision minus truth of omega_B and of the centre fundamental.
Phase-averaged profiles (yaw rate and centre x over the plate cycle) are kept for the report.
"""
from __future__ import annotations

import math

import numpy as np

from peel_ros.core.gap.bags import RunData, fit_sinusoid

N_BINS = 8
OBJ_STATS = ("omega_deg_s", "drift_mm", "cx_re", "cx_im", "cy_re", "cy_im")
SENS_STATS = ("d_omega_deg_s", "dcx_re", "dcx_im", "dcy_re", "dcy_im")
ACT_JOINTS = (0, 1, 2, 3)


def object_stats(t: np.ndarray, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, omega_p: float, x_ref: float,
                 settle_s: float, window_end_s: float, tail_s: float) -> dict:
    """Object-stage statistics of a pose series (t from the motion start; x, y in m; yaw in rad, unwrapped)."""
    m = (t >= settle_s) & (t <= window_end_s + 1e-9)
    tm = t[m]
    omega = float(np.polyfit(tm, yaw[m], 1)[0] * 180 / math.pi)
    pre = t < 0
    x0, y0 = (x[pre].mean(), y[pre].mean()) if pre.sum() >= 2 else (x[0], y[0])
    tail = (t >= window_end_s - tail_s) & (t <= window_end_s + 1e-9)
    drift = float(math.hypot(x[tail].mean() - x0, y[tail].mean() - y0) * 1e3)
    t_ref = -x_ref / omega_p
    cx = fit_sinusoid(tm, x[m] * 1e3, omega_p, t_ref, trend=True)[2]
    cy = fit_sinusoid(tm, y[m] * 1e3, omega_p, t_ref, trend=True)[2]
    # phase-averaged profiles over the plate cycle (psi = phase of X)
    psi = (omega_p * tm + x_ref) % (2 * math.pi)
    rate = np.diff(yaw[m]) / np.maximum(np.diff(tm), 1e-6) * 180 / math.pi
    psi_mid = (omega_p * 0.5 * (tm[1:] + tm[:-1]) + x_ref) % (2 * math.pi)
    xd = x[m] * 1e3 - np.polyval(np.polyfit(tm, x[m] * 1e3, 1), tm)
    return dict(omega_deg_s=omega, drift_mm=drift, cx_re=cx.real, cx_im=cx.imag, cy_re=cy.real, cy_im=cy.imag,
                prof_rate=_bin(psi_mid, rate - omega), prof_x=_bin(psi, xd))


def _bin(psi: np.ndarray, v: np.ndarray) -> list:
    k = np.minimum((psi / (2 * math.pi) * N_BINS).astype(int), N_BINS - 1)
    out = []
    for b in range(N_BINS):
        s = k == b
        out.append(float(v[s].mean()) if s.any() else float("nan"))
    return out


def real_object_stats(run: RunData, cfg, source: str = "vision") -> dict:
    p = run.pose if source == "vision" else run.gt_pose
    return object_stats(p[:, 0], p[:, 1], p[:, 2], p[:, 3], run.omega_p_rad_s, run.x_phase_ref_rad, cfg.settle_s,
                        cfg.sim_duration_s, cfg.drift_tail_s)


def sim_object_stats(samples: dict, t_obs: np.ndarray, omega_p: float, x_phase_rad: float, cfg) -> dict:
    """The same statistics of a simulated run sampled at the vision time stamps t_obs (>= 0 part; the object is
    at rest before the start)."""
    ts = samples["t"]
    tt = np.clip(t_obs, 0.0, ts[-1])
    x = np.interp(tt, ts, samples["x"])
    y = np.interp(tt, ts, samples["y"])
    yaw = np.interp(tt, ts, samples["yaw"])
    x[t_obs < 0], y[t_obs < 0] = samples["x"][0], samples["y"][0]
    return object_stats(t_obs, x, y, yaw, omega_p, x_phase_rad, cfg.settle_s, cfg.sim_duration_s, cfg.drift_tail_s)


def sensing_stats(run: RunData, cfg) -> dict | None:
    """Vision minus ground truth (None without truth)."""
    if run.gt_pose is None:
        return None
    v = real_object_stats(run, cfg, "vision")
    g = real_object_stats(run, cfg, "truth")
    return dict(d_omega_deg_s=v["omega_deg_s"] - g["omega_deg_s"], dcx_re=v["cx_re"] - g["cx_re"],
                dcx_im=v["cx_im"] - g["cx_im"], dcy_re=v["cy_re"] - g["cy_re"], dcy_im=v["cy_im"] - g["cy_im"],
                truth=g, vision=v)


def actuation_ratios(run: RunData) -> np.ndarray:
    """H_j = measured / commanded complex amplitude per joint (4,)."""
    return run.c_js / run.c_cmd


def actuation_sigma(run: RunData, cfg) -> np.ndarray:
    """Per-joint standard error of |H - H_pred| (complex component): fit noise + floor."""
    se = run.js_resid * math.sqrt(2.0 / max(run.js_n, 1)) / np.maximum(np.abs(run.c_cmd), 1e-9)
    return np.sqrt(se ** 2 + cfg.floor_joint_ratio ** 2)


def actuation_z(run: RunData, H_pred: np.ndarray, cfg) -> np.ndarray:
    e = (actuation_ratios(run) - H_pred) / actuation_sigma(run, cfg)
    return np.concatenate([e.real, e.imag])


def amp_phase(H: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude error (%) and phase error (deg, negative = lags) of joint ratios."""
    return (np.abs(H) - 1.0) * 100.0, np.degrees(np.angle(H))
