"""Kinematics of the peel arm: (X, Theta) of the plate <-> joints q1..q4 (no rclpy).

Geometry (config/arm.yaml, urdf/peel_arm.urdf): base at the origin, z up. joint1 and joint2 turn about z
(a horizontal 2-link arm, links L1, L2, at height h on a base column); joint3 turns about z at the wrist
point and is passive on the real robot (a linear guide keeps the bar parallel to world +x:
q3 = -(q1 + q2)); joint4 turns about the bar's long axis (world +x) and is Theta. The bar runs
``bar_length_m`` from the wrist along +x; the plate is fixed at its tip.

The **plate frame** (URDF link ``plate``, also ``plate_top``) is the centre of the plate's top surface,
which lies on the bar axis: x along the bar, z the top-surface normal (= world z at Theta = 0). Its
rotation is Rz(q1+q2+q3) Rx(q4).

The wrist point is (x_w, 0, h) with x_w = wrist_x0_m + X (the paper's X, eq. 11). **Elbow-up** means the
elbow is on the +y side of the base-wrist line: q1 > 0, q2 < 0 (used everywhere, consistently).

All functions are vectorised: inputs broadcast over leading (time) axes, joint vectors are the last axis.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from peel_ros.config import check, check_positive, config_dir, from_dict, load_yaml

JOINT_NAMES: tuple[str, str, str, str] = ("joint1", "joint2", "joint3", "joint4")


class WorkspaceError(ValueError):
    """A requested plate pose is outside the arm's workspace (the message names the value)."""


@dataclass(frozen=True)
class JointLimit:
    """Limits of one joint (SI: rad, rad/s, rad/s^2, N m)."""

    name: str
    lower_rad: float
    upper_rad: float
    velocity_rad_s: float
    acceleration_rad_s2: float
    effort_nm: float = 10.0

    def __post_init__(self) -> None:
        check_positive(self, "velocity_rad_s", "acceleration_rad_s2", "effort_nm")
        for n in ("lower_rad", "upper_rad"):
            v = getattr(self, n)
            check(isinstance(v, (int, float)) and math.isfinite(v), f"JointLimit({self.name}).{n}",
                  f"must be finite, got {v!r}")
        check(self.lower_rad < self.upper_rad, f"JointLimit({self.name}).lower_rad",
              f"must be < upper_rad ({self.upper_rad}), got {self.lower_rad}")


def _default_joints() -> tuple[JointLimit, ...]:
    return (
        JointLimit("joint1", -3.1, 3.1, 3.0, 600.0, 50.0),
        JointLimit("joint2", -2.9, 2.9, 3.0, 600.0, 30.0),
        JointLimit("joint3", -3.1, 3.1, 3.0, 600.0, 10.0),
        JointLimit("joint4", -1.5, 1.5, 35.0, 6000.0, 5.0),
    )


@dataclass(frozen=True)
class ArmConfig:
    """The arm's geometry and joint limits (defaults = the simulated arm, config/arm.yaml)."""

    base_height_m: float = 0.30
    link1_m: float = 0.30
    link2_m: float = 0.30
    bar_length_m: float = 0.50
    plate_size_m: float = 0.10
    plate_thickness_m: float = 0.005
    wrist_x0_m: float = 0.45
    limit_margin: float = 0.02
    min_abs_sin_q2: float = 0.1
    joints: tuple[JointLimit, ...] = field(default_factory=_default_joints)

    def __post_init__(self) -> None:
        check_positive(self, "base_height_m", "link1_m", "link2_m", "bar_length_m", "plate_size_m",
                       "plate_thickness_m", "wrist_x0_m")
        check(0.0 <= self.limit_margin < 0.5, "ArmConfig.limit_margin", f"must be in [0, 0.5), got {self.limit_margin}")
        check(0.0 <= self.min_abs_sin_q2 < 1.0, "ArmConfig.min_abs_sin_q2",
              f"must be in [0, 1), got {self.min_abs_sin_q2}")
        names = tuple(j.name for j in self.joints)
        check(names == JOINT_NAMES, "ArmConfig.joints", f"must name exactly {list(JOINT_NAMES)} in order, got {list(names)}")
        reach = self.link1_m + self.link2_m
        check(abs(self.link1_m - self.link2_m) < self.wrist_x0_m < reach, "ArmConfig.wrist_x0_m",
              f"nominal wrist {self.wrist_x0_m} m is outside the reach ({abs(self.link1_m - self.link2_m)}, {reach}) m")
        # the nominal pose itself must respect the limits
        q0 = ik(self, 0.0, 0.0)
        for j, lim in enumerate(self.joints):
            check(lim.lower_rad < q0[j] < lim.upper_rad, f"ArmConfig.joints[{j}]",
                  f"nominal pose {lim.name} = {q0[j]:.4f} rad is outside [{lim.lower_rad}, {lim.upper_rad}]")

    # ---- convenience views ------------------------------------------------------------------------------
    @property
    def lower(self) -> np.ndarray:
        return np.array([j.lower_rad for j in self.joints])

    @property
    def upper(self) -> np.ndarray:
        return np.array([j.upper_rad for j in self.joints])

    @property
    def velocity_limits(self) -> np.ndarray:
        return np.array([j.velocity_rad_s for j in self.joints])

    @property
    def acceleration_limits(self) -> np.ndarray:
        return np.array([j.acceleration_rad_s2 for j in self.joints])

    @property
    def nominal_plate_position(self) -> np.ndarray:
        return np.array([self.wrist_x0_m + self.bar_length_m, 0.0, self.base_height_m])


