"""trajectory_generator: streams the plate oscillation (eqs. 10-11) to a JointTrajectoryController.

Publishes trajectory_msgs/JointTrajectory on /joint_trajectory_controller/joint_trajectory: every
``chunk_s`` (timer on the node's clock, so use_sim_time works with a slower-than-real-time sim) a chunk of
points at ``rate_hz`` covering the next ``lookahead_s``, followed by a safety ramp-down tail (see
core.arm.trajectory). Subscribes /joint_states (validated: joint names, sizes, finite values, and the stamp:
within 1 s before / 0.5 s after the node clock and increasing; zero = unstamped is accepted) to start from
the measured position. Services
~/start and ~/stop (std_srvs/Trigger). Motion parameters change at run time: a change that would exceed
a joint limit is rejected with the reason; an accepted one ramps the old motion down and the new one up.
Publishes /diagnostics (state, commanded rate, limit margins, bad-input counts).
"""
from __future__ import annotations

import math

import numpy as np
import rclpy
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy, HistoryPolicy
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger
from trajectory_msgs.msg import JointTrajectory
from diagnostic_msgs.msg import DiagnosticArray

from peel_ros.config import ConfigError
from peel_ros.core.arm.kinematics import JOINT_NAMES, load_arm
from peel_ros.core.arm.trajectory import (LimitError, MotionPlan, Oscillation, check_oscillation, make_chunk,
                                      MIN_RATE_HZ)
from peel_ros.nodes import common as c
from peel_ros.nodes.cdr import chunk_to_cdr

TRAJ_TOPIC = "/joint_trajectory_controller/joint_trajectory"

# name: (default, description, (min, max) or None, read_only)
PARAMS = {
    "amplitude_deg": (12.0, "A_p, rotational amplitude of Theta (eq. 10), deg", (0.0, 60.0), False),
    "linear_amplitude_mm": (3.0, "B_p, linear amplitude of X (eq. 11), mm", (0.0, 30.0), False),
    "frequency_hz": (12.0, "w_p / 2 pi, plate frequency, Hz", (0.05, 60.0), False),
    "ramp_s": (0.5, "duration of the smooth amplitude ramp in and out (and of a stop), s", (0.05, 20.0), False),
    "duration_s": (0.0, "total motion time incl. ramps; 0 = until ~/stop", (0.0, 86400.0), False),
    "autostart": (False, "start the motion as soon as the arm's position is known", None, False),
    "chunk_s": (0.1, "period between trajectory messages, s (node clock)", (0.01, 2.0), False),
    "lookahead_s": (0.3, "time covered by each message beyond its start, s (> chunk_s)", (0.02, 5.0), False),
    "lead_s": (0.0, "first point of a message lies this far after now, s (0: the JTC never interpolates from its own state)", (0.0, 0.5), False),
    "rate_hz": (1000.0, "sample rate of the trajectory points, Hz (>= 500)", (MIN_RATE_HZ, 10000.0), True),
    "stop_tail": (True, "end every message with the ramp-down of a stop at its end (safe if this node dies)",
                  None, False),
    "require_joint_states": (True, "refuse to start until a valid /joint_states has been received", None, False),
    "joint_states_timeout_s": (0.5, "a /joint_states older than this is stale, s (node clock)", (0.01, 60.0), False),
    "arm_config": ("", "arm YAML (joint limits, geometry); empty = config/arm.yaml", None, True),
    "diagnostics_period_s": (1.0, "period of /diagnostics, s", (0.05, 60.0), False),
}
MOTION_KEYS = ("amplitude_deg", "linear_amplitude_mm", "frequency_hz", "ramp_s", "duration_s")


def _descriptor(name, default, desc, rng, ro):
    d = ParameterDescriptor(description=desc, read_only=ro)
    if rng is not None and isinstance(default, float):
        d.floating_point_range = [FloatingPointRange(from_value=float(rng[0]), to_value=float(rng[1]), step=0.0)]
    return d


