"""PyBullet test rigs for the paper's parameter estimation (section V, Fig. 6), generating CSVs from known parameters.

Bending rig (Fig. 6(a)): two links of length l, each a point mass m at its centre (the paper's node model, Fig. 5),
in a vertical plane. The base is the clamp. Joint 1 at the clamp sets phi_1 (angle of link 1 below the horizontal);
by default it is a fixed joint at ``clamp_deg`` (phi_1 constant), with ``compliant_clamp`` it is a second
Kelvin-Voigt bending joint (same k_b, c_b) so phi_1(t) moves too. Joint 2, at the link junction, is the bending
joint: phi_2 = angle of link 2 relative to link 1, positive = sagging down; torque = -k_b phi_2 - c_b dphi_2/dt
applied with TORQUE_CONTROL after disabling the default motors (VELOCITY_CONTROL, force 0). The sheet is released
at rest from ``initial_phi2_deg`` and sags/oscillates under gravity.

Compression rig (Fig. 6(b)): a loading plate of mass M rests on the link (thickness d) on a table. The link is a
prismatic Kelvin-Voigt joint between table and plate: s = compression (positive down), force = -k_s s - c_s ds/dt.
A known load F(t) = F0 (1 - cos 2 pi f t) / 2 presses the plate (a load-controlled dynamic test). The load cell
reads f_s = F(t) + M g, the total load on the specimen, so f_s = k_s s + c_s ds/dt + M d2s/dt2.

Sensor noise (``NoiseConfig``): white Gaussian, angle 0.2 deg, displacement 5 um, force 1 mN (one sigma).
All internal quantities are SI; CSVs are written in the paper's units (deg, mm, N).
"""
from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass

import numpy as np

from peel_ros.config import check, check_positive, config_dir, load_yaml
from peel_ros.core.estimation.viscoelastic import BendingData, CompressionData

DEG = math.pi / 180.0


@dataclass(frozen=True)
class NoiseConfig:
    """One-sigma white Gaussian sensor noise (0 = clean)."""

    angle_deg: float = 0.2
    displacement_um: float = 5.0
    force_mn: float = 1.0
    seed: int = 0

    def __post_init__(self) -> None:
        check_positive(self, "angle_deg", "displacement_um", "force_mn", allow_zero=True)
        check(self.seed >= 0, "NoiseConfig.seed", "must be >= 0")


@dataclass(frozen=True)
class BendingRigConfig:
    """Two-link cantilever (Fig. 6(a)); defaults are the paper's cheese link (section V-B)."""

    mass_g: float = 0.285
    link_mm: float = 10.0
    k_b_nmm_per_deg: float = 2.72e-3
    c_b_nmm_s_per_deg: float = 4.23e-6
    clamp_deg: float = 0.0
    compliant_clamp: bool = False
    initial_phi2_deg: float = 0.0
    duration_s: float = 0.4
    sample_hz: float = 1000.0
    dt_s: float = 1.0e-5
    gravity_m_s2: float = 9.81

    def __post_init__(self) -> None:
        check_positive(self, "mass_g", "link_mm", "k_b_nmm_per_deg", "duration_s", "sample_hz", "dt_s",
                       "gravity_m_s2")
        check_positive(self, "c_b_nmm_s_per_deg", allow_zero=True)
        n = 1.0 / (self.sample_hz * self.dt_s)
        check(abs(n - round(n)) < 1e-6 and round(n) >= 1, "BendingRigConfig.dt_s",
              f"1/sample_hz must be an integer multiple of dt_s, got ratio {n:.4f}")
        check(abs(self.clamp_deg) < 80 and abs(self.initial_phi2_deg) < 80, "BendingRigConfig.clamp_deg",
              "clamp and initial angles must be within +-80 deg")


@dataclass(frozen=True)
class CompressionRigConfig:
    """Load-controlled compression of one link (Fig. 6(b)); defaults are the paper's cheese (section V-B)."""

    link_mm: float = 10.0
    thickness_mm: float = 2.5
    k_s_n_per_mm: float = 12.0
    c_s_n_s_per_mm: float = 7.9e-3
    plate_mass_g: float = 10.0
    load_n: float = 3.0
    load_hz: float = 20.0
    duration_s: float = 0.5
    sample_hz: float = 1000.0
    dt_s: float = 1.0e-5
    gravity_m_s2: float = 9.81

    def __post_init__(self) -> None:
        check_positive(self, "link_mm", "thickness_mm", "k_s_n_per_mm", "plate_mass_g", "load_n", "load_hz",
                       "duration_s", "sample_hz", "dt_s")
        check_positive(self, "c_s_n_s_per_mm", "gravity_m_s2", allow_zero=True)
        n = 1.0 / (self.sample_hz * self.dt_s)
        check(abs(n - round(n)) < 1e-6 and round(n) >= 1, "CompressionRigConfig.dt_s",
              f"1/sample_hz must be an integer multiple of dt_s, got ratio {n:.4f}")


