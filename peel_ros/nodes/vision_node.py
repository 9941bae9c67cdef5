"""vision: the object's pose and angular velocity on the plate from camera frames (core.vision.VisionEstimator).

Subscribes  /camera/image_raw (sensor_msgs/Image: rgb8, bgr8 or mono8; others rejected; layout
            (step, size, data length) checked, and the size against the intrinsics in use)
            /camera/camera_info (sensor_msgs/CameraInfo; until one arrives, config/camera.yaml's intrinsics;
            refused unless K, D and the size make a usable camera; same reliability as the images)
Publishes   /peel/object_pose (geometry_msgs/PoseStamped, frame "plate": object centre (m), yaw about z)
            /peel/object_velocity (geometry_msgs/TwistStamped, frame "plate": angular.z = omega_B, rad/s)
            /diagnostics (confidence, rates, latency, queue drops, rejects)

Convention: an estimate is published only when its confidence >= ``min_confidence`` (no covariance is
sent; a missing message means "not known"); stamps are the image's stamp. The image callback only
enqueues into a bounded queue that drops the oldest frame; a worker thread does the estimation, so a
slow frame never blocks the executor and the node always works on recent frames.
"""
from __future__ import annotations

import collections
import math
import threading
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import CameraInfo, Image

from peel_ros.core.physics.params import load_object
from peel_ros.core.vision.camera import load_camera
from peel_ros.core.vision.config import load_vision
from peel_ros.core.vision.estimator import VisionEstimator
from peel_ros.core.vision.image import image_fields_to_array
from peel_ros.nodes.common import (ERROR, OK, WARN, InvalidMessage, ThrottledLog, diag_array, diag_status, spin_node,
                                   valid_stamp_ns)

MAX_SIDE_PX = 16384  # a camera_info larger than this is refused (undistortion maps would not fit in memory)
DIST_SIZES = {"plumb_bob": (5,), "rational_polynomial": (8,), "equidistant": ()}

# name -> (default, description, range or None, read_only)
PARAMS = {
    "camera_config": ("", "camera YAML used until a camera_info arrives (default config/camera.yaml)", None, True),
    "vision_config": ("", "estimator YAML (default config/vision.yaml)", None, True),
    "object": ("", "object variant or YAML (tile layout, mark); default: vision_config's object_name", None, True),
    "queue_size": (2, "frames buffered between the image callback and the worker (oldest dropped)", (1, 100), True),
    "min_confidence": (0.5, "publish only estimates at least this confident", (0.0, 1.0), False),
    "diagnostics_period_s": (1.0, "/diagnostics period (node clock: sim time with use_sim_time)", (0.05, 60.0), False),
    "reliable_image_qos": (True, "subscribe to images and camera_info with RELIABLE QoS (like sim_robot's "
                                 "publisher); false: BEST_EFFORT, for sensor-data publishers (large frames may "
                                 "then be lost)", None, True),
}


def cv2_error():
    import cv2

    return cv2.error


def image_to_array(msg: Image) -> np.ndarray:
    """sensor_msgs/Image -> numpy view (H, W, 3) or (H, W); InvalidMessage when the layout is inconsistent."""
    try:
        return image_fields_to_array(msg.encoding, msg.height, msg.width, msg.step, msg.data)
    except ValueError as e:
        raise InvalidMessage(str(e)) from None


