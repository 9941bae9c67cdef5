"""Vision core: tile layout, camera/render consistency, estimator accuracy and robustness, omega filter,
bad input, and the ``peel vision`` CLI on an image folder, a video and a rosbag2."""
from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from peel_ros.config import ConfigError, from_dict
from peel_ros.core.physics.layout import kabsch_2d, layout_in_plate, object_pose_2d, tile_grid_indices, tile_layout
from peel_ros.core.physics.params import ObjectConfig
from peel_ros.core.vision import CameraConfig, VisionConfig, VisionEstimator, load_camera
from peel_ros.core.vision.metrics import add_noise, angle_diff, darken, drop_mask, score
from peel_ros.core.vision.omega import OmegaFilter
from peel_ros.core.vision.synthetic import SyntheticMotion

FPS = 60.0


# ---- layout ----------------------------------------------------------------------------------------------

def test_layout_is_the_52_tile_disk_in_xy_order_with_an_asymmetric_mark():
    obj = ObjectConfig()
    xy, is_mark = tile_layout(obj)
    assert xy.shape == (52, 2)
    assert set(np.round(np.abs(xy.ravel()) * 1e3, 6)) == {5.0, 15.0, 25.0, 35.0}
    assert np.all(np.hypot(xy[:, 0], xy[:, 1]) <= obj.radius_m if hasattr(obj, "radius_m") else 0.040 + 1e-12)
    order = np.lexsort((xy[:, 1], xy[:, 0]))
    assert np.array_equal(order, np.arange(52)), "tiles must be sorted by x, then y"
    idx = tile_grid_indices(obj)
    np.testing.assert_allclose((idx + 0.5) * obj.tile_m, xy)
    assert is_mark.sum() == len(obj.mark_tiles)
    # the mark is not invariant under any rotation by 90, 180, 270 deg: yaw observable over 360 deg
    mark = {tuple(np.round(p * 1e3).astype(int)) for p in xy[is_mark]}
    for k in (1, 2, 3):
        c, s = round(math.cos(k * math.pi / 2)), round(math.sin(k * math.pi / 2))
        rot = {(c * x - s * y, s * x + c * y) for x, y in mark}
        assert rot != mark
    with pytest.raises(ValueError, match="mark_tiles"):
        tile_layout(ObjectConfig(mark_tiles=((9, 9),)))


def test_object_pose_2d_recovers_rigid_poses_and_best_fits_noise():
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, y, yaw = rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(-math.pi, math.pi)
        p = layout_in_plate(x, y, yaw)
        ex, ey, eyaw = object_pose_2d(p)
        assert abs(ex - x) < 1e-12 and abs(ey - y) < 1e-12 and abs(angle_diff(eyaw, yaw)) < 1e-12
        noisy = np.column_stack([p + rng.normal(0, 2e-4, p.shape), np.zeros(len(p))])
        ex, ey, eyaw = object_pose_2d(noisy)
        assert math.hypot(ex - x, ey - y) < 1e-4 and abs(angle_diff(eyaw, yaw)) < math.radians(0.5)
    with pytest.raises(ValueError):
        object_pose_2d(np.zeros((10, 2)))
    with pytest.raises(ValueError):
        kabsch_2d(np.zeros((1, 2)), np.zeros((1, 2)))


# ---- camera --------------------------------------------------------------------------------------------

