"""Vision benchmark: accuracy vs the synthetic ground truth over runs x image conditions, estimator speed
on one core, and the vision node's latency per frame.

    .venv/bin/python bench/bench_vision.py            # full (~3-4 min on 2 cores)
    .venv/bin/python bench/bench_vision.py --quick    # 2 runs, short

Targets: yaw RMS <= 2 deg, centre RMS <= 1 mm, omega_B error <= 5 % over a 1 s window at
60 frames/s; >= 200 frames/s at 640x480 on one core for the estimator alone.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

TARGETS = {"yaw_rms_deg": 2.0, "centre_rms_mm": 1.0, "omega_rel_err_max": 0.05}

# (name, SyntheticMotion kwargs)
RUNS = [
    ("A12_w350", dict(amplitude_deg=12, omega_b_deg_s=350)),                      # paper Fig. 9
    ("A16_w16_rigid", dict(amplitude_deg=16, omega_b_deg_s=15.7, omega_p_rad_s=14 * math.pi,
                           linear_amplitude_mm=2, ripple=0.5)),                     # paper Fig. 3
    ("A24_w252_bent", dict(amplitude_deg=24, omega_b_deg_s=251.7, omega_p_rad_s=14 * math.pi,
                           linear_amplitude_mm=2, bend_mm=1.5)),                    # paper Fig. 4
    ("A24_w720", dict(amplitude_deg=24, omega_b_deg_s=720, yaw0_deg=-100)),
    ("A24_w-720", dict(amplitude_deg=24, omega_b_deg_s=-720, yaw0_deg=170, centre_mm=(-2.0, 2.0))),
    ("A45_w360", dict(amplitude_deg=45, omega_b_deg_s=360, yaw0_deg=45)),
]
CONDITIONS = ("clean", "noise", "blur", "drop10", "dark30", "all")


def sheet_run(camera, fps: float, duration: float, exposure: float, settle: float = 0.5, progress=None):
    """Frames of the lead's sheet physics (SheetSim, paper Fig. 9 motion): (times, sharp, blurred, truth_fn).

    States are kept every 1 ms (the sim's output step); frame times are rounded to the ms; the blurred
    frame averages the renders at the whole ms within the exposure."""
    import pybullet as pb

    from peel_ros.core.physics.params import PlateMotion, load_object, load_sim
    from peel_ros.core.physics.sheet import SheetSim, plate_state_sinusoid
    from peel_ros.core.vision.synthetic import PLATE_CENTRE
    from peel_ros.sim.scene import PlateScene

    obj, simcfg = load_object("cheese"), load_sim()
    motion = PlateMotion()
    sim = SheetSim(obj, simcfg, seed=0)
    sim.reset(plate_state_sinusoid(motion, 0.0, PLATE_CENTRE), seed=0)
    dt = simcfg.output_dt_s
    n_steps = int(round((settle + duration) / dt)) + 10
    states, gt = [], []
    for _ in range(n_steps):
        sim.step_sinusoid(motion, 1, center=PLATE_CENTRE)
        pp, qp = sim.plate_pose()
        states.append((pp, qp, sim.tile_positions(), sim.tile_quaternions_xyzw()))
        gt.append((sim.time_s,) + tuple(sim.object_pose_in_plate()))
    gt = np.array(gt)
    frame_idx = [int(round((settle + k / fps) / dt)) - 1 for k in range(int(round(duration * fps)))]
    times = gt[frame_idx, 0]
    half = int(round(exposure / dt / 2))
    cid = pb.connect(pb.DIRECT)
    try:
        scene = PlateScene(cid, obj)

        def render(i):
            pp, qp, pos, quat = states[i]
            scene.set_plate_pose(pp, qp)
            scene.set_tile_poses(pos, quat)
            return scene.render(camera)
        sharp, blurred = [], []
        for i in frame_idx:
            sharp.append(render(i))
            acc = sum(render(j).astype(np.float32) for j in range(i - half, i + half + 1))
            blurred.append(np.clip(acc / (2 * half + 1) + 0.5, 0, 255).astype(np.uint8))
            if progress is not None:
                progress()
    finally:
        pb.disconnect(physicsClientId=cid)

    def truth(t):
        return tuple(float(np.interp(t, gt[:, 0], gt[:, k])) for k in (1, 2, 3))
    return times, sharp, blurred, truth


def accuracy(runs, fps: float, duration: float, noise_sigma: float, exposure: float, seed: int = 0,
             with_sheet: bool = True):
    from tqdm import tqdm

    from peel_ros.core.vision import VisionConfig, VisionEstimator, load_camera
    from peel_ros.core.vision.metrics import add_noise, darken, drop_mask, score
    from peel_ros.core.vision.synthetic import SyntheticMotion
    from peel_ros.sim.scene import render_run

    cam = load_camera()
    cfg = VisionConfig()
    times0 = np.arange(int(round(duration * fps))) / fps
    rows, frames_cache = [], {}
    names = [n for n, _ in runs] + (["sheet_A12"] if with_sheet else [])
    bar = tqdm(total=len(names) * len(times0), desc="render", file=sys.stderr, leave=False, mininterval=2.0)
    for ri, name in enumerate(names):
        if ri < len(runs):
            motion = SyntheticMotion(**runs[ri][1])
            times = times0
            sharp, blurred = render_run(motion, cam, times, exposure_s=exposure, subframes=4, progress=bar.update)
            truth = motion.truth
        else:
            times, sharp, blurred, truth = sheet_run(cam, fps, duration, exposure, progress=bar.update)
        frames_cache[name] = sharp
        rng = np.random.default_rng(seed + ri)
        keep = drop_mask(len(times), 0.10, rng)
        for cond in CONDITIONS:
            if cond == "clean":
                fr, idx = sharp, np.arange(len(times))
            elif cond == "noise":
                fr, idx = [add_noise(f, noise_sigma, rng) for f in sharp], np.arange(len(times))
            elif cond == "blur":
                fr, idx = blurred, np.arange(len(times))
            elif cond == "drop10":
                idx = np.flatnonzero(keep)
                fr = [sharp[i] for i in idx]
            elif cond == "dark30":
                fr, idx = [darken(f, 0.7) for f in sharp], np.arange(len(times))
            else:
                idx = np.flatnonzero(keep)
                fr = [darken(add_noise(blurred[i], noise_sigma, rng), 0.7) for i in idx]
            est = VisionEstimator(cam.K, cam.width, cam.height, cfg)
            res = [est.process(f, float(times[i])) for f, i in zip(fr, idx)]
            s = score(times[idx], [r.x for r in res], [r.y for r in res], [r.yaw for r in res],
                      [r.ok for r in res], [r.omega for r in res],
                      [r.omega_confidence >= cfg.min_confidence for r in res], truth, cfg.omega_window_s)
            s.update(run=name, condition=cond, track_resets=est.omega.resets)
            rows.append(s)
    bar.close()
    return rows, frames_cache


def speed(frames, noise_sigma: float, repeats: int = 5):
    import cv2

    from peel_ros.core.vision import VisionConfig, VisionEstimator, load_camera
    from peel_ros.core.vision.metrics import add_noise

    cv2.setNumThreads(1)
    try:
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    except (AttributeError, OSError):
        pass
    cam = load_camera()
    out = {}
    rng = np.random.default_rng(1)
    for label, fr in (("clean", frames), ("noise", [add_noise(f, noise_sigma, rng) for f in frames])):
        est = VisionEstimator(cam.K, cam.width, cam.height, VisionConfig())
        dt = 1.0 / 60
        stage = {"plate": [], "warp": [], "segment": [], "total": []}
        for f in fr[:5]:
            est.process(f, 0.0)  # warm-up
        est.reset()
        n, passes = 0, []
        for r in range(repeats):
            t0 = time.perf_counter()
            for i, f in enumerate(fr):
                e = est.process(f, (r * len(fr) + i) * dt)
                n += 1
                for k in stage:
                    if k in e.timings_ms:
                        stage[k].append(e.timings_ms[k])
            passes.append(len(fr) / (time.perf_counter() - t0))
        # the machine is shared: the best pass is the least disturbed one; the median is also shown
        out[label] = {"fps": float(np.median(passes)), "fps_best_pass": float(max(passes)), "frames": n,
                      **{f"{k}_ms_median": float(np.median(v)) for k, v in stage.items() if v},
                      "total_ms_p99": float(np.percentile(stage["total"], 99)) if stage["total"] else float("nan")}
    return out


def node_latency(frames, n_frames: int = 120, rate_hz: float = 60.0):
    """Start the vision node as a subprocess, feed frames, time image publish -> pose received."""
    import subprocess

    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseStamped
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import CameraInfo, Image

    from peel_ros.core.vision import load_camera

    env = dict(os.environ, ROS_DOMAIN_ID=str(100 + os.getpid() % 100), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    os.environ.update(ROS_DOMAIN_ID=env["ROS_DOMAIN_ID"], ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    proc = subprocess.Popen([sys.executable, "-m", "peel_ros.nodes.vision_node"], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    rclpy.init()
    node = Node("bench_vision_feeder")
    cam = load_camera()
    qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
    pub_img = node.create_publisher(Image, "/camera/image_raw", qos)
    pub_info = node.create_publisher(CameraInfo, "/camera/camera_info", qos)
    sent, lat, node_lat = {}, [], []

    def on_pose(msg):
        k = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        if k in sent:
            lat.append((time.perf_counter() - sent[k]) * 1e3)

    def on_diag(msg):
        for st in msg.status:
            for kv in st.values:
                if kv.key in ("latency_ms_mean", "estimator_ms_mean"):
                    node_lat.append((kv.key, float(kv.value)))

    node.create_subscription(PoseStamped, "/peel/object_pose", on_pose, qos)
    node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    info = CameraInfo()
    ci = cam.camera_info()
    info.width, info.height = ci["width"], ci["height"]
    info.k, info.d, info.r, info.p = ci["k"], ci["d"], ci["r"], ci["p"]
    info.distortion_model, info.header.frame_id = ci["distortion_model"], ci["frame_id"]
    try:
        deadline = time.time() + 20
        while pub_img.get_subscription_count() == 0 and time.time() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        for i in range(n_frames):
            f = frames[i % len(frames)]
            msg = Image()
            msg.header.stamp.sec, msg.header.stamp.nanosec = 1000 + i // 60, int((i % 60) / 60 * 1e9)
            msg.header.frame_id = "camera_optical"
            msg.height, msg.width, msg.encoding, msg.step = f.shape[0], f.shape[1], "rgb8", f.shape[1] * 3
            msg.data = f.tobytes()
            info.header.stamp = msg.header.stamp
            pub_info.publish(info)
            sent[(msg.header.stamp.sec, msg.header.stamp.nanosec)] = time.perf_counter()
            pub_img.publish(msg)
            t_next = time.perf_counter() + 1.0 / rate_hz
            while time.perf_counter() < t_next:
                rclpy.spin_once(node, timeout_sec=max(0.0, t_next - time.perf_counter()))
        t_end = time.perf_counter() + 2.0
        while time.perf_counter() < t_end:
            rclpy.spin_once(node, timeout_sec=0.05)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
    lat = np.array(lat)
    return {"frames_sent": n_frames, "poses_received": int(len(lat)),
            "end_to_end_ms_median": float(np.median(lat)) if len(lat) else float("nan"),
            "end_to_end_ms_p95": float(np.percentile(lat, 95)) if len(lat) else float("nan"),
            "node_internal_ms_mean_last": next((v for k, v in reversed(node_lat) if k == "latency_ms_mean"),
                                               float("nan")),
            "node_estimator_ms_mean_last": next((v for k, v in reversed(node_lat) if k == "estimator_ms_mean"),
                                                float("nan"))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 runs of 1.2 s (smoke)")
    ap.add_argument("--fps", type=float, default=60.0)
    ap.add_argument("--duration", type=float, default=1.5, help="seconds per run")
    ap.add_argument("--noise", type=float, default=6.0, help="Gaussian noise sigma (grey levels)")
    ap.add_argument("--exposure", type=float, default=1 / 240, help="motion-blur exposure (s)")
    ap.add_argument("--no-node", action="store_true", help="skip the node latency part")
    ap.add_argument("--no-sheet", action="store_true", help="skip the SheetSim-driven run")
    ap.add_argument("--json", metavar="FILE", help="also write all figures to FILE")
    ap.add_argument("--speed-only", action="store_true", help="only the speed and node parts (frames of one run)")
    a = ap.parse_args(argv)
    runs = [RUNS[0], RUNS[3]] if a.quick else RUNS
    dur = 1.2 if a.quick else a.duration
    if a.speed_only:
        from peel_ros.core.vision import load_camera
        from peel_ros.core.vision.synthetic import SyntheticMotion
        from peel_ros.sim.scene import render_run

        runs = [RUNS[3]]
        frames = {RUNS[3][0]: render_run(SyntheticMotion(**RUNS[3][1]), load_camera(),
                                         np.arange(int(dur * a.fps)) / a.fps)[0]}
        rows = []
    else:
        rows, frames = accuracy(runs, a.fps, dur, a.noise, a.exposure, with_sheet=not (a.no_sheet or a.quick))
    if rows:
        print(f"# accuracy at {a.fps:g} frames/s, {dur:g} s per run, 640x480; noise sigma {a.noise:g}, "
              f"blur exposure {a.exposure * 1e3:.1f} ms, 10 % frames dropped, 30 % darker")
        print(f"{'run':<16}{'condition':<9}{'valid':>7}{'centre_rms_mm':>15}{'yaw_rms_deg':>13}{'yaw_max_deg':>13}"
              f"{'omega_err_max%':>16}{'resets':>8}  pass")
    worst = {}
    for r in rows:
        ok = all(r[k] <= v for k, v in TARGETS.items() if math.isfinite(r[k])) and all(
            math.isfinite(r[k]) for k in TARGETS)
        r["pass"] = bool(ok)
        for k in TARGETS:
            worst.setdefault((r["condition"], k), []).append(r[k])
        print(f"{r['run']:<16}{r['condition']:<9}{r['valid_frac'] * 100:>6.1f}%{r['centre_rms_mm']:>15.3f}"
              f"{r['yaw_rms_deg']:>13.3f}{r['yaw_max_deg']:>13.2f}{r['omega_rel_err_max'] * 100:>16.2f}"
              f"{r['track_resets']:>8}  {'yes' if ok else 'NO'}")
    print("# worst over runs per condition (targets: centre 1 mm, yaw 2 deg, omega 5 %)")
    for cond in CONDITIONS if rows else ():
        w = {k: np.nanmax(worst[(cond, k)]) for k in TARGETS}
        print(f"  {cond:<8} centre_rms {w['centre_rms_mm']:.3f} mm  yaw_rms {w['yaw_rms_deg']:.3f} deg  "
              f"omega_err_max {w['omega_rel_err_max'] * 100:.2f} %")
    sp = speed(frames[runs[-1][0]], a.noise)
    print("# estimator speed, one core (cv2.setNumThreads(1), pinned), 640x480")
    for k, v in sp.items():
        g = {q: v.get(f"{q}_ms_median", float("nan")) for q in ("plate", "warp", "segment", "total")}
        print(f"  {k:<6} {v['fps']:.0f} frames/s median pass, {v['fps_best_pass']:.0f} best  (median ms: plate "
              f"{g['plate']:.2f}, warp {g['warp']:.2f}, segment {g['segment']:.2f}, total {g['total']:.2f}; "
              f"p99 total {v['total_ms_p99']:.2f})")
    result = {"accuracy": rows, "speed": sp}
    if not a.no_node:
        nl = node_latency(frames[runs[-1][0]])
        result["node"] = nl
        print(f"# node (subprocess, DDS localhost): {nl['poses_received']}/{nl['frames_sent']} poses, image publish -> "
              f"pose received median {nl['end_to_end_ms_median']:.2f} ms, p95 {nl['end_to_end_ms_p95']:.2f} ms; "
              f"in-node receive -> publish mean {nl['node_internal_ms_mean_last']:.2f} ms (estimator alone "
              f"{nl['node_estimator_ms_mean_last']:.2f} ms)")
    if a.json:
        with open(a.json, "w") as fh:
            json.dump(result, fh, indent=2, default=float)
    return 0


if __name__ == "__main__":
    sys.exit(main())
