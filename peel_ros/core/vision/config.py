"""Vision configuration (config/vision.yaml): the fiducial board on the plate and the estimator's knobs."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from peel_ros.config import check, check_positive, config_dir, load_yaml


@dataclass(frozen=True)
class BoardConfig:
    """ArUco markers printed on the plate's top face, one per corner.

    Marker ``ids[k]`` sits in plate quadrant k: 0 (+x,+y), 1 (-x,+y), 2 (-x,-y), 3 (+x,-y), its outer
    edges ``margin_mm`` inside the plate's edges; its top edge (ArUco corners 0-1) faces plate +y.
    """

    dictionary: str = "DICT_4X4_50"
    ids: tuple[int, int, int, int] = (0, 1, 2, 3)
    marker_mm: float = 18.0
    margin_mm: float = 1.0
    plate_mm: float = 100.0
    plate_thickness_mm: float = 5.0
    background_gray: int = 235

    def __post_init__(self) -> None:
        check_positive(self, "marker_mm", "plate_mm", "plate_thickness_mm")
        check_positive(self, "margin_mm", allow_zero=True)
        check(2 * (self.marker_mm + self.margin_mm) < self.plate_mm, "BoardConfig.marker_mm",
              "two markers and margins must fit on the plate")
        check(len(set(self.ids)) == 4 and all(0 <= i < 50 for i in self.ids), "BoardConfig.ids",
              "need 4 distinct ids in 0..49")
        check(self.dictionary.startswith("DICT_"), "BoardConfig.dictionary", "an OpenCV aruco DICT_* name")
        check(0 <= self.background_gray <= 255, "BoardConfig.background_gray", "must be 0..255")


@dataclass(frozen=True)
class VisionConfig:
    """Estimator parameters (peel_ros.core.vision.estimator)."""

    board: BoardConfig = field(default_factory=BoardConfig)
    object_name: str = "cheese"          # config/objects/<name>.yaml: tile layout and mark
    # plate detection
    detect_scale: float = 0.5            # ArUco detection on a downscaled frame, corners refined at full size
    roi_margin_px: int = 40              # tracking: detect only in the previous plate's bounding box + margin
    min_markers: int = 1
    max_reproj_px: float = 2.0           # plate pose rejected above this RMS reprojection error
    # plate-frame warp used for segmentation
    warp_mm_per_px: float = 0.5
    warp_half_mm: float = 48.0           # warp the square |x|,|y| <= this (inside the markers' quiet zone)
    # colour segmentation (ratios, so that a darker scene does not matter): object = yellow or mark
    min_value: int = 50                  # ignore pixels darker than this (max of R,G,B)
    yellow_blue_ratio: float = 0.70      # yellow: B < ratio * min(R, G)
    red_green_ratio: float = 0.55        # mark: G < ratio * R and B < ratio * R
    # sanity limits -> confidence
    min_area_ratio: float = 0.6          # object area / layout area
    max_area_ratio: float = 1.5
    min_mark_area_ratio: float = 0.35
    max_mark_area_ratio: float = 2.0
    parallax_correction: bool = True     # remove the visible side walls' bias from the centroid
    edge_yaw: bool = True                # fine yaw from the tile edges (mod 90 deg), quadrant from the mark
    edge_sigma_px: float = 2.0           # smoothing of the edge map (warp pixels)
    min_edge_coherence: float = 0.2      # below: yaw from the mark alone
    # omega filter
    omega_window_s: float = 1.0
    omega_min_samples: int = 8
    max_gap_s: float = 0.25              # longer gaps break the yaw track (turns may be lost)
    outlier_deg: float = 8.0             # residuals above max(this, 4 MAD) are rejected in the fit
    min_confidence: float = 0.5          # estimates below are not published

    def __post_init__(self) -> None:
        check(0.1 <= self.detect_scale <= 1.0, "VisionConfig.detect_scale", "must be in [0.1, 1]")
        check(self.roi_margin_px >= 0, "VisionConfig.roi_margin_px", "must be >= 0")
        check(1 <= self.min_markers <= 4, "VisionConfig.min_markers", "must be 1..4")
        check_positive(self, "max_reproj_px", "warp_mm_per_px", "warp_half_mm", "yellow_blue_ratio",
                       "red_green_ratio", "min_area_ratio", "max_area_ratio", "min_mark_area_ratio",
                       "max_mark_area_ratio", "omega_window_s", "max_gap_s", "outlier_deg")
        check(self.min_area_ratio < self.max_area_ratio, "VisionConfig.min_area_ratio", "must be < max_area_ratio")
        check(self.min_mark_area_ratio < self.max_mark_area_ratio, "VisionConfig.min_mark_area_ratio",
              "must be < max_mark_area_ratio")
        check_positive(self, "edge_sigma_px", "min_edge_coherence", allow_zero=True)
        check(self.min_edge_coherence <= 1.0, "VisionConfig.min_edge_coherence", "must be <= 1")
        check(self.omega_min_samples >= 3, "VisionConfig.omega_min_samples", "must be >= 3")
        check(0.0 <= self.min_confidence <= 1.0, "VisionConfig.min_confidence", "must be in [0, 1]")
        check(0 <= self.min_value <= 255, "VisionConfig.min_value", "must be 0..255")


def load_vision(path: str | Path | None = None) -> VisionConfig:
    return load_yaml(VisionConfig, path or (config_dir() / "vision.yaml"))


__all__ = ["BoardConfig", "VisionConfig", "load_vision"]
