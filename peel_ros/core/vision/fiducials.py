"""The plate's fiducial board (4 ArUco markers) and the plate pose from a camera frame.

Texture convention: image column grows with plate +x, image row grows with plate -y (image top = +y);
the texture covers exactly the plate's top face.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from peel_ros.core.vision.config import BoardConfig

QUADRANTS = ((1, 1), (-1, 1), (-1, -1), (1, -1))


def aruco_dictionary(board: BoardConfig):
    name = board.dictionary
    if not hasattr(cv2.aruco, name):
        raise ValueError(f"BoardConfig.dictionary: unknown OpenCV aruco dictionary {name!r}")
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, name))


def marker_centres_mm(board: BoardConfig) -> np.ndarray:
    """(4, 2) marker centres in the plate frame (mm), in the order of board.ids."""
    c = board.plate_mm / 2 - board.margin_mm - board.marker_mm / 2
    return np.array([(sx * c, sy * c) for sx, sy in QUADRANTS], float)


def marker_corners_plate(board: BoardConfig) -> dict[int, np.ndarray]:
    """id -> (4, 3) corners in the plate frame (m, z = 0) in ArUco order (TL, TR, BR, BL as printed)."""
    s = board.marker_mm / 2
    out = {}
    for mid, (cx, cy) in zip(board.ids, marker_centres_mm(board)):
        pts = np.array([(cx - s, cy + s), (cx + s, cy + s), (cx + s, cy - s), (cx - s, cy - s)])
        out[int(mid)] = np.column_stack([pts * 1e-3, np.zeros(4)])
    return out


def board_texture(board: BoardConfig, px_per_mm: float = 8.0) -> np.ndarray:
    """RGB texture of the plate's top face (square, plate_mm * px_per_mm pixels)."""
    n = int(round(board.plate_mm * px_per_mm))
    img = np.full((n, n), board.background_gray, np.uint8)
    side = int(round(board.marker_mm * px_per_mm))
    d = aruco_dictionary(board)
    for mid, (cx, cy) in zip(board.ids, marker_centres_mm(board)):
        m = cv2.aruco.generateImageMarker(d, int(mid), side)
        col = int(round((cx + board.plate_mm / 2) * px_per_mm - side / 2))
        row = int(round((board.plate_mm / 2 - cy) * px_per_mm - side / 2))
        img[row:row + side, col:col + side] = m
    return np.repeat(img[:, :, None], 3, axis=2)


@dataclass
class PlatePose:
    """Plate pose in the camera optical frame: x_cam = R x_plate + t (m)."""

    R: np.ndarray
    t: np.ndarray
    n_markers: int
    reproj_rms_px: float
    image_corners: np.ndarray    # (4 n, 2) detected corners (full-resolution pixels)
    ids: list                    # marker ids, in the order of image_corners
    bbox: tuple[int, int, int, int]  # x0, y0, x1, y1 of the projected plate (pixels)