def test_camera_config_validates_and_builds_consistent_matrices():
    import pybullet as p

    cam = load_camera()
    assert cam.width == 640 and cam.height == 480
    K = cam.K
    assert K[0, 2] == pytest.approx(319.5) and K[0, 0] == pytest.approx(240 / math.tan(math.radians(20)))
    cid = p.connect(p.DIRECT)
    try:
        vm = p.computeViewMatrix(cam.position_m, cam.look_at_m, cam.up, physicsClientId=cid)
    finally:
        p.disconnect(cid)
    np.testing.assert_allclose(cam.view_matrix(), vm, atol=1e-9)
    info = cam.camera_info()
    assert info["frame_id"] == "camera_optical" and info["k"] == [float(v) for v in K.ravel()]
    assert info["p"][3] == 0.0 and info["d"] == [0.0] * 5
    # the plate centre is seen at the principal point; +x world is image right, +y world image up
    uv = cam.project(np.array([[0.95, 0, 0.30], [0.96, 0, 0.30], [0.95, 0.01, 0.30]]))
    assert uv[0] == pytest.approx([319.5, 239.5])
    assert uv[1, 0] > uv[0, 0] and uv[2, 1] < uv[0, 1]
    for bad, field in (({"width": 0}, "width"), ({"fov_y_deg": -1.0}, "fov_y_deg"),
                       ({"up": [0.0, 0.0, 1.0]}, "up"), ({"near_m": 5.0}, "near_m"), ({"fx": -3.0}, "fx")):
        with pytest.raises(ConfigError, match=field):
            from_dict(CameraConfig, bad)
    with pytest.raises(ConfigError, match="colour"):
        from_dict(CameraConfig, {"colour": 1})


def test_rendered_plate_agrees_with_the_camera_model():
    """ArUco corners found in a TinyRenderer frame sit where CameraConfig.project puts them."""
    import cv2

    from peel_ros.core.vision.config import BoardConfig
    from peel_ros.core.vision.fiducials import PlateDetector, marker_corners_plate
    from peel_ros.core.vision.synthetic import quat_to_matrix
    from peel_ros.sim.scene import render_run

    cam = load_camera()
    m = SyntheticMotion(amplitude_deg=30, omega_b_deg_s=0, centre_mm=(0, 0), wobble_mm=0)
    t = 1.5 * math.pi / m.omega_p_rad_s  # Theta = +30 deg
    (img,), _ = render_run(m, cam, [t])
    det = PlateDetector(BoardConfig(), cam.K, 0.5)
    plate = det.detect(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY))
    assert plate is not None and plate.n_markers == 4
    pp, qp, *_ = m.tiles(t)
    R = quat_to_matrix(qp)
    corners = marker_corners_plate(BoardConfig())
    truth = np.concatenate([cam.project(pp + corners[i] @ R.T) for i in plate.ids])
    d = plate.image_corners - truth
    err = np.linalg.norm(d, axis=1)
    # no global offset (the half-pixel convention of the renderer is handled), corners within ~1 px
    assert np.linalg.norm(d.mean(axis=0)) < 0.3 and np.median(err) < 1.0, d
    # plate pose: tilt recovered to 0.2 deg
    Rw, _ = cam.world_T_optical()
    tilt = math.degrees(math.atan2((Rw @ plate.R)[2, 1], (Rw @ plate.R)[1, 1]))
    assert tilt == pytest.approx(30.0, abs=0.2)


# ---- estimator on rendered runs ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def fast_run():
    """0.6 s at 60 fps: A_p = 24 deg, 720 deg/s, sharp and motion-blurred (4.2 ms exposure)."""
    from peel_ros.sim.scene import render_run

    cam = load_camera()
    motion = SyntheticMotion(amplitude_deg=24, omega_b_deg_s=720, yaw0_deg=-60)
    times = np.arange(36) / FPS
    sharp, blurred = render_run(motion, cam, times, exposure_s=1 / 240, subframes=3)
    return cam, motion, times, sharp, blurred


def _run(cam, frames, times, cfg=None, encoding="rgb8"):
    cfg = cfg or VisionConfig(omega_window_s=0.5)
    est = VisionEstimator(cam.K, cam.width, cam.height, cfg)
    return est, [est.process(f, float(t), encoding) for f, t in zip(frames, times)]


def _score(res, times, motion, window=0.5):
    return score(times, [r.x for r in res], [r.y for r in res], [r.yaw for r in res], [r.ok for r in res],
                 [r.omega for r in res], [r.omega_confidence >= 0.5 for r in res], motion.truth, window)


