"""Viscoelastic parameter estimation from bending and compression tests (paper section V, eqs. 3-9).

Bending (Fig. 6(a)): two links of length l joined by one Kelvin-Voigt joint, the end of link 1 at the clamp, link 2
free, sagging under gravity. Each link is a point mass m at its centre (the paper's node model). Angles, positive
downward: phi_1 = angle of link 1 below the horizontal (at the clamp), phi_2 = angle of link 2 relative to link 1
(the bending joint). With phi_1(t) a measured input, Lagrange's equation for phi_2 is (corrected eq. 3)::

    c_b dphi2 + k_b phi2 = 1/2 m g l cos(phi1 + phi2) - 1/4 m l^2 (ddphi1 + ddphi2)
                           - 1/2 m l^2 (ddphi1 cos phi2 + dphi1^2 sin phi2)

(for a fixed clamp the last line and ddphi1 vanish, leaving the paper's eq. 3 with dphi2 and ddphi2 where the print
has typos). Stacking samples gives A p_b = q (eq. 4), A = [dphi2, phi2], solved by least squares (eq. 5)
with Savitzky-Golay derivatives. Because that equation-error fit needs ddphi2 from noisy angles, the default
method then refines (c_b, k_b, phi2(t0), dphi2(t0)) by an output-error fit: integrate the EOM and minimise the
angle residual. The reconstruction (Fig. 7) is that integration.

Compression (Fig. 6(b)): c_s ds/dt + k_s s = f_s (eq. 6; optionally minus M d2s/dt2 for a known plate mass M),
least squares B p_s = f_s (eqs. 7-8), then p_c = p_s (d/l)^2 (eq. 9): with Young's modulus E, k_s = E l^2/d for
the l x l face and thickness d, k_c = E l d / l = E d for the l x d face and length l, so k_c/k_s = (d/l)^2.

Confidence intervals: the least-squares covariance s^2 (J^T J)^-1, inflated by n / n_eff where n_eff is the
effective number of independent residuals from their autocorrelation (smoothing correlates neighbours);
Student t quantile. Data that cannot identify a parameter (interval wider than ``max_rel_ci``) is rejected.
SI internally; the ``*_paper`` views and JSON use the paper's units (N mm/deg, N/mm, ...).
"""
from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from peel_ros.config import ConfigError, check, check_positive, config_dir, load_yaml

DEG = math.pi / 180.0
G = 9.81
BENDING_COLUMNS = ("t_s", "phi1_deg", "phi2_deg")
COMPRESSION_COLUMNS = ("t_s", "s_mm", "f_n")
# SI -> paper units
NMM_PER_DEG = 1e3 * DEG        # N m/rad -> N mm/deg (also N m s/rad -> N mm s/deg)
N_PER_MM = 1e-3                # N/m -> N/mm (also N s/m -> N s/mm)


class EstimationError(ValueError):
    """The data cannot be used or cannot identify the parameters. The message names the file and the problem."""


@dataclass(frozen=True)
class EstimationConfig:
    """Numerics of the estimator (config/estimation.yaml, section ``estimation``)."""

    confidence: float = 0.95
    min_samples: int = 50
    bending_sg_window_s: float = 0.011
    compression_sg_window_s: float = 0.011
    sg_polyorder: int = 3
    bending_method: str = "output_error"   # or "least_squares" (the paper's eq. 5 only)
    phi1_input: str = "auto"                # "fixed": clamp angle = mean phi1; "measured": use phi1(t); auto: decide
    max_rel_ci: float = 0.5                 # reject if a 95% half-width exceeds this fraction of the estimate
    max_dt_jitter: float = 0.05             # sampling must be uniform within this fraction of the mean step
    min_motion_deg: float = 0.5             # bending: phi2 must move at least this much
    min_motion_mm: float = 0.005            # compression: s must move at least this much
    gravity_m_s2: float = G

    def __post_init__(self) -> None:
        check(0.5 < self.confidence < 1.0, "EstimationConfig.confidence", f"must be in (0.5, 1), got {self.confidence}")
        check(self.min_samples >= 10, "EstimationConfig.min_samples", "must be >= 10")
        check_positive(self, "bending_sg_window_s", "compression_sg_window_s", "max_rel_ci", "max_dt_jitter",
                       "gravity_m_s2")
        check_positive(self, "min_motion_deg", "min_motion_mm", allow_zero=True)
        check(1 <= self.sg_polyorder <= 5, "EstimationConfig.sg_polyorder", "must be 1..5")
        check(self.phi1_input in ("auto", "fixed", "measured"), "EstimationConfig.phi1_input",
              f"must be 'auto', 'fixed' or 'measured', got {self.phi1_input!r}")
        check(self.bending_method in ("output_error", "least_squares"), "EstimationConfig.bending_method",
              f"must be 'output_error' or 'least_squares', got {self.bending_method!r}")


