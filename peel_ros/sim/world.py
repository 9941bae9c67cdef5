"""The simulated robot: the PyBullet arm (urdf/peel_arm.urdf) carrying the sheet of ``peel_ros.core.physics.sheet``.

``BulletWorld`` (ROS-free) owns one PyBullet DIRECT client (every call passes ``physicsClientId``, so two
worlds in one process are independent) and advances in control steps of ``control_dt_s`` (1 ms; an integer
multiple of the sheet substep, dm_control style). One control step:

1. sample the joint trajectory follower (``peel_ros.core.arm.jtc``) at the end of the step; joint3 is slaved to
   ``-(q1 + q2)`` as the real robot's linear guide does;
2. send position targets with velocity feed-forward to PyBullet's joint motors (bounded by the URDF
   efforts), apply the sheet's reaction of the previous step to the plate link;
3. ``stepSimulation``; read the plate frame (link ``plate``: top-surface centre) before/after the step,
   accelerations by finite difference of the velocities over the step;
4. ``SheetSim.step_plate`` with these two plate states (constant acceleration across the step).

Only the control step's own work happens every step: the camera frame (``peel_ros.sim.scene``; by default
``FastPlateRenderer`` from the known plate and tile poses, or TinyRenderer in a second DIRECT client) is
drawn only when :meth:`BulletWorld.render` is called, the ground truth (Kabsch fit) only when
:meth:`object_pose` is called, the failure criteria every ``failure_check_steps``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pybullet as pb

from peel_ros.config import check, check_positive, config_dir, load_yaml
from peel_ros.core.arm.jtc import JointLimits, JointTrajectoryFollower
from peel_ros.core.arm.kinematics import JOINT_NAMES, ArmConfig, fk, load_arm, nominal_q
from peel_ros.core.physics.params import ObjectConfig, SimConfig, load_sim


@dataclass(frozen=True)
class WorldConfig:
    """Numerics of the simulated robot (config/sim_robot.yaml, section ``world``)."""

    control_dt_s: float = 1.0e-3
    # PyBullet POSITION_CONTROL motor gains (Bullet's velocity-constraint motor: kp on position error,
    # kd on velocity error; the force is bounded by the URDF effort)
    position_gain: float = 1.0
    velocity_gain: float = 1.0
    # apply the sheet's force/torque on the plate link (one control step late)
    apply_reaction: bool = True
    # a trajectory stamp further than this from now is refused
    max_stamp_offset_s: float = 1.0
    # the phase (sliding/walking/running) is classified per plate cycle (joint4 velocity upward zero crossings);
    # a "cycle" is closed after this long at the latest
    max_phase_window_s: float = 0.5
    # check the sheet's failure criteria every this many control steps
    failure_check_steps: int = 10
    # camera renderer: "fast" (peel_ros.sim.scene.FastPlateRenderer, OpenCV from the known poses) or
    # "tiny" (PyBullet's ER_TINY_RENDERER on a visual copy of the scene; 10-40x slower)
    renderer: str = "fast"
    # the object counts as lost (ground truth stops) when at least this fraction of its tile centres lies
    # outside the plate's top face ("off_plate": a quarter of the object over the edge) or outside the
    # camera image ("out_of_view")
    off_plate_fraction: float = 0.25
    out_of_view_fraction: float = 0.1

    def __post_init__(self) -> None:
        check_positive(self, "control_dt_s", "position_gain", "velocity_gain", "max_stamp_offset_s",
                       "max_phase_window_s")
        check(self.control_dt_s <= 0.01, "WorldConfig.control_dt_s", f"must be <= 0.01 s, got {self.control_dt_s}")
        check(self.position_gain <= 1.0 and self.velocity_gain <= 2.0, "WorldConfig.position_gain",
              "PyBullet motor gains must be <= 1 (position) and <= 2 (velocity)")
        check(isinstance(self.failure_check_steps, int) and self.failure_check_steps >= 1,
              "WorldConfig.failure_check_steps", "must be an integer >= 1")
        check(0.0 < self.off_plate_fraction <= 1.0 and 0.0 < self.out_of_view_fraction <= 1.0,
              "WorldConfig.off_plate_fraction", "fractions must be in (0, 1]")
        check(self.renderer in ("fast", "tiny"), "WorldConfig.renderer",
              f"must be 'fast' or 'tiny', got {self.renderer!r}")


def load_world_config(path: str | Path | None = None) -> WorldConfig:
    p = Path(path) if path else config_dir() / "sim_robot.yaml"
    return load_yaml(WorldConfig, p, section="world")


def urdf_path() -> Path:
    for cand in (config_dir().parent / "urdf" / "peel_arm.urdf", Path(__file__).resolve().parents[2] / "urdf" / "peel_arm.urdf"):
        if cand.is_file():
            return cand
    try:  # installed with colcon
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory("peel_ros")) / "urdf" / "peel_arm.urdf"
    except Exception:  # pragma: no cover
        return config_dir().parent / "urdf" / "peel_arm.urdf"


def _quat_xyzw_to_mat(q) -> np.ndarray:
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def displace_snapshot(snap: tuple, pose: tuple, seen: tuple) -> tuple:
    """A :meth:`BulletWorld.camera_snapshot` with the object moved rigidly, in the plate's plane, from its pose
    (x, y, yaw in the plate frame) to ``seen``: what a camera shows when its pipeline reports ``seen`` (the
    effects file's tracker). The plate and the tiles' heights above it are unchanged."""
    plate_p, plate_q, x, q = snap
    if x is None:
        return snap
    Rp = _quat_xyzw_to_mat(plate_q)
    o = np.asarray(plate_p, float)
    loc = (x - o) @ Rp
    dyaw = float(seen[2] - pose[2])
    c, s = np.cos(dyaw), np.sin(dyaw)
    rel = loc[:, :2] - np.array(pose[:2])
    loc = loc.copy()
    loc[:, 0] = c * rel[:, 0] - s * rel[:, 1] + seen[0]
    loc[:, 1] = s * rel[:, 0] + c * rel[:, 1] + seen[1]
    n = Rp[:, 2] * np.sin(dyaw / 2)   # the rotation about the plate's normal, xyzw, applied before each tile's
    rw, (rx, ry, rz) = np.cos(dyaw / 2), n
    qx, qy, qz, qw = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    q2 = np.stack([rw * qx + rx * qw + ry * qz - rz * qy, rw * qy - rx * qz + ry * qw + rz * qx,
                   rw * qz + rx * qy - ry * qx + rz * qw, rw * qw - rx * qx - ry * qy - rz * qz], axis=1)
    return plate_p, plate_q, o + loc @ Rp.T, q2


PHASES = ("sliding", "walking", "running")


class BulletWorld:
    """The arm + sheet + camera scene. Deterministic for a given seed; instances are independent.

    ``obj=None`` simulates the arm alone (no sheet).
    """

    def __init__(self, arm: ArmConfig | None = None, obj: ObjectConfig | None = None,
                 simcfg: SimConfig | None = None, cfg: WorldConfig | None = None, camera=None, seed: int = 0,
                 urdf: str | Path | None = None, effects=None) -> None:
        self.arm = arm or load_arm()
        self.cfg = cfg or load_world_config()
        self.simcfg = simcfg or load_sim()
        self.obj = obj
        self.camera = camera
        self.seed = int(seed)
        dt = self.cfg.control_dt_s
        if obj is not None:
            ratio = dt / self.simcfg.dt_s
            check(abs(ratio - round(ratio)) < 1e-6 and round(ratio) >= 1, "WorldConfig.control_dt_s",
                  f"must be an integer multiple of the sheet substep {self.simcfg.dt_s} s, got ratio {ratio:.4f}")
        self.dt = dt
        self.cid = pb.connect(pb.DIRECT)
        c = self.cid
        pb.setGravity(0, 0, -self.simcfg.gravity_m_s2, physicsClientId=c)
        pb.setTimeStep(dt, physicsClientId=c)
        self.body = pb.loadURDF(str(urdf or urdf_path()), useFixedBase=True, flags=pb.URDF_USE_INERTIA_FROM_FILE,
                                physicsClientId=c)
        names = {}
        links = {}
        for j in range(pb.getNumJoints(self.body, physicsClientId=c)):
            info = pb.getJointInfo(self.body, j, physicsClientId=c)
            names[info[1].decode()] = j
            links[info[12].decode()] = j
        missing = [n for n in JOINT_NAMES if n not in names] + ([] if "plate" in links else ["link plate"])
        if missing:
            raise ValueError(f"{urdf or urdf_path()}: missing {missing}")
        self.joint_ids = [names[n] for n in JOINT_NAMES]
        self.plate_link = links["plate"]
        self.efforts = [j.effort_nm for j in self.arm.joints]
        self.limits = JointLimits.from_arm(self.arm)
        self.q0 = nominal_q(self.arm)
        self.follower = JointTrajectoryFollower(self.limits, self.q0, dt, self.cfg.max_stamp_offset_s)
        # fitted unmodelled effects (peel gap diagnose's effects.yaml, peel_ros.core.gap.effects_file.EffectsFile):
        # the servo filters the joint commands, the object-stage effect goes into the sheet
        self.effects = effects
        if effects is not None and effects.object_dynamics is not None \
                and effects.object_dynamics.effect == "plate_compliance":
            raise ValueError("effects: object_dynamics plate_compliance is not available in the simulated robot "
                             "(its arm has no bar mode); use it with peel simulate / peel sweep")
        self.actuation = None
        self.sheet = None
        self._scene = None
        self._render_cid = None
        self.reset_arm()
        if obj is not None:
            from peel_ros.sim.sheet_backends import make_sheet

            self.sheet = make_sheet(self.simcfg.sheet_backend, obj, self.simcfg, plate=self.plate_state(),
                                    seed=self.seed, effects=effects.sheet_effects() if effects is not None else None)
        self._reset_counters()

    # ---- state ------------------------------------------------------------------------------------------
    def _reset_counters(self) -> None:
        self.steps = 0
        self.failure: str | None = None
        self.lost: str | None = None
        self.lost_reason: str | None = None
        self._react = (np.zeros(3), np.zeros(3))
        self._phase_acc = [False, False]
        self._phase_t0 = self.time_s
        self._last_qd4 = 0.0
        self.phase: str | None = None
        self.cmd = (self.q0.copy(), np.zeros(4))
        self._prev_plate = self.plate_state()

    def reset_arm(self) -> None:
        """Arm at the nominal pose (X = 0, Theta = 0), at rest; time 0; no trajectory."""
        c = self.cid
        for i, j in enumerate(self.joint_ids):
            pb.resetJointState(self.body, j, float(self.q0[i]), 0.0, physicsClientId=c)
        self.time_s = 0.0
        self.follower.reset(self.q0)
        if self.effects is not None:
            self.actuation = self.effects.actuation_filter(self.dt, self.q0)
            self._q_act = self.q0.copy()

    def reset_object(self, seed: int | None = None) -> None:
        """Put the object back, resting centred on the plate where the plate is now (the arm keeps going)."""
        if self.sheet is not None:
            self.sheet.reset(self.plate_state(), seed=self.seed if seed is None else seed)
        self.failure = None
        self.lost = self.lost_reason = None
        self._react = (np.zeros(3), np.zeros(3))
        self._phase_acc = [False, False]
        self._phase_t0 = self.time_s
        self.phase = None

    def joint_state(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position, velocity, effort) of joint1..joint4."""
        st = pb.getJointStates(self.body, self.joint_ids, physicsClientId=self.cid)
        return (np.array([s[0] for s in st]), np.array([s[1] for s in st]), np.array([s[3] for s in st]))

    def plate_state(self, accel: tuple[np.ndarray, np.ndarray] | None = None):
        """The plate frame (top-surface centre) as a ``PlateState``, world, SI."""
        from peel_ros.core.physics.sheet import PlateState

        ls = pb.getLinkState(self.body, self.plate_link, computeLinkVelocity=1, computeForwardKinematics=1,
                             physicsClientId=self.cid)
        (cx, cy, cz), (px, py, pz), (vx, vy, vz), (wx, wy, wz) = ls[0], ls[4], ls[6], ls[7]
        rx, ry, rz = px - cx, py - cy, pz - cz
        # v = v_com + w x (p_frame - p_com), written out (same arithmetic as np.cross, without its overhead)
        v = np.array([vx + (wy * rz - wz * ry), vy + (wz * rx - wx * rz), vz + (wx * ry - wy * rx)])
        a, al = accel if accel is not None else ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        return PlateState(np.array(ls[4]), _quat_xyzw_to_mat(ls[5]), v, np.array(ls[7]), np.array(a, float),
                          np.array(al, float))

    # ---- input --------------------------------------------------------------------------------------------
    def submit_trajectory(self, joint_names, points, stamp_s: float) -> str | None:
        """Hand a trajectory to the follower; None when accepted, else the reason it was refused."""
        return self.follower.submit(joint_names, points, stamp_s, self.time_s)

    # ---- stepping -------------------------------------------------------------------------------------------
    def step(self) -> None:
        """One control step (see the module docstring)."""
        c, dt = self.cid, self.dt
        q_cmd, v_cmd = self.follower.sample(self.time_s + dt)
        q_cmd = q_cmd.copy()
        v_cmd = v_cmd.copy()
        q_cmd[2], v_cmd[2] = -(q_cmd[0] + q_cmd[1]), -(v_cmd[0] + v_cmd[1])  # the linear guide
        self.cmd = (q_cmd, v_cmd)
        if self.actuation is not None:  # the fitted servo + delay between the command and the joints
            q_act = self.actuation.step(q_cmd)
            q_act[2] = -(q_act[0] + q_act[1])
            q_cmd, v_cmd = q_act, (q_act - self._q_act) / dt
            self._q_act = q_act
        # Bullet's position motor ends the step at about target + v_target dt: aim one step back so the
        # joint is at q_cmd at the end of this step (measured: one-step lead otherwise)
        q_target = q_cmd - v_cmd * dt
        pb.setJointMotorControlArray(self.body, self.joint_ids, pb.POSITION_CONTROL,
                                     targetPositions=q_target.tolist(), targetVelocities=v_cmd.tolist(),
                                     forces=self.efforts, positionGains=[self.cfg.position_gain] * 4,
                                     velocityGains=[self.cfg.velocity_gain] * 4, physicsClientId=c)
        p0 = self._prev_plate
        if self.sheet is not None and self.cfg.apply_reaction and self.failure != "diverged":
            f, tau = self._react
            pb.applyExternalForce(self.body, self.plate_link, f.tolist(), p0.position.tolist(), pb.WORLD_FRAME,
                                  physicsClientId=c)
            pb.applyExternalTorque(self.body, self.plate_link, tau.tolist(), pb.WORLD_FRAME, physicsClientId=c)
        pb.stepSimulation(physicsClientId=c)
        self.time_s = (self.steps + 1) * dt
        self.steps += 1
        p1 = self.plate_state()
        a = (p1.velocity - p0.velocity) / dt
        al = (p1.angular_velocity - p0.angular_velocity) / dt
        p0.acceleration, p0.angular_acceleration = a, al
        p1.acceleration, p1.angular_acceleration = a.copy(), al.copy()
        self._prev_plate = p1
        if self.sheet is not None and self.failure != "diverged":
            self._step_sheet(p0, p1)
        self._update_phase(v_cmd[3])

    def _step_sheet(self, p0, p1) -> None:
        from peel_ros.core.physics.sheet import DivergenceError

        try:
            self.sheet.step_plate(p0, p1, self.dt)
        except DivergenceError:
            self.failure = "diverged"
            self._set_lost("diverged", f"the sheet integration diverged at sim time {self.time_s:.3f} s")
            self._react = (np.zeros(3), np.zeros(3))
            return
        f, tau = self.sheet.plate_reaction()
        if np.all(np.isfinite(f)) and np.all(np.isfinite(tau)):
            self._react = (f, tau)
        left, right = self.sheet.phase_flags()[:2]
        self._phase_acc[0] |= bool(left)
        self._phase_acc[1] |= bool(right)
        if self.steps % self.cfg.failure_check_steps == 0:
            self._check_object()

    def _check_object(self) -> None:
        """The paper's failure criteria (slip, turned over; on a fresh pose) and whether the object is lost:
        off the plate, out of the camera's view, turned over or diverged (then the ground truth stops)."""
        sh = self.sheet
        if self.failure is None:
            sh.object_pose_in_plate()  # the slip criterion uses the last fitted pose
            self.failure = sh.check_failure()
        if self.lost is not None:
            return
        if self.failure == "turned_over":
            self._set_lost("turned_over", f"the object turned over at sim time {self.time_s:.3f} s")
            return
        loc = sh.tiles_in_plate()
        half = self.simcfg.plate_size_mm * 1e-3 / 2
        n_off = int(np.count_nonzero((np.abs(loc[:, 0]) > half) | (np.abs(loc[:, 1]) > half)))
        if n_off >= self.cfg.off_plate_fraction * sh.n:
            self._set_lost("off_plate", f"the object left the plate at sim time {self.time_s:.3f} s: {n_off} of "
                                        f"{sh.n} tile centres outside the plate's top face")
            return
        if self.camera is not None:
            uv = self._project(sh.x)
            W, H = self.camera.width, self.camera.height
            n_out = int(np.count_nonzero(~np.all(np.isfinite(uv), axis=1) | (uv[:, 0] < -0.5) | (uv[:, 1] < -0.5)
                                         | (uv[:, 0] > W - 0.5) | (uv[:, 1] > H - 0.5)))
            if n_out >= self.cfg.out_of_view_fraction * sh.n:
                self._set_lost("out_of_view", f"the object left the camera's view at sim time {self.time_s:.3f} s: "
                                              f"{n_out} of {sh.n} tile centres outside the image")

    def _project(self, pts: np.ndarray) -> np.ndarray:
        if getattr(self, "_cam_proj", None) is None or self._cam_proj[0] is not self.camera:
            R, t = self.camera.world_T_optical()
            self._cam_proj = (self.camera, R, t, self.camera.K)
        _, R, t, K = self._cam_proj
        pc = (pts - t) @ R
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = pc @ K.T
            uv = uv[:, :2] / np.where(pc[:, 2:3] > 0, uv[:, 2:3], np.nan)
        return uv

    def _set_lost(self, kind: str, reason: str) -> None:
        if self.lost is None:
            self.lost, self.lost_reason = kind, reason

    def _update_phase(self, qd4: float) -> None:
        """Close a plate cycle on an upward zero crossing of the Theta velocity (or after max_phase_window_s)."""
        up = self._last_qd4 < 0.0 <= qd4
        self._last_qd4 = qd4
        if up or self.time_s - self._phase_t0 >= self.cfg.max_phase_window_s:
            if self.sheet is not None:
                both, one = self._phase_acc
                self.phase = "running" if both else ("walking" if one else "sliding")
            self._phase_acc = [False, False]
            self._phase_t0 = self.time_s

    def run(self, duration_s: float) -> None:
        for _ in range(int(round(duration_s / self.dt))):
            self.step()

    # ---- observations ---------------------------------------------------------------------------------------
    def plate_pose_fk(self, q: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Plate frame pose by the kinematic model (peel_ros.core.arm.kinematics.fk) of joint positions q."""
        if q is None:
            q = self.joint_state()[0]
        return fk(self.arm, q)

    def tracking_error(self) -> np.ndarray:
        """Commanded minus measured joint positions (rad), per joint."""
        return self.cmd[0] - self.joint_state()[0]

    def object_pose(self) -> tuple[float, float, float] | None:
        """Ground truth (x_m, y_m, yaw_rad unwrapped) of the object in the plate frame, or None without one
        or once the object is lost (see :attr:`lost_reason`)."""
        if self.sheet is None or self.lost is not None:
            return None
        return self.sheet.object_pose_in_plate()

    def object_omega_b(self) -> float | None:
        """Ground-truth omega_B (rad/s) about the plate normal, or None (no object, or lost)."""
        if self.sheet is None or self.lost is not None:
            return None
        return self.sheet.object_omega_b_rad_s()

    # ---- camera -----------------------------------------------------------------------------------------------
    def camera_snapshot(self) -> tuple:
        """What a frame shows, copied: (plate position, plate quaternion xyzw, tile positions or None, tile
        quaternions xyzw or None). :meth:`render_snapshot` draws it without touching PyBullet (any thread)."""
        ls = pb.getLinkState(self.body, self.plate_link, computeForwardKinematics=1, physicsClientId=self.cid)
        if self.sheet is not None and self.failure != "diverged":
            return ls[4], ls[5], self.sheet.x.copy(), self.sheet.q[:, [1, 2, 3, 0]]
        return ls[4], ls[5], None, None

    def render_snapshot(self, snap: tuple) -> np.ndarray:
        """The frame of a :meth:`camera_snapshot` with the fast renderer (no PyBullet call; one thread at a time)."""
        from peel_ros.sim.scene import FastPlateRenderer

        if self.camera is None:
            from peel_ros.core.vision.camera import CameraConfig

            self.camera = CameraConfig()
        r = getattr(self, "_fast", None)
        if r is None or r.camera != self.camera:
            r = self._fast = FastPlateRenderer(self.camera, self.obj or ObjectConfig())
        return r.render(*snap)

    def render(self) -> np.ndarray:
        """An RGB frame (H, W, 3) uint8 of the camera scene with the current plate and tile poses."""
        if self.cfg.renderer == "fast":
            return self.render_snapshot(self.camera_snapshot())
        if self.camera is None:
            from peel_ros.core.vision.camera import CameraConfig

            self.camera = CameraConfig()
        ls = pb.getLinkState(self.body, self.plate_link, computeForwardKinematics=1, physicsClientId=self.cid)
        tiles = (None, None)
        if self.sheet is not None and self.failure != "diverged":
            tiles = (self.sheet.x, self.sheet.q[:, [1, 2, 3, 0]])
        from peel_ros.sim.scene import PlateScene

        if self._scene is None:
            self._render_cid = pb.connect(pb.DIRECT)
            self._scene = PlateScene(self._render_cid, self.obj or ObjectConfig())
        self._scene.set_plate_pose(ls[4], ls[5])
        if tiles[0] is not None:
            self._scene.set_tile_poses(*tiles)
        return self._scene.render(self.camera)

    def close(self) -> None:
        if getattr(self, "sheet", None) is not None:
            from peel_ros.sim.sheet_backends import close_sheet

            close_sheet(self.sheet)
        for attr in ("cid", "_render_cid"):
            cid = getattr(self, attr, None)
            if cid is not None:
                try:
                    pb.disconnect(physicsClientId=cid)
                except pb.error:
                    pass
                setattr(self, attr, None)

    def __enter__(self) -> "BulletWorld":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass


__all__ = ["BulletWorld", "WorldConfig", "load_world_config", "urdf_path", "PHASES"]
