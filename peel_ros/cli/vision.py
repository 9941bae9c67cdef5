"""``peel vision``: run the vision estimator offline on a rosbag2, an image folder or a video file.

    peel vision my_bag/ --out pose.csv            # sensor_msgs/Image on /camera/image_raw (+ camera_info)
    peel vision frames/ --fps 60 --out pose.csv   # *.png / *.jpg, in name order
    peel vision clip.mp4 --out pose.csv --json

CSV columns: time_s, x_m, y_m, yaw_rad (unwrapped), omega_B_rad_s, confidence, omega_confidence, status.
x, y, yaw are empty when the frame gave no confident estimate, omega_B when it is not confident: the
file never holds a made-up number. Intrinsics: the bag's camera_info if it has one, else --camera
(default config/camera.yaml); the image size must match them.
"""
from __future__ import annotations

import csv
import math
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from peel_ros.cli import UserError, emit_json

IMAGE_EXT = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
VIDEO_EXT = (".mp4", ".avi", ".mkv", ".mov", ".webm", ".m4v", ".mpg", ".mpeg")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("vision", help="object pose and omega_B from recorded camera frames (CSV)",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("input", help="rosbag2 directory, folder of images, or video file")
    p.add_argument("--out", required=True, help="output CSV")
    p.add_argument("--camera", help="camera YAML (default config/camera.yaml)")
    p.add_argument("--config", help="vision YAML (default config/vision.yaml)")
    p.add_argument("--object", help="object variant or YAML (default: the vision config's object_name)")
    p.add_argument("--topic", default="/camera/image_raw", help="image topic in a bag")
    p.add_argument("--info-topic", default="/camera/camera_info", help="camera_info topic in a bag")
    p.add_argument("--fps", type=float, help="frame rate of an image folder / override a video's (default: "
                                              "the camera config's rate_hz / the video's own)")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=run)


# ---- frame sources: yield (t_s, image, encoding) ----------------------------------------------------------

def _bag_frames(path: Path, topic: str, info_topic: str):
    """(intrinsics or None, count, generator of frames) from a rosbag2 directory."""
    try:
        from rosbags.rosbag2 import Reader
        from rosbags.typesys import Stores, get_typestore
    except ImportError as e:  # pragma: no cover
        raise UserError(f"reading bags needs the 'rosbags' package: {e}") from None
    store = get_typestore(Stores.ROS2_JAZZY)
    try:
        reader = Reader(path)
        reader.open()
    except Exception as e:
        raise UserError(f"{path}: not a readable rosbag2: {e}") from None
    conns = [c for c in reader.connections if c.topic == topic]
    if not conns:
        topics = sorted({c.topic for c in reader.connections})
        reader.close()
        raise UserError(f"{path}: no topic {topic} (has: {', '.join(topics) or 'none'})")
    if conns[0].msgtype != "sensor_msgs/msg/Image":
        reader.close()
        raise UserError(f"{path}: {topic} is {conns[0].msgtype}, expected sensor_msgs/msg/Image")
    info = None
    iconns = [c for c in reader.connections if c.topic == info_topic and c.msgtype == "sensor_msgs/msg/CameraInfo"]
    if iconns:
        for c, _, raw in reader.messages(connections=iconns):
            m = store.deserialize_cdr(raw, c.msgtype)
            info = (np.asarray(m.k, float), np.asarray(m.d, float), int(m.width), int(m.height))
            break
    count = sum(c.msgcount for c in conns)

    def gen():
        from peel_ros.core.vision.image import image_fields_to_array

        try:
            for c, _, raw in reader.messages(connections=conns):
                m = store.deserialize_cdr(raw, c.msgtype)
                t = m.header.stamp.sec + m.header.stamp.nanosec * 1e-9
                try:
                    img = image_fields_to_array(m.encoding, m.height, m.width, m.step, m.data)
                except ValueError as e:
                    yield t, None, str(e)
                    continue
                yield t, img, m.encoding
        finally:
            reader.close()
    return info, count, gen()


def _folder_frames(path: Path, fps: float):
    import cv2

    files = sorted(f for f in path.iterdir() if f.suffix.lower() in IMAGE_EXT)
    if not files:
        raise UserError(f"{path}: no images ({', '.join(IMAGE_EXT)})")

    def gen():
        for i, f in enumerate(files):
            im = cv2.imread(str(f), cv2.IMREAD_COLOR)
            if im is None:
                yield i / fps, None, f"{f.name}: cannot decode"
                continue
            yield i / fps, im, "bgr8"
    return len(files), gen()


