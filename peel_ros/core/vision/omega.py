"""Yaw unwrapping and a robust windowed estimate of the object's angular velocity omega_B.

Each new yaw (wrapped, observable over 360 deg thanks to the mark) is unwrapped against the prediction
Y_last + omega (t - t_last), so a fast object (720 deg/s = 12 deg per frame at 60 fps) and dropped frames
are fine as long as the prediction is within 180 deg. omega_B is the slope of a least-squares line
through the unwrapped yaw over the last ``window_s`` seconds, refitted without samples whose residual
exceeds max(outlier, 4 MAD). A gap longer than ``max_gap_s`` (object not seen) or persistent
disagreement with the prediction resets the track: the number of turns in between is unknown.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

TWO_PI = 2 * math.pi


def wrap_pi(a: float) -> float:
    """Angle in [-pi, pi)."""
    return (a + math.pi) % TWO_PI - math.pi


@dataclass
class OmegaEstimate:
    omega_rad_s: float     # nan when not available
    confidence: float      # 0..1
    n_samples: int
    span_s: float
    residual_rms_rad: float


class OmegaFilter:
    def __init__(self, window_s: float = 1.0, min_samples: int = 8, max_gap_s: float = 0.25,
                 outlier_rad: float = math.radians(8.0), gate_rad: float = math.radians(60.0)):
        self.window_s = float(window_s)
        self.min_samples = int(min_samples)
        self.max_gap_s = float(max_gap_s)
        self.outlier_rad = float(outlier_rad)
        self.gate_rad = float(gate_rad)
        self.resets = 0
        self.rejected = 0
        self.reset()

    def reset(self) -> None:
        self._t: deque[float] = deque()
        self._y: deque[float] = deque()
        self._suspects = 0
        self._last: tuple[float, float] | None = None
        self._est = OmegaEstimate(float("nan"), 0.0, 0, 0.0, float("nan"))

    @property
    def estimate(self) -> OmegaEstimate:
        return self._est

    def _predict(self, t: float) -> float:
        assert self._last is not None
        tl, yl = self._last
        w = self._est.omega_rad_s if (math.isfinite(self._est.omega_rad_s) and self._est.confidence > 0) else None
        if w is None and len(self._t) >= 2 and self._t[-1] > self._t[-2]:
            w = (self._y[-1] - self._y[-2]) / (self._t[-1] - self._t[-2])
        return yl + (w or 0.0) * (t - tl)

    def update(self, t: float, yaw: float) -> tuple[float | None, bool]:
        """Add a measured (wrapped) yaw at time t. Returns (unwrapped yaw or None if rejected, track_reset)."""
        reset = False
        if self._last is not None and (t - self._last[0] > self.max_gap_s or t <= self._last[0]):
            self.reset()
            self.resets += 1
            reset = True
        if self._last is None:
            y = float(yaw)
        else:
            pred = self._predict(t)
            y = pred + wrap_pi(yaw - pred)
            if abs(y - pred) > self.gate_rad:
                self._suspects += 1
                self.rejected += 1
                if self._suspects >= 3:  # the track is wrong (or the object was moved): start again
                    self.reset()
                    self.resets += 1
                    self._last = (t, float(yaw))
                    self._t.append(t)
                    self._y.append(float(yaw))
                    return float(yaw), True
                self._refit(t)
                return None, reset
        self._suspects = 0
        self._last = (t, y)
        self._t.append(t)
        self._y.append(y)
        self._refit(t)
        return y, reset

    def miss(self, t: float) -> None:
        """A frame without a usable yaw (keeps the window honest: the estimate ages)."""
        if self._last is not None and t - self._last[0] > self.max_gap_s:
            self.reset()
            self.resets += 1
        else:
            self._refit(t)

    def _refit(self, t_now: float) -> None:
        while self._t and self._t[0] < t_now - self.window_s - 1e-9:
            self._t.popleft()
            self._y.popleft()
        n = len(self._t)
        if n < max(3, self.min_samples):
            self._est = OmegaEstimate(float("nan"), 0.0, n, (self._t[-1] - self._t[0]) if n else 0.0, float("nan"))
            return
        t = np.fromiter(self._t, float, n)
        y = np.fromiter(self._y, float, n)
        tc = t - t.mean()
        keep = np.ones(n, bool)
        for _ in range(2):
            tk, yk = tc[keep], y[keep]
            if len(tk) < 3 or np.ptp(tk) <= 0:
                break
            b, a = np.polyfit(tk, yk, 1)
            r = y - (a + b * tc)
            mad = 1.4826 * np.median(np.abs(r[keep] - np.median(r[keep])))
            keep = np.abs(r) <= max(self.outlier_rad, 4 * mad)
        tk, yk = tc[keep], y[keep]
        nk = len(tk)
        if nk < max(3, self.min_samples) or np.ptp(tk) <= 0:
            self._est = OmegaEstimate(float("nan"), 0.0, nk, 0.0, float("nan"))
            return
        b, a = np.polyfit(tk, yk, 1)
        r = yk - (a + b * tk)
        rms = float(np.sqrt(np.mean(r ** 2)))
        span = float(tk.max() - tk.min())
        # standard error of the slope
        se = rms / max(math.sqrt(np.sum((tk - tk.mean()) ** 2)), 1e-12)
        cover = min(1.0, span / (0.8 * self.window_s))
        quality = 1.0 / (1.0 + (se / (0.02 * abs(b) + math.radians(2.0))) ** 2)
        age = t_now - float(t[-1])
        fresh = 1.0 if age <= self.max_gap_s else 0.0
        conf = cover * quality * fresh * (nk / n)
        self._est = OmegaEstimate(float(b), float(conf), nk, span, rms)


__all__ = ["OmegaFilter", "OmegaEstimate", "wrap_pi"]
