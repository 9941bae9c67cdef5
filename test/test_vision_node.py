"""Topic-level tests of the vision node: real process, isolated DDS domain, rendered frames as input."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytestmark = pytest.mark.ros

FPS = 60.0


@pytest.fixture(scope="module")
def frames():
    from peel_ros.core.vision import load_camera
    from peel_ros.core.vision.synthetic import SyntheticMotion
    from peel_ros.sim.scene import render_run

    cam = load_camera()
    motion = SyntheticMotion(amplitude_deg=16, omega_b_deg_s=300, yaw0_deg=30)
    times = np.arange(24) / FPS
    sharp, _ = render_run(motion, cam, times)
    return cam, motion, times, sharp


def _info_msg(cam, width=None, height=None):
    from sensor_msgs.msg import CameraInfo

    ci = cam.camera_info()
    m = CameraInfo()
    m.width, m.height = width or ci["width"], height or ci["height"]
    m.k, m.d, m.r, m.p = ci["k"], ci["d"], ci["r"], ci["p"]
    m.distortion_model = ci["distortion_model"]
    m.header.frame_id = ci["frame_id"]
    return m


def _image_msg(arr, t, encoding="rgb8"):
    from sensor_msgs.msg import Image

    m = Image()
    ns = int(round(t * 1e9))
    m.header.stamp.sec, m.header.stamp.nanosec = 100 + ns // 10**9, ns % 10**9
    m.header.frame_id = "camera_optical"
    m.height, m.width = arr.shape[:2]
    m.encoding = encoding
    m.step = arr.shape[1] * (arr.shape[2] if arr.ndim == 3 else 1)
    m.data = np.ascontiguousarray(arr).tobytes()
    return m


@pytest.fixture
def vision(ros, tmp_path):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import CameraInfo, Image

    # a short omega window so that 24 frames give a confident omega_B
    cfg = tmp_path / "vision.yaml"
    cfg.write_text("omega_window_s: 0.25\nomega_min_samples: 6\n")
    proc = ros.launch("vision", params={"vision_config": str(cfg), "queue_size": 4, "diagnostics_period_s": 0.2})
    qos = QoSProfile(depth=30, reliability=ReliabilityPolicy.RELIABLE)
    pub_img = ros.publisher(Image, "/camera/image_raw", qos)
    pub_info = ros.publisher(CameraInfo, "/camera/camera_info", 5)
    ros.wait_for_subscriber(pub_img, timeout=20.0)
    ros.wait_for_subscriber(pub_info, timeout=5.0)
    return proc, pub_img, pub_info


def _collect(ros):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped, TwistStamped

    return (ros.collect(PoseStamped, "/peel/object_pose"), ros.collect(TwistStamped, "/peel/object_velocity"),
            ros.collect(DiagnosticArray, "/diagnostics"))


def _diag_values(diags):
    _, msg = diags[-1]
    st = [s for s in msg.status if s.name.startswith("vision")][-1]
    return st, {kv.key: kv.value for kv in st.values}


def test_node_estimates_pose_and_omega(ros, vision, frames):
    cam, motion, times, sharp = frames
    proc, pub_img, pub_info = vision
    poses, vels, diags = _collect(ros)
    for topic in ("/peel/object_pose", "/peel/object_velocity"):
        ros.wait_for_publisher(topic, timeout=10.0)  # every estimate comes within ~1 s of the frames
    for f, t in zip(sharp, times):
        pub_info.publish(_info_msg(cam))
        pub_img.publish(_image_msg(f, t))
        ros.spin_for(1.0 / 30)
    ros.spin_until(lambda: len(poses) >= 18 and len(vels) >= 3, timeout=15.0, what="poses and velocities")
    assert proc.alive()
    errs = []
    for _, m in poses:
        t = m.header.stamp.sec - 100 + m.header.stamp.nanosec * 1e-9
        gx, gy, gyaw = motion.truth(t)
        assert m.header.frame_id == "plate"
        yaw = 2 * math.atan2(m.pose.orientation.z, m.pose.orientation.w)
        errs.append((math.hypot(m.pose.position.x - gx, m.pose.position.y - gy) * 1e3,
                     abs(math.degrees((yaw - gyaw + math.pi) % (2 * math.pi) - math.pi))))
    errs = np.array(errs)
    assert errs[:, 0].max() < 1.0, f"centre errors (mm) {errs[:, 0]}"
    assert errs[:, 1].max() < 2.0, f"yaw errors (deg) {errs[:, 1]}"
    w = np.array([m.twist.angular.z for _, m in vels])
    assert np.all(np.abs(w - math.radians(300)) < 0.05 * math.radians(300)), np.degrees(w)
    ros.spin_until(lambda: len(diags) > 0, timeout=5.0, what="diagnostics")
    st, vals = _diag_values(diags)
    assert float(vals["frames_processed"]) >= 18
    assert math.isfinite(float(vals["latency_ms_mean"])) or len(diags) > 1


def test_node_rejects_bad_frames_without_inventing(ros, vision, frames):
    cam, motion, times, sharp = frames
    proc, pub_img, pub_info = vision
    poses, vels, diags = _collect(ros)
    pub_info.publish(_info_msg(cam))
    ros.spin_for(0.2)
    rng = np.random.default_rng(0)
    good = sharp[0]
    bad = []
    bad.append(_image_msg(good[:, :, 0].copy(), 0.0, "rgb8"))                 # data shorter than step*height
    m = _image_msg(good, 0.0)
    m.encoding = "rgba8"                                                      # unsupported encoding
    bad.append(m)
    m = _image_msg(good, 0.0)
    m.step = 10                                                               # step < width*channels
    bad.append(m)
    bad.append(_image_msg(good[::2, ::2].copy(), 0.0))                        # size disagrees with camera_info
    bad.append(_image_msg(np.zeros((0, 0, 3), np.uint8), 0.0))               # empty
    bad.append(_image_msg(rng.integers(0, 256, good.shape, dtype=np.uint8), 0.01))  # noise: no plate
    bad.append(_image_msg(np.full_like(good, 200), 0.02))                     # blank: no plate

    def handled(v=None):
        """Frames the node has accounted for: refused in its callback, processed without an estimate, dropped."""
        if v is None:
            if not diags:
                return 0
            _, v = _diag_values(diags)
        return sum(int(v.get(k, 0)) for k in ("rejected", "no_plate", "unreliable", "not_confident", "dropped_queue"))

    ros.wait_for_publisher("/diagnostics", timeout=10.0)
    ros.spin_until(lambda: bool(diags), timeout=10.0, what="a first /diagnostics from the vision node")
    # one frame at a time, each waited for: a burst can overflow the subscription's keep-last history on a loaded
    # machine, and this test is about what the node does with each bad frame, not about throughput
    for k, b in enumerate(bad):
        pub_img.publish(b)
        ros.spin_until(lambda: handled() >= k + 1, timeout=10.0, what=f"the node to account for bad frame {k}")
    # a camera_info with garbage must be rejected too, and not replace the good intrinsics
    badinfo = _info_msg(cam)
    badinfo.k = [float("nan")] * 9
    pub_info.publish(badinfo)
    ros.spin_until(lambda: handled() >= len(bad) + 1, timeout=10.0, what="the node to reject the bad camera_info")
    assert proc.alive(), proc.output()[-2000:]
    assert poses == [] and vels == [], "an estimate was published from bad frames"
    _, v = _diag_values(diags)
    assert int(v.get("rejected", 0)) == 6 and int(v.get("no_plate", 0)) == 2, v
    st, vals = _diag_values(diags)
    assert int(vals["rejected_image"]) >= 5 and int(vals["rejected_camera_info"]) >= 1
    # still works afterwards
    pub_img.publish(_image_msg(sharp[3], times[3] + 0.5))
    ros.spin_until(lambda: len(poses) >= 1, timeout=5.0, what="a pose after the bad frames")
    gx, gy, _ = motion.truth(times[3])
    _, m = poses[-1]
    assert math.hypot(m.pose.position.x - gx, m.pose.position.y - gy) < 1e-3
    assert "rejected" in proc.output() or "no estimate" in proc.output()