def arm_config_path() -> Path:
    return config_dir() / "arm.yaml"


def load_arm(path: str | Path | None = None) -> ArmConfig:
    """The arm from a YAML file (default config/arm.yaml)."""
    return load_yaml(ArmConfig, path or arm_config_path())


def arm_from_dict(data: dict, where: str = "arm") -> ArmConfig:
    return from_dict(ArmConfig, data, where)


# ---- inverse kinematics -------------------------------------------------------------------------------------

def _q12(arm: ArmConfig, r: np.ndarray, X_for_msg: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    L1, L2 = arm.link1_m, arm.link2_m
    c2 = (r * r - L1 * L1 - L2 * L2) / (2.0 * L1 * L2)
    s2_abs = np.sqrt(np.clip(1.0 - c2 * c2, 0.0, None))
    bad = (np.abs(c2) > 1.0) | (s2_abs < arm.min_abs_sin_q2) | ~np.isfinite(r)
    if np.any(bad):
        idx = np.flatnonzero(np.ravel(bad))[0]
        Xb = float(np.ravel(X_for_msg)[idx])
        rb = float(np.ravel(r)[idx])
        lo = math.sqrt(L1 * L1 + L2 * L2 - 2 * L1 * L2 * math.sqrt(1 - arm.min_abs_sin_q2 ** 2))
        hi = math.sqrt(L1 * L1 + L2 * L2 + 2 * L1 * L2 * math.sqrt(1 - arm.min_abs_sin_q2 ** 2))
        raise WorkspaceError(
            f"X = {Xb * 1e3:.3f} mm puts the wrist at x_w = {rb:.4f} m, outside the workspace "
            f"[{lo:.4f}, {hi:.4f}] m (|sin q2| >= {arm.min_abs_sin_q2}); X must be in "
            f"[{(lo - arm.wrist_x0_m) * 1e3:.1f}, {(hi - arm.wrist_x0_m) * 1e3:.1f}] mm")
    q2 = -np.arctan2(s2_abs, c2)  # elbow-up: elbow on +y, q2 < 0
    s2 = np.sin(q2)
    q1 = -np.arctan2(L2 * s2, L1 + L2 * c2)  # wrist on the +x axis: atan2(0, r) = 0
    return q1, q2


def ik(arm: ArmConfig, X_m, theta_rad) -> np.ndarray:
    """Joint positions (..., 4) for plate displacement X (m) along the bar and rotation Theta (rad).

    Elbow-up solution, q3 = -(q1 + q2) (bar parallel to world +x), q4 = Theta.
    Raises WorkspaceError (naming X) outside the reachable set; no limit check here (see check_limits).
    """
    X = np.asarray(X_m, dtype=float)
    th = np.asarray(theta_rad, dtype=float)
    X, th = np.broadcast_arrays(X, th)
    if not np.all(np.isfinite(th)):
        raise WorkspaceError(f"Theta must be finite, got {th[~np.isfinite(th)].ravel()[0]!r}")
    r = arm.wrist_x0_m + X
    q1, q2 = _q12(arm, r, X)
    return np.stack([q1, q2, -(q1 + q2), th.copy()], axis=-1)


def _jacobian(arm: ArmConfig, q1, q2):
    L1, L2 = arm.link1_m, arm.link2_m
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    J = np.empty(np.shape(q1) + (2, 2))
    J[..., 0, 0] = -L1 * s1 - L2 * s12
    J[..., 0, 1] = -L2 * s12
    J[..., 1, 0] = L1 * c1 + L2 * c12
    J[..., 1, 1] = L2 * c12
    return J


def ik_derivatives(arm: ArmConfig, X, Xd, Xdd, theta, thetad, thetadd):
    """(q, qdot, qddot), each (..., 4), for X(t), Theta(t) and their first two time derivatives.

    Analytic Jacobian of the wrist point: v_w = J(q) qdot_12 with v_w = (Xdot, 0);
    a_w = J qddot_12 + Jdot qdot_12. Joint3 follows -(q1+q2) at all orders, joint4 = Theta.
    """
    X, Xd, Xdd, theta, thetad, thetadd = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in
                                                              (X, Xd, Xdd, theta, thetad, thetadd)))
    q = ik(arm, X, theta)
    q1, q2 = q[..., 0], q[..., 1]
    L1, L2 = arm.link1_m, arm.link2_m
    J = _jacobian(arm, q1, q2)
    det = L1 * L2 * np.sin(q2)
    # inverse of 2x2 J applied to (Xd, 0)
    inv = np.empty_like(J)
    inv[..., 0, 0] = J[..., 1, 1] / det
    inv[..., 0, 1] = -J[..., 0, 1] / det
    inv[..., 1, 0] = -J[..., 1, 0] / det
    inv[..., 1, 1] = J[..., 0, 0] / det
    v = np.stack([Xd, np.zeros_like(Xd)], axis=-1)
    qd12 = np.einsum("...ij,...j->...i", inv, v)
    w1 = qd12[..., 0]
    w12 = qd12[..., 0] + qd12[..., 1]
    jdot_qd = np.stack([
        -L1 * np.cos(q1) * w1 ** 2 - L2 * np.cos(q1 + q2) * w12 ** 2,
        -L1 * np.sin(q1) * w1 ** 2 - L2 * np.sin(q1 + q2) * w12 ** 2,
    ], axis=-1)
    a = np.stack([Xdd, np.zeros_like(Xdd)], axis=-1)
    qdd12 = np.einsum("...ij,...j->...i", inv, a - jdot_qd)
    qd = np.stack([qd12[..., 0], qd12[..., 1], -(qd12[..., 0] + qd12[..., 1]), thetad], axis=-1)
    qdd = np.stack([qdd12[..., 0], qdd12[..., 1], -(qdd12[..., 0] + qdd12[..., 1]), thetadd], axis=-1)
    return q, qd, qdd


