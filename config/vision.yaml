# Vision estimator (peel_ros.core.vision.config.VisionConfig); see docs/vision.md.
board:                      # ArUco board printed on the plate's top face (one marker per corner)
  dictionary: DICT_4X4_50
  ids: [0, 1, 2, 3]         # quadrants (+x,+y), (-x,+y), (-x,-y), (+x,-y) of the plate frame
  marker_mm: 18.0
  margin_mm: 1.0            # marker's outer edges from the plate's edges
  plate_mm: 100.0
  plate_thickness_mm: 5.0
  background_gray: 235
object_name: cheese         # config/objects/<name>.yaml: tile layout and mark
detect_scale: 0.5           # ArUco detection on a downscaled frame; corners refined at full size
roi_margin_px: 40           # tracking: search the previous plate's bounding box + margin first
min_markers: 1
max_reproj_px: 2.0          # plate pose rejected above this RMS reprojection error (inliers)
warp_mm_per_px: 0.5         # plate-frame warp grid for segmentation
warp_half_mm: 48.0
min_value: 50               # pixels darker than this (max channel) are never object
yellow_blue_ratio: 0.70     # object (yellow): B < ratio * min(R, G)
red_green_ratio: 0.55       # mark (red): G, B < ratio * R
min_area_ratio: 0.6         # object area / layout area accepted range (confidence falls outside)
max_area_ratio: 1.5
min_mark_area_ratio: 0.35
max_mark_area_ratio: 2.0
parallax_correction: true   # remove the centroid bias of the object's visible side walls
edge_yaw: true              # fine yaw from the tile edges (mod 90 deg); the mark picks the quadrant
edge_sigma_px: 2.0
min_edge_coherence: 0.2     # below: yaw from the mark alone
omega_window_s: 1.0         # omega_B = slope of a robust line fit over this window
omega_min_samples: 8
max_gap_s: 0.25             # a longer gap without the object breaks the yaw track
outlier_deg: 8.0
min_confidence: 0.5         # estimates below are not published