class TrajectoryGenerator(Node):
    def __init__(self, **kwargs):
        super().__init__("trajectory_generator", **kwargs)
        for name, (default, desc, rng, ro) in PARAMS.items():
            self.declare_parameter(name, default, _descriptor(name, default, desc, rng, ro))
        self._p = {n: self.get_parameter(n).value for n in PARAMS}
        arm_path = self._p["arm_config"] or None
        self.arm = load_arm(arm_path)
        self.tlog = c.ThrottledLog(self.get_logger())
        # validate the initial motion (refuse to come up with parameters that exceed the limits)
        err = self._validate(self._p)
        if err:
            raise ConfigError(f"initial parameters rejected: {err}")
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self.plan = MotionPlan(self.arm, rate_hz=self._p["rate_hz"])
        self._origin_ns: int | None = None   # clock time of plan time 0
        self._last_now_ns = 0
        self._q_meas: np.ndarray | None = None
        self._q_meas_ns = 0
        self._bad_js = 0
        self._good_js = 0
        self._bad_js_reason = ""
        self._js_stamps = c.StampGuard(max_age_s=1.0, max_future_s=0.5, allow_zero=True)
        self._chunks = 0
        self._points = 0
        self._last_error = ""
        self._usage = check_oscillation(self.arm, self._osc(self._p), self._p["rate_hz"], margin=0.0)
        self._autostart_pending = bool(self._p["autostart"])
        self._timer_period = self._p["chunk_s"]

        qos = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
        self.pub = self.create_publisher(JointTrajectory, TRAJ_TOPIC, qos)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.create_subscription(JointState, "/joint_states", self._on_joint_states, 50)
        self.create_service(Trigger, "~/start", self._srv_start)
        self.create_service(Trigger, "~/stop", self._srv_stop)
        self.timer = self.create_timer(self._timer_period, self._tick)
        self.diag_timer = self.create_timer(self._p["diagnostics_period_s"], self._publish_diagnostics)
        self.get_logger().info(
            f"ready: A_p {self._p['amplitude_deg']} deg, B_p {self._p['linear_amplitude_mm']} mm, "
            f"f {self._p['frequency_hz']} Hz, ramp {self._p['ramp_s']} s, points at {self._p['rate_hz']} Hz, "
            f"chunks every {self._p['chunk_s']} s covering {self._p['lookahead_s']} s"
            + (" (autostart)" if self._p["autostart"] else "; call ~/start"))

    # ---- parameters ---------------------------------------------------------------------------------------
    def _osc(self, p) -> Oscillation:
        return Oscillation.from_params(p["amplitude_deg"], p["linear_amplitude_mm"], p["frequency_hz"],
                                       p["ramp_s"], p["duration_s"])

    def _validate(self, p) -> str:
        """'' if the parameter set is acceptable, else the reason."""
        for name, (default, _d, rng, _ro) in PARAMS.items():
            v = p[name]
            if isinstance(default, bool):
                if not isinstance(v, bool):
                    return f"{name} must be a bool, got {v!r}"
                continue
            if isinstance(default, str):
                if not isinstance(v, str):
                    return f"{name} must be a string"
                continue
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                return f"{name} must be a finite number, got {v!r}"
            if rng is not None and not (rng[0] <= v <= rng[1]):
                return f"{name} = {v} is outside [{rng[0]}, {rng[1]}]"
        if p["lookahead_s"] <= p["chunk_s"]:
            return f"lookahead_s ({p['lookahead_s']}) must exceed chunk_s ({p['chunk_s']})"
        try:
            osc = self._osc(p)
            check_oscillation(self.arm, osc, p["rate_hz"])
        except (LimitError, ConfigError, ValueError) as e:
            return str(e)
        return ""

    def _on_set_parameters(self, params) -> SetParametersResult:
        cand = dict(self._p)
        for prm in params:
            if prm.name not in PARAMS:
                continue
            v = prm.value
            if isinstance(PARAMS[prm.name][0], float) and isinstance(v, int) and not isinstance(v, bool):
                v = float(v)
            cand[prm.name] = v
        err = self._validate(cand)
        if err:
            self.get_logger().warning(f"parameter change rejected: {err}")
            return SetParametersResult(successful=False, reason=err)
        motion_changed = any(cand[k] != self._p[k] for k in MOTION_KEYS)
        self._p = cand
        if motion_changed:
            self._usage = check_oscillation(self.arm, self._osc(cand), cand["rate_hz"], margin=0.0)
        if motion_changed and self._origin_ns is not None:
            t = self._t_mod()
            if t is not None and self.plan.busy(t):
                try:
                    t0 = self.plan.change(t, self._osc(cand))
                    self.get_logger().info(f"motion changed: ramping down, new motion from plan time {t0:.3f} s")
                    self._publish_chunk()
                except LimitError as e:  # cannot happen after _validate, but never crash
                    return SetParametersResult(successful=False, reason=str(e))
        return SetParametersResult(successful=True)

    # ---- time ---------------------------------------------------------------------------------------------
    def _now_ns(self) -> int:
        return int(self.get_clock().now().nanoseconds)

    def _plan_time(self, ns: int) -> float:
        return (ns - self._origin_ns) * 1e-9

    def _t_mod(self) -> float | None:
        """Plan time from which the plan may be edited (the next message starts there)."""
        if self._origin_ns is None:
            return None
        return self._plan_time(self._now_ns()) + self._p["lead_s"]

    # ---- inputs -------------------------------------------------------------------------------------------
    def _on_joint_states(self, msg: JointState) -> None:
        try:
            q, _v, _e = c.joint_state_arrays(msg)
            now = self._now_ns()
            ns = self._js_stamps.check(msg.header.stamp, now)
        except Exception as e:  # InvalidMessage, or anything unforeseen: refused, never a crash
            self._bad_js += 1
            self._bad_js_reason = str(e) if isinstance(e, c.InvalidMessage) else f"{type(e).__name__}: {e}"
            self.tlog.warn("joint_states", f"rejected /joint_states: {self._bad_js_reason}")
            return
        self._js_stamps.accept(ns, now)
        self._good_js += 1
        self._q_meas = q
        self._q_meas_ns = now

    def _fresh_q(self):
        if self._q_meas is None:
            return None
        if (self._now_ns() - self._q_meas_ns) * 1e-9 > self._p["joint_states_timeout_s"]:
            return None
        return self._q_meas

    # ---- start / stop -------------------------------------------------------------------------------------
    def _start(self) -> tuple[bool, str]:
        now = self._now_ns()
        if now == 0:
            return False, "clock not running yet (use_sim_time without /clock?)"
        q = self._fresh_q()
        if q is None and self._p["require_joint_states"]:
            return False, "no recent valid /joint_states: the arm's position is unknown"
        if self._origin_ns is not None and self.plan.busy(self._t_mod()):
            return False, f"already {self.plan.state(self._t_mod())}; call ~/stop first or change parameters"
        osc = self._osc(self._p)
        # a fresh plan whose time 0 is now (+ lead): small plan times, exact grid
        self._origin_ns = now
        self.plan = MotionPlan(self.arm, q_rest=q, rate_hz=self._p["rate_hz"])
        try:
            t0 = self.plan.start(self._p["lead_s"], osc, q_current=q)
        except (LimitError, ValueError) as e:
            self._last_error = str(e)
            return False, str(e)
        self._publish_chunk()
        end = "until ~/stop" if not osc.finite else f"for {osc.duration_s:g} s"
        return True, (f"started: A_p {self._p['amplitude_deg']} deg, B_p {self._p['linear_amplitude_mm']} mm, "
                      f"{self._p['frequency_hz']} Hz {end}; oscillation begins {t0 - self._p['lead_s']:.3f} s from now")

    def _srv_start(self, req, resp):
        ok, msg = self._start()
        (self.get_logger().info if ok else self.get_logger().warning)(f"~/start: {msg}")
        resp.success, resp.message = ok, msg
        return resp

    def _srv_stop(self, req, resp):
        self._autostart_pending = False
        t = self._t_mod()
        if t is None or not self.plan.busy(t):
            resp.success, resp.message = True, "already at rest"
            return resp
        t_rest = self.plan.stop(t)
        self._publish_chunk()
        resp.success = True
        resp.message = f"stopping: at rest at the nominal pose in {t_rest - t + self._p['lead_s']:.3f} s"
        self.get_logger().info(f"~/stop: {resp.message}")
        return resp

    # ---- output -------------------------------------------------------------------------------------------
    def _publish_chunk(self) -> bool:
        if self._origin_ns is None:
            return False
        now = self._now_ns()
        t_from = self._plan_time(now) + self._p["lead_s"]
        ch = make_chunk(self.plan, t_from, self._p["lookahead_s"], stop_tail=self._p["stop_tail"])
        if ch is None or len(ch) == 0:
            return False
        stamp_ns = self._origin_ns + int(round(ch.start_s * 1e9))
        # the serialized message (peel_ros.nodes.cdr: the bytes rclpy would send for chunk_to_msg's message,
        # without a Python object per point)
        self.pub.publish(chunk_to_cdr(ch, stamp_ns))
        self._chunks += 1
        self._points += len(ch)
        return True

    def _tick(self) -> None:
        now = self._now_ns()
        if now < self._last_now_ns:  # clock jumped back (sim reset): forget the plan
            self.tlog.warn("clock", "clock jumped backwards: motion plan dropped")
            self._origin_ns = None
            self.plan = MotionPlan(self.arm, rate_hz=self._p["rate_hz"])
        self._last_now_ns = now
        if self._timer_period != self._p["chunk_s"]:  # chunk_s changed at run time
            self.timer.cancel()
            self.destroy_timer(self.timer)
            self._timer_period = self._p["chunk_s"]
            self.timer = self.create_timer(self._timer_period, self._tick)
        if self._autostart_pending:
            ok, msg = self._start()
            if ok:
                self._autostart_pending = False
                self.get_logger().info(f"autostart: {msg}")
            else:
                self.tlog.info("autostart", f"autostart waiting: {msg}")
            return
        self._publish_chunk()

    def _publish_diagnostics(self) -> None:
        t = self._t_mod()
        state = "idle" if t is None else self.plan.state(t)
        level, msg = c.OK, state
        js = self._fresh_q()
        if js is None:
            level, msg = c.WARN, f"{state}; no recent /joint_states"
        if self._bad_js:
            level = c.WARN
            msg += f"; {self._bad_js} bad /joint_states (last: {self._bad_js_reason})"
        values = {
            "state": state,
            "commanded_rate_hz": self._p["rate_hz"],
            "chunk_period_s": self._p["chunk_s"],
            "lookahead_s": self._p["lookahead_s"],
            "chunks_sent": self._chunks,
            "points_sent": self._points,
            "amplitude_deg": self._p["amplitude_deg"],
            "linear_amplitude_mm": self._p["linear_amplitude_mm"],
            "frequency_hz": self._p["frequency_hz"],
            "bad_joint_states": self._bad_js,
            "joint_states_accepted": self._good_js,
            "callback_errors": getattr(self, "callback_errors", 0),
        }
        usage = self._usage
        for qi, qname in enumerate(("position", "velocity", "acceleration")):
            for j, jn in enumerate(JOINT_NAMES):
                values[f"{jn}_{qname}_margin"] = float(1.0 - usage[qi, j])
        if self._last_error:
            values["last_error"] = self._last_error
        st = c.diag_status("peel_ros: trajectory_generator", level, msg, values)
        self.diag_pub.publish(c.diag_array(self, [st]))

    def on_shutdown(self) -> None:
        """Best effort: publish the complete ramp-down so the arm comes to rest smoothly."""
        t = self._t_mod()
        if t is None or not self.plan.busy(t) or not rclpy.ok():
            return
        self.plan.stop(t)
        self._p["lookahead_s"] = max(self._p["lookahead_s"], self.plan.t_end - t + 0.01)
        self._publish_chunk()


def main(args=None) -> int:
    return c.spin_node(TrajectoryGenerator, args)


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
