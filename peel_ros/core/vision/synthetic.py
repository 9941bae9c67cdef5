"""Kinematic synthetic motion with exact ground truth, for the vision tests and benchmark.

The plate follows eqs. (10)-(11), Theta(t) = -A_p sin(w_p t), X(t) = B_p sin(w_p t). The object is the
tile layout turning about the plate normal with a rippled rate omega(t) = omega_B (1 + ripple sin(w_p t))
(a stepping object turns in jerks at the plate frequency), its centre circling slowly around an offset,
optionally bent: tile heights z = bend (u / r)^2 (1 + sin(w_p t)) / 2 over the object's x coordinate u
(the two "legs" lifting), each tile tilted with the local slope.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peel_ros.core.physics.layout import object_pose_2d, tile_layout
from peel_ros.core.physics.params import ObjectConfig

PLATE_CENTRE = (0.95, 0.0, 0.30)


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of xyzw quaternions (broadcast)."""
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], axis=-1)


def quat_axis(axis: str, angle) -> np.ndarray:
    angle = np.asarray(angle, float)
    q = np.zeros(angle.shape + (4,))
    q[..., "xyz".index(axis)] = np.sin(angle / 2)
    q[..., 3] = np.cos(angle / 2)
    return q


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@dataclass(frozen=True)
class SyntheticMotion:
    amplitude_deg: float = 12.0          # A_p
    linear_amplitude_mm: float = 3.0     # B_p
    omega_p_rad_s: float = 24 * math.pi  # w_p
    omega_b_deg_s: float = 360.0         # mean object rate
    ripple: float = 0.3                  # relative rate ripple at w_p
    yaw0_deg: float = 10.0
    centre_mm: tuple[float, float] = (1.5, -1.0)
    wobble_mm: float = 1.0               # radius of the centre's slow circle (1 turn per 2 s)
    bend_mm: float = 0.0                 # peak lift of the object's ends

    def plate(self, t: float) -> tuple[float, float]:
        """(Theta rad, X m)."""
        s = math.sin(self.omega_p_rad_s * t)
        return -math.radians(self.amplitude_deg) * s, self.linear_amplitude_mm * 1e-3 * s

    def object(self, t: float) -> tuple[float, float, float]:
        """Commanded (x m, y m, yaw rad unwrapped) of the object in the plate frame."""
        w = math.radians(self.omega_b_deg_s)
        wp = self.omega_p_rad_s
        yaw = math.radians(self.yaw0_deg) + w * t - self.ripple * w / wp * (math.cos(wp * t) - 1.0)
        ph = math.pi * t
        x = (self.centre_mm[0] + self.wobble_mm * math.cos(ph)) * 1e-3
        y = (self.centre_mm[1] + self.wobble_mm * math.sin(ph)) * 1e-3
        return x, y, yaw

    def tiles(self, t: float, obj: ObjectConfig | None = None):
        """World poses at time t: (plate_pos, plate_quat, tile_pos (N,3), tile_quat (N,4), tile_xyz_plate (N,3))."""
        obj = obj or ObjectConfig()
        xy, _ = tile_layout(obj)
        theta, X = self.plate(t)
        ox, oy, yaw = self.object(t)
        u = xy[:, 0]
        r = obj.radius_mm * 1e-3
        lift = 0.5 * (1 + math.sin(self.omega_p_rad_s * t)) * self.bend_mm * 1e-3
        z = lift * (u / r) ** 2
        slope = np.arctan(2 * lift * u / r ** 2)
        c, s = math.cos(yaw), math.sin(yaw)
        pxy = xy @ np.array([[c, s], [-s, c]]) + (ox, oy)
        p_plate = np.column_stack([pxy, obj.thickness_m / 2 + z])
        qp = quat_axis("x", theta)
        Rp = quat_to_matrix(qp)
        pp = np.array([PLATE_CENTRE[0] + X, PLATE_CENTRE[1], PLATE_CENTRE[2]])
        pos = pp + p_plate @ Rp.T
        # tile orientation: plate * yaw * tilt about the object's y (slope dz/du, rotation -slope about y)
        q_local = _quat_mul(np.broadcast_to(quat_axis("z", yaw), (len(xy), 4)), quat_axis("y", -slope))
        quat = _quat_mul(np.broadcast_to(qp, (len(xy), 4)), q_local)
        return pp, qp, pos, quat, p_plate

    def truth(self, t: float, obj: ObjectConfig | None = None) -> tuple[float, float, float]:
        """Ground truth as the project defines it: Kabsch fit of the tile centres' plate-frame (x, y)."""
        *_, p_plate = self.tiles(t, obj)
        x, y, yaw = object_pose_2d(p_plate[:, :2], obj)
        yc = self.object(t)[2]
        return x, y, yc + (yaw - yc + math.pi) % (2 * math.pi) - math.pi  # unwrapped like the command


__all__ = ["SyntheticMotion", "PLATE_CENTRE", "quat_axis", "quat_to_matrix"]
