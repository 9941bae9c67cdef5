"""Cost of one BulletWorld control step (1 ms) by configuration, and the real-time factor each allows.

    .venv/bin/python bench/bench_sim_robot.py [--seconds 1.0]

Runs the paper's motion (12 deg, 3 mm, 12 Hz) through the JTC core. Prints ms per control step and the
real-time factor for: arm alone, arm + sheet, arm + sheet + a 320x240 camera frame every 33 steps.
"""
import argparse
import math
import sys
import time

import numpy as np


from peel_ros.core.kinematics import JOINT_NAMES, ik_derivatives  # noqa: E402
from peel_ros.core.params import load_object  # noqa: E402
from peel_ros.core.vision.camera import CameraConfig  # noqa: E402
from peel_ros.sim.world import BulletWorld  # noqa: E402


def points(arm, T):
    t = np.arange(0.0, T, 0.005)
    ramp = 0.3
    r = np.where(t < ramp, np.sin(0.5 * math.pi * t / ramp) ** 2, 1.0)
    rd = np.where(t < ramp, 0.5 * math.pi / ramp * np.sin(math.pi * t / ramp), 0.0)
    rdd = np.where(t < ramp, 0.5 * (math.pi / ramp) ** 2 * np.cos(math.pi * t / ramp), 0.0)
    wp = 24 * math.pi
    s, c = np.sin(wp * t), np.cos(wp * t)
    sig = lambda a: (a * r * s, a * (rd * s + r * wp * c), a * (rdd * s + 2 * rd * wp * c - r * wp * wp * s))
    X, th = sig(3e-3), sig(-math.radians(12))
    q, qd, _ = ik_derivatives(arm, X[0], X[1], X[2], th[0], th[1], th[2])
    return [(float(x), q[k].tolist(), qd[k].tolist()) for k, x in enumerate(t)]


def measure(name, obj, camera, seconds):
    w = BulletWorld(obj=obj, camera=camera)
    w.submit_trajectory(list(JOINT_NAMES), points(w.arm, seconds + 0.2), 0.0)
    if camera is not None:
        w.render()  # scene assets
    w.run(0.05)  # warm-up (numba kernels loaded)
    n = int(round(seconds / w.dt))
    t0 = time.perf_counter()
    for k in range(n):
        w.step()
        if camera is not None and k % 33 == 0:
            w.render()
    el = time.perf_counter() - t0
    err = np.abs(w.tracking_error()).max()
    w.close()
    print(f"{name:34s} {el / n * 1e3:6.3f} ms/step   real-time factor {seconds / el:5.2f}   "
          f"|tracking error| {err:.1e} rad")
    return el / n


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=1.0)
    a = ap.parse_args()
    cheese = load_object("cheese")
    base = measure("arm only", None, None, a.seconds)
    sheet = measure("arm + sheet (cheese)", cheese, None, a.seconds)
    cam = measure("arm + sheet + camera 320x240 @30Hz", cheese, CameraConfig(width=320, height=240), a.seconds)
    print(f"ratios: sheet/arm {sheet / base:.1f}x, camera adds {(cam - sheet) / sheet * 100:.0f} % to arm+sheet")


if __name__ == "__main__":
    main()
