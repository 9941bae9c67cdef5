"""Object pose (centre, yaw in the plate frame) and omega_B from camera frames.

Per frame: plate pose from the ArUco board (fiducials.PlateDetector) -> warp of the plate region onto
the plane of the object's top face -> colour segmentation -> image moments: the object's centroid and
the mark's centroid; yaw = direction from the object centre to the mark centroid minus its direction in
the layout (peel_ros.core.physics.layout). A flat object's top face is exact under this warp; its visible side
walls add a band on the side facing the camera, whose centroid bias (half the walls' parallax shift, for
a convex outline) is removed. The yaw is unwrapped and omega_B estimated by omega.OmegaFilter.

Nothing is invented: a frame that fails a check returns ``ok=False`` with a reason and confidence 0.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import cv2
import numpy as np

from peel_ros.core.physics.layout import tile_layout
from peel_ros.core.physics.params import ObjectConfig
from peel_ros.core.vision.config import VisionConfig
from peel_ros.core.vision.fiducials import PlateDetector
from peel_ros.core.vision.omega import OmegaFilter, wrap_pi
from peel_ros.core.vision.segment import PlateWarp, edge_orientation, segment_mono, segment_rgb

NAN = float("nan")
ENCODINGS = ("rgb8", "bgr8", "mono8")


@dataclass
class FrameEstimate:
    """One frame's result. Angles in rad, lengths in m (plate frame), SI throughout."""

    t: float
    ok: bool                     # pose valid (confidence >= min_confidence)
    reason: str                  # "ok" or why not
    x: float = NAN
    y: float = NAN
    yaw: float = NAN             # wrapped, [-pi, pi)
    yaw_unwrapped: float = NAN
    confidence: float = 0.0
    omega: float = NAN           # omega_B, rad/s (windowed fit)
    omega_confidence: float = 0.0
    n_markers: int = 0
    reproj_px: float = NAN
    area_ratio: float = NAN
    mark_ratio: float = NAN
    track_reset: bool = False
    plate_R: np.ndarray | None = None
    plate_t: np.ndarray | None = None
    timings_ms: dict = field(default_factory=dict)


def _band(v: float, lo: float, hi: float, soft: float = 0.15) -> float:
    """1 inside [lo, hi], falling linearly to 0 over a relative ``soft`` outside."""
    if not math.isfinite(v):
        return 0.0
    if v < lo:
        return max(0.0, 1.0 - (lo - v) / (soft * lo))
    if v > hi:
        return max(0.0, 1.0 - (v - hi) / (soft * hi))
    return 1.0


def _segment(r: float, a: float) -> tuple[float, float]:
    """Circular segment beyond a chord at signed distance a from the centre: (area, centroid distance)."""
    a = min(max(a, -r), r)
    h2 = max(r * r - a * a, 0.0)
    area = r * r * math.acos(a / r) - a * math.sqrt(h2)
    return area, (2.0 / 3.0) * h2 ** 1.5 / area if area > 0 else r


def wall_bias(cx: float, cy: float, r: float, C: np.ndarray, h: float) -> tuple[float, float]:
    """Centroid shift of the silhouette of a slab (top face: disk (c, r) at height h) seen from C.

    On the plane of the top face, the slab's silhouette is the top disk together with the bottom face's
    image, the disk scaled by (1 - h / C_z) about C's foot; their walls show only where the foot lies
    outside the object (the plate tilted beyond ~11 deg with the default camera). Returns the offset of
    the union's centroid from c (exact for two disks; the thin hull sliver between them is neglected).
    """
    if C[2] <= h:
        return 0.0, 0.0
    lam = h / C[2]
    c1 = np.array([cx, cy])
    c2 = C[:2] + (1 - lam) * (c1 - C[:2])
    r2 = (1 - lam) * r
    d = float(np.hypot(*(c2 - c1)))
    if d + r2 <= r or d < 1e-12:
        return 0.0, 0.0
    u = (c2 - c1) / d
    a1 = (d * d + r * r - r2 * r2) / (2 * d)
    s1, g1 = _segment(r, a1)
    s2, g2 = _segment(r2, d - a1)
    al = s1 + s2
    xl = (s1 * g1 + s2 * (d - g2)) / al if al > 0 else 0.0
    A1, A2 = math.pi * r * r, math.pi * r2 * r2
    xu = (A2 * d - al * xl) / (A1 + A2 - al)
    return float(xu * u[0]), float(xu * u[1])


