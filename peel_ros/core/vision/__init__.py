"""Vision: plate pose from the ArUco board, object centre/yaw from colour segmentation, omega_B (no rclpy)."""
from peel_ros.core.vision.camera import CameraConfig, camera_from_info, load_camera
from peel_ros.core.vision.config import BoardConfig, VisionConfig, load_vision
from peel_ros.core.vision.estimator import ENCODINGS, FrameEstimate, VisionEstimator

__all__ = ["CameraConfig", "camera_from_info", "load_camera", "BoardConfig", "VisionConfig", "load_vision",
           "VisionEstimator", "FrameEstimate", "ENCODINGS"]