def load_estimation_config(path: str | os.PathLike | None = None) -> EstimationConfig:
    return load_yaml(EstimationConfig, path or (config_dir() / "estimation.yaml"), "estimation")


@dataclass(frozen=True)
class Specimen:
    """The test's link: m (bending), l, d (compression), and the compression plate mass (0 = eq. 6 as printed)."""

    mass_g: float | None = None
    link_mm: float | None = None
    thickness_mm: float | None = None
    plate_mass_g: float = 0.0

    def __post_init__(self) -> None:
        for n in ("mass_g", "link_mm", "thickness_mm"):
            v = getattr(self, n)
            check(v is None or (math.isfinite(v) and v > 0), f"Specimen.{n}", f"must be a finite number > 0, got {v!r}")
        check_positive(self, "plate_mass_g", allow_zero=True)


# ---- data ----------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BendingData:
    """Sampled bending test: t (s), phi1, phi2 (rad)."""

    t: np.ndarray
    phi1: np.ndarray
    phi2: np.ndarray
    source: str = "<data>"


@dataclass(frozen=True)
class CompressionData:
    """Sampled compression test: t (s), s (m, compression positive), f (N)."""

    t: np.ndarray
    s: np.ndarray
    f: np.ndarray
    source: str = "<data>"


def _read_csv(path: str | os.PathLike, columns: tuple[str, ...]) -> dict[str, np.ndarray]:
    p = Path(path)
    if not p.is_file():
        raise EstimationError(f"{p}: no such file")
    try:
        with open(p, encoding="utf-8", newline="") as fh:
            rows = [r for r in csv.reader(line for line in fh if line.strip() and not line.lstrip().startswith("#"))]
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise EstimationError(f"{p}: cannot read CSV: {e}") from None
    if not rows:
        raise EstimationError(f"{p}: empty file (expected header {','.join(columns)})")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in columns if c not in header]
    if missing:
        raise EstimationError(f"{p}: missing column(s) {', '.join(missing)}; found {', '.join(header) or 'none'}")
    idx = [header.index(c) for c in columns]
    out = np.empty((len(rows) - 1, len(columns)))
    for i, r in enumerate(rows[1:]):
        for j, k in enumerate(idx):
            try:
                out[i, j] = float(r[k])
            except (IndexError, ValueError):
                raise EstimationError(f"{p}: line {i + 2}: column {columns[j]} is not a number: "
                                      f"{r[k] if k < len(r) else '<missing>'!r}") from None
    return {c: out[:, j] for j, c in enumerate(columns)}


def read_bending_csv(path: str | os.PathLike) -> BendingData:
    """Columns t_s, phi1_deg, phi2_deg (extra columns ignored, '#' lines are comments)."""
    d = _read_csv(path, BENDING_COLUMNS)
    return BendingData(d["t_s"], d["phi1_deg"] * DEG, d["phi2_deg"] * DEG, str(path))


def read_compression_csv(path: str | os.PathLike) -> CompressionData:
    """Columns t_s, s_mm, f_n."""
    d = _read_csv(path, COMPRESSION_COLUMNS)
    return CompressionData(d["t_s"], d["s_mm"] * 1e-3, d["f_n"], str(path))