class PlateDetector:
    """ArUco detection at reduced resolution (optionally inside a predicted ROI), sub-pixel corner
    refinement at full resolution, then the planar PnP (IPPE) for the plate pose."""

    def __init__(self, board: BoardConfig, K: np.ndarray, detect_scale: float = 0.5, roi_margin_px: int = 40):
        self.board = board
        self.K = np.asarray(K, float)
        self.scale = float(detect_scale)
        self.margin = int(roi_margin_px)
        self.subpix_win_max = 4
        self._last_n = 4
        self._side = 0.0  # last marker side (px, full resolution)
        p = cv2.aruco.DetectorParameters()
        p.adaptiveThreshWinSizeMin = 5
        p.adaptiveThreshWinSizeMax = 15
        p.adaptiveThreshWinSizeStep = 10
        p.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_NONE  # refined below at full resolution
        p.minMarkerPerimeterRate = 0.02
        self._det = cv2.aruco.ArucoDetector(aruco_dictionary(board), p)
        self._obj = marker_corners_plate(board)
        h = board.plate_mm / 2e3
        self._plate_outline = np.array([[-h, -h, 0], [h, -h, 0], [h, h, 0], [-h, h, 0]], float)
        self._term = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 20, 0.01)

    def _detect(self, gray: np.ndarray, x0: int, y0: int):
        # downscale only as far as the markers stay >= ~24 px wide (small frames: full resolution)
        s = min(1.0, max(self.scale, 24.0 / self._side)) if self._side > 0 else self.scale
        if s < 1.0:
            small = cv2.resize(gray, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
        else:
            small = gray
        corners, ids, _ = self._det.detectMarkers(small)
        if ids is None:
            return [], []
        out_c, out_id = [], []
        for c, i in zip(corners, ids.ravel()):
            if int(i) in self._obj:
                # pixel-centre convention: full = (small + 0.5) / s - 0.5
                out_c.append((c.reshape(4, 2) + 0.5) / s - 0.5 + (x0, y0))
                out_id.append(int(i))
        return out_c, out_id

    def detect(self, gray: np.ndarray, roi: tuple[int, int, int, int] | None = None) -> PlatePose | None:
        """Plate pose from a grayscale frame, or None when no marker of the board is found."""
        H, W = gray.shape[:2]
        found = ([], [])
        if roi is not None:
            x0, y0, x1, y1 = roi
            x0, y0 = max(0, x0 - self.margin), max(0, y0 - self.margin)
            x1, y1 = min(W, x1 + self.margin), min(H, y1 + self.margin)
            if x1 - x0 > 32 and y1 - y0 > 32:
                found = self._detect(gray[y0:y1, x0:x1], x0, y0)
        if len(found[1]) < min(4, self._last_n) or not found[1]:  # lost markers in the ROI: whole frame
            full = self._detect(gray, 0, 0)
            if len(full[1]) > len(found[1]):
                found = full
        if not found[1] and self.scale < 1.0:  # perhaps too small for the reduced resolution
            side, self._side = self._side, 1.0
            found = self._detect(gray, 0, 0)
            self._side = side
        corners, ids = found
        self._last_n = len(ids) if ids else 4
        if not ids:
            return None
        img = np.concatenate(corners).astype(np.float32)
        # sub-pixel refinement at full resolution; window scaled to the marker size
        side = float(np.median([np.linalg.norm(c[0] - c[1]) for c in corners]))
        self._side = side
        win = int(max(2, min(self.subpix_win_max, round(side / 12))))
        img = np.ascontiguousarray(img.reshape(-1, 1, 2))
        ok = np.all((img[:, 0, 0] > win + 1) & (img[:, 0, 0] < W - win - 2)
                    & (img[:, 0, 1] > win + 1) & (img[:, 0, 1] < H - win - 2))
        if ok:
            cv2.cornerSubPix(gray, img, (win, win), (-1, -1), self._term)
        img = img.reshape(-1, 2).astype(np.float64)
        obj = np.concatenate([self._obj[i] for i in ids])
        keep = np.ones(len(obj), bool)
        if len(ids) >= 2:
            # corners displaced by a partial occlusion (the object over a marker's inner corner) are
            # outliers of the plate homography: find them with RANSAC, solve on the rest
            _, mask = cv2.findHomography(obj[:, :2], img, cv2.RANSAC, 1.5, maxIters=200, confidence=0.999)
            if mask is not None and mask.sum() >= 6:
                keep = mask.ravel() > 0
        if len(ids) == 1:
            # canonical IPPE_SQUARE order is (-s,+s), (+s,+s), (+s,-s), (-s,-s): ours, about the centre
            ok, rvec, tvec = cv2.solvePnP(obj - obj.mean(axis=0), img, self.K, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)
        else:
            ok, rvec, tvec = cv2.solvePnP(obj[keep], img[keep], self.K, None, flags=cv2.SOLVEPNP_IPPE)
        if not ok:
            return None
        if len(ids) == 1:
            R, _ = cv2.Rodrigues(rvec)
            tvec = tvec - (R @ obj.mean(axis=0)).reshape(3, 1)
        rvec, tvec = cv2.solvePnPRefineLM(obj[keep], img[keep], self.K, None, rvec, tvec)
        R, _ = cv2.Rodrigues(rvec)
        t = tvec.reshape(3)
        if t[2] <= 0:
            return None
        err = np.linalg.norm(self.project(R, t, obj[keep]) - img[keep], axis=1)
        rms = float(np.sqrt(np.mean(err ** 2)))
        out = self.project(R, t, self._plate_outline)
        x0, y0 = np.floor(out.min(axis=0)).astype(int)
        x1, y1 = np.ceil(out.max(axis=0)).astype(int)
        return PlatePose(R, t, len(ids), rms, img, list(ids), (int(x0), int(y0), int(x1), int(y1)))

    def project(self, R: np.ndarray, t: np.ndarray, pts: np.ndarray) -> np.ndarray:
        pc = pts @ R.T + t
        uv = pc @ self.K.T
        return uv[:, :2] / uv[:, 2:3]


__all__ = ["QUADRANTS", "aruco_dictionary", "marker_centres_mm", "marker_corners_plate", "board_texture",
           "PlatePose", "PlateDetector"]
