"""sim_robot: the simulated peel arm + sheet + camera (peel_ros.sim.world.BulletWorld) as a ROS 2 node.

The simulation owns time: it publishes /clock and stamps everything with the simulation time; it runs as
fast as it can up to ``real_time_factor`` (0 = no cap). Every other node runs with use_sim_time.

Threads and processes: the simulation thread steps the world and takes snapshots (joint state, ground truth,
what the camera sees, diagnostics) at their rates; they go, in one batch per /clock tick (at most 5 ms of
simulated time), down a pipe to a child process (``peel_ros.nodes.sim_robot_io``, node ``<name>_publisher``)
that builds the messages, draws the camera frames and publishes them, so that neither the DDS writes nor the
drawing hold the simulation's GIL (``publisher_process:=false``, or a child that cannot start or dies: the same
publishers inside this process, called from the simulation thread). The pipe is bounded: a slow publisher
slows the simulation down rather than dropping messages or growing memory. The trajectory input is read from
its serialized bytes (``peel_ros.nodes.cdr``), on rclpy's EventsExecutor.

When the object is lost (off the plate, out of the camera's view, turned over, or the integration diverged:
``BulletWorld.lost``) the node logs it once, reports it as an ERROR in /diagnostics and stops publishing
the ground truth (until ~/reset).

Subscribes  /joint_trajectory_controller/joint_trajectory (trajectory_msgs/JointTrajectory; JTC semantics,
            peel_ros.core.arm.jtc; a refused trajectory is logged (throttled), counted in /diagnostics, and the
            current command is left untouched)
Publishes   /joint_states (sensor_msgs/JointState: joint1..4 position, velocity, effort)
            /camera/image_raw (sensor_msgs/Image rgb8), /camera/camera_info
            /peel/ground_truth/object_pose (geometry_msgs/PoseStamped, frame "plate")
            /peel/ground_truth/object_velocity (geometry_msgs/TwistStamped, frame "plate"; angular.z = omega_B)
            /clock (rosgraph_msgs/Clock), /diagnostics
Services    ~/reset (std_srvs/Trigger): put the object back on the plate, centred, at rest relative to it.
"""
from __future__ import annotations

import collections
import fcntl
import math
import os
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import rclpy
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory

from peel_ros.config import ConfigError
from peel_ros.core.arm.kinematics import JOINT_NAMES, load_arm
from peel_ros.core.physics.params import load_object, load_sim
from peel_ros.nodes.cdr import parse_joint_trajectory
from peel_ros.nodes.common import ERROR, OK, WARN, ThrottledLog, spin_node
from peel_ros.nodes.sim_robot_io import PublisherProcess, SimPublishers, ros_remaps
from peel_ros.sim.world import BulletWorld, displace_snapshot, load_world_config

TRAJECTORY_TOPIC = "/joint_trajectory_controller/joint_trajectory"
# a loop that fell further behind its real-time pace than this goes on from where it is (counted as an
# overrun in /diagnostics), as a real controller's loop does: catching up would publish a burst of stamps
# faster than real time, which a listener's keep-last queue may drop and which no real arm produces
MAX_CATCH_UP_S = 0.02


def _rate_to_steps(rate_hz: float, dt: float) -> int:
    return max(1, int(round(1.0 / (rate_hz * dt))))


