"""The sheet-like viscoelastic object on the plate (paper section IV), as a ROS-free simulator.

``SheetSim`` owns the state of the 52 tiles and advances it with the compiled kernel
(:mod:`peel_ros.core.physics.sheet_kernel`). The plate is either moved by eqs. (10)-(11) directly
(:meth:`SheetSim.step_sinusoid`, the paper's setting, used by the offline tools) or by any plate
state stream (:meth:`SheetSim.step_plate`, used by the PyBullet arm in ``peel_ros.sim.world``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from peel_ros.core.physics import sheet_kernel as K
from peel_ros.core.physics.layout import kabsch_2d, tile_grid_indices, tile_layout
from peel_ros.core.physics.params import ObjectConfig, PlateMotion, PlateResidual, SheetEffects, SimConfig, DEG


class DivergenceError(RuntimeError):
    """The integration produced a non-finite state (an instability), reported as such, never as a number."""


@dataclass
class PlateState:
    """Pose and motion of the plate frame (top-surface centre; x along the bar, z normal), world, SI."""

    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    angular_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    acceleration: np.ndarray = field(default_factory=lambda: np.zeros(3))
    angular_acceleration: np.ndarray = field(default_factory=lambda: np.zeros(3))


def _rotvec_to_mat(r: np.ndarray) -> np.ndarray:
    th = float(np.linalg.norm(r))
    if th < 1e-12:
        return np.eye(3)
    k = r / th
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * Kx + (1 - math.cos(th)) * Kx @ Kx


def _rotvecs_to_mats(r: np.ndarray) -> np.ndarray:
    """Rodrigues' formula for (n, 3) rotation vectors -> (n, 3, 3)."""
    th = np.linalg.norm(r, axis=1)
    k = r / np.where(th > 1e-12, th, 1.0)[:, None]
    Kx = np.zeros((len(r), 3, 3))
    Kx[:, 0, 1], Kx[:, 0, 2], Kx[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    Kx[:, 1, 0], Kx[:, 2, 0], Kx[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    st, ct = np.sin(th)[:, None, None], (1 - np.cos(th))[:, None, None]
    return np.eye(3) + st * Kx + ct * (Kx @ Kx)


def _mat_to_rotvec(R: np.ndarray) -> np.ndarray:
    c = max(-1.0, min(1.0, (np.trace(R) - 1) / 2))
    th = math.acos(c)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-9:
        return 0.5 * v
    return th / (2 * math.sin(th)) * v


def build_pairs(obj: ObjectConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Neighbour pairs (i, j) of the grid (right and up neighbours) and the unit direction i->j (rest frame)."""
    idx = tile_grid_indices(obj)
    where = {tuple(c): k for k, c in enumerate(idx.tolist())}
    pi, pj, e = [], [], []
    for k, (ix, iy) in enumerate(idx.tolist()):
        for dx, dy in ((1, 0), (0, 1)):
            j = where.get((ix + dx, iy + dy))
            if j is not None:
                pi.append(k)
                pj.append(j)
                e.append((dx, dy, 0.0))
    return np.array(pi, np.int64), np.array(pj, np.int64), np.array(e, float)


def kernel_params(obj: ObjectConfig, sim: SimConfig, effects: SheetEffects | None = None) -> np.ndarray:
    """The kernel's parameter vector (SI) from the typed configs (effects: the gap library's additions)."""
    idx = tile_grid_indices(obj)
    n = len(idx)
    m = obj.mass_kg / n
    l, d = obj.tile_m, obj.thickness_m
    p = np.zeros(K.P_NPARAM)
    p[K.P_M] = m
    p[K.P_IXX] = m * (l * l + d * d) / 12.0
    p[K.P_IYY] = m * (l * l + d * d) / 12.0
    p[K.P_IZZ] = m * (2 * l * l) / 12.0
    p[K.P_KC] = obj.k_c_si
    p[K.P_CC] = obj.c_c_si
    p[K.P_KSH] = obj.shear_stiffness_factor * obj.k_c_si
    p[K.P_CSH] = 2.0 * obj.shear_damping_ratio * math.sqrt(p[K.P_KSH] * m)
    p[K.P_KB] = obj.k_b_si
    p[K.P_CB] = obj.c_b_si
    p[K.P_KYAW] = p[K.P_KSH] * (l / 2) ** 2
    p[K.P_CYAW] = p[K.P_CSH] * (l / 2) ** 2
    p[K.P_KCON] = obj.k_contact_si
    p[K.P_CCON] = obj.c_contact_si
    p[K.P_EXP] = obj.contact_exponent
    p[K.P_MUS] = obj.mu_s
    p[K.P_MUK] = obj.mu_k
    p[K.P_VSTICK] = sim.stick_velocity_m_s
    p[K.P_HALF_D] = d / 2
    p[K.P_HALF_L] = l / 2
    p[K.P_HALF_PLATE] = sim.plate_size_mm * 1e-3 / 2
    p[K.P_G] = sim.gravity_m_s2
    p[K.P_CONTACT_MODE] = float(K.CONTACT_MODES[sim.contact_point])
    p[K.P_FRICTION_ELASTIC] = 1.0 if sim.friction_normal == "elastic" else 0.0
    fx = effects or SheetEffects()
    p[K.P_ADHESION] = fx.adhesion_n
    p[K.P_DRAG_LIN] = fx.drag_lin_n_s_per_m
    p[K.P_DRAG_QUAD] = fx.drag_quad_n_s2_per_m2
    p[K.P_VISC] = fx.viscous_n_s_per_m
    p[K.P_STRIBECK_V] = fx.stribeck_velocity_m_s
    p[K.P_ADHESION_RANGE] = fx.adhesion_range_m
    if fx.adhesion_load and fx.adhesion_n > 0 and sim.contact_point != "node":
        raise ValueError("SheetEffects.adhesion_load: implemented for contact_point 'node' only, "
                         f"got {sim.contact_point!r}")
    p[K.P_ADHESION_LOAD] = 1.0 if fx.adhesion_load else 0.0
    if fx.film_n_s_per_m > 0 and sim.contact_point != "node":
        raise ValueError("SheetEffects.film_n_s_per_m: implemented for contact_point 'node' only, "
                         f"got {sim.contact_point!r}")
    p[K.P_FILM_C] = fx.film_n_s_per_m
    p[K.P_FILM_RANGE] = fx.film_range_m
    return p


def resting_overlap_m(obj: ObjectConfig) -> float:
    """Static overlap a0 of one tile under its own weight: k a0^p = m g (eq. 1 at rest)."""
    n = len(tile_grid_indices(obj))
    return (obj.mass_kg / n * 9.81 / obj.k_contact_si) ** (1.0 / obj.contact_exponent)


class SheetSim:
    """52-tile sheet on a moving plate. Deterministic for a given seed; instances are independent."""

    def __init__(self, obj: ObjectConfig, sim: SimConfig, plate: PlateState | None = None, seed: int | None = None,
                 params: np.ndarray | None = None, effects: SheetEffects | None = None):
        self.obj = obj
        self.cfg = sim
        self.layout_xy, self.is_mark = tile_layout(obj)
        self.n = len(self.layout_xy)
        self.pi, self.pj, self.eloc = build_pairs(obj)
        self.effects = effects or SheetEffects()
        self.prm = kernel_params(obj, sim, self.effects) if params is None else np.asarray(params, float).copy()
        self._F = np.zeros((self.n, 3))
        self._T = np.zeros((self.n, 3))
        self._Rt = np.zeros((self.n, 3, 3))
        self._flags = np.zeros(4, np.int64)
        self._react = np.zeros(6)
        self._dummy_traj = np.zeros((1, 24))
        self._residual: tuple | None = None   # (dt_s, (n, 6) table) of a PlateResidual
        self.reset(plate, seed)

    # ---- state ----------------------------------------------------------------------------------------
    def reset(self, plate: PlateState | None = None, seed: int | None = None) -> None:
        """Place the object centred on the plate, resting at the static overlap (seeded small perturbation)."""
        plate = plate or PlateState()
        self.seed = self.cfg.seed if seed is None else int(seed)
        rng = np.random.default_rng(self.seed)
        dxy = rng.uniform(-1, 1, 2) * self.cfg.perturb_position_mm * 1e-3
        dyaw = rng.uniform(-1, 1) * self.cfg.perturb_yaw_deg * DEG
        if self.cfg.perturb_position_mm == 0 and self.cfg.perturb_yaw_deg == 0:
            dxy[:] = 0
            dyaw = 0.0
        cy, sy = math.cos(dyaw), math.sin(dyaw)
        xy = self.layout_xy @ np.array([[cy, sy], [-sy, cy]]) + dxy
        z = self.obj.thickness_m / 2 - resting_overlap_m(self.obj)
        local = np.column_stack([xy, np.full(self.n, z)])
        R = np.asarray(plate.rotation, float)
        self.x = np.ascontiguousarray(local @ R.T + plate.position)
        self.v = np.zeros((self.n, 3))
        # rigid attachment to a moving plate at t = 0
        self.v[:] = plate.velocity + np.cross(plate.angular_velocity, self.x - plate.position)
        Rq = R @ np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1.0]])
        q = _mat_to_quat_wxyz(Rq)
        self.q = np.ascontiguousarray(np.tile(q, (self.n, 1)))
        self.wb = np.ascontiguousarray(np.tile(Rq.T @ plate.angular_velocity, (self.n, 1)))
        self.fslide = np.zeros(self.n, np.int64)
        self.time_s = 0.0
        self.plate = _copy_plate(plate)
        self._flags[:] = 0
        self._flags[2] = self.n
        self._react[:] = 0
        self._last_react = np.zeros(6)
        self._yaw_unwrapped = None
        self._last_pose = None
        self._pose_ref = None
        self.failed: str | None = None
        self._pose_ref = self.object_pose_in_plate()[:2]

    # ---- stepping -------------------------------------------------------------------------------------
    def _run(self, nsub: int, mode: int, sp: np.ndarray, traj: np.ndarray) -> None:
        self._react[:] = 0
        ok = K.run_substeps(self.x, self.v, self.q, self.wb, self.fslide, self.pi, self.pj, self.eloc,
                            self.prm, self.cfg.dt_s, nsub, self.time_s, mode, sp, traj,
                            self._F, self._T, self._Rt, self._flags, self._react)
        self.time_s += nsub * self.cfg.dt_s
        self._last_react = self._react / max(nsub, 1)
        if not ok:
            self.failed = "diverged"
            raise DivergenceError(f"sheet integration diverged at t = {self.time_s:.4f} s "
                                  f"(dt = {self.cfg.dt_s:g} s, object {self.obj.name})")

    def sinusoid_vector(self, motion: PlateMotion, center=(0.0, 0.0, 0.0)) -> np.ndarray:
        fx = self.effects
        return sinusoid_vector(motion, center, fx.x_phase_deg, fx.lateral_amplitude_m, fx.lateral_phase_deg)

    def set_plate_residual(self, residual: PlateResidual | None) -> None:
        """From now on :meth:`step_sinusoid` adds ``residual`` (the measured plate beyond the sinusoid)."""
        self._residual = None if residual is None else (
            float(residual.dt_s), np.ascontiguousarray(np.array(residual.rows, dtype=np.float64)))

    def step_sinusoid(self, motion: PlateMotion, n_out: int = 1, center=(0.0, 0.0, 0.0)) -> None:
        """Advance n_out output periods with the plate moved by eqs. (10)-(11) about ``center`` (plus the plate
        residual, when one is set)."""
        sp = self.sinusoid_vector(motion, center)
        nsub = self.cfg.substeps
        mode, tab = 0, self._dummy_traj
        if self._residual is not None:
            sp[K.S_RES_DT], tab = self._residual
            mode = 2
        for _ in range(n_out):
            self._run(nsub, mode, sp, tab)
        if mode == 0:
            fx = self.effects
            self.plate = plate_state_sinusoid(motion, self.time_s, center, fx.x_phase_deg, fx.lateral_amplitude_m,
                                              fx.lateral_phase_deg)
        else:
            pp, Rp, vp, wp, ap, alp = (np.zeros(3), np.zeros((3, 3)), np.zeros(3), np.zeros(3), np.zeros(3),
                                       np.zeros(3))
            K.residual_plate(self.time_s, sp, tab, pp, Rp, vp, wp, ap, alp)
            self.plate = PlateState(pp, Rp, vp, wp, ap, alp)

    def step_plate(self, p0: PlateState, p1: PlateState, duration_s: float) -> None:
        """Advance ``duration_s`` with the plate interpolated from p0 to p1 (Hermite in position,
        geodesic in rotation, linear in velocities; accelerations from the velocity change)."""
        nsub = int(round(duration_s / self.cfg.dt_s))
        if nsub < 1 or abs(nsub * self.cfg.dt_s - duration_s) > 1e-9:
            raise ValueError(f"duration_s={duration_s} is not an integer multiple of dt_s={self.cfg.dt_s}")
        self._run(nsub, 1, np.zeros(K.S_N), plate_trajectory(p0, p1, duration_s, nsub))
        self.plate = _copy_plate(p1)

    # ---- observations -----------------------------------------------------------------------------------
    def tile_positions(self) -> np.ndarray:
        return self.x.copy()

    def tile_velocities(self) -> np.ndarray:
        return self.v.copy()

    def tile_quaternions_xyzw(self) -> np.ndarray:
        return self.q[:, [1, 2, 3, 0]].copy()

    def plate_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.plate.position.copy(), _mat_to_quat_wxyz(self.plate.rotation)[[1, 2, 3, 0]]

    def tiles_in_plate(self) -> np.ndarray:
        """Tile centres in the plate frame (N, 3)."""
        return (self.x - self.plate.position) @ self.plate.rotation

    def object_pose_in_plate(self) -> tuple[float, float, float]:
        """Ground truth (x_m, y_m, yaw_rad): best-fit 2-D rigid transform of the tiles in the plate frame;
        yaw is unwrapped over successive calls."""
        loc = self.tiles_in_plate()
        return self._unwrapped_pose(*kabsch_2d(self.layout_xy, loc[:, :2]))

    def _unwrapped_pose(self, tx: float, ty: float, yaw: float) -> tuple[float, float, float]:
        if self._yaw_unwrapped is None:
            self._yaw_unwrapped = yaw
        else:
            d = (yaw - self._yaw_unwrapped + math.pi) % (2 * math.pi) - math.pi
            self._yaw_unwrapped += d
        self._last_pose = (tx, ty, self._yaw_unwrapped)
        return self._last_pose

    def observe(self) -> tuple[np.ndarray, tuple[float, float, float], float]:
        """(tiles_in_plate(), object_pose_in_plate(), object_normal_z()) in one compiled call: what a run records
        after each output period (the Python forms cost about a quarter of a run's time)."""
        loc = np.empty((self.n, 3))
        tx, ty, yaw, nz = K.observe(self.x, self.q, np.ascontiguousarray(self.plate.position, np.float64),
                                    np.ascontiguousarray(self.plate.rotation, np.float64), self.layout_xy, loc)
        return loc, self._unwrapped_pose(tx, ty, yaw), nz

    def object_omega_b_rad_s(self) -> float:
        """Instantaneous omega_B about the plate normal: mass-weighted angular momentum / inertia, plate frame."""
        loc = self.tiles_in_plate()
        vrel = self.v - self.plate.velocity - np.cross(self.plate.angular_velocity, self.x - self.plate.position)
        vl = vrel @ self.plate.rotation
        c = loc[:, :2].mean(axis=0)
        r = loc[:, :2] - c
        vc = vl[:, :2] - vl[:, :2].mean(axis=0)
        lz = np.sum(r[:, 0] * vc[:, 1] - r[:, 1] * vc[:, 0])
        return float(lz / np.sum(r * r))

    def object_normal_z(self) -> float:
        """Mean tile normal projected on the plate normal (< 0: the object turned over)."""
        nz_world = self._tile_normals()
        return float(np.mean(nz_world @ self.plate.rotation[:, 2]))

    def _tile_normals(self) -> np.ndarray:
        w, x, y, z = self.q.T
        return np.column_stack([2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y)])

    def center_slip_m(self) -> float:
        pose = self._last_pose or self.object_pose_in_plate()
        return float(math.hypot(pose[0] - self._pose_ref[0], pose[1] - self._pose_ref[1]))

    def phase_flags(self) -> tuple[bool, bool, int, int]:
        """Over the last step: (some instant with both halves airborne, some instant with >= 1 half airborne,
        min tiles in contact, summed tile-contacts)."""
        f = self._flags
        return bool(f[0]), bool(f[1]), int(f[2]), int(f[3])

    def plate_reaction(self) -> tuple[np.ndarray, np.ndarray]:
        """Mean force and torque (about the plate origin) the sheet exerted on the plate over the last step."""
        return self._last_react[:3].copy(), self._last_react[3:].copy()

    def check_failure(self) -> str | None:
        """Paper VI: failure when the centre slips more than failure_slip_mm or the object turns over."""
        if self.failed:
            return self.failed
        if self.center_slip_m() > self.cfg.failure_slip_mm * 1e-3:
            self.failed = "slip"
        elif self.object_normal_z() < 0.0:
            self.failed = "turned_over"
        return self.failed


def _mat_to_quat_wxyz(R: np.ndarray) -> np.ndarray:
    R = np.asarray(R, float)
    tr = np.trace(R)
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q / np.linalg.norm(q)


def _copy_plate(p: PlateState) -> PlateState:
    return PlateState(*(np.array(a, float, copy=True) for a in (p.position, p.rotation, p.velocity,
                                                               p.angular_velocity, p.acceleration,
                                                               p.angular_acceleration)))


def sinusoid_vector(motion: PlateMotion, center=(0.0, 0.0, 0.0), x_phase_deg: float = 0.0,
                    lateral_amplitude_m: float = 0.0, lateral_phase_deg: float = 0.0) -> np.ndarray:
    """The kernel's parameter vector of eqs. (10)-(11) (see sheet_kernel.S_*), with an optional lateral motion
    Y(t) = lateral_amplitude_m sin(omega_p t + lateral_phase) (in phase with -Theta(t) at phase 0)."""
    sp = np.zeros(K.S_N)
    sp[K.S_A] = motion.amplitude_deg * DEG
    sp[K.S_B] = motion.linear_amplitude_mm * 1e-3
    sp[K.S_W] = motion.omega_p_rad_s
    sp[K.S_RAMP] = motion.ramp_s
    sp[K.S_PHASE] = motion.phase_rad
    sp[K.S_PX:K.S_PZ + 1] = center
    sp[K.S_PHASE_X] = x_phase_deg * DEG
    sp[K.S_BY] = lateral_amplitude_m
    sp[K.S_PHASE_Y] = lateral_phase_deg * DEG
    return sp


def plate_state_sinusoid(motion: PlateMotion, t: float, center=(0.0, 0.0, 0.0), x_phase_deg: float = 0.0,
                         lateral_amplitude_m: float = 0.0, lateral_phase_deg: float = 0.0) -> PlateState:
    """PlateState of eqs. (10)-(11) at time t (the kernel's own function)."""
    pp, Rp, vp, wp, ap, alp = (np.zeros(3), np.zeros((3, 3)), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    K.sinusoid_plate(t, sinusoid_vector(motion, center, x_phase_deg, lateral_amplitude_m, lateral_phase_deg),
                     pp, Rp, vp, wp, ap, alp)
    return PlateState(pp, Rp, vp, wp, ap, alp)


def plate_trajectory(p0: PlateState, p1: PlateState, T: float, nsub: int) -> np.ndarray:
    """(nsub, 24) plate states at the substeps between p0 (s=0) and p1 (s=1), for kernel mode 1."""
    out = np.empty((nsub, 24))
    f = np.asarray
    _plate_trajectory_fill(f(p0.position, np.float64), f(p0.rotation, np.float64), f(p0.velocity, np.float64),
                           f(p0.angular_velocity, np.float64), f(p1.position, np.float64),
                           f(p1.rotation, np.float64), f(p1.velocity, np.float64),
                           f(p1.angular_velocity, np.float64), float(T), out)
    return out


@nb.njit(cache=True, nogil=True)
def _plate_trajectory_fill(x0, R0, v0, w0, x1, R1, v1, w1, T, out):
    """Rows of :func:`plate_trajectory`: Hermite position, linear velocities, constant accelerations,
    rotation exp(s [rv]x) R0 with rv the rotation vector of R1 R0^T (Rodrigues), at s = k / nsub
    (the formulas of the vectorised numpy form; equal to it to ~1e-15)."""
    nsub = out.shape[0]
    M = np.empty((3, 3))
    for a in range(3):
        for b in range(3):
            M[a, b] = R1[a, 0] * R0[b, 0] + R1[a, 1] * R0[b, 1] + R1[a, 2] * R0[b, 2]
    c = max(-1.0, min(1.0, (M[0, 0] + M[1, 1] + M[2, 2] - 1) / 2))
    th1 = math.acos(c)
    rv = np.array([M[2, 1] - M[1, 2], M[0, 2] - M[2, 0], M[1, 0] - M[0, 1]])
    if th1 < 1e-9:
        rv *= 0.5
    else:
        rv *= th1 / (2 * math.sin(th1))
    Kx = np.empty((3, 3))
    K2 = np.empty((3, 3))
    Rs = np.empty((3, 3))
    for k in range(nsub):
        s = k / nsub
        h00 = 2 * s**3 - 3 * s**2 + 1
        h10 = s**3 - 2 * s**2 + s
        h01 = -2 * s**3 + 3 * s**2
        h11 = s**3 - s**2
        for a in range(3):
            out[k, a] = h00 * x0[a] + h10 * T * v0[a] + h01 * x1[a] + h11 * T * v1[a]
            out[k, 12 + a] = v0[a] + s * (v1[a] - v0[a])
            out[k, 15 + a] = w0[a] + s * (w1[a] - w0[a])
            out[k, 18 + a] = (v1[a] - v0[a]) / T
            out[k, 21 + a] = (w1[a] - w0[a]) / T
        r0, r1, r2 = s * rv[0], s * rv[1], s * rv[2]
        th = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
        d = th if th > 1e-12 else 1.0
        k0, k1, k2 = r0 / d, r1 / d, r2 / d
        Kx[0, 0], Kx[0, 1], Kx[0, 2] = 0.0, -k2, k1
        Kx[1, 0], Kx[1, 1], Kx[1, 2] = k2, 0.0, -k0
        Kx[2, 0], Kx[2, 1], Kx[2, 2] = -k1, k0, 0.0
        st, ct = math.sin(th), 1 - math.cos(th)
        for a in range(3):
            for b in range(3):
                K2[a, b] = Kx[a, 0] * Kx[0, b] + Kx[a, 1] * Kx[1, b] + Kx[a, 2] * Kx[2, b]
        for a in range(3):
            for b in range(3):
                Rs[a, b] = (1.0 if a == b else 0.0) + st * Kx[a, b] + ct * K2[a, b]
        for a in range(3):
            for b in range(3):
                out[k, 3 + 3 * a + b] = Rs[a, 0] * R0[0, b] + Rs[a, 1] * R0[1, b] + Rs[a, 2] * R0[2, b]


def plate_trajectory_numpy(p0: PlateState, p1: PlateState, T: float, nsub: int) -> np.ndarray:
    """The vectorised numpy form of :func:`plate_trajectory` (the reference it is tested against)."""
    s = np.arange(nsub) / nsub
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    pos = (h00[:, None] * p0.position + h10[:, None] * T * p0.velocity + h01[:, None] * p1.position
           + h11[:, None] * T * p1.velocity)
    vel = p0.velocity + s[:, None] * (p1.velocity - p0.velocity)
    w = p0.angular_velocity + s[:, None] * (p1.angular_velocity - p0.angular_velocity)
    acc = np.broadcast_to((p1.velocity - p0.velocity) / T, (nsub, 3))
    alpha = np.broadcast_to((p1.angular_velocity - p0.angular_velocity) / T, (nsub, 3))
    rv = _mat_to_rotvec(p1.rotation @ p0.rotation.T)
    out = np.empty((nsub, 24))
    out[:, 0:3] = pos
    out[:, 3:12] = (_rotvecs_to_mats(s[:, None] * rv) @ p0.rotation).reshape(nsub, 9)
    out[:, 12:15] = vel
    out[:, 15:18] = w
    out[:, 18:21] = acc
    out[:, 21:24] = alpha
    return np.ascontiguousarray(out)