class VisionEstimator:
    """Stateful per-camera estimator. ``process(image, t)`` -> FrameEstimate."""

    def __init__(self, K: np.ndarray, width: int, height: int, cfg: VisionConfig | None = None,
                 obj: ObjectConfig | None = None, dist: np.ndarray | None = None):
        self.cfg = cfg or VisionConfig()
        self.obj = obj or ObjectConfig()
        self.K = np.asarray(K, float).reshape(3, 3)
        if not np.all(np.isfinite(self.K)) or self.K[0, 0] <= 0 or self.K[1, 1] <= 0:
            raise ValueError(f"VisionEstimator: invalid camera matrix {self.K.reshape(-1).tolist()}")
        self.width, self.height = int(width), int(height)
        # lens distortion (OpenCV plumb_bob / rational): frames are undistorted first (precomputed maps)
        self._maps = None
        if dist is not None and np.any(np.asarray(dist, float) != 0):
            d = np.asarray(dist, float).reshape(-1)
            if not np.all(np.isfinite(d)):
                raise ValueError("VisionEstimator: distortion coefficients contain NaN/inf")
            self._maps = cv2.initUndistortRectifyMap(self.K, d, None, self.K, (self.width, self.height),
                                                     cv2.CV_16SC2)
        self.detector = PlateDetector(self.cfg.board, self.K, self.cfg.detect_scale, self.cfg.roi_margin_px)
        self.warp = PlateWarp(self.cfg, self.cfg.board)
        xy, is_mark = tile_layout(self.obj)
        if not is_mark.any():
            raise ValueError(f"ObjectConfig.mark_tiles is empty for {self.obj.name}: yaw is not observable")
        self.area_ref = len(xy) * self.obj.tile_m ** 2
        self.r_eq = math.sqrt(self.area_ref / math.pi)  # the outline as a disk of the same area
        self.mark_area_ref = int(is_mark.sum()) * self.obj.tile_m ** 2
        mref = xy[is_mark].mean(axis=0)
        self.mark_ref_angle = math.atan2(mref[1], mref[0])
        self.mark_ref_dist = float(np.hypot(*mref))
        if self.mark_ref_dist < 0.5 * self.obj.tile_m:
            raise ValueError("ObjectConfig.mark_tiles: the mark's centroid is at the object centre; yaw is "
                             "not observable from it")
        self.omega = OmegaFilter(self.cfg.omega_window_s, self.cfg.omega_min_samples, self.cfg.max_gap_s,
                                 math.radians(self.cfg.outlier_deg))
        self._roi: tuple[int, int, int, int] | None = None
        self.last_warp: np.ndarray | None = None

    def reset(self) -> None:
        self.omega.reset()
        self._roi = None

    def _fail(self, t: float, reason: str, timings: dict, **kw) -> FrameEstimate:
        self.omega.miss(t)
        est = self.omega.estimate
        return FrameEstimate(t, False, reason, omega=est.omega_rad_s, omega_confidence=est.confidence,
                             timings_ms=timings, **kw)

    def process(self, image: np.ndarray, t: float, encoding: str = "rgb8") -> FrameEstimate:
        t0 = time.perf_counter()
        tm: dict = {}
        if encoding not in ENCODINGS:
            return self._fail(t, f"unsupported encoding {encoding!r} (supported: {', '.join(ENCODINGS)})", tm)
        img = np.asarray(image)
        want = (self.height, self.width) if encoding == "mono8" else (self.height, self.width, 3)
        if img.dtype != np.uint8 or img.shape != want:
            return self._fail(t, f"frame {img.shape} {img.dtype} does not match the camera "
                                 f"({want} uint8, {encoding})", tm)
        if self._maps is not None:
            img = cv2.remap(img, self._maps[0], self._maps[1], cv2.INTER_LINEAR)
        if encoding == "mono8":
            gray = img
        else:
            gray = cv2.cvtColor(img, cv2.COLOR_RGB2GRAY if encoding == "rgb8" else cv2.COLOR_BGR2GRAY)
        plate = self.detector.detect(gray, self._roi)
        t1 = time.perf_counter()
        tm["plate"] = (t1 - t0) * 1e3
        if plate is None:
            self._roi = None
            return self._fail(t, "no plate: no fiducial marker found", tm)
        common = dict(n_markers=plate.n_markers, reproj_px=plate.reproj_rms_px, plate_R=plate.R, plate_t=plate.t)
        if plate.n_markers < self.cfg.min_markers or plate.reproj_rms_px > self.cfg.max_reproj_px:
            self._roi = None
            return self._fail(t, f"plate unreliable: {plate.n_markers} markers, reprojection "
                                 f"{plate.reproj_rms_px:.2f} px", tm, **common)
        self._roi = plate.bbox
        h = self.obj.thickness_m
        M = self.warp.homography(self.K, plate.R, plate.t, h)
        w = self.warp.warp(img, M)
        if encoding == "bgr8":
            w = w[:, :, ::-1]
        self.last_warp = w
        t2 = time.perf_counter()
        tm["warp"] = (t2 - t1) * 1e3
        if encoding == "mono8":
            objm, markm = segment_mono(w, self.warp.valid, self.cfg)
        else:
            objm, markm = segment_rgb(w, self.warp.valid, self.cfg)
        ob = self.warp.blob(objm)
        mb = self.warp.blob(markm)
        t3 = time.perf_counter()
        tm["segment"] = (t3 - t2) * 1e3
        area_ratio = ob.area_m2 / self.area_ref
        mark_ratio = mb.area_m2 / self.mark_area_ref
        common.update(area_ratio=area_ratio, mark_ratio=mark_ratio)
        if ob.area_m2 <= 0 or area_ratio < 0.25 * self.cfg.min_area_ratio:
            return self._fail(t, f"object not visible (area {area_ratio:.2f} of expected)", tm, **common)
        if mb.area_m2 <= 0 or mark_ratio < 0.25 * self.cfg.min_mark_area_ratio:
            return self._fail(t, f"mark not visible (area {mark_ratio:.2f} of expected)", tm, **common)
        cx, cy = ob.cx_m, ob.cy_m
        if self.cfg.parallax_correction:
            C = -plate.R.T @ plate.t  # camera centre in the plate frame
            for _ in range(2):
                bx, by = wall_bias(cx, cy, self.r_eq, C, h)
                cx, cy = ob.cx_m - bx, ob.cy_m - by
        dx, dy = mb.cx_m - cx, mb.cy_m - cy
        dist = math.hypot(dx, dy)
        yaw_mark = wrap_pi(math.atan2(dy, dx) - self.mark_ref_angle)
        # fine yaw from the edges (mod 90 deg), the quadrant from the mark
        yaw, agree = yaw_mark, 1.0
        if self.cfg.edge_yaw:
            y4, coh = edge_orientation(w, objm, self.warp.valid, self.cfg.edge_sigma_px, mono=encoding == "mono8")
            if math.isfinite(y4) and coh >= self.cfg.min_edge_coherence:
                k = round((yaw_mark - y4) / (math.pi / 2))
                yaw = wrap_pi(y4 + k * math.pi / 2)
                d = abs(wrap_pi(yaw - yaw_mark))
                agree = 1.0 if d <= math.radians(20) else max(0.5, 1.0 - (d - math.radians(20)) / math.radians(50))
        t4 = time.perf_counter()
        tm["yaw"] = (t4 - t3) * 1e3
        conf = ({4: 1.0, 3: 0.95, 2: 0.85}.get(plate.n_markers, 0.6)
                * max(0.0, 1.0 - (plate.reproj_rms_px / self.cfg.max_reproj_px) ** 2 * 0.5)
                * _band(area_ratio, self.cfg.min_area_ratio, self.cfg.max_area_ratio)
                * _band(mark_ratio, self.cfg.min_mark_area_ratio, self.cfg.max_mark_area_ratio)
                * _band(dist / self.mark_ref_dist, 0.75, 1.25) * agree)
        if conf < self.cfg.min_confidence:
            return self._fail(t, f"unreliable: confidence {conf:.2f} (object area {area_ratio:.2f}, mark area "
                                 f"{mark_ratio:.2f}, mark distance {dist / self.mark_ref_dist:.2f} of expected)",
                              tm, x=cx, y=cy, yaw=yaw, confidence=conf, **common)
        yu, reset = self.omega.update(t, yaw)
        est = self.omega.estimate
        tm["total"] = (time.perf_counter() - t0) * 1e3
        if yu is None:
            return FrameEstimate(t, False, "yaw disagrees with the track (outlier)", cx, cy, yaw, NAN, conf,
                                 est.omega_rad_s, est.confidence, timings_ms=tm, **common)
        return FrameEstimate(t, True, "ok", cx, cy, yaw, yu, conf, est.omega_rad_s, est.confidence,
                             track_reset=reset, timings_ms=tm, **common)


__all__ = ["VisionEstimator", "FrameEstimate", "ENCODINGS"]
