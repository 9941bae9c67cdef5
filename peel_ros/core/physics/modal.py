"""The object's first bending natural angular frequency omega_n (paper VI-A: 10 pi rad/s for the cheese).

How it is measured ("the way the paper means it"): the free object (no plate, no gravity) is a chain of tiles
whose only soft joints are the paper's bending joints; omega_n is its lowest elastic out-of-plane mode. Two
independent measurements, which agree (test_physics.py):

1. ``modal_omega_n``: linearise the kernel's joint forces about the flat rest state by central finite
   differences (6 DOF per tile), solve K phi = w^2 M phi, drop the rigid-body and zero-stiffness modes
   (the joint's torsion is free, so the model has zero-energy twist mechanisms), and return the lowest
   mode whose strain energy lies in the bending joints.
2. ``ringdown_omega_n``: time domain, the way a lab would: deflect the free sheet into that mode, let the
   integrator ring it down, and take the frequency of the rim-vs-centre deflection (zero crossings).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from peel_ros.core.physics import sheet_kernel as K
from peel_ros.core.physics.params import ObjectConfig, SimConfig
from peel_ros.core.physics.sheet import SheetSim, _mat_to_quat_wxyz, _rotvec_to_mat


def _free_sim(obj: ObjectConfig, dt: float = 2e-5) -> SheetSim:
    cfg = SimConfig(dt_s=dt, output_dt_s=dt * 50, gravity_m_s2=0.0, perturb_position_mm=0.0, perturb_yaw_deg=0.0)
    s = SheetSim(obj, cfg, seed=0)
    s.x[:, 2] += 1.0  # far above the plate: no contact
    return s


def _forces(s: SheetSim, x, q, v=None, wb=None):
    F = np.zeros((s.n, 3))
    T = np.zeros((s.n, 3))
    Rt = np.zeros((s.n, 3, 3))
    flags = np.zeros(3, np.int64)
    react = np.zeros(6)
    pp, Rp = np.zeros(3), np.eye(3)
    z3 = np.zeros(3)
    K.compute_forces(x, np.zeros_like(x) if v is None else v, q, np.zeros_like(x) if wb is None else wb,
                     np.zeros(s.n, np.int64), s.pi, s.pj, s.eloc, s.prm, pp, Rp, z3, z3, z3,
                     z3, s.cfg.dt_s, F, T, Rt, flags, react, False)
    return np.concatenate([F, T], axis=1).ravel()


def stiffness_matrix(obj: ObjectConfig, eps: float = 1e-7) -> tuple[np.ndarray, np.ndarray, SheetSim]:
    """Linearised stiffness K (6N x 6N, world-frame translations and small rotation vectors) and mass M."""
    s = _free_sim(obj)
    x0, q0 = s.x.copy(), s.q.copy()
    n6 = 6 * s.n
    Km = np.zeros((n6, n6))
    for c in range(n6):
        i, d = divmod(c, 6)
        cols = []
        for sgn in (1, -1):
            x, q = x0.copy(), q0.copy()
            if d < 3:
                x[i, d] += sgn * eps
            else:
                rv = np.zeros(3)
                rv[d - 3] = sgn * eps
                Rq = _rotvec_to_mat(rv) @ _quat_to_mat(q0[i])
                q[i] = _mat_to_quat_wxyz(Rq)
            cols.append(_forces(s, x, q))
        Km[:, c] = -(cols[0] - cols[1]) / (2 * eps)
    asym = float(np.abs(Km - Km.T).max() / max(np.abs(Km).max(), 1e-30))
    Km = 0.5 * (Km + Km.T)
    stiffness_matrix.last_asymmetry = asym
    m = s.prm[K.P_M]
    I = s.prm[[K.P_IXX, K.P_IYY, K.P_IZZ]]
    M = np.tile(np.concatenate([[m, m, m], I]), s.n)
    return Km, M, s


def _quat_to_mat(q):
    R = np.zeros((3, 3))
    K._quat_to_mat(q, R)
    return R


def modal_analysis(obj: ObjectConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Natural angular frequencies (ascending), mode shapes (columns, mass-normalised) and each mode's share
    of strain energy in the bending joints."""
    Km, M, s = stiffness_matrix(obj)
    Mi = 1.0 / np.sqrt(M)
    A = (Mi[:, None] * Km) * Mi[None, :]
    w2, V = np.linalg.eigh(A)
    phi = Mi[:, None] * V
    # strain energy in the bending joints alone: stiffness with only k_b on
    ob = replace(obj, k_c_n_per_mm=obj.k_c_n_per_mm * 1e-9, shear_stiffness_factor=1e-9)
    Kb, _, _ = stiffness_matrix(ob)
    eb = np.einsum("ij,ik,kj->j", phi, Kb, phi)
    et = np.einsum("ij,ik,kj->j", phi, Km, phi)
    share = np.where(et > 1e-30, eb / np.maximum(et, 1e-30), 0.0)
    return np.sqrt(np.clip(w2, 0, None)), phi, share


def modal_omega_n(obj: ObjectConfig) -> float:
    """Lowest elastic mode dominated by bending (> 50% of its strain energy in the bending joints), rad/s.

    For the cheese this is the saddle mode (z ~ x^2 - y^2), 8.22 pi rad/s; the next, axisymmetric ("bowl",
    z ~ r^2) mode is at 10.13 pi (see modal_analysis)."""
    w, _, share = modal_analysis(obj)
    w_max = w.max()
    for wk, sk in zip(w, share):
        if wk > 1e-4 * w_max and wk > 0.5 and sk > 0.5:
            return float(wk)
    raise RuntimeError("no bending mode found")


def ringdown_omega_n(obj: ObjectConfig, duration_s: float = 1.0, dt: float = 2e-5, amplitude_m: float = 1e-4) -> float:
    """Time-domain check: excite the lowest bending mode of the free sheet, count its oscillation frequency.

    The amplitude must stay small (default 0.1 mm at the rim): the lowest mode is a saddle, which is not
    developable, so at ~1 mm it already stretches the stiff in-plane joints and stiffens (10.4 pi at 1 mm)."""
    w, phi, share = modal_analysis(obj)
    w_max = w.max()
    k = next(i for i, (wk, sk) in enumerate(zip(w, share)) if wk > 1e-4 * w_max and wk > 0.5 and sk > 0.5)
    s = _free_sim(obj, dt)
    mode = phi[:, k].reshape(s.n, 6)
    mode = mode / np.abs(mode[:, 2]).max() * amplitude_m
    s.x += mode[:, :3]
    for i in range(s.n):
        s.q[i] = _mat_to_quat_wxyz(_rotvec_to_mat(mode[i, 3:]) @ _quat_to_mat(s.q[i]))
    probe = int(np.argmax(np.abs(mode[:, 2])))
    from peel_ros.core.physics.params import PlateMotion

    still = PlateMotion(amplitude_deg=0.0, linear_amplitude_mm=0.0)
    n_out = int(duration_s / s.cfg.output_dt_s)
    zs = np.zeros(n_out)
    for j in range(n_out):
        s.step_sinusoid(still, 1, center=(0.0, 0.0, -10.0))
        zs[j] = s.x[probe, 2] - s.x[:, 2].mean()
    zs -= zs.mean()
    sgn = np.signbit(zs)
    crossings = np.nonzero(sgn[1:] != sgn[:-1])[0]
    if len(crossings) < 3:
        raise RuntimeError("ring-down too short to measure a frequency")
    t_c = crossings * s.cfg.output_dt_s  # one sample per output period
    period = 2 * (t_c[-1] - t_c[0]) / (len(crossings) - 1)
    return 2 * math.pi / period
