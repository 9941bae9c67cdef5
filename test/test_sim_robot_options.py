"""sim_robot's options beyond the nominal model: the sheet integrated by Bullet (sheet_backend) and a fitted
effects file (effects): in the world directly, and sim_robot at topic level with each."""
import math

import numpy as np
import pytest
import yaml

from peel_ros.core.arm.kinematics import JOINT_NAMES, load_arm, nominal_q
from peel_ros.core.physics.params import load_object, load_sim
from peel_ros.sim.world import BulletWorld

ARM = load_arm()
Q0 = nominal_q(ARM)
DELAY = {"schema": "peel_ros/effects/1",
         "actuation": {"effect": "command_latency", "form": "delay", "delay_ms": 20.0, "joints": [None] * 4},
         "object_dynamics": None, "sensing": {"effect": "camera_latency", "form": "delay",
                                              "parameters": {"delay_ms": 30.0}}}


def _sine_points(f_hz=5.0, amp=0.02, T=0.6, dt=0.002):
    t = np.arange(0.0, T, dt)
    q = np.tile(Q0, (len(t), 1))
    qd = np.zeros_like(q)
    q[:, 3] += amp * np.sin(2 * math.pi * f_hz * t)
    qd[:, 3] = amp * 2 * math.pi * f_hz * np.cos(2 * math.pi * f_hz * t)
    return [(float(tt), q[k].tolist(), qd[k].tolist()) for k, tt in enumerate(t)]


def test_effects_file_delays_the_joints_by_its_latency(tmp_path):
    """A 20 ms command latency in effects.yaml: joint4 follows the same sine 20 ms later than without it."""
    from peel_ros.core.gap.effects_file import load_effects

    p = tmp_path / "effects.yaml"
    p.write_text(yaml.safe_dump(DELAY))
    traces = {}
    for name, ef in (("nominal", None), ("delayed", load_effects(p))):
        with BulletWorld(arm=ARM, obj=None, effects=ef) as w:
            pts = _sine_points()
            reason = w.submit_trajectory(JOINT_NAMES, pts, 0.0)
            assert reason is None, reason
            q4 = []
            for _ in range(500):
                w.step()
                q4.append(w.joint_state()[0][3] - Q0[3])
            traces[name] = np.array(q4)
    a, b = traces["nominal"][100:450], traces["delayed"][100:450]
    lags = np.arange(0, 41)
    err = [np.sum((traces["delayed"][100 + k:450 + k] - a) ** 2) for k in lags]
    best = int(lags[int(np.argmin(err))])
    assert best == 20, f"delay measured {best} ms"
    assert np.max(np.abs(a)) > 0.015 and np.max(np.abs(b - a)) > 1e-3


def test_bullet_sheet_backend_in_the_world_rests_like_the_kernel():
    """sheet_backend bullet in the simulated robot: the object rests on the still plate as the kernel's does."""
    obj = load_object("cheese")
    pos = {}
    for backend in ("kernel", "bullet"):
        with BulletWorld(arm=ARM, obj=obj, simcfg=load_sim(sheet_backend=backend)) as w:
            for _ in range(20):
                w.step()
            pos[backend] = w.sheet.tile_positions()
            assert type(w.sheet).__name__ == ("SheetSim" if backend == "kernel" else "BulletSheet")
    assert np.max(np.abs(pos["bullet"] - pos["kernel"])) < 1e-4  # m


def test_world_refuses_plate_compliance_effect():
    from peel_ros.core.gap.effects_file import parse_effects

    ef = parse_effects(dict(DELAY, object_dynamics={"effect": "plate_compliance", "form": "compliance",
                                                    "parameters": {"f_n_hz": 20.0, "damping_ratio": 0.1}}))
    with pytest.raises(ValueError, match="plate_compliance"):
        BulletWorld(arm=ARM, obj=None, effects=ef)


@pytest.mark.ros
def test_sim_robot_runs_with_the_bullet_sheet_and_an_effects_file(ros, tmp_path):
    """Topic level: sim_robot with sheet_backend:=bullet and effects:=FILE publishes ground truth of an object at
    rest on the plate and camera frames stamped 30 ms after their capture (the file's camera latency)."""
    from geometry_msgs.msg import PoseStamped
    from sensor_msgs.msg import Image

    p = tmp_path / "effects.yaml"
    p.write_text(yaml.safe_dump(DELAY))
    proc = ros.launch("sim_robot", params={"object": "cheese", "camera_enable": True, "camera_rate_hz": 50.0,
                                           "real_time_factor": 0.0, "sheet_backend": "bullet",
                                           "effects": str(p)})
    pose = ros.collect(PoseStamped, "/peel/ground_truth/object_pose", 50)
    imgs = ros.collect(Image, "/camera/image_raw", 5)
    ros.spin_until(lambda: len(pose) >= 3 and len(imgs) >= 2, 120.0, "ground truth and images (bullet sheet)")
    assert proc.alive()
    last = pose[-1][1].pose.position
    assert math.hypot(last.x, last.y) < 2e-3 and all(map(math.isfinite, (last.x, last.y, last.z)))
    stamps = sorted(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for _, m in imgs)
    # frames are captured every 20 ms from t = 0: the stamps sit 30 ms after a capture instant
    frac = [((s - 0.030) / 0.020) % 1.0 for s in stamps]
    assert all(min(f, 1 - f) < 0.05 for f in frac), stamps