def ik_vel(arm: ArmConfig, X, Xd, theta, thetad) -> tuple[np.ndarray, np.ndarray]:
    """(q, qdot) for X, Xdot, Theta, Thetadot."""
    q, qd, _ = ik_derivatives(arm, X, Xd, np.zeros_like(np.asarray(Xd, float)), theta, thetad, 0.0)
    return q, qd


# ---- forward kinematics -------------------------------------------------------------------------------------

def wrist_point(arm: ArmConfig, q) -> np.ndarray:
    """World position (..., 3) of the wrist point (joint3 axis at the arm's height)."""
    q = np.asarray(q, dtype=float)
    L1, L2 = arm.link1_m, arm.link2_m
    q1, q2 = q[..., 0], q[..., 1]
    return np.stack([L1 * np.cos(q1) + L2 * np.cos(q1 + q2),
                     L1 * np.sin(q1) + L2 * np.sin(q1 + q2),
                     np.full(np.shape(q1), arm.base_height_m)], axis=-1)


def fk(arm: ArmConfig, q) -> tuple[np.ndarray, np.ndarray]:
    """Plate frame pose for joint positions q (..., 4): position (..., 3) and rotation (..., 3, 3).

    Position = wrist + Rz(psi) (bar_length, 0, 0) with psi = q1+q2+q3; rotation = Rz(psi) Rx(q4).
    """
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != 4:
        raise ValueError(f"q must have 4 joints on its last axis, got shape {q.shape}")
    pw = wrist_point(arm, q)
    psi = q[..., 0] + q[..., 1] + q[..., 2]
    th = q[..., 3]
    cp, sp, ct, st = np.cos(psi), np.sin(psi), np.cos(th), np.sin(th)
    R = np.zeros(np.shape(psi) + (3, 3))
    # Rz(psi) @ Rx(th)
    R[..., 0, 0] = cp
    R[..., 0, 1] = -sp * ct
    R[..., 0, 2] = sp * st
    R[..., 1, 0] = sp
    R[..., 1, 1] = cp * ct
    R[..., 1, 2] = -cp * st
    R[..., 2, 1] = st
    R[..., 2, 2] = ct
    pos = pw + arm.bar_length_m * np.stack([cp, sp, np.zeros_like(cp)], axis=-1)
    return pos, R


def plate_xtheta(arm: ArmConfig, q) -> tuple[np.ndarray, np.ndarray]:
    """(X, Theta) of joint positions q (..., 4): X = x_wrist - wrist_x0_m, Theta = q4 (inverse of ik)."""
    q = np.asarray(q, dtype=float)
    pw = wrist_point(arm, q)
    return pw[..., 0] - arm.wrist_x0_m, q[..., 3].copy()


def nominal_q(arm: ArmConfig) -> np.ndarray:
    """Joint positions of the nominal pose (X = 0, Theta = 0)."""
    return ik(arm, 0.0, 0.0)


__all__ = ["JOINT_NAMES", "JointLimit", "ArmConfig", "WorkspaceError", "load_arm", "arm_from_dict",
           "arm_config_path", "ik", "ik_derivatives", "ik_vel", "fk", "plate_xtheta", "wrist_point", "nominal_q"]