def _video_frames(path: Path, fps: float | None):
    import cv2

    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise UserError(f"{path}: cannot open the video (OpenCV has no decoder for it?)")
    vfps = cap.get(cv2.CAP_PROP_FPS) or 0.0
    rate = fps or (vfps if vfps > 0 else None)
    if rate is None:
        cap.release()
        raise UserError(f"{path}: the video has no frame rate; give --fps")
    n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0) or None

    def gen():
        i = 0
        try:
            while True:
                ok, im = cap.read()
                if not ok:
                    break
                yield i / rate, im, "bgr8"
                i += 1
        finally:
            cap.release()
    return n, gen()


def _fmt(v: float) -> str:
    return "" if v is None or not math.isfinite(v) else f"{v:.6g}"


def run(args) -> int:
    from tqdm import tqdm

    from peel_ros.core.physics.params import load_object
    from peel_ros.core.vision.camera import camera_from_info, load_camera
    from peel_ros.core.vision.config import load_vision
    from peel_ros.core.vision.estimator import VisionEstimator

    src = Path(args.input)
    if not src.exists():
        raise UserError(f"{src}: no such file or directory")
    if args.fps is not None and not (args.fps > 0 and math.isfinite(args.fps)):
        raise UserError(f"--fps must be > 0, got {args.fps}")
    cfg = load_vision(args.config)
    obj = load_object(args.object or cfg.object_name)
    cam = load_camera(args.camera)
    dist = None
    if src.is_dir() and (src / "metadata.yaml").exists():
        info, total, frames = _bag_frames(src, args.topic, args.info_topic)
        kind = "rosbag2"
        if info is not None:
            K, dist, w, h = info
            cam = camera_from_info(K, w, h, cam)
    elif src.is_dir():
        total, frames = _folder_frames(src, args.fps or cam.rate_hz)
        kind = "images"
    elif src.suffix.lower() in VIDEO_EXT:
        total, frames = _video_frames(src, args.fps)
        kind = "video"
    else:
        raise UserError(f"{src}: not a rosbag2 directory (no metadata.yaml), an image folder or a video "
                        f"({', '.join(VIDEO_EXT)})")
    est = VisionEstimator(cam.K, cam.width, cam.height, cfg, obj, dist=dist)
    reasons: Counter = Counter()
    n = n_ok = 0
    last_omega = float("nan")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(out, "w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["time_s", "x_m", "y_m", "yaw_rad", "omega_B_rad_s", "confidence", "omega_confidence",
                     "status"])
        for t, img, enc in tqdm(frames, total=total, desc="peel vision", unit="frame", file=sys.stderr,
                                disable=None):
            n += 1
            if img is None:
                reasons[f"bad frame: {enc}"[:80]] += 1
                wr.writerow([_fmt(t), "", "", "", "", "0", "0", f"bad frame: {enc}"])
                continue
            if img.shape[:2] != (cam.height, cam.width):
                raise UserError(f"frame {n} is {img.shape[1]}x{img.shape[0]} but the camera intrinsics are for "
                                f"{cam.width}x{cam.height}: give --camera with this camera's intrinsics")
            e = est.process(img, t, enc)
            good = e.ok and e.confidence >= cfg.min_confidence
            om_ok = math.isfinite(e.omega) and e.omega_confidence >= cfg.min_confidence
            n_ok += good
            reasons["ok" if good else e.reason.split(":")[0]] += 1
            if om_ok:
                last_omega = e.omega
            wr.writerow([_fmt(t), _fmt(e.x) if good else "", _fmt(e.y) if good else "",
                         _fmt(e.yaw_unwrapped) if good else "", _fmt(e.omega) if om_ok else "",
                         f"{e.confidence:.3f}", f"{e.omega_confidence:.3f}", "ok" if good else e.reason])
    if n == 0:
        raise UserError(f"{src}: no frames")
    summary = {"input": str(src), "kind": kind, "out": str(out), "frames": n, "valid": n_ok,
               "valid_frac": n_ok / n, "last_omega_B_rad_s": last_omega if math.isfinite(last_omega) else None,
               "last_omega_B_deg_s": math.degrees(last_omega) if math.isfinite(last_omega) else None,
               "track_resets": est.omega.resets, "status_counts": dict(reasons)}
    if args.json:
        emit_json(summary)
    else:
        om = f"{math.degrees(last_omega):.1f} deg/s" if math.isfinite(last_omega) else "n/a"
        print(f"{n} frames ({kind}), {n_ok} with a confident pose; last omega_B {om}; wrote {out}")
    return 0