def load_rig_configs(path: str | os.PathLike | None = None):
    """(BendingRigConfig, CompressionRigConfig, NoiseConfig) from config/estimation.yaml sections."""
    p = path or (config_dir() / "estimation.yaml")
    return (load_yaml(BendingRigConfig, p, "bending_rig"), load_yaml(CompressionRigConfig, p, "compression_rig"),
            load_yaml(NoiseConfig, p, "noise"))


def _link_xml(name: str, mass: float, com_x: float) -> str:
    # point mass at the link centre: a tiny inertia (radius of gyration 0.1 mm) keeps Bullet well-posed
    i = mass * 1e-8
    return (f'<link name="{name}"><inertial><origin xyz="{com_x} 0 0"/><mass value="{mass}"/>'
            f'<inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial></link>')


def _bending_urdf(cfg: BendingRigConfig) -> str:
    m, l = cfg.mass_g * 1e-3, cfg.link_mm * 1e-3
    j1 = "revolute" if cfg.compliant_clamp else "fixed"
    lim = '<limit lower="-3" upper="3" effort="1" velocity="100"/>'
    return (
        '<?xml version="1.0"?><robot name="bending_rig">'
        '<link name="clamp"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/>'
        '</inertial></link>'
        + _link_xml("link1", m, l / 2) + _link_xml("link2", m, l / 2)
        + f'<joint name="phi1" type="{j1}"><parent link="clamp"/><child link="link1"/>'
          f'<origin xyz="0 0 0" rpy="0 {cfg.clamp_deg * DEG} 0"/><axis xyz="0 1 0"/>{lim}</joint>'
        + f'<joint name="phi2" type="revolute"><parent link="link1"/><child link="link2"/>'
          f'<origin xyz="{l} 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>{lim}</joint>'
        + '</robot>')


def _compression_urdf(cfg: CompressionRigConfig) -> str:
    M = cfg.plate_mass_g * 1e-3
    i = M * 1e-6
    return (
        '<?xml version="1.0"?><robot name="compression_rig"><link name="table"><inertial><mass value="0"/>'
        '<inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        f'<link name="plate"><inertial><origin xyz="0 0 0"/><mass value="{M}"/>'
        f'<inertia ixx="{i}" iyy="{i}" izz="{i}" ixy="0" ixz="0" iyz="0"/></inertial></link>'
        '<joint name="s" type="prismatic"><parent link="table"/><child link="plate"/>'
        f'<origin xyz="0 0 {cfg.thickness_mm * 1e-3}"/><axis xyz="0 0 -1"/>'
        '<limit lower="-1" upper="1" effort="100" velocity="100"/></joint></robot>')