def _validate_series(src: str, t: np.ndarray, series: dict[str, np.ndarray], cfg: EstimationConfig) -> float:
    """Common checks; returns the sample period."""
    n = len(t)
    for name, v in {"t_s": t, **series}.items():
        if len(v) != n:
            raise EstimationError(f"{src}: column {name} has {len(v)} samples, t_s has {n}")
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            raise EstimationError(f"{src}: column {name} has {bad.size} NaN/inf value(s), first at data row {bad[0] + 1}")
    if n < cfg.min_samples:
        raise EstimationError(f"{src}: too short: {n} samples, need at least {cfg.min_samples}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.flatnonzero(dt <= 0)[0])
        raise EstimationError(f"{src}: time t_s is not strictly increasing at data row {i + 2} "
                              f"({t[i]:.6g} -> {t[i + 1]:.6g} s)")
    h = float(np.mean(dt))
    if np.max(np.abs(dt - h)) > cfg.max_dt_jitter * h:
        raise EstimationError(f"{src}: non-uniform sampling (step {dt.min():.3g}..{dt.max():.3g} s); "
                              f"resample to a uniform rate first")
    return h


def _sg(x: np.ndarray, h: float, window_s: float, poly: int, src: str):
    """Savitzky-Golay smoothed value and first two derivatives; window in seconds -> odd sample count."""
    from scipy.signal import savgol_filter

    w = int(round(window_s / h)) | 1
    w = max(w, poly + 2 + ((poly + 2) % 2 == 0))
    if w >= len(x):
        raise EstimationError(f"{src}: too short for the derivative window ({len(x)} samples, window {w})")
    return (savgol_filter(x, w, poly, deriv=0, delta=h), savgol_filter(x, w, poly, deriv=1, delta=h),
            savgol_filter(x, w, poly, deriv=2, delta=h), w)


def _n_eff(r: np.ndarray) -> float:
    """Effective number of independent residuals (Bartlett: n / (1 + 2 sum rho_k), sum until rho drops <= 0)."""
    n = len(r)
    r = r - r.mean()
    v = float(r @ r)
    if v <= 0:
        return float(n)
    s = 0.0
    for k in range(1, min(n // 4, 200)):
        rho = float(r[:-k] @ r[k:]) / v
        if rho <= 0:
            break
        s += rho
    return n / (1.0 + 2.0 * s)


def _lsq_cov(J: np.ndarray, r: np.ndarray, n_params: int):
    """Covariance of a least-squares estimate and the effective residual count."""
    n = len(r)
    ne = max(_n_eff(r), n_params + 2.0)
    s2 = float(r @ r) / (n - n_params)
    cov = s2 * np.linalg.pinv(J.T @ J) * (n / ne)
    return cov, ne


def _t_quantile(conf: float, dof: float) -> float:
    from scipy.stats import t as student

    return float(student.ppf(0.5 + conf / 2, max(dof, 1.0)))


def _check_identified(src: str, names: list[str], values: np.ndarray, half: np.ndarray, cfg: EstimationConfig,
                      hint: str) -> None:
    for n, v, h in zip(names, values, half):
        if not (v > 0):
            raise EstimationError(f"{src}: cannot identify {n}: estimate {v:.3g} is not positive; {hint}")
        if h > cfg.max_rel_ci * v:
            raise EstimationError(f"{src}: cannot identify {n}: {cfg.confidence:.0%} interval +-{100 * h / v:.0f}% "
                                  f"(limit {100 * cfg.max_rel_ci:.0f}%); {hint}")


# ---- bending -------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class BendingResult:
    """Estimated bending joint (SI: N m/rad, N m s/rad) with intervals and the reconstruction (Fig. 7)."""

    k_b_si: float
    c_b_si: float
    k_b_ci_si: tuple[float, float]
    c_b_ci_si: tuple[float, float]
    residual_rad: float
    method: str
    ls_k_b_si: float
    ls_c_b_si: float
    n_samples: int
    n_eff: float
    confidence: float
    mass_kg: float
    link_m: float
    t: np.ndarray = field(repr=False)
    phi1: np.ndarray = field(repr=False)
    phi2: np.ndarray = field(repr=False)
    phi2_rec: np.ndarray = field(repr=False)
    source: str = ""

    @property
    def k_b_nmm_per_deg(self) -> float:
        return self.k_b_si * NMM_PER_DEG

    @property
    def c_b_nmm_s_per_deg(self) -> float:
        return self.c_b_si * NMM_PER_DEG

    @property
    def natural_frequency_hz(self) -> float:
        return math.sqrt(self.k_b_si / (self.mass_kg * self.link_m ** 2 / 4)) / (2 * math.pi)

    @property
    def damping_ratio(self) -> float:
        return self.c_b_si / (2 * math.sqrt(self.k_b_si * self.mass_kg * self.link_m ** 2 / 4))

    def to_json(self) -> dict:
        return {
            "test": "bending", "source": self.source, "method": self.method,
            "k_b_nmm_per_deg": self.k_b_nmm_per_deg, "c_b_nmm_s_per_deg": self.c_b_nmm_s_per_deg,
            "k_b_nmm_per_deg_ci": [v * NMM_PER_DEG for v in self.k_b_ci_si],
            "c_b_nmm_s_per_deg_ci": [v * NMM_PER_DEG for v in self.c_b_ci_si],
            "confidence": self.confidence, "residual_deg": self.residual_rad / DEG,
            "least_squares_k_b_nmm_per_deg": self.ls_k_b_si * NMM_PER_DEG,
            "least_squares_c_b_nmm_s_per_deg": self.ls_c_b_si * NMM_PER_DEG,
            "natural_frequency_hz": self.natural_frequency_hz, "damping_ratio": self.damping_ratio,
            "n_samples": self.n_samples, "n_eff": self.n_eff,
            "mass_g": self.mass_kg * 1e3, "link_mm": self.link_m * 1e3,
        }


def _bending_rhs_terms(m, l, g, p1, dp1, ddp1, p2):
    """Everything in the phi2 EOM except c dphi2, k phi2 and the 1/4 m l^2 ddphi2 inertia."""
    return (0.5 * m * g * l * np.cos(p1 + p2) - 0.25 * m * l * l * ddp1
            - 0.5 * m * l * l * (ddp1 * np.cos(p2) + dp1 * dp1 * np.sin(p2)))


def simulate_phi2(t: np.ndarray, phi1: np.ndarray, dphi1: np.ndarray, ddphi1: np.ndarray, k: float, c: float,
                  phi2_0: float, dphi2_0: float, mass_kg: float, link_m: float, g: float = G,
                  substeps: int = 2) -> np.ndarray:
    """Integrate the corrected two-link EOM (RK4) for phi2 on the uniform grid t, phi1(t) given."""
    n = len(t)
    h = (t[-1] - t[0]) / (n - 1) / substeps
    tf = t[0] + np.arange((n - 1) * 2 * substeps + 1) * (h / 2)   # half-step grid for RK4 midpoints
    P1, D1, DD1 = (np.interp(tf, t, a) for a in (phi1, dphi1, ddphi1))
    inv_i = 4.0 / (mass_kg * link_m * link_m)
    m, l = mass_kg, link_m
    a0 = 0.5 * m * g * l
    b0 = 0.25 * m * l * l
    b1 = 0.5 * m * l * l
    cos, sin = math.cos, math.sin
    P1, D1, DD1 = P1.tolist(), D1.tolist(), DD1.tolist()

    def acc(j, x, v):
        p1, dp1, ddp1 = P1[j], D1[j], DD1[j]
        return (a0 * cos(p1 + x) - b0 * ddp1 - b1 * (ddp1 * cos(x) + dp1 * dp1 * sin(x)) - c * v - k * x) * inv_i

    out = np.empty(n)
    x, v = phi2_0, dphi2_0
    out[0] = x
    j = 0
    for i in range(1, n):
        for _ in range(substeps):
            k1x, k1v = v, acc(j, x, v)
            k2x, k2v = v + 0.5 * h * k1v, acc(j + 1, x + 0.5 * h * k1x, v + 0.5 * h * k1v)
            k3x, k3v = v + 0.5 * h * k2v, acc(j + 1, x + 0.5 * h * k2x, v + 0.5 * h * k2v)
            k4x, k4v = v + h * k3v, acc(j + 2, x + h * k3x, v + h * k3v)
            x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
            v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
            j += 2
        out[i] = x
    return out


def phi1_is_fixed(phi1: np.ndarray, smooth: np.ndarray, mode: str = "auto") -> bool:
    """Is phi1 a constant clamp angle? auto: its spread is within 2x its sample-to-sample noise (or < 0.05 deg)."""
    if mode != "auto":
        return mode == "fixed"
    noise = float(np.std(phi1 - smooth))
    spread = float(np.std(phi1))
    return spread < max(2.0 * noise, 0.05 * DEG)


def estimate_bending(data: BendingData, mass_kg: float, link_m: float,
                     cfg: EstimationConfig = EstimationConfig()) -> BendingResult:
    """k_b, c_b from a two-link sag test (eqs. 3-5, corrected), refined by output error unless configured off."""
    from scipy.optimize import least_squares

    src = data.source
    check(mass_kg > 0 and math.isfinite(mass_kg), "mass", f"must be > 0, got {mass_kg}")
    check(link_m > 0 and math.isfinite(link_m), "link length", f"must be > 0, got {link_m}")
    t = np.asarray(data.t, float)
    p1, p2 = np.asarray(data.phi1, float), np.asarray(data.phi2, float)
    h = _validate_series(src, t, {"phi1_deg": p1, "phi2_deg": p2}, cfg)
    motion = float(np.ptp(p2)) / DEG
    if motion < cfg.min_motion_deg:
        raise EstimationError(f"{src}: no motion: phi2 varies by only {motion:.3g} deg (need >= "
                              f"{cfg.min_motion_deg} deg); release the link from an angle away from its rest sag")
    m, l, g = mass_kg, link_m, cfg.gravity_m_s2
    s1, d1, dd1, w = _sg(p1, h, cfg.bending_sg_window_s, cfg.sg_polyorder, src)
    if phi1_is_fixed(p1, s1, cfg.phi1_input):
        # a fixed clamp: phi1 noise must not enter the EOM through its second derivative
        s1, d1, dd1 = np.full_like(p1, np.mean(p1)), np.zeros_like(p1), np.zeros_like(p1)
    s2, d2, dd2, _ = _sg(p2, h, cfg.bending_sg_window_s, cfg.sg_polyorder, src)
    e = w // 2
    sl = slice(e, len(t) - e)
    A = np.column_stack([d2[sl], s2[sl]])                      # eq. (4): [dphi2, phi2]
    q = _bending_rhs_terms(m, l, g, s1[sl], d1[sl], dd1[sl], s2[sl]) - 0.25 * m * l * l * dd2[sl]
    scale = np.linalg.norm(A, axis=0)
    if np.any(scale == 0) or np.linalg.cond(A / scale) > 1e8:
        raise EstimationError(f"{src}: cannot identify c_b, k_b: the regressor [dphi2, phi2] is rank deficient "
                              f"(no motion?)")
    p_ls, *_ = np.linalg.lstsq(A, q, rcond=None)                # eq. (5)
    c_ls, k_ls = float(p_ls[0]), float(p_ls[1])
    hint = ("record a free oscillation: release link 2 at rest from an angle several degrees away from its sag, "
            "sample >= 500 Hz for several periods")

    if cfg.bending_method == "least_squares":
        r = q - A @ p_ls
        cov, ne = _lsq_cov(A, r, 2)
        c_hat, k_hat = c_ls, k_ls
        half = _t_quantile(cfg.confidence, ne - 2) * np.sqrt(np.diag(cov))
        _check_identified(src, ["c_b", "k_b"], np.array([c_hat, k_hat]), half, cfg, hint)
        rec = simulate_phi2(t, s1, d1, dd1, k_hat, c_hat, float(s2[0]), float(d2[0]), m, l, g)
        half_c, half_k = half
    else:
        # output error: parameters relative to a positive start value; x = [c/c0, k/k0, phi2(0), dphi2(0)]
        k0 = k_ls if k_ls > 0 else 0.5 * m * g * l * np.mean(np.cos(s1 + s2)) / max(abs(np.mean(s2)), 1e-3)
        k0 = float(abs(k0)) or 1e-6
        c0 = c_ls if c_ls > 0 else 0.2 * math.sqrt(k0 * m * l * l / 4)
        x0 = np.array([1.0, 1.0, s2[0], d2[0]])
        xs = np.array([1.0, 1.0, max(np.ptp(p2), 1e-3), max(np.ptp(d2), 1e-2)])

        def resid(x):
            return simulate_phi2(t, s1, d1, dd1, x[1] * k0, x[0] * c0, x[2], x[3], m, l, g) - p2

        sol = least_squares(resid, x0, x_scale=xs, bounds=([1e-6, 1e-6, -np.inf, -np.inf], np.inf), method="trf")
        r = sol.fun
        cov, ne = _lsq_cov(sol.jac, r, 4)
        tq = _t_quantile(cfg.confidence, ne - 4)
        c_hat, k_hat = float(sol.x[0] * c0), float(sol.x[1] * k0)
        half_c, half_k = tq * math.sqrt(cov[0, 0]) * c0, tq * math.sqrt(cov[1, 1]) * k0
        _check_identified(src, ["c_b", "k_b"], np.array([c_hat, k_hat]), np.array([half_c, half_k]), cfg, hint)
        rec = p2 + r
    resid_rms = float(np.sqrt(np.mean((rec - p2) ** 2)))
    return BendingResult(
        k_b_si=k_hat, c_b_si=c_hat, k_b_ci_si=(k_hat - half_k, k_hat + half_k),
        c_b_ci_si=(c_hat - half_c, c_hat + half_c), residual_rad=resid_rms, method=cfg.bending_method,
        ls_k_b_si=k_ls, ls_c_b_si=c_ls, n_samples=len(t), n_eff=float(ne), confidence=cfg.confidence,
        mass_kg=m, link_m=l, t=t, phi1=p1, phi2=p2, phi2_rec=rec, source=src)


# ---- compression ---------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CompressionResult:
    """Estimated compression (s: l x l face) and converted (c: l x d face, eq. 9) Kelvin-Voigt parameters, SI."""

    k_s_si: float
    c_s_si: float
    k_s_ci_si: tuple[float, float]
    c_s_ci_si: tuple[float, float]
    residual_n: float
    n_samples: int
    n_eff: float
    confidence: float
    link_m: float
    thickness_m: float
    plate_mass_kg: float
    t: np.ndarray = field(repr=False)
    s: np.ndarray = field(repr=False)
    f: np.ndarray = field(repr=False)
    f_rec: np.ndarray = field(repr=False)
    source: str = ""

    @property
    def ratio(self) -> float:
        """(d/l)^2 of eq. (9)."""
        return (self.thickness_m / self.link_m) ** 2

    @property
    def k_c_si(self) -> float:
        return self.k_s_si * self.ratio

    @property
    def c_c_si(self) -> float:
        return self.c_s_si * self.ratio

    def to_json(self) -> dict:
        r = self.ratio
        return {
            "test": "compression", "source": self.source, "method": "least_squares",
            "k_s_n_per_mm": self.k_s_si * N_PER_MM, "c_s_n_s_per_mm": self.c_s_si * N_PER_MM,
            "k_s_n_per_mm_ci": [v * N_PER_MM for v in self.k_s_ci_si],
            "c_s_n_s_per_mm_ci": [v * N_PER_MM for v in self.c_s_ci_si],
            "k_c_n_per_mm": self.k_c_si * N_PER_MM, "c_c_n_s_per_mm": self.c_c_si * N_PER_MM,
            "k_c_n_per_mm_ci": [v * N_PER_MM * r for v in self.k_s_ci_si],
            "c_c_n_s_per_mm_ci": [v * N_PER_MM * r for v in self.c_s_ci_si],
            "conversion_d_over_l_squared": r, "confidence": self.confidence, "residual_n": self.residual_n,
            "time_constant_ms": 1e3 * self.c_s_si / self.k_s_si, "n_samples": self.n_samples, "n_eff": self.n_eff,
            "link_mm": self.link_m * 1e3, "thickness_mm": self.thickness_m * 1e3,
            "plate_mass_g": self.plate_mass_kg * 1e3,
        }


def convert_compression(p_s: tuple[float, float], thickness: float, link: float) -> tuple[float, float]:
    """Eq. (9): (c_c, k_c) = (c_s, k_s) (d/l)^2 (any consistent units)."""
    r = (thickness / link) ** 2
    return p_s[0] * r, p_s[1] * r


def estimate_compression(data: CompressionData, link_m: float, thickness_m: float,
                         cfg: EstimationConfig = EstimationConfig(), plate_mass_kg: float = 0.0) -> CompressionResult:
    """k_s, c_s by least squares on eq. (6)-(8); k_c, c_c by eq. (9)."""
    src = data.source
    check(link_m > 0 and math.isfinite(link_m), "link length", f"must be > 0, got {link_m}")
    check(thickness_m > 0 and math.isfinite(thickness_m), "thickness", f"must be > 0, got {thickness_m}")
    check(plate_mass_kg >= 0 and math.isfinite(plate_mass_kg), "plate mass", f"must be >= 0, got {plate_mass_kg}")
    t, s, f = (np.asarray(a, float) for a in (data.t, data.s, data.f))
    h = _validate_series(src, t, {"s_mm": s, "f_n": f}, cfg)
    motion = float(np.ptp(s)) * 1e3
    if motion < cfg.min_motion_mm:
        raise EstimationError(f"{src}: no motion: s varies by only {motion:.3g} mm (need >= {cfg.min_motion_mm} mm)")
    ss, ds, dds, w = _sg(s, h, cfg.compression_sg_window_s, cfg.sg_polyorder, src)
    e = w // 2
    sl = slice(e, len(t) - e)
    B = np.column_stack([ds[sl], ss[sl]])                      # eq. (7)
    y = f[sl] - plate_mass_kg * dds[sl]
    scale = np.linalg.norm(B, axis=0)
    if np.any(scale == 0) or np.linalg.cond(B / scale) > 1e8:
        raise EstimationError(f"{src}: cannot identify c_s, k_s: the regressor [ds/dt, s] is rank deficient")
    p, *_ = np.linalg.lstsq(B, y, rcond=None)                   # eq. (8)
    r = y - B @ p
    cov, ne = _lsq_cov(B, r, 2)
    half = _t_quantile(cfg.confidence, ne - 2) * np.sqrt(np.diag(cov))
    c_hat, k_hat = float(p[0]), float(p[1])
    _check_identified(src, ["c_s", "k_s"], np.array([c_hat, k_hat]), half, cfg,
                      "load and unload faster (the viscous force c_s ds/dt must be visible above the force noise)")
    f_rec = np.full_like(f, np.nan)
    f_rec[sl] = B @ p + plate_mass_kg * dds[sl]
    return CompressionResult(
        k_s_si=k_hat, c_s_si=c_hat, k_s_ci_si=(k_hat - half[1], k_hat + half[1]),
        c_s_ci_si=(c_hat - half[0], c_hat + half[0]), residual_n=float(np.sqrt(np.mean(r ** 2))),
        n_samples=len(t), n_eff=float(ne), confidence=cfg.confidence, link_m=link_m, thickness_m=thickness_m,
        plate_mass_kg=plate_mass_kg, t=t, s=s, f=f, f_rec=f_rec, source=src)


# ---- output ----------------------------------------------------------------------------------------------
def to_object_config(base, bending: BendingResult | None = None, compression: CompressionResult | None = None,
                     name: str | None = None):
    """An ObjectConfig = ``base`` with the estimated fields replaced (what ``peel simulate --object`` takes).

    Bending sets k_b, c_b and resets bending_stiffness_scale to 1 (the estimate is the joint's stiffness);
    compression sets k_c, c_c (eq. 9) and thickness_mm; either sets tile_mm to the test's link length l
    (the parameters are per joint unit of an l x l tile). mass_g (the whole object's) is kept from the base.
    """
    kw: dict = {"name": name or f"{base.name}_estimated"}
    if bending is not None:
        kw.update(k_b_nmm_per_deg=bending.k_b_nmm_per_deg, c_b_nmm_s_per_deg=bending.c_b_nmm_s_per_deg,
                  bending_stiffness_scale=1.0, tile_mm=bending.link_m * 1e3)
    if compression is not None:
        kw.update(k_c_n_per_mm=compression.k_c_si * N_PER_MM, c_c_n_s_per_mm=compression.c_c_si * N_PER_MM,
                  thickness_mm=compression.thickness_m * 1e3, tile_mm=compression.link_m * 1e3)
    if bending is not None and compression is not None and abs(bending.link_m - compression.link_m) > 1e-9:
        raise ConfigError(f"link length differs between the bending ({bending.link_m * 1e3:g} mm) and the "
                          f"compression test ({compression.link_m * 1e3:g} mm)")
    try:
        return replace(base, **kw)
    except ConfigError as e:
        raise ConfigError(f"estimated object not valid: {e}") from None


__all__ = ["EstimationError", "EstimationConfig", "load_estimation_config", "Specimen", "BendingData",
           "CompressionData", "read_bending_csv", "read_compression_csv", "BendingResult", "CompressionResult",
           "estimate_bending", "estimate_compression", "convert_compression", "simulate_phi2", "to_object_config",
           "BENDING_COLUMNS", "COMPRESSION_COLUMNS"]