# parameter name -> (default, description, range or None, read_only)
PARAMS = {
    "object": ("cheese", "object on the plate: cheese, pancake, rigid, a YAML path, or 'none' (arm only)", None, True),
    "seed": (0, "seed of the object's initial perturbation", (0, 2**31 - 1), True),
    "real_time_factor": (1.0, "cap on simulated / wall time (0 = as fast as possible)", (0.0, 100.0), False),
    "camera_enable": (True, "render and publish /camera/image_raw and /camera/camera_info", None, True),
    "camera_rate_hz": (30.0, "camera frame rate in simulated time", (0.5, 500.0), False),
    "camera_width": (320, "image width (px); intrinsics scale with it (config/camera.yaml field of view)", (16, 1920), True),
    "camera_height": (240, "image height (px)", (16, 1080), True),
    "joint_state_rate_hz": (500.0, "/joint_states rate in simulated time (rounded to whole control steps)", (1.0, 1000.0), False),
    "clock_rate_hz": (200.0, "/clock rate in simulated time (rounded to whole control steps)", (10.0, 1000.0), False),
    "ground_truth_rate_hz": (100.0, "/peel/ground_truth/* rate in simulated time", (1.0, 1000.0), False),
    "diagnostics_period_s": (1.0, "/diagnostics period in simulated time", (0.05, 60.0), False),
    "arm_config": ("", "arm YAML (default config/arm.yaml)", None, True),
    "world_config": ("", "world YAML with a 'world' section (default config/sim_robot.yaml)", None, True),
    "camera_config": ("", "camera YAML (default config/camera.yaml)", None, True),
    "sheet_backend": ("", "integrator of the sheet: kernel (compiled) | bullet (every tile a PyBullet body, ~50x "
                          "slower); empty = config/sim.yaml", None, True),
    "effects": ("", "effects.yaml from `peel gap diagnose`: the fitted servo filters the joint commands, the "
                    "object effect goes into the sheet, the camera latency delays the image stamps (a tracker, "
                    "predictor or scale form: the frames show the object where that camera reports it)", None, True),
    "wait_for_graph_s": (0.0, "before the first step, wait (wall time, at most this long) until a trajectory "
                         "publisher, an image subscriber (camera on) and a ground-truth subscriber (object on) "
                         "are matched (0 = start at once)",
                         (0.0, 600.0), True),
    "trajectory_sync_s": (0.0, "once a trajectory was accepted, never run more than this much simulated time past "
                          "the arrival of the latest one: the simulation waits for a streaming generator that is "
                          "starved of CPU instead of running out of trajectory (0 = never wait)", (0.0, 10.0), True),
    "publisher_process": (True, "publish from a child process (DDS writes and frame drawing off the simulation's "
                          "GIL, on the second core); false: from the simulation thread", None, True),
    "reset_object_on_start": (False, "put the object back (resting, centred) when the first trajectory is accepted, "
                              "so that its motion starts with the arm's", None, True),
}


