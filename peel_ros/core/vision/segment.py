"""Plate-frame warp and colour segmentation of the object and its mark.

The frame is warped onto a square grid of the plane z = h of the plate frame (h = the object's top face),
so pixel moments give metric centroids directly. Colour tests use ratios of channels, so a uniformly
darker scene changes nothing; a mono8 frame falls back to intensity relative to the plate background.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from peel_ros.core.vision.config import BoardConfig, VisionConfig
from peel_ros.core.vision.fiducials import marker_centres_mm


@dataclass
class Blob:
    area_m2: float
    cx_m: float
    cy_m: float


class PlateWarp:
    """Warp grid: column j <-> x = x0 + j s, row i <-> y = x0' - i s (image up = plate +y)."""

    def __init__(self, cfg: VisionConfig, board: BoardConfig):
        self.s = cfg.warp_mm_per_px * 1e-3
        self.n = int(round(2 * cfg.warp_half_mm / cfg.warp_mm_per_px))
        half = self.n * self.s / 2
        self.x0 = -half + self.s / 2
        self.y0 = half - self.s / 2
        # grid pixel (j, i, 1) -> plate (x, y, 1)
        self.A = np.array([[self.s, 0, self.x0], [0, -self.s, self.y0], [0, 0, 1.0]])
        # pixels that may hold the object: everything but the fiducial squares (+1 mm)
        jj, ii = np.meshgrid(np.arange(self.n), np.arange(self.n))
        x, y = self.x0 + jj * self.s, self.y0 - ii * self.s
        valid = np.ones((self.n, self.n), bool)
        r = (board.marker_mm / 2 + 1.0) * 1e-3
        for cx, cy in marker_centres_mm(board) * 1e-3:
            valid &= ~((np.abs(x - cx) < r) & (np.abs(y - cy) < r))
        self.valid = valid.astype(np.uint8)

    def homography(self, K: np.ndarray, R: np.ndarray, t: np.ndarray, z: float) -> np.ndarray:
        """3x3 map from warp-grid pixels to image pixels for the plane z of the plate frame."""
        Hp = K @ np.column_stack([R[:, 0], R[:, 1], R[:, 2] * z + t])
        return Hp @ self.A

    def warp(self, img: np.ndarray, M: np.ndarray) -> np.ndarray:
        return cv2.warpPerspective(img, M, (self.n, self.n), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                                   borderMode=cv2.BORDER_CONSTANT, borderValue=0)

    def blob(self, mask: np.ndarray) -> Blob:
        m = cv2.moments(mask, binaryImage=True)
        if m["m00"] <= 0:
            return Blob(0.0, float("nan"), float("nan"))
        j, i = m["m10"] / m["m00"], m["m01"] / m["m00"]
        return Blob(m["m00"] * self.s * self.s, self.x0 + j * self.s, self.y0 - i * self.s)


def segment_rgb(warped: np.ndarray, valid: np.ndarray, cfg: VisionConfig) -> tuple[np.ndarray, np.ndarray]:
    """(object mask, mark mask) as uint8 0/1 from an RGB warp. Object = yellow or mark colour."""
    R, G, B = (warped[:, :, k].astype(np.int16) for k in range(3))
    mn = np.minimum(R, G)
    bright = np.maximum(mn, R) >= cfg.min_value
    yellow = (B * 100 < int(cfg.yellow_blue_ratio * 100) * mn) & (mn - B > 25) & bright
    q = int(cfg.red_green_ratio * 100)
    red = (G * 100 < q * R) & (B * 100 < q * R) & (R - np.maximum(G, B) > 25) & (R >= cfg.min_value)
    mark = (red & (valid > 0)).astype(np.uint8)
    obj = ((yellow | red) & (valid > 0)).astype(np.uint8)
    return obj, mark


def segment_mono(warped: np.ndarray, valid: np.ndarray, cfg: VisionConfig) -> tuple[np.ndarray, np.ndarray]:
    """Intensity fallback for mono8: object darker than the plate background, mark much darker."""
    g = warped if warped.ndim == 2 else warped[:, :, 0]
    v = g[valid > 0]
    bg = float(np.percentile(v, 90)) if v.size else 0.0
    if bg < cfg.min_value:
        z = np.zeros_like(valid)
        return z, z
    obj = ((g < 0.9 * bg) & (g > 0.03 * bg) & (valid > 0)).astype(np.uint8)
    mark = ((g < 0.45 * bg) & (g > 0.03 * bg) & (valid > 0)).astype(np.uint8)
    return obj, mark


__all__ = ["Blob", "PlateWarp", "segment_rgb", "segment_mono"]