class VisionNode(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("vision", **kwargs)
        for name, (default, desc, rng, ro) in PARAMS.items():
            d = ParameterDescriptor(description=desc, read_only=ro)
            if rng is not None and isinstance(default, float):
                d.floating_point_range = [FloatingPointRange(from_value=rng[0], to_value=rng[1])]
            elif rng is not None and isinstance(default, int):
                d.integer_range = [IntegerRange(from_value=rng[0], to_value=rng[1], step=1)]
            self.declare_parameter(name, default, d)
        p = {n: self.get_parameter(n).value for n in PARAMS}
        self.cfg = load_vision(p["vision_config"] or None)
        self.obj = load_object(p["object"] or self.cfg.object_name)
        self.cam = load_camera(p["camera_config"] or None)
        self.min_confidence = float(p["min_confidence"])
        self.add_on_set_parameters_callback(self._on_params)
        self.log = ThrottledLog(self.get_logger(), 2.0)

        self._lock = threading.Lock()
        self._cv = threading.Condition(self._lock)
        self._queue: collections.deque = collections.deque(maxlen=int(p["queue_size"]))
        self._stop = False
        # intrinsics: (K, D, width, height, source); the worker rebuilds the estimator when they change
        self._intr = (self.cam.K, np.zeros(5), self.cam.width, self.cam.height, "config")
        self._est: VisionEstimator | None = None
        self._est_key = None
        self._pending_est = None
        self._info_key_ok = None
        self.stats = collections.Counter()
        self._lat: collections.deque = collections.deque(maxlen=300)       # receive -> publish, ms
        self._proc_ms: collections.deque = collections.deque(maxlen=300)   # estimator alone, ms
        self._stamps: collections.deque = collections.deque(maxlen=240)
        self._last = None  # last FrameEstimate

        rel = ReliabilityPolicy.RELIABLE if p["reliable_image_qos"] else ReliabilityPolicy.BEST_EFFORT
        img_qos = QoSProfile(depth=max(2, int(p["queue_size"])), reliability=rel, history=HistoryPolicy.KEEP_LAST)
        self.create_subscription(Image, "/camera/image_raw", self._on_image, img_qos)
        self.create_subscription(CameraInfo, "/camera/camera_info", self._on_info,
                                 QoSProfile(depth=10, reliability=rel, history=HistoryPolicy.KEEP_LAST))
        self.pub_pose = self.create_publisher(PoseStamped, "/peel/object_pose", 10)
        self.pub_vel = self.create_publisher(TwistStamped, "/peel/object_velocity", 10)
        self.pub_diag = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._diag_timer = self.create_timer(float(p["diagnostics_period_s"]), self._publish_diag)
        self._worker = threading.Thread(target=self._run, name="vision_worker", daemon=True)
        self._worker.start()
        self.get_logger().info(f"vision: object {self.obj.name}, camera {self.cam.width}x{self.cam.height} "
                               f"(config intrinsics until a camera_info arrives), queue {p['queue_size']}")

    # ---- parameters ---------------------------------------------------------------------------------------
    def _on_params(self, params) -> SetParametersResult:
        for prm in params:
            if prm.name == "min_confidence":
                v = prm.value
                if not isinstance(v, (int, float)) or not (0.0 <= float(v) <= 1.0):
                    return SetParametersResult(successful=False, reason="min_confidence must be in [0, 1]")
            elif prm.name == "diagnostics_period_s":
                v = prm.value
                if not isinstance(v, (int, float)) or not (0.05 <= float(v) <= 60.0):
                    return SetParametersResult(successful=False, reason="diagnostics_period_s must be in [0.05, 60]")
        for prm in params:
            if prm.name == "min_confidence":
                self.min_confidence = float(prm.value)
            elif prm.name == "diagnostics_period_s":
                self.destroy_timer(self._diag_timer)
                self._diag_timer = self.create_timer(float(prm.value), self._publish_diag)
        return SetParametersResult(successful=True)

    # ---- callbacks (executor thread): validate and enqueue only ---------------------------------------------
    def _reject(self, key: str, why: str) -> None:
        self.stats[f"rejected_{key}"] += 1
        self.stats["rejected"] += 1
        self._last_reject = why
        self.log.warn(key, f"vision: rejected {key}: {why}")

    def _on_info(self, msg: CameraInfo) -> None:
        try:
            w, h = int(msg.width), int(msg.height)
            if not (0 < w <= MAX_SIDE_PX and 0 < h <= MAX_SIDE_PX):
                raise InvalidMessage(f"size {w}x{h} (each side must be in 1..{MAX_SIDE_PX})")
            valid_stamp_ns(msg.header.stamp)
            K = np.asarray(msg.k, float).reshape(3, 3)
            if not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0 or K[2, 2] != 1.0:
                raise InvalidMessage(f"invalid K {K.reshape(-1).tolist()}")
            if K[1, 0] != 0 or K[2, 0] != 0 or K[2, 1] != 0:
                raise InvalidMessage(f"K is not upper triangular {K.reshape(-1).tolist()}")
            if not (0 <= K[0, 2] < w and 0 <= K[1, 2] < h):
                raise InvalidMessage(f"principal point ({K[0, 2]:.1f}, {K[1, 2]:.1f}) outside the {w}x{h} image")
            D = np.asarray(msg.d, float).reshape(-1)
            if D.size and not np.all(np.isfinite(D)):
                raise InvalidMessage("distortion contains NaN/inf")
            if D.size and np.any(D != 0):
                sizes = DIST_SIZES.get(msg.distortion_model)
                if not sizes:
                    raise InvalidMessage(f"unsupported distortion model {msg.distortion_model!r} "
                                         "(plumb_bob or rational_polynomial)")
                if D.size not in sizes:
                    raise InvalidMessage(f"{msg.distortion_model} needs {sizes[0]} coefficients, got {D.size}")
            D = D if D.size and np.any(D != 0) else np.zeros(5)
            key = (tuple(np.round(K.reshape(-1), 9)), tuple(np.round(D, 12)), w, h)
            est = None
            if key != self._est_key and key != self._info_key_ok:
                est = VisionEstimator(K, w, h, self.cfg, self.obj, dist=D)  # raises on intrinsics it cannot use
                self._info_key_ok = key
        except (InvalidMessage, ValueError, TypeError, cv2_error()) as e:
            self._reject("camera_info", str(e))
            return
        except Exception as e:  # never a crash
            self._reject("camera_info", f"{type(e).__name__}: {e}")
            return
        self.stats["camera_info_accepted"] += 1
        with self._lock:
            self._intr = (K, D, w, h, "camera_info")
            if est is not None:
                self._pending_est = (key, est)

    def _on_image(self, msg: Image) -> None:
        t_rx = time.perf_counter()
        self.stats["frames_in"] += 1
        try:
            valid_stamp_ns(msg.header.stamp)
            img = image_to_array(msg)
            t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            item = (img.copy(), msg.encoding, t, msg.header.stamp, t_rx)
        except InvalidMessage as e:
            self._reject("image", str(e))
            return
        except Exception as e:  # never a crash
            self._reject("image", f"{type(e).__name__}: {e}")
            return
        with self._cv:
            if len(self._queue) == self._queue.maxlen:
                self.stats["dropped_queue"] += 1
            self._queue.append(item)
            self._cv.notify()

    # ---- worker thread -------------------------------------------------------------------------------------
    def _estimator(self):
        with self._lock:
            K, D, w, h, src = self._intr
            pending, self._pending_est = self._pending_est, None
        key = (tuple(np.round(K.reshape(-1), 9)), tuple(np.round(D, 12)), w, h)
        if pending is not None and pending[0] == key and key != self._est_key:
            self._est, self._est_key = pending[1], key  # built (and so checked) by the camera_info callback
            self._intr_source = src
        if key != self._est_key:
            self._est = VisionEstimator(K, w, h, self.cfg, self.obj, dist=D)
            self._est_key = key
            self._intr_source = src
        return self._est

    def _run(self) -> None:
        while True:
            with self._cv:
                while not self._queue and not self._stop:
                    self._cv.wait(timeout=0.5)
                if self._stop:
                    return
                img, enc, t, stamp, t_rx = self._queue.popleft()
            try:
                self._process(img, enc, t, stamp, t_rx)
            except Exception as e:  # never let one frame kill the worker
                self._reject("processing", f"{type(e).__name__}: {e}")

    def _process(self, img, enc, t, stamp, t_rx) -> None:
        est = self._estimator()
        if img.shape[:2] != (est.height, est.width):
            self._reject("image", f"image is {img.shape[1]}x{img.shape[0]} but the camera_info/config says "
                                  f"{est.width}x{est.height}")
            return
        t0 = time.perf_counter()
        e = est.process(img, t, enc)
        self._proc_ms.append((time.perf_counter() - t0) * 1e3)
        self.stats["frames_processed"] += 1
        self._stamps.append(t)
        self._last = e
        if e.track_reset:
            self.stats["track_resets"] += 1
        published = False
        if e.ok and e.confidence >= self.min_confidence:
            m = PoseStamped()
            m.header.stamp = stamp
            m.header.frame_id = "plate"
            m.pose.position.x, m.pose.position.y = float(e.x), float(e.y)
            m.pose.position.z = float(self.obj.thickness_m)
            m.pose.orientation.z, m.pose.orientation.w = math.sin(e.yaw / 2), math.cos(e.yaw / 2)
            self.pub_pose.publish(m)
            published = True
            self.stats["poses_published"] += 1
        else:
            self.stats["not_confident"] += 1
            key = "no_plate" if e.reason.startswith("no plate") else "unreliable"
            self.stats[key] += 1
            self.log.warn(key, f"vision: no estimate at t={t:.3f}: {e.reason}")
        if math.isfinite(e.omega) and e.omega_confidence >= self.min_confidence:
            v = TwistStamped()
            v.header.stamp = stamp
            v.header.frame_id = "plate"
            v.twist.angular.z = float(e.omega)
            self.pub_vel.publish(v)
            self.stats["velocities_published"] += 1
        if published:
            self._lat.append((time.perf_counter() - t_rx) * 1e3)

    # ---- diagnostics ---------------------------------------------------------------------------------------
    def _publish_diag(self) -> None:
        lat, pm = list(self._lat), list(self._proc_ms)
        st = list(self._stamps)
        rate = (len(st) - 1) / (st[-1] - st[0]) if len(st) >= 2 and st[-1] > st[0] else 0.0
        e = self._last
        vals = {
            "confidence": e.confidence if e else 0.0,
            "omega_confidence": e.omega_confidence if e else 0.0,
            "omega_B_rad_s": e.omega if e and math.isfinite(e.omega) else "n/a",
            "n_markers": e.n_markers if e else 0,
            "rate_hz": rate,
            "latency_ms_mean": float(np.mean(lat)) if lat else "n/a",   # last <= 300 published frames
            "latency_ms_max": float(np.max(lat)) if lat else "n/a",
            "estimator_ms_mean": float(np.mean(pm)) if pm else "n/a",
            "callback_errors": getattr(self, "callback_errors", 0),
            "intrinsics": getattr(self, "_intr_source", self._intr[4]),
            **{k: v for k, v in sorted(self.stats.items())},
        }
        if e is None:
            level, message = WARN, "no frame processed yet"
        elif e.ok:
            level, message = OK, f"tracking (confidence {e.confidence:.2f})"
        else:
            level, message = (ERROR if e.reason.startswith("no plate") else WARN), e.reason
        if self.stats.get("rejected") and getattr(self, "_last_reject", None):
            vals["last_reject"] = self._last_reject
        self.pub_diag.publish(diag_array(self, [diag_status("vision: object pose", level, message, vals,
                                                            hardware_id="camera")]))

    def on_shutdown(self) -> None:
        with self._cv:
            self._stop = True
            self._cv.notify_all()
        self._worker.join(timeout=2.0)


def main(args=None) -> int:
    return spin_node(VisionNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
