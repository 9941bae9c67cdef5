"""The camera model shared by the simulated camera, the estimator and the tools (no rclpy).

Pinhole model in OpenCV's convention (pixel centres at integer coordinates, u right, v down; the
"camera_optical" frame has z forward, x right, y down). ``CameraConfig`` (config/camera.yaml) gives the
pose (world position, look-at point, up vector) and the intrinsics (vertical field of view, or
fx/fy/cx/cy). The PyBullet view/projection matrices are built from the same K, so a rendered frame is
exactly consistent with the published camera_info (checked in test_vision_scene.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from peel_ros.config import ConfigError, check, check_positive, config_dir, load_yaml


@dataclass(frozen=True)
class CameraConfig:
    """A world-fixed pinhole camera. Default: 0.21 m above the plate centre looking straight down,
    image +x = world +x, image up = world +y; the 100 mm plate spans ~65 % of the 480 px height."""

    position_m: tuple[float, float, float] = (0.95, 0.0, 0.51)
    look_at_m: tuple[float, float, float] = (0.95, 0.0, 0.30)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    width: int = 640
    height: int = 480
    fov_y_deg: float = 40.0
    # explicit intrinsics (pixels); when null they follow from fov_y_deg (square pixels, centred)
    fx: Optional[float] = None
    fy: Optional[float] = None
    cx: Optional[float] = None
    cy: Optional[float] = None
    rate_hz: float = 60.0
    near_m: float = 0.02
    far_m: float = 3.0
    frame_id: str = "camera_optical"

    def __post_init__(self) -> None:
        check(isinstance(self.width, int) and 16 <= self.width <= 8192, "CameraConfig.width", "must be 16..8192")
        check(isinstance(self.height, int) and 16 <= self.height <= 8192, "CameraConfig.height", "must be 16..8192")
        check_positive(self, "fov_y_deg", "rate_hz", "near_m", "far_m")
        check(self.fov_y_deg < 170, "CameraConfig.fov_y_deg", "must be < 170 deg")
        check(self.near_m < self.far_m, "CameraConfig.near_m", "must be < far_m")
        for n in ("fx", "fy", "cx", "cy"):
            v = getattr(self, n)
            check(v is None or (math.isfinite(v) and (v > 0 or n in ("cx", "cy"))), f"CameraConfig.{n}",
                  f"must be null or a finite number (> 0 for focal lengths), got {v!r}")
        f = np.subtract(self.look_at_m, self.position_m)
        check(np.linalg.norm(f) > 1e-6, "CameraConfig.look_at_m", "must differ from position_m")
        check(np.linalg.norm(np.cross(f, self.up)) > 1e-6 * np.linalg.norm(f) * max(np.linalg.norm(self.up), 1e-12),
              "CameraConfig.up", "must not be parallel to the viewing direction (or zero)")
        check(bool(self.frame_id), "CameraConfig.frame_id", "must not be empty")

    # ---- intrinsics -------------------------------------------------------------------------------
    @property
    def K(self) -> np.ndarray:
        """3x3 intrinsic matrix (OpenCV convention)."""
        f_fov = (self.height / 2.0) / math.tan(math.radians(self.fov_y_deg) / 2.0)
        fx = self.fx if self.fx is not None else f_fov
        fy = self.fy if self.fy is not None else f_fov
        cx = self.cx if self.cx is not None else (self.width - 1) / 2.0
        cy = self.cy if self.cy is not None else (self.height - 1) / 2.0
        return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])

    # ---- extrinsics -------------------------------------------------------------------------------
    def world_T_optical(self) -> tuple[np.ndarray, np.ndarray]:
        """(R, t): the camera_optical frame in world (columns of R = optical x, y, z in world)."""
        eye = np.asarray(self.position_m, float)
        z = np.asarray(self.look_at_m, float) - eye
        z /= np.linalg.norm(z)
        x = np.cross(z, np.asarray(self.up, float))
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        return np.column_stack([x, y, z]), eye

    def project(self, pts_world: np.ndarray) -> np.ndarray:
        """(N, 3) world points -> (N, 2) pixels (u, v)."""
        R, t = self.world_T_optical()
        pc = (np.asarray(pts_world, float).reshape(-1, 3) - t) @ R
        uv = pc @ self.K.T
        return uv[:, :2] / uv[:, 2:3]

    # ---- PyBullet ---------------------------------------------------------------------------------
    def view_matrix(self) -> list[float]:
        """PyBullet/OpenGL view matrix (column-major 16 floats), same as computeViewMatrix(eye, target, up)."""
        R, eye = self.world_T_optical()
        # OpenGL eye frame: x right, y up, z backwards = optical (x, -y, -z)
        Rgl = np.column_stack([R[:, 0], -R[:, 1], -R[:, 2]])
        M = np.eye(4)
        M[:3, :3] = Rgl.T
        M[:3, 3] = -Rgl.T @ eye
        return [float(v) for v in M.T.reshape(-1)]

    def projection_matrix(self) -> list[float]:
        """PyBullet projection matrix (column-major) for K, width, height, near, far (TinyRenderer pixel convention)."""
        K, W, H, n, f = self.K, self.width, self.height, self.near_m, self.far_m
        P = np.zeros((4, 4))
        # PyBullet's TinyRenderer samples pixel i (counted from the left / from the bottom) at
        # NDC 2 i / N - 1, not at the pixel centre 2 (i + 0.5) / N - 1: the half-pixel terms below make
        # the rendered frame agree with K in OpenCV's convention (measured in test_vision_scene.py).
        P[0, 0] = 2 * K[0, 0] / W
        P[0, 2] = 1 - 2 * K[0, 2] / W
        P[1, 1] = 2 * K[1, 1] / H
        P[1, 2] = 2 * (K[1, 2] + 1.0) / H - 1
        P[2, 2] = -(f + n) / (f - n)
        P[2, 3] = -2 * f * n / (f - n)
        P[3, 2] = -1.0
        return [float(v) for v in P.T.reshape(-1)]

    # ---- ROS ----------------------------------------------------------------------------------------
    def camera_info(self) -> dict:
        """sensor_msgs/CameraInfo fields as a plain dict (no distortion, R = I, P = [K | 0])."""
        K = self.K
        P = np.zeros((3, 4))
        P[:, :3] = K
        return {"width": self.width, "height": self.height, "distortion_model": "plumb_bob",
                "d": [0.0] * 5, "k": [float(v) for v in K.reshape(-1)],
                "r": [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0], "p": [float(v) for v in P.reshape(-1)],
                "frame_id": self.frame_id}


def camera_from_info(k: "list[float] | np.ndarray", width: int, height: int,
                     base: CameraConfig | None = None) -> CameraConfig:
    """A CameraConfig with the intrinsics of a camera_info (K row-major); pose from ``base``."""
    K = np.asarray(k, float).reshape(3, 3)
    base = base or CameraConfig()
    if not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ConfigError(f"camera_info: invalid K {K.reshape(-1).tolist()}")
    from dataclasses import replace
    return replace(base, width=int(width), height=int(height), fx=float(K[0, 0]), fy=float(K[1, 1]),
                   cx=float(K[0, 2]), cy=float(K[1, 2]))


def load_camera(path: str | Path | None = None) -> CameraConfig:
    """config/camera.yaml (or ``path``)."""
    return load_yaml(CameraConfig, path or (config_dir() / "camera.yaml"))


__all__ = ["CameraConfig", "camera_from_info", "load_camera"]
