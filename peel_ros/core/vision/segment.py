"""Plate-frame warp and colour segmentation of the object and its mark.

The frame is warped onto a square grid of the plane z = h of the plate frame (h = the object's top face),
so pixel moments give metric centroids directly. Colour tests use ratios of channels, so a uniformly
darker scene changes nothing; a mono8 frame falls back to intensity relative to the plate background.
"""
from __future__ import annotations

import math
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


def edge_orientation(warped: np.ndarray, obj_mask: np.ndarray, valid: np.ndarray | None = None,
                     sigma_px: float = 2.0, mono: bool = False) -> tuple[float, float]:
    """The object's orientation modulo 90 deg from its edges, and the coherence (0..1).

    Every edge of the tiled object (its staircase outline, the mark's outline, the seams between bent
    tiles) is parallel to the object's x or y axis, so the gradient directions theta of a smoothed
    "yellowness" map, averaged as exp(4 i theta) with weight |g|^4, give yaw mod 90 deg, with little
    sensitivity to the parallax of lifted parts (a scaling about the camera's foot keeps directions).
    """
    x, y, w, h = cv2.boundingRect(obj_mask)
    if w < 4 or h < 4:
        return float("nan"), 0.0
    m = int(math.ceil(3 * sigma_px)) + 2
    x0, y0 = max(0, x - m), max(0, y - m)
    x1, y1 = min(warped.shape[1], x + w + m), min(warped.shape[0], y + h + m)
    sub = warped[y0:y1, x0:x1]
    if mono:  # darker than the plate background
        g = sub if sub.ndim == 2 else sub[:, :, 0]
        f = cv2.subtract(np.full_like(g, int(np.percentile(g, 95))), g)
    else:
        f = cv2.subtract(cv2.min(sub[:, :, 0], sub[:, :, 1]), sub[:, :, 2])  # saturating: >= 0
    if valid is not None:  # never the fiducials' edges (aligned with the plate, not the object)
        f = f * valid[y0:y1, x0:x1]
    f = f.astype(np.float32)
    if sigma_px > 0:
        f = cv2.GaussianBlur(f, (0, 0), sigma_px)
    gx = cv2.Sobel(f, cv2.CV_32F, 1, 0, ksize=3)
    gy = -cv2.Sobel(f, cv2.CV_32F, 0, 1, ksize=3)  # warp rows grow towards -y
    # (gx + i gy)^4 = |g|^4 exp(4 i theta): weight |g|^4 (strong edges), no division needed
    a = gx * gx
    gy2 = gy * gy
    m2 = a + gy2
    a -= gy2                # Re (g^2)
    b = gx * gy
    b *= 2.0                # Im (g^2)
    zr = float(np.dot(a.ravel(), a.ravel()) - np.dot(b.ravel(), b.ravel()))
    zi = 2.0 * float(np.dot(a.ravel(), b.ravel()))
    tot = float(np.dot(m2.ravel(), m2.ravel()))
    if tot <= 0:
        return float("nan"), 0.0
    return math.atan2(zi, zr) / 4.0, math.hypot(zr, zi) / tot


__all__ = ["Blob", "PlateWarp", "segment_rgb", "segment_mono", "edge_orientation"]
