"""The fast kernel path agrees with tiles integrated by PyBullet itself (the paper's laws applied on top)."""
import math
from dataclasses import replace

import numpy as np

from peel_ros.sim.bullet_sheet import BulletSheet as BulletSheetSim
from peel_ros.core.physics.params import ObjectConfig, PlateMotion, SimConfig
from peel_ros.core.physics.sheet import SheetSim


def test_kernel_and_bullet_bodies_agree_on_a_shaking_plate():
    obj = ObjectConfig()
    cfg = replace(SimConfig(), perturb_position_mm=0.0, perturb_yaw_deg=0.0)
    m = PlateMotion(omega_p_rad_s=16 * math.pi, ramp_s=0.02)
    a, b = SheetSim(obj, cfg), BulletSheetSim(obj, cfg)
    try:
        a.step_sinusoid(m, 60)
        b.step_sinusoid(m, 60)
        lift = b.tiles_in_plate()[:, 2].max()
        assert lift > obj.thickness_m  # the plate did throw it: not a trivial rest state
        # two integrators (Bullet's rotation update differs from the kernel's): close, not identical
        assert np.abs(a.x - b.x).max() < min(1e-3, 0.2 * lift)
        ya, yb = a.object_pose_in_plate()[2], b.object_pose_in_plate()[2]
        assert abs(ya) > math.radians(0.5) and abs(ya - yb) < 0.05 * abs(ya)
    finally:
        b.close()


def test_two_bullet_backends_do_not_disturb_each_other():
    obj = ObjectConfig()
    cfg = SimConfig()
    m = PlateMotion(omega_p_rad_s=16 * math.pi)
    a, b = BulletSheetSim(obj, cfg, seed=1), BulletSheetSim(obj, cfg, seed=1)
    try:
        for _ in range(10):
            a.step_sinusoid(m, 1)
            b.step_sinusoid(m, 1)
        assert a.client != b.client and np.array_equal(a.x, b.x)
    finally:
        a.close()
        b.close()