def test_accuracy_at_24_deg_and_720_deg_s(fast_run):
    cam, motion, times, sharp, _ = fast_run
    est, res = _run(cam, sharp, times)
    s = _score(res, times, motion)
    assert s["valid_frac"] == 1.0
    assert s["centre_rms_mm"] < 1.0 and s["yaw_rms_deg"] < 2.0, s
    assert s["omega_frames"] >= 5 and s["omega_rel_err_max"] < 0.05, s
    assert est.omega.resets == 0
    # unwrapped yaw follows the commanded turns (> 1 turn in 0.6 s)
    yu = np.array([r.yaw_unwrapped for r in res])
    truth = np.array([motion.truth(t)[2] for t in times])
    assert abs((yu[-1] - yu[0]) - (truth[-1] - truth[0])) < math.radians(2)


def test_accuracy_with_noise_blur_drops_and_a_darker_scene(fast_run):
    cam, motion, times, sharp, blurred = fast_run
    rng = np.random.default_rng(5)
    keep = drop_mask(len(times), 0.10, rng)
    idx = np.flatnonzero(keep)
    frames = [darken(add_noise(blurred[i], 6.0, rng), 0.7) for i in idx]
    _, res = _run(cam, frames, times[idx])
    s = _score(res, times[idx], motion)
    assert s["valid_frac"] >= 0.9
    assert s["centre_rms_mm"] < 1.0 and s["yaw_rms_deg"] < 2.0, s
    assert s["omega_frames"] >= 3 and s["omega_rel_err_max"] < 0.05, s


def test_bgr8_and_mono8_inputs(fast_run):
    cam, motion, times, sharp, _ = fast_run
    _, rgb = _run(cam, sharp[:12], times[:12])
    _, bgr = _run(cam, [f[:, :, ::-1].copy() for f in sharp[:12]], times[:12], encoding="bgr8")
    for a, b in zip(rgb, bgr):
        assert a.ok and b.ok and a.x == pytest.approx(b.x, abs=1e-9) and a.yaw == pytest.approx(b.yaw, abs=1e-9)
    import cv2

    mono = [cv2.cvtColor(f, cv2.COLOR_RGB2GRAY) for f in sharp[:12]]
    _, res = _run(cam, mono, times[:12], encoding="mono8")
    s = _score(res, times[:12], motion)
    # the intensity fallback is weaker than colour but still usable on a clean frame
    assert s["valid_frac"] >= 0.8 and s["centre_rms_mm"] < 1.5 and s["yaw_rms_deg"] < 3.0, s


def test_bad_frames_give_a_reason_and_no_number(fast_run):
    cam, motion, times, sharp, _ = fast_run
    est = VisionEstimator(cam.K, cam.width, cam.height, VisionConfig())
    cases = [
        (sharp[0][::2, ::2], "rgb8", "does not match"),
        (sharp[0], "rgba8", "unsupported encoding"),
        (sharp[0].astype(np.float32), "rgb8", "does not match"),
        (np.full_like(sharp[0], 128), "rgb8", "no plate"),
        (np.random.default_rng(0).integers(0, 256, sharp[0].shape, dtype=np.uint8), "rgb8", "no plate"),
    ]
    for img, enc, why in cases:
        e = est.process(img, 0.1, enc)
        assert not e.ok and why in e.reason and e.confidence == 0.0
        assert math.isnan(e.x) and math.isnan(e.yaw) and math.isnan(e.omega)
    # plate visible, object gone: erase the yellow/red pixels
    f = sharp[0].copy()
    col = (f[:, :, 2].astype(int) < 0.7 * np.minimum(f[:, :, 0], f[:, :, 1])) | (f[:, :, 1] < 0.55 * f[:, :, 0])
    f[col] = 235
    e = est.process(f, 0.2)
    assert not e.ok and "object not visible" in e.reason
    with pytest.raises(ValueError):
        VisionEstimator(np.full((3, 3), np.nan), 640, 480)


