"""The sheet's integrators (kernel | bullet) and the contact discretisation: same laws, conservative contact."""
import math
from dataclasses import replace

import numpy as np
import pytest

from peel_ros.config import ConfigError, from_dict
from peel_ros.core.physics import sheet_kernel as K
from peel_ros.core.physics.params import ObjectConfig, PlateMotion, SimConfig
from peel_ros.core.physics.sheet import SheetSim, _mat_to_quat_wxyz, _rotvec_to_mat, kernel_params, plate_state_sinusoid
from peel_ros.sim.sheet_backends import make_sheet


def _tile_energy(prm, x, v, q, wb, mode):
    """Kinetic + gravity + contact potential (integral of eq. (1)'s elastic part) of one tile on a flat plate."""
    m, g, k, p = prm[K.P_M], prm[K.P_G], prm[K.P_KCON], prm[K.P_EXP]
    inertia = np.array([prm[K.P_IXX], prm[K.P_IYY], prm[K.P_IZZ]])
    hd, hl = prm[K.P_HALF_D], prm[K.P_HALF_L]
    R = np.zeros((3, 3))
    K._quat_to_mat(q[0], R)
    corners = np.array([[sx * hl, sy * hl, -hd] for sx in (-1, 1) for sy in (-1, 1)])
    depth = -(x[0, 2] + corners @ R[2])
    if mode == "node":
        a, kk = [hd - x[0, 2]], k
    elif mode == "lowest_point":
        a, kk = [depth.max()], k
    else:
        a, kk = list(depth), k / 4
    return (0.5 * m * v[0] @ v[0] + 0.5 * np.sum(inertia * wb[0] ** 2) + m * g * x[0, 2]
            + sum(kk * max(ai, 0.0) ** (p + 1) / (p + 1) for ai in a))


def _bouncing_tile(contact_point: str, seconds: float = 0.3):
    """A spinning tile dropped on a still plate with an elastic, frictionless contact (c_contact = mu = 0):
    energy at the start and its range over the run."""
    obj = replace(ObjectConfig(), c_contact_n_s_per_mm=0.0, mu_s=0.0, mu_k=0.0)
    prm = kernel_params(obj, replace(SimConfig(), contact_point=contact_point))
    hd = prm[K.P_HALF_D]
    x = np.array([[0.0, 0.0, hd + 0.5e-3]])
    v = np.array([[0.0, 0.0, -0.05]])
    q = np.array([_mat_to_quat_wxyz(_rotvec_to_mat(np.array([0.08, 0.05, 0.0])))])
    wb = np.array([[30.0, -20.0, 5.0]])
    none = np.zeros(0, np.int64)
    args = (np.zeros(1, np.int64), none, none, np.zeros((0, 3)), prm, 2e-5, 50)
    scratch = (np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3, 3)), np.zeros(4, np.int64), np.zeros(6))
    e0 = _tile_energy(prm, x, v, q, wb, contact_point)
    es = []
    for k in range(int(round(seconds / 1e-3))):
        K.run_substeps(x, v, q, wb, *args, k * 1e-3, 0, np.zeros(K.S_N), np.zeros((1, 24)), *scratch)
        es.append(_tile_energy(prm, x, v, q, wb, contact_point))
    return e0, min(es), max(es)


@pytest.mark.parametrize("contact_point", ["node", "corners"])
def test_elastic_contact_neither_creates_nor_destroys_energy(contact_point):
    e0, lo, hi = _bouncing_tile(contact_point)
    assert hi < 1.03 * e0 and lo > 0.97 * e0


def test_default_contact_is_conservative():
    """The default contact point must not pump energy into a tile that turns while it touches (measuring the
    overlap at the lowest corner but pushing at the node without the torque did: x15 in 0.3 s)."""
    e0, lo, hi = _bouncing_tile(SimConfig().contact_point)
    assert hi < 1.03 * e0


def test_overlap_at_lowest_corner_pushed_at_node_is_not_conservative():
    """The documented variant: it injects energy (why it is not the default)."""
    e0, _, hi = _bouncing_tile("lowest_point")
    assert hi > 2 * e0


def test_bad_backend_name_is_refused_naming_the_field():
    with pytest.raises(ConfigError, match="sheet_backend"):
        from_dict(SimConfig, {"sheet_backend": "ode"}, where="sim.yaml")
    with pytest.raises(ConfigError, match="sheet_backend"):
        make_sheet("ode", ObjectConfig(), SimConfig())
    with pytest.raises(ConfigError, match="contact_point"):
        SimConfig(contact_point="everywhere")