@pytest.mark.ros
def test_sim_robot_refuses_a_bad_effects_file_naming_the_key(ros, tmp_path):
    bad = dict(DELAY, sensing={"effect": "camera_latency", "form": "delay", "parameters": {"delay_ms": 900}})
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(bad))
    proc = ros.launch("sim_robot", params={"object": "none", "camera_enable": False, "effects": str(p)})
    import time

    deadline = time.monotonic() + 30
    while proc.alive() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not proc.alive() and proc.returncode != 0
    assert "sensing.parameters.delay_ms" in proc.output()
    proc2 = ros.launch("sim_robot", params={"object": "none", "camera_enable": False, "sheet_backend": "ode"})
    deadline = time.monotonic() + 30
    while proc2.alive() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not proc2.alive() and "sheet_backend" in proc2.output()


@pytest.mark.ros
def test_sim_robot_keeps_publishing_when_its_publisher_process_dies(ros):
    """sim_robot publishes from a child process; if that child is killed, it says so and goes on publishing
    /joint_states, /clock and the ground truth from its own process within seconds (what was in the pipe to the
    dead child is lost; the stamps still only increase)."""
    import os
    import signal
    import time

    import psutil
    from geometry_msgs.msg import PoseStamped
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    proc = ros.launch("sim_robot", params={"object": "cheese", "camera_enable": False, "real_time_factor": 1.0})
    js = ros.collect(JointState, "/joint_states", 200)
    clock = ros.collect(Clock, "/clock", 50)
    pose = ros.collect(PoseStamped, "/peel/ground_truth/object_pose", 50)
    ros.spin_until(lambda: len(js) >= 50 and len(pose) >= 3, 60.0, "joint states and ground truth from the child")
    kids = [c for c in psutil.Process(proc.proc.pid).children(recursive=True) if "sim_robot_io" in " ".join(c.cmdline())]
    assert len(kids) == 1, "sim_robot publishes from one child process"
    os.kill(kids[0].pid, signal.SIGKILL)
    t_kill = time.monotonic()
    n_js, n_clock, n_pose = len(js), len(clock), len(pose)
    ros.spin_until(lambda: "publisher process ended" in proc.output(), 20.0, "sim_robot to notice its child died")
    ros.spin_until(lambda: len(js) >= n_js + 200 and len(clock) >= n_clock + 50 and len(pose) >= n_pose + 20,
                   30.0, "joint states, clock and ground truth published in-process after the child died")
    assert proc.alive(), proc.output()[-2000:]
    after = [t for t, _ in js if t > t_kill]
    assert after and after[0] - t_kill < 5.0
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for _, m in js]
    assert all(b > a for a, b in zip(stamps, stamps[1:])), "joint state stamps not increasing across the switch"


@pytest.mark.ros
def test_sim_robot_carries_a_tracker_only_at_its_frame_rate(ros, tmp_path):
    """A tracker form in effects.yaml: sim_robot refuses it at another camera rate than the one it was fitted at
    (naming the key) and runs with it at that rate, publishing frames."""
    import time

    from sensor_msgs.msg import Image

    tr = dict(DELAY, sensing={"effect": "camera_latency", "form": "tracker+delay",
                              "parameters": {"delay_ms": 5.0, "tracking_index": 1.4, "frame_rate_hz": 60.0}})
    p = tmp_path / "tracker.yaml"
    p.write_text(yaml.safe_dump(tr))
    proc = ros.launch("sim_robot", params={"object": "cheese", "camera_enable": True, "camera_rate_hz": 30.0,
                                           "effects": str(p)})
    deadline = time.monotonic() + 30
    while proc.alive() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not proc.alive() and proc.returncode != 0
    assert "sensing.parameters.frame_rate_hz is 60 Hz but camera_rate_hz is 30" in proc.output()
    proc2 = ros.launch("sim_robot", params={"object": "cheese", "camera_enable": True, "camera_rate_hz": 60.0,
                                            "real_time_factor": 0.0, "effects": str(p)})
    imgs = ros.collect(Image, "/camera/image_raw", 5)
    ros.spin_until(lambda: len(imgs) >= 3, 120.0, "camera frames with the tracker")
    assert proc2.alive()