# ---- omega filter --------------------------------------------------------------------------------------

def test_omega_filter_unwraps_fast_rotation_with_drops_and_outliers():
    rng = np.random.default_rng(1)
    w = math.radians(-720)
    f = OmegaFilter(window_s=1.0, min_samples=8)
    t_all = np.arange(90) / FPS
    keep = drop_mask(len(t_all), 0.1, rng)
    for k, t in enumerate(t_all[keep]):
        yaw = 0.3 + w * t + rng.normal(0, math.radians(0.3))
        if k in (20, 45):
            yaw += math.pi  # a mark mistaken for its opposite: rejected, not unwrapped into a turn
        f.update(t, (yaw + math.pi) % (2 * math.pi) - math.pi)
    est = f.estimate
    assert est.confidence > 0.5 and abs(est.omega_rad_s - w) < 0.01 * abs(w)
    assert f.resets == 0 and f.rejected == 2
    # a long gap breaks the track (the turns in between are unknown)
    f.update(t_all[-1] + 1.0, 0.0)
    assert f.resets == 1 and math.isnan(f.estimate.omega_rad_s) and f.estimate.confidence == 0.0


def test_omega_filter_needs_samples_and_ages():
    f = OmegaFilter(window_s=1.0, min_samples=8, max_gap_s=0.25)
    for k in range(5):
        f.update(k / FPS, 0.1 * k)
    assert math.isnan(f.estimate.omega_rad_s) and f.estimate.confidence == 0.0
    for k in range(5, 60):
        f.update(k / FPS, 0.1 * k)
    assert f.estimate.omega_rad_s == pytest.approx(6.0, rel=1e-6)
    f.miss(60 / FPS + 0.5)  # object lost for 0.5 s
    assert f.estimate.confidence == 0.0


def test_vision_config_rejects_bad_values():
    for bad, field in (({"detect_scale": 2.0}, "detect_scale"), ({"min_confidence": 1.5}, "min_confidence"),
                       ({"min_area_ratio": 2.0}, "min_area_ratio"), ({"board": {"ids": [0, 0, 1, 2]}}, "ids"),
                       ({"omega_min_samples": 1}, "omega_min_samples")):
        with pytest.raises(ConfigError, match=field):
            from_dict(VisionConfig, bad)
    with pytest.raises(ConfigError, match="omega_windw_s"):
        from_dict(VisionConfig, {"omega_windw_s": 1.0})


# ---- CLI -----------------------------------------------------------------------------------------------