def test_make_sheet_builds_both_backends_with_one_interface():
    obj, cfg = ObjectConfig(), SimConfig()
    k = make_sheet("kernel", obj, cfg, seed=3)
    b = make_sheet(None, obj, replace(cfg, sheet_backend="bullet"), seed=3)
    try:
        assert type(k) is SheetSim and b.backend == "bullet"
        assert np.array_equal(k.x, b.x)  # the same seeded start
        for name in ("reset", "step_sinusoid", "step_plate", "object_pose_in_plate", "object_omega_b_rad_s",
                     "phase_flags", "tiles_in_plate", "tile_positions", "tile_quaternions_xyzw", "plate_reaction",
                     "check_failure", "center_slip_m", "object_normal_z"):
            assert callable(getattr(b, name))
    finally:
        b.close()


def test_bullet_backend_follows_a_plate_stream_like_the_kernel():
    """step_plate (the arm's interface) on both backends: the same plate stream gives the same sheet."""
    obj = ObjectConfig()
    cfg = replace(SimConfig(), perturb_position_mm=0.0, perturb_yaw_deg=0.0)
    m = PlateMotion(omega_p_rad_s=16 * math.pi, ramp_s=0.02)
    p0 = plate_state_sinusoid(m, 0.0)
    a, b = make_sheet("kernel", obj, cfg, plate=p0), make_sheet("bullet", obj, cfg, plate=p0)
    try:
        fa, fb = np.zeros(3), np.zeros(3)
        for k in range(40):
            p0, p1 = plate_state_sinusoid(m, k * 1e-3), plate_state_sinusoid(m, (k + 1) * 1e-3)
            a.step_plate(p0, p1, 1e-3)
            b.step_plate(p0, p1, 1e-3)
            fa += a.plate_reaction()[0]
            fb += b.plate_reaction()[0]
        lift = a.tiles_in_plate()[:, 2].max() - obj.thickness_m / 2
        assert lift > 0.2e-3  # the plate moved the sheet: not a rest state
        assert np.abs(a.x - b.x).max() < 0.1 * lift
        # the mean force on the plate over the 40 ms (the sheet's momentum balance): same within 10%
        assert np.linalg.norm(fa - fb) < 0.1 * np.linalg.norm(fa)
    finally:
        b.close()


def test_bullet_tiles_are_not_clamped_at_100_rad_s():
    """A floating-base btMultiBody clamps each velocity component at 100; tiles turn faster at landings."""
    b = make_sheet("bullet", ObjectConfig(), replace(SimConfig(), gravity_m_s2=0.0))
    try:
        b.x[:, 2] += 0.1  # in the air, spinning rigidly about the vertical at 300 rad/s
        w = np.array([0.0, 0.0, 300.0])
        b.v[:] = np.cross(w, b.x - b.x.mean(axis=0))
        b.wb[:] = w
        b._sync_to_bullet()
        b.step_sinusoid(PlateMotion(amplitude_deg=0.0, linear_amplitude_mm=0.0), 1)
        assert np.abs(b.wb[:, 2] - 300.0).max() < 30.0
    finally:
        b.close()


SMALL = replace(ObjectConfig(), radius_mm=7.5, mass_g=4 * ObjectConfig().mass_g / 52, mark_tiles=())  # 2 x 2 tiles


def _incline(beta_deg):
    from peel_ros.core.physics.sheet import PlateState

    b = math.radians(beta_deg)
    return PlateState(rotation=np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]]))


@pytest.mark.parametrize("beta_deg, sticks", [(20.0, True), (45.0, False)])
def test_corner_contacts_keep_coulomb_friction(beta_deg, sticks):
    """With 4 contact points per tile the slide law is still eq. (2), g (sin b - mu_k cos b) above atan(mu_s), and a
    tile well below it sticks. (Near atan(mu_s), at 36.5 deg, this variant creeps: its stick is not exact; the
    default "node" contact holds there, test_physics.py::test_tile_sticks_below_atan_mu_s.)"""
    cfg = replace(SimConfig(), perturb_position_mm=0.0, perturb_yaw_deg=0.0, contact_point="corners")
    p = _incline(beta_deg)
    s = SheetSim(SMALL, cfg, plate=p)
    ys = []
    for _ in range(100):
        s.step_plate(p, p, 1e-3)
        ys.append(s.tiles_in_plate()[:, 1].mean())
    if sticks:
        assert abs(ys[-1] - ys[0]) < 1e-8
    else:
        t = np.arange(1, 101) * 1e-3
        acc = 2 * np.polyfit(t[20:], np.array(ys)[20:], 2)[0]
        b = math.radians(beta_deg)
        assert acc == pytest.approx(-9.81 * (math.sin(b) - 0.4 * math.cos(b)), rel=1e-2)


def test_cli_refuses_a_bad_sheet_backend_naming_it(capsys):
    from peel_ros.cli import main

    assert main(["simulate", "--sheet-backend", "ode", "--duration-s", "0.01"]) == 2
    assert "sheet_backend" in capsys.readouterr().err