def _load_urdf(text: str, cid: int, pb):
    fd, path = tempfile.mkstemp(suffix=".urdf")
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        return pb.loadURDF(path, useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
    finally:
        os.unlink(path)


def _setup(pb, dt: float, g: float) -> int:
    cid = pb.connect(pb.DIRECT)
    pb.setGravity(0, 0, -g, physicsClientId=cid)
    pb.setPhysicsEngineParameter(fixedTimeStep=dt, numSubSteps=0, physicsClientId=cid)
    return cid


def _free_joints(pb, body: int, joints: list[int], cid: int) -> None:
    """No default motors, no Bullet damping: the Kelvin-Voigt torque is the only joint load."""
    for j in range(-1, pb.getNumJoints(body, physicsClientId=cid)):
        pb.changeDynamics(body, j, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0, physicsClientId=cid)
    pb.setJointMotorControlArray(body, joints, pb.VELOCITY_CONTROL, forces=[0.0] * len(joints),
                                 physicsClientId=cid)


def simulate_bending(cfg: BendingRigConfig = BendingRigConfig(), noise: NoiseConfig | None = None) -> BendingData:
    """Run the cantilever rig; return sampled phi_1, phi_2 (rad) with optional sensor noise."""
    import pybullet as pb

    k = cfg.k_b_nmm_per_deg * 1e-3 / DEG
    c = cfg.c_b_nmm_s_per_deg * 1e-3 / DEG
    cid = _setup(pb, cfg.dt_s, cfg.gravity_m_s2)
    try:
        body = _load_urdf(_bending_urdf(cfg), cid, pb)
        names = {pb.getJointInfo(body, j, physicsClientId=cid)[1].decode(): j
                 for j in range(pb.getNumJoints(body, physicsClientId=cid))}
        j2 = names["phi2"]
        active = [names["phi1"], j2] if cfg.compliant_clamp else [j2]
        _free_joints(pb, body, active, cid)
        pb.resetJointState(body, j2, cfg.initial_phi2_deg * DEG, 0.0, physicsClientId=cid)
        sub = int(round(1.0 / (cfg.sample_hz * cfg.dt_s)))
        n = int(round(cfg.duration_s * cfg.sample_hz)) + 1
        out = np.empty((n, 2))
        for i in range(n * sub):
            states = pb.getJointStates(body, active, physicsClientId=cid)
            q = np.array([s[0] for s in states])
            qd = np.array([s[1] for s in states])
            if i % sub == 0:
                q2 = q[-1]
                q1 = q[0] if cfg.compliant_clamp else 0.0
                out[i // sub] = (cfg.clamp_deg * DEG + q1, q2)
            tau = -k * q - c * qd
            pb.setJointMotorControlArray(body, active, pb.TORQUE_CONTROL, forces=tau.tolist(), physicsClientId=cid)
            pb.stepSimulation(physicsClientId=cid)
    finally:
        pb.disconnect(physicsClientId=cid)
    t = np.arange(n) / cfg.sample_hz
    if noise is not None and noise.angle_deg > 0:
        rng = np.random.default_rng(noise.seed)
        out = out + rng.normal(0.0, noise.angle_deg * DEG, out.shape)
    return BendingData(t=t, phi1=out[:, 0], phi2=out[:, 1], source="bending rig")


def compression_load(cfg: CompressionRigConfig, t):
    """The applied actuator load F(t) (N)."""
    return cfg.load_n * 0.5 * (1.0 - np.cos(2 * np.pi * cfg.load_hz * np.asarray(t)))


def simulate_compression(cfg: CompressionRigConfig = CompressionRigConfig(),
                         noise: NoiseConfig | None = None) -> CompressionData:
    """Run the compression rig; return sampled s (m) and load-cell force f_s (N) with optional noise."""
    import pybullet as pb

    k = cfg.k_s_n_per_mm * 1e3
    c = cfg.c_s_n_s_per_mm * 1e3
    M = cfg.plate_mass_g * 1e-3
    cid = _setup(pb, cfg.dt_s, cfg.gravity_m_s2)
    try:
        body = _load_urdf(_compression_urdf(cfg), cid, pb)
        _free_joints(pb, body, [0], cid)
        sub = int(round(1.0 / (cfg.sample_hz * cfg.dt_s)))
        n = int(round(cfg.duration_s * cfg.sample_hz)) + 1
        s_out = np.empty(n)
        f_out = np.empty(n)
        for i in range(n * sub):
            s, sd = pb.getJointState(body, 0, physicsClientId=cid)[:2]
            load = float(compression_load(cfg, i * cfg.dt_s))
            if i % sub == 0:
                s_out[i // sub] = s
                f_out[i // sub] = load + M * cfg.gravity_m_s2
            # joint axis points down: a positive joint force compresses; gravity acts on the plate already
            pb.setJointMotorControl2(body, 0, pb.TORQUE_CONTROL, force=load - k * s - c * sd, physicsClientId=cid)
            pb.stepSimulation(physicsClientId=cid)
    finally:
        pb.disconnect(physicsClientId=cid)
    t = np.arange(n) / cfg.sample_hz
    if noise is not None:
        rng = np.random.default_rng(noise.seed + 1)
        s_out = s_out + rng.normal(0.0, noise.displacement_um * 1e-6, n) * (noise.displacement_um > 0)
        f_out = f_out + rng.normal(0.0, noise.force_mn * 1e-3, n) * (noise.force_mn > 0)
    return CompressionData(t=t, s=s_out, f=f_out, source="compression rig")


def write_bending_csv(data: BendingData, path: str | os.PathLike, comment: str = "") -> None:
    """CSV with columns t_s, phi1_deg, phi2_deg (``comment`` lines are prefixed with '#')."""
    _write(path, comment, "t_s,phi1_deg,phi2_deg",
           np.column_stack([data.t, data.phi1 / DEG, data.phi2 / DEG]))


def write_compression_csv(data: CompressionData, path: str | os.PathLike, comment: str = "") -> None:
    """CSV with columns t_s, s_mm, f_n."""
    _write(path, comment, "t_s,s_mm,f_n", np.column_stack([data.t, data.s * 1e3, data.f]))


def _write(path, comment: str, header: str, arr: np.ndarray) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        for line in comment.splitlines():
            fh.write(f"# {line}\n")
        fh.write(header + "\n")
        np.savetxt(fh, arr, delimiter=",", fmt="%.9g")


__all__ = ["NoiseConfig", "BendingRigConfig", "CompressionRigConfig", "load_rig_configs", "simulate_bending",
           "simulate_compression", "compression_load", "write_bending_csv", "write_compression_csv"]