class SimRobot(Node):
    EXECUTOR = "events"

    def __init__(self, **kwargs) -> None:
        super().__init__("sim_robot", **kwargs)
        for name, (default, desc, rng, ro) in PARAMS.items():
            d = ParameterDescriptor(description=desc, read_only=ro)
            if rng is not None and isinstance(default, float):
                d.floating_point_range = [FloatingPointRange(from_value=float(rng[0]), to_value=float(rng[1]))]
            elif rng is not None and isinstance(default, int) and not isinstance(default, bool):
                d.integer_range = [IntegerRange(from_value=int(rng[0]), to_value=int(rng[1]), step=1)]
            self.declare_parameter(name, default, d)
        self._check_params({n: self.get_parameter(n).value for n in PARAMS})
        self.add_on_set_parameters_callback(self._on_set_parameters)
        p = {n: self.get_parameter(n).value for n in PARAMS}
        self.log = ThrottledLog(self.get_logger(), 2.0)

        arm = load_arm(p["arm_config"] or None)
        wcfg = load_world_config(p["world_config"] or None)
        obj = None if p["object"] == "none" else load_object(p["object"])
        camera = None
        if p["camera_enable"]:
            from peel_ros.core.vision.camera import load_camera

            base = load_camera(p["camera_config"] or None)
            camera = replace(base, width=int(p["camera_width"]), height=int(p["camera_height"]),
                             rate_hz=float(p["camera_rate_hz"]))
        simcfg = load_sim(**({"sheet_backend": p["sheet_backend"]} if p["sheet_backend"] else {}))
        effects = None
        self._cam_delay_s, self._cam_jitter_s = 0.0, 0.0
        self._tracker = None
        if p["effects"]:
            from peel_ros.core.gap.effects_file import load_effects

            effects = load_effects(p["effects"])
            if effects.sensing is not None:
                self._cam_delay_s = effects.sensing.delay_ms * 1e-3
                self._cam_jitter_s = effects.sensing.jitter_ms * 1e-3
                # the plate's roll Theta is joint 4 (peel_ros.core.arm.kinematics.plate_xtheta), read at the frame
                self._tracker = self._make_tracker(effects.sensing, camera, wcfg,
                                                   plate_roll=lambda: float(self.world.joint_state()[0][3]))
        self._cam_rng = np.random.default_rng(int(p["seed"]))
        self._last_cam_stamp = -math.inf
        self.world = BulletWorld(arm=arm, obj=obj, simcfg=simcfg, cfg=wcfg, camera=camera, seed=int(p["seed"]),
                                 effects=effects)
        self.camera = camera
        self.dt = self.world.dt
        self._apply_rates(p)

        self._obj = self.world.obj
        self._pubs: SimPublishers | None = None
        self._io: PublisherProcess | None = None
        if p["publisher_process"]:
            try:
                self._io = PublisherProcess(self.get_name(), self.get_namespace(), camera, self.world.obj, JOINT_NAMES,
                                            ros_remaps(sys.argv))
                try:  # one page in flight (~10 batches, <= ~50 ms of simulated time): a lagging child slows
                    # the simulation down at once, and what is published is never far behind the simulation
                    fcntl.fcntl(self._io.proc.stdin.fileno(), 1031, 4096)  # F_SETPIPE_SZ
                except OSError:
                    pass
            except Exception as e:
                self.get_logger().warn(f"publisher_process: {e}; publishing from the simulation thread")
        if self._io is None:
            self._pubs = SimPublishers(self, camera, self.world.obj, JOINT_NAMES)
        self._batch: list = []
        # raw: the bytes, read by peel_ros.nodes.cdr without a Python object per point
        self.create_subscription(JointTrajectory, TRAJECTORY_TOPIC, self._on_trajectory_cdr, 10, raw=True)
        self.create_service(Trigger, "~/reset", self._on_reset)

        self._inbox: collections.deque = collections.deque(maxlen=100)
        self._reset_requests: collections.deque = collections.deque()
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._counts = collections.Counter()
        self._rejections_period = 0
        self._last_rejection = ""
        self._reset_on_start = bool(p["reset_object_on_start"])
        self._wait_for_graph_s = float(p["wait_for_graph_s"])
        self._sync_s = float(p["trajectory_sync_s"])
        self._last_accept_t = None
        self._lost_logged = False
        self._thread = threading.Thread(target=self._run, name="sim_robot_loop", daemon=True)
        self._thread.start()
        self.get_logger().info(f"sim_robot: object {p['object']}, camera {'%dx%d @ %g Hz' % (camera.width, camera.height, camera.rate_hz) if camera else 'off'}, "
                               f"real_time_factor {p['real_time_factor']}, control step {self.dt * 1e3:g} ms, publishing "
                               f"{'from a child process (pid %d)' % self._io.proc.pid if self._io else 'in-process'}")

    @staticmethod
    def _make_tracker(sens, camera, wcfg, plate_roll=None):
        """The effects file's tracker, predictor (camera_latency forms tracker, predictor and their +delay), image
        scale (form scale), roll leak (form roll: plate_roll() the plate's roll, rad, at the frame) or marker offset
        (form marker), or None: a filter's response holds at the frame rate it was fitted at, so the camera must run
        at that rate, and the frames are drawn by the fast renderer (which draws the object where the filter reports
        it)."""
        from peel_ros.core.gap.sensing import (ROLL_MM_PER_DEG, PoseMarker, PosePredictor, PoseRollLeak, PoseScale,
                                               PoseTracker)

        if (sens.tracking_index is None and sens.horizon_ms is None and sens.image_scale is None
                and sens.roll_leak_mm_per_deg is None and sens.marker_offset_mm is None) or camera is None:
            return None
        if wcfg.renderer != "fast":
            raise ConfigError(f"effects: the camera_latency form {sens.form} needs the fast renderer (world "
                              f"renderer is {wcfg.renderer!r})")
        if sens.image_scale is not None:
            return PoseScale(sens.image_scale)
        if sens.marker_offset_mm is not None:
            return PoseMarker(sens.marker_offset_mm * 1e-3, math.radians(sens.marker_angle_deg))
        if sens.roll_leak_mm_per_deg is not None:
            if plate_roll is None:
                raise ValueError("the roll form's camera needs the plate's roll (plate_roll)")
            return PoseRollLeak(sens.roll_leak_mm_per_deg / ROLL_MM_PER_DEG, plate_roll)
        if abs(camera.rate_hz - sens.frame_rate_hz) > 0.02 * sens.frame_rate_hz:
            raise ConfigError(f"effects: sensing.parameters.frame_rate_hz is {sens.frame_rate_hz:g} Hz but "
                              f"camera_rate_hz is {camera.rate_hz:g}: the {sens.form} form holds at its own frame rate")
        if sens.horizon_ms is not None:
            return PosePredictor(sens.horizon_ms * 1e-3)
        return PoseTracker(*sens.tracker_gains())

    def _reset_tracker(self) -> None:
        if self._tracker is not None:
            self._tracker.reset()

    def _tracked_snapshot(self, t: float) -> tuple:
        """The frame's snapshot, with the object where the effects file's tracker reports it."""
        w = self.world
        snap = w.camera_snapshot()
        if self._tracker is None or snap[2] is None:
            return snap
        pose = w.object_pose()
        if pose is None or not all(map(math.isfinite, pose)):
            return snap
        return displace_snapshot(snap, pose, tuple(self._tracker.step(t, pose)))

    # ---- parameters -------------------------------------------------------------------------------------
    def _camera_stamp(self, t_capture: float) -> float:
        """The image's stamp: the capture time plus the effects file's camera offset (late > 0, early < 0) and
        jitter, never earlier than the offset alone allows, increasing."""
        if self._cam_delay_s == 0.0 and self._cam_jitter_s == 0.0:
            return t_capture
        t = t_capture + self._cam_delay_s + (self._cam_jitter_s * float(self._cam_rng.standard_normal())
                                             if self._cam_jitter_s > 0 else 0.0)
        t = max(t, t_capture + min(self._cam_delay_s, 0.0), self._last_cam_stamp + 1e-6)
        self._last_cam_stamp = t
        return t

    def _check_params(self, p: dict) -> None:
        obj = p.get("object")
        if obj is not None and obj != "none":
            if not (obj in ("cheese", "pancake", "rigid") or Path(obj).suffix in (".yaml", ".yml")):
                raise ConfigError(f"object: {obj!r} is not cheese, pancake, rigid, none or a .yaml path")
            load_object(obj)  # raises ConfigError naming the problem
        if p.get("sheet_backend") not in (None, "", "kernel", "bullet"):
            raise ConfigError(f"sheet_backend: {p['sheet_backend']!r} is not kernel or bullet")
        if p.get("effects"):
            from peel_ros.core.gap.effects_file import load_effects

            ef = load_effects(p["effects"])  # raises ConfigError naming the key
            if ef.sensing is not None and ef.sensing.plate_frame():
                why = "looked up at another time than the image's stamp" if ef.sensing.form == "transform" \
                    else "interpolated between samples too sparse for the plate's motion"
                raise ConfigError(f"effects: {p['effects']}: sensing camera_latency ({ef.sensing.form}) is a "
                                  f"vision pipeline's plate transform {why}, and sim_robot's camera has no such "
                                  "transform: look the plate's transform up at the image's stamp in the pipeline")
            if ef.object_dynamics is not None and ef.object_dynamics.effect == "plate_compliance":
                raise ConfigError(f"effects: {p['effects']}: object_dynamics plate_compliance is not available in "
                                  "sim_robot (its arm has no bar mode); use it with peel simulate / peel sweep")
        for n in ("arm_config", "world_config", "camera_config"):
            v = p.get(n)
            if v and not Path(v).is_file():
                raise ConfigError(f"{n}: no such file {v!r}")
        for n in ("real_time_factor", "camera_rate_hz", "joint_state_rate_hz", "clock_rate_hz",
                  "ground_truth_rate_hz", "diagnostics_period_s"):
            v = p.get(n)
            if v is not None and not math.isfinite(float(v)):
                raise ConfigError(f"{n}: must be finite, got {v!r}")

    def _on_set_parameters(self, params) -> SetParametersResult:
        try:
            self._check_params({q.name: q.value for q in params})
        except ConfigError as e:
            return SetParametersResult(successful=False, reason=str(e))
        new = {n: self.get_parameter(n).value for n in PARAMS}
        new.update({q.name: q.value for q in params})
        if hasattr(self, "world"):
            self._apply_rates(new)
        return SetParametersResult(successful=True)

    def _apply_rates(self, p: dict) -> None:
        dt = self.dt
        self.rtf_cap = float(p["real_time_factor"])
        self.n_js = _rate_to_steps(float(p["joint_state_rate_hz"]), dt)
        self.n_clock = _rate_to_steps(float(p["clock_rate_hz"]), dt)
        self.n_gt = _rate_to_steps(float(p["ground_truth_rate_hz"]), dt)
        self.n_cam = _rate_to_steps(float(p["camera_rate_hz"]), dt)
        self.n_diag = _rate_to_steps(1.0 / float(p["diagnostics_period_s"]), dt)
        # the publishers get a batch with every /clock, at least every 5 ms of simulated time (one write and
        # one wake-up of the publisher process per batch, not per message)
        self.n_flush = min(self.n_clock, _rate_to_steps(200.0, dt))
        self._pace_reset = True

    # ---- callbacks (executor thread): hand over to the simulation thread ---------------------------------
    def _on_trajectory_cdr(self, data: bytes) -> None:
        try:
            self._inbox.append(parse_joint_trajectory(data))
        except Exception as e:  # CdrError, or anything unforeseen: refused, never a crash
            try:
                msg = deserialize_message(data, JointTrajectory)
            except Exception:
                self._reject(f"malformed trajectory ({type(e).__name__}: {e})")
                return
            self._on_trajectory(msg)  # rclpy reads what the fast path did not: the same checks follow

    def _on_trajectory(self, msg: JointTrajectory) -> None:
        try:
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            if msg.header.stamp.nanosec >= 1_000_000_000:
                stamp = float("nan")
            points = []
            for p in msg.points:
                d = p.time_from_start
                tfs = d.sec + d.nanosec * 1e-9 if d.nanosec < 1_000_000_000 else float("nan")
                points.append((tfs, np.asarray(p.positions, float), np.asarray(p.velocities, float),
                               np.asarray(p.accelerations, float)))
            self._inbox.append((list(msg.joint_names), points, stamp))
        except Exception as e:  # never let a message crash the node
            self._reject(f"malformed trajectory ({type(e).__name__}: {e})")

    def _on_reset(self, request, response):
        done, at = threading.Event(), {}
        self._reset_requests.append((done, at))
        ok = done.wait(5.0)
        response.success = bool(ok)
        # the simulated time of the reset: what is stamped from it on shows the object put back
        response.message = (f"object put back on the plate at sim time {at['t']:.6f} s" if ok
                            else "simulation did not respond within 5 s")
        return response

    def _reject(self, reason: str) -> None:
        self._counts["rejected"] += 1
        self._rejections_period += 1
        self._last_rejection = reason
        self.log.warn("trajectory", f"refused trajectory, keeping the current command: {reason}")

    # ---- the simulation loop ------------------------------------------------------------------------------
    def _run(self) -> None:
        w = self.world
        try:
            self._publish_step(force=True)
            if self._wait_for_graph_s > 0:
                self._wait_for_graph()
            wall0, sim0 = time.monotonic(), w.time_s
            self._pace_reset = False
            self._diag_wall, self._diag_sim = wall0, sim0
            while not self._stop.is_set() and rclpy.ok():
                while self._inbox:
                    names, points, stamp = self._inbox.popleft()
                    reason = w.submit_trajectory(names, points, stamp)
                    if reason is None:
                        self._counts["accepted"] += 1
                        self._last_accept_t = w.time_s
                        if self._reset_on_start and self._counts["accepted"] == 1 and w.sheet is not None:
                            w.reset_object()
                            self._reset_tracker()
                            self._put(("gt_reset",))
                            self.get_logger().info(f"first trajectory at sim time {w.time_s:.3f} s: object "
                                                   f"put back on the plate (reset_object_on_start)")
                    else:
                        self._reject(reason)
                while self._reset_requests:
                    w.reset_object()
                    self._reset_tracker()
                    self._put(("gt_reset",))
                    self._lost_logged = False
                    self._counts["resets"] += 1
                    done, at = self._reset_requests.popleft()
                    at["t"] = w.time_s
                    done.set()
                if (self._sync_s > 0 and self._last_accept_t is not None
                        and w.time_s - self._last_accept_t >= self._sync_s - 0.5 * self.dt):
                    self._counts["sync_waits"] += 1
                    time.sleep(0.0005)  # wait for the next trajectory (trajectory_sync_s)
                    continue
                w.step()
                self._publish_step()
                if self._pace_reset:
                    wall0, sim0 = time.monotonic(), w.time_s
                    self._pace_reset = False
                if self.rtf_cap > 0:
                    ahead = (w.time_s - sim0) / self.rtf_cap - (time.monotonic() - wall0)
                    if ahead > 0.002:
                        time.sleep(ahead)
                    elif ahead < -MAX_CATCH_UP_S:  # behind: go on from here, never catch up in a burst
                        wall0, sim0 = time.monotonic(), w.time_s
                        self._counts["overruns"] += 1
        except Exception as e:  # the simulation died: say so loudly, keep the node up for diagnostics
            if self._stop.is_set() or not rclpy.ok():
                return  # shutting down
            self.get_logger().error(f"simulation loop stopped: {type(e).__name__}: {e}")
            self._sim_error = f"{type(e).__name__}: {e}"
            try:
                self._put(("diag", w.time_s, self._diagnostics(0.0)))
                self._flush()
            except Exception:
                pass

    def _wait_for_graph(self) -> None:
        """Hold at the start (publishing /clock and /joint_states at the start time every 0.1 s of wall time)
        until the trajectory topic has a publisher, and the images, the camera_info and the ground truth are
        matched with a subscriber by their publishers (in the publisher process), so that the
        motion, the frames and what a listener records do not depend on how quickly discovery happened."""
        t_end = time.monotonic() + self._wait_for_graph_s
        def ready() -> bool:
            if self.count_publishers(TRAJECTORY_TOPIC) == 0:
                return False
            # matched by the publishers themselves (in the publisher process: its own discovery)
            m = self._io.matched() if self._io is not None else self._pubs.matched()
            if m is None:
                return False
            return ((self.camera is None or (m["image"] > 0 and m["camera_info"] > 0))
                    and (self.world.sheet is None or m["object_velocity"] > 0))
        while not ready() and time.monotonic() < t_end and not self._stop.is_set() and rclpy.ok():
            time.sleep(0.1)
            self._publish_step(force=True)
        self.get_logger().info("graph ready: starting the simulation" if ready() else
                               f"wait_for_graph_s: no trajectory publisher / image or ground-truth subscriber after "
                               f"{self._wait_for_graph_s:g} s; starting anyway")

    def _put(self, item) -> None:
        """Queue a snapshot item for this step's batch (see peel_ros.nodes.sim_robot_io for the kinds)."""
        self._batch.append(item)

    def _flush(self) -> None:
        """Hand this step's batch to the publishers: down the pipe to the child (blocks while the pipe is full:
        back-pressure), or published here. A child that died is replaced by in-process publishers."""
        batch, self._batch = self._batch, []
        if not batch:
            return
        if self._io is not None:
            try:
                self._io.send(batch)
                return
            except OSError as e:
                self.get_logger().error(f"publisher process ended ({type(e).__name__}: {e}, exit code "
                                        f"{self._io.proc.poll()}); publishing from the simulation thread")
                self._io.close(timeout_s=0.5)
                self._io = None
                self._pubs = SimPublishers(self, self.camera, self._obj, JOINT_NAMES)
        for item in batch:
            try:
                self._pubs.publish(item)
            except Exception as e:  # never let one message stop the simulation
                if self._stop.is_set() or not rclpy.ok():
                    return
                self.log.error("publish", f"publishing {item[0]} failed: {type(e).__name__}: {e}")

    def _publish_step(self, force: bool = False) -> None:
        """Snapshots at their rates (simulation thread); the publishers (the child process, or in-process) turn them into messages."""
        w = self.world
        k = w.steps
        t = w.time_s
        if force or k % self.n_clock == 0:
            self._put(("clock", t))
        if force or k % self.n_js == 0:
            q, qd, eff = w.joint_state()
            self._put(("js", t, q.tolist(), qd.tolist(), eff.tolist()))
            self._counts["joint_states"] += 1
        if w.sheet is not None and (force or k % self.n_gt == 0):
            self._snapshot_ground_truth(t)
        if self.camera is not None and (force or k % self.n_cam == 0):
            if w.cfg.renderer == "fast":
                self._put(("frame", t, self._camera_stamp(t), self._tracked_snapshot(t)))
            else:
                self._put(("image", t, self._camera_stamp(t), w.render()))
            self._counts["frames"] += 1
        if not force and k % self.n_diag == 0:
            now = time.monotonic()
            rtf = (t - self._diag_sim) / max(now - self._diag_wall, 1e-9)
            self._diag_wall, self._diag_sim = now, t
            self._put(("diag", t, self._diagnostics(rtf)))
        if force or k % self.n_flush == 0:
            self._flush()

    def _snapshot_ground_truth(self, t: float) -> None:
        w = self.world
        if w.lost is not None:
            if not self._lost_logged:
                self._lost_logged = True
                self.get_logger().error(f"object lost ({w.lost}): {w.lost_reason}; ground truth stopped "
                                        f"(~/reset puts the object back)")
            return
        pose = w.object_pose()
        omega = w.object_omega_b()
        if pose is None or omega is None or not all(map(math.isfinite, (*pose, omega))):
            return
        z = float(np.mean(w.sheet.tiles_in_plate()[:, 2]))
        self._put(("gt", t, pose, omega, z))

    def _diagnostics(self, rtf: float) -> list:
        """The statuses of /diagnostics: (name, level, message, values) each."""
        w = self.world
        err = w.tracking_error()
        c = self._counts
        sim_err = getattr(self, "_sim_error", None)
        values = {"sim_time_s": round(w.time_s, 6), "real_time_factor": rtf, "real_time_factor_cap": self.rtf_cap,
                  "joint_state_rate_hz": 1.0 / (self.n_js * self.dt), "clock_rate_hz": 1.0 / (self.n_clock * self.dt),
                  "camera_rate_hz": (1.0 / (self.n_cam * self.dt)) if self.camera else 0.0,
                  "frames": c["frames"], "joint_states": c["joint_states"], "trajectory_sync_waits": c["sync_waits"],
                  "overruns": c["overruns"]}
        for i, n in enumerate(JOINT_NAMES):
            values[f"tracking_error_{n}_rad"] = float(err[i])
        values["safety_limited"] = bool(np.any(w.follower.safety.limited))
        values["follower_internal_errors"] = w.follower.internal_errors
        level, msg = OK, "running"
        if rtf > 0 and self.rtf_cap > 0 and rtf < 0.5 * self.rtf_cap:
            level, msg = WARN, f"slower than real time x{self.rtf_cap:g} (x{rtf:.2f})"
        if sim_err:
            level, msg = ERROR, f"simulation stopped: {sim_err}"
        robot = ("sim_robot: simulation", level, msg, values)
        tv = {"accepted": c["accepted"], "rejected": c["rejected"], "rejected_last_period": self._rejections_period,
              "last_rejection": self._last_rejection, "following": w.follower.active}
        tlevel = WARN if self._rejections_period else OK
        tmsg = f"{self._rejections_period} refused in the last period" if self._rejections_period else "ok"
        self._rejections_period = 0
        traj = ("sim_robot: trajectory input", tlevel, tmsg, tv)
        statuses = [robot, traj]
        if w.sheet is not None:
            pose = w.object_pose()
            ov = {"phase": w.phase or "unknown", "failure": w.failure or "none", "lost": w.lost or "no",
                  "resets": c["resets"]}
            if pose is not None:
                ov.update({"x_m": pose[0], "y_m": pose[1], "yaw_rad": pose[2], "omega_b_rad_s": w.object_omega_b()})
            if w.lost is not None:
                olevel, omsg = ERROR, f"object lost ({w.lost}): {w.lost_reason}; ground truth stopped"
            else:
                olevel, omsg = (WARN if w.failure else OK), w.failure or (w.phase or "starting")
            statuses.append(("sim_robot: object", olevel, omsg, ov))
        return statuses

    def on_shutdown(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=5.0)
        if self._io is not None:
            self._io.close()
        self.world.close()


def main(args=None) -> int:
    # the simulation thread takes the GIL back within 0.2 ms (not the default 5 ms) when the publisher or the
    # executor thread holds it: the kernel runs without the GIL, and every step waits for its Python part
    sys.setswitchinterval(float(os.environ.get("PEEL_SWITCH_INTERVAL_S", "2e-4")))
    return spin_node(SimRobot, args=args)


if __name__ == "__main__":
    raise SystemExit(main())
