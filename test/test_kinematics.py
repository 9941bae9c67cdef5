"""Arm kinematics (core.arm.kinematics): IK/FK round trip, passive joint3, Jacobian derivatives, workspace, URDF."""
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from peel_ros.config import ConfigError, config_dir, from_dict
from peel_ros.core.arm.kinematics import (JOINT_NAMES, ArmConfig, WorkspaceError, fk, ik, ik_derivatives, load_arm,
                                      nominal_q, plate_xtheta, wrist_point)

ARM = load_arm()
URDF = config_dir().parent / "urdf" / "peel_arm.urdf"


def test_yaml_equals_defaults_and_nominal_plate_position():
    assert ARM == ArmConfig()
    pos, R = fk(ARM, nominal_q(ARM))
    np.testing.assert_allclose(pos, [0.95, 0.0, 0.30], atol=1e-12)
    np.testing.assert_allclose(R, np.eye(3), atol=1e-12)


def test_ik_fk_round_trip_and_passive_joint3():
    rng = np.random.default_rng(1)
    X = rng.uniform(-0.05, 0.05, 200)
    th = rng.uniform(-1.0, 1.0, 200)
    q = ik(ARM, X, th)
    assert q.shape == (200, 4)
    np.testing.assert_allclose(q[:, 2], -(q[:, 0] + q[:, 1]), atol=1e-12)
    X2, th2 = plate_xtheta(ARM, q)
    np.testing.assert_allclose(X2, X, atol=1e-12)
    np.testing.assert_allclose(th2, th, atol=1e-12)
    pos, R = fk(ARM, q)
    np.testing.assert_allclose(pos[:, 0], 0.95 + X, atol=1e-12)
    np.testing.assert_allclose(pos[:, 1:], np.tile([0.0, 0.30], (200, 1)), atol=1e-12)
    # rotation about world x by Theta: the plate normal is (0, -sin, cos)
    np.testing.assert_allclose(R[:, :, 2], np.stack([0 * th, -np.sin(th), np.cos(th)], 1), atol=1e-12)
    np.testing.assert_allclose(R[:, :, 0], np.tile([1.0, 0, 0], (200, 1)), atol=1e-12)


def test_elbow_up_means_elbow_on_plus_y():
    q = ik(ARM, np.linspace(-0.05, 0.05, 11), 0.0)
    assert np.all(q[:, 0] > 0) and np.all(q[:, 1] < 0)
    elbow_y = ARM.link1_m * np.sin(q[:, 0])
    assert np.all(elbow_y > 0)
    np.testing.assert_allclose(wrist_point(ARM, q)[:, 1], 0.0, atol=1e-12)


def test_jacobian_derivatives_match_finite_differences():
    dt = 1e-5
    t = np.arange(0.0, 0.2, dt)
    w, B, A = 2 * math.pi * 12, 3e-3, 0.2
    X, Xd, Xdd = B * np.sin(w * t), B * w * np.cos(w * t), -B * w * w * np.sin(w * t)
    th, thd, thdd = -A * np.sin(w * t), -A * w * np.cos(w * t), A * w * w * np.sin(w * t)
    q, qd, qdd = ik_derivatives(ARM, X, Xd, Xdd, th, thd, thdd)
    fd_v = np.gradient(q, dt, axis=0)
    fd_a = np.gradient(qd, dt, axis=0)
    s = slice(5, -5)
    np.testing.assert_allclose(qd[s], fd_v[s], atol=1e-5 * np.abs(qd).max())
    np.testing.assert_allclose(qdd[s], fd_a[s], atol=1e-4 * np.abs(qdd).max())
    # the plate really moves along x only: d/dt of the FK position equals (Xd, 0, 0)
    pos, _ = fk(ARM, q)
    np.testing.assert_allclose(np.gradient(pos[:, 0], dt)[s], Xd[s], atol=1e-6)


def test_outside_workspace_names_the_value():
    with pytest.raises(WorkspaceError, match=r"X = 200\.000 mm"):
        ik(ARM, 0.2, 0.0)
    with pytest.raises(WorkspaceError, match="X = -440"):
        ik(ARM, np.array([0.0, -0.44]), 0.0)
    with pytest.raises(WorkspaceError):
        ik(ARM, 0.0, float("nan"))


def test_config_validation_names_the_field():
    with pytest.raises(ConfigError, match="wrist_x0_m"):
        ArmConfig(wrist_x0_m=0.7)
    with pytest.raises(ConfigError, match="link1_m"):
        from_dict(ArmConfig, {"link1_m": -1.0})
    with pytest.raises(ConfigError, match="unknown key"):
        from_dict(ArmConfig, {"link_1": 0.3})
    with pytest.raises(ConfigError, match="joints"):
        from_dict(ArmConfig, {"joints": [dict(name="j", lower_rad=-1.0, upper_rad=1.0, velocity_rad_s=1.0,
                                                   acceleration_rad_s2=1.0)]})


def test_urdf_matches_config():
    root = ET.parse(URDF).getroot()
    joints = {j.get("name"): j for j in root.findall("joint")}
    links = {l.get("name") for l in root.findall("link")}
    assert {"plate", "plate_top"} <= links
    for jl in ARM.joints:
        j = joints[jl.name]
        assert j.get("type") == "revolute"
        lim = j.find("limit")
        assert float(lim.get("lower")) == jl.lower_rad and float(lim.get("upper")) == jl.upper_rad
        assert float(lim.get("velocity")) == jl.velocity_rad_s and float(lim.get("effort")) == jl.effort_nm
    axis = {n: tuple(float(v) for v in joints[n].find("axis").get("xyz").split()) for n in JOINT_NAMES}
    assert axis == {"joint1": (0, 0, 1), "joint2": (0, 0, 1), "joint3": (0, 0, 1), "joint4": (1, 0, 0)}
    xyz = {n: [float(v) for v in j.find("origin").get("xyz").split()] for n, j in joints.items()}
    assert xyz["joint1"][2] == ARM.base_height_m
    assert xyz["joint2"][0] == ARM.link1_m and xyz["joint3"][0] == ARM.link2_m
    assert xyz["plate_joint"][0] == ARM.bar_length_m
    for l in root.findall("link"):
        m = l.find("inertial/mass")
        assert m is not None and float(m.get("value")) > 0, l.get("name")


def test_urdf_fk_in_pybullet_matches_fk():
    pb = pytest.importorskip("pybullet")
    cid = pb.connect(pb.DIRECT)
    try:
        body = pb.loadURDF(str(URDF), useFixedBase=True, physicsClientId=cid)
        names = [pb.getJointInfo(body, i, physicsClientId=cid)[1].decode() for i in range(4)]
        assert names == list(JOINT_NAMES)
        plate = [i for i in range(pb.getNumJoints(body, physicsClientId=cid))
                 if pb.getJointInfo(body, i, physicsClientId=cid)[12].decode() == "plate"][0]
        for X, th in ((0.0, 0.0), (0.004, 0.3), (-0.01, -0.5)):
            q = ik(ARM, X, th)
            for i in range(4):
                pb.resetJointState(body, i, q[i], physicsClientId=cid)
            st = pb.getLinkState(body, plate, computeForwardKinematics=True, physicsClientId=cid)
            pos, R = fk(ARM, q)
            np.testing.assert_allclose(st[4], pos, atol=1e-6)
            np.testing.assert_allclose(np.array(pb.getMatrixFromQuaternion(st[5])).reshape(3, 3), R, atol=1e-6)
    finally:
        pb.disconnect(physicsClientId=cid)
