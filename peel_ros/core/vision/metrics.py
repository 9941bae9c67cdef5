"""Image degradations and accuracy metrics for the vision tests and benchmark (numpy only)."""
from __future__ import annotations

import math

import numpy as np


def add_noise(img: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Additive Gaussian noise (intensity units), clipped to uint8."""
    return np.clip(img.astype(np.float32) + rng.normal(0.0, sigma, img.shape).astype(np.float32), 0, 255
                   ).astype(np.uint8)


def darken(img: np.ndarray, factor: float) -> np.ndarray:
    """A uniformly darker scene (factor 0.7 = 30 % darker)."""
    return np.clip(img.astype(np.float32) * factor + 0.5, 0, 255).astype(np.uint8)


def drop_mask(n: int, fraction: float, rng: np.random.Generator) -> np.ndarray:
    """Which of n frames survive when ``fraction`` of them are dropped at random (exactly round(f n))."""
    keep = np.ones(n, bool)
    k = int(round(fraction * n))
    if k:
        keep[rng.choice(n, size=k, replace=False)] = False
    return keep


def angle_diff(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (np.asarray(a) - np.asarray(b) + math.pi) % (2 * math.pi) - math.pi


def score(t, est_x, est_y, est_yaw, est_ok, est_omega, est_omega_ok, truth_fn, window_s: float = 1.0) -> dict:
    """Accuracy of a run against ground truth ``truth_fn(t) -> (x, y, yaw_unwrapped)``.

    omega error: at every frame at least ``window_s`` after the start with a confident omega_B, the
    relative error vs the true mean rate over the preceding window (= what a 1 s windowed estimate claims).
    """
    t = np.asarray(t, float)
    ok = np.asarray(est_ok, bool)
    gt = np.array([truth_fn(ti) for ti in t]).reshape(-1, 3)
    out = {"frames": int(len(t)), "valid": int(ok.sum()), "valid_frac": float(ok.mean()) if len(t) else 0.0}
    if ok.any():
        dx = (np.asarray(est_x)[ok] - gt[ok, 0]) * 1e3
        dy = (np.asarray(est_y)[ok] - gt[ok, 1]) * 1e3
        dyaw = np.degrees(angle_diff(np.asarray(est_yaw)[ok], gt[ok, 2]))
        out["centre_rms_mm"] = float(np.sqrt(np.mean(dx ** 2 + dy ** 2)))
        out["centre_max_mm"] = float(np.max(np.hypot(dx, dy)))
        out["yaw_rms_deg"] = float(np.sqrt(np.mean(dyaw ** 2)))
        out["yaw_max_deg"] = float(np.max(np.abs(dyaw)))
    else:
        out.update(centre_rms_mm=float("nan"), centre_max_mm=float("nan"), yaw_rms_deg=float("nan"),
                   yaw_max_deg=float("nan"))
    om_ok = np.asarray(est_omega_ok, bool) & (t >= t[0] + window_s - 1e-9) if len(t) else np.zeros(0, bool)
    rel = []
    for i in np.flatnonzero(om_ok):
        y1 = truth_fn(t[i])[2]
        y0 = truth_fn(t[i] - window_s)[2]
        w_true = (y1 - y0) / window_s
        rel.append((est_omega[i] - w_true) / max(abs(w_true), math.radians(1.0)))
    rel = np.abs(np.array(rel))
    out["omega_frames"] = int(len(rel))
    out["omega_rel_err_max"] = float(rel.max()) if len(rel) else float("nan")
    out["omega_rel_err_rms"] = float(np.sqrt(np.mean(rel ** 2))) if len(rel) else float("nan")
    return out


__all__ = ["add_noise", "darken", "drop_mask", "angle_diff", "score"]