def _read_csv(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


def _check_csv(rows, motion, t0=0.0, min_valid=0.9, tol_mm=1.0, tol_deg=2.0):
    assert list(rows[0].keys())[:6] == ["time_s", "x_m", "y_m", "yaw_rad", "omega_B_rad_s", "confidence"]
    valid = [r for r in rows if r["status"] == "ok"]
    assert len(valid) >= min_valid * len(rows)
    yaw0 = None
    for r in valid:
        t = float(r["time_s"]) - t0
        gx, gy, gyaw = motion.truth(t)
        assert math.hypot(float(r["x_m"]) - gx, float(r["y_m"]) - gy) * 1e3 < tol_mm
        assert abs(math.degrees(angle_diff(float(r["yaw_rad"]), gyaw))) < tol_deg
        yaw0 = yaw0 if yaw0 is not None else float(r["yaw_rad"])
    for r in rows:
        if r["status"] != "ok":
            assert r["x_m"] == "" and r["yaw_rad"] == ""


def test_cli_on_image_folder_video_and_bad_input(fast_run, tmp_path, capsys):
    import json

    import cv2

    from peel_ros.cli import main

    cam, motion, times, sharp, _ = fast_run
    folder = tmp_path / "frames"
    folder.mkdir()
    for i, f in enumerate(sharp[:20]):
        cv2.imwrite(str(folder / f"f{i:03d}.png"), f[:, :, ::-1])
    out = tmp_path / "pose.csv"
    assert main(["vision", str(folder), "--out", str(out), "--fps", "60", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["frames"] == 20 and summary["valid"] >= 18
    _check_csv(_read_csv(out), motion)
    video = tmp_path / "clip.avi"
    vw = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 60, (cam.width, cam.height))
    assert vw.isOpened()
    for f in sharp[:20]:
        vw.write(f[:, :, ::-1])
    vw.release()
    assert main(["vision", str(video), "--out", str(tmp_path / "v.csv")]) == 0
    _check_csv(_read_csv(tmp_path / "v.csv"), motion, min_valid=0.8, tol_mm=1.5, tol_deg=3.0)
    capsys.readouterr()
    assert main(["vision", str(tmp_path / "nothing"), "--out", str(tmp_path / "x.csv")]) == 2
    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["vision", str(empty), "--out", str(tmp_path / "x.csv")]) == 2
    small = tmp_path / "small"
    small.mkdir()
    cv2.imwrite(str(small / "a.png"), sharp[0][::2, ::2])
    assert main(["vision", str(small), "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert "no such file" in err and "no images" in err and "--camera" in err


def test_cli_on_a_rosbag2_with_camera_info(fast_run, tmp_path):
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore

    from peel_ros.cli import main

    cam, motion, times, sharp, _ = fast_run
    ts = get_typestore(Stores.ROS2_JAZZY)
    Image, CameraInfo = ts.types["sensor_msgs/msg/Image"], ts.types["sensor_msgs/msg/CameraInfo"]
    Header, Time = ts.types["std_msgs/msg/Header"], ts.types["builtin_interfaces/msg/Time"]
    Roi = ts.types["sensor_msgs/msg/RegionOfInterest"]
    bag = tmp_path / "bag"
    ci = cam.camera_info()
    t0 = 50.0
    with Writer(bag, version=9) as w:
        ci_conn = w.add_connection("/camera/camera_info", CameraInfo.__msgtype__, typestore=ts)
        im_conn = w.add_connection("/camera/image_raw", Image.__msgtype__, typestore=ts)
        for i, f in enumerate(sharp[:24]):
            ns = int(round((t0 + times[i]) * 1e9))
            hdr = Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="camera_optical")
            info = CameraInfo(header=hdr, height=ci["height"], width=ci["width"], distortion_model="plumb_bob",
                              d=np.zeros(5), k=np.array(ci["k"]), r=np.array(ci["r"]), p=np.array(ci["p"]),
                              binning_x=0, binning_y=0,
                              roi=Roi(x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))
            w.write(ci_conn, ns, ts.serialize_cdr(info, CameraInfo.__msgtype__))
            img = Image(header=hdr, height=f.shape[0], width=f.shape[1], encoding="rgb8", is_bigendian=0,
                        step=f.shape[1] * 3, data=np.ascontiguousarray(f).reshape(-1))
            if i == 5:  # one corrupt frame in the bag
                img = Image(header=hdr, height=f.shape[0], width=f.shape[1], encoding="rgb8", is_bigendian=0,
                            step=f.shape[1] * 3, data=np.zeros(10, np.uint8))
            w.write(im_conn, ns, ts.serialize_cdr(img, Image.__msgtype__))
    out = tmp_path / "bag.csv"
    assert main(["vision", str(bag), "--out", str(out)]) == 0
    rows = _read_csv(out)
    assert len(rows) == 24 and rows[5]["status"].startswith("bad frame") and rows[5]["x_m"] == ""
    _check_csv(rows, motion, t0=t0, min_valid=0.9)
    assert main(["vision", str(bag), "--out", str(out), "--topic", "/nope"]) == 2
