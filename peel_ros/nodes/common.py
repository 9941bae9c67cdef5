"""Shared helpers of the peel_ros nodes: validation, diagnostics, time conversion, main().

- :class:`ThrottledLog`: one log line per key per period (a flood of bad messages gives one line).
- :func:`diag_status`, :func:`diag_array`: diagnostic_msgs builders (levels OK/WARN/ERROR/STALE).
- Validators raising :class:`InvalidMessage` with the reason: :func:`finite_array`, :func:`joint_state_arrays`,
  :func:`trajectory_arrays`, :func:`check_stamp`.
- Time: :func:`duration_to_float`, :func:`float_to_duration`, :func:`stamp_to_ns`, :func:`ns_to_stamp`, ...
- :func:`chunk_to_msg`: a core.arm.trajectory.Chunk as a trajectory_msgs/JointTrajectory.
- :func:`spin_node`: init, spin, clean shutdown (like ros2/demos demo_nodes_py).
"""
from __future__ import annotations

import os
import sys
import time
from typing import Iterable, Mapping

import numpy as np

from peel_ros.core.arm.kinematics import JOINT_NAMES
from peel_ros.core.arm.jtc import InvalidTrajectory, check_trajectory

OK = b"\x00"
WARN = b"\x01"
ERROR = b"\x02"
STALE = b"\x03"
_LEVEL_NAMES = {OK: "OK", WARN: "WARN", ERROR: "ERROR", STALE: "STALE"}


class InvalidMessage(ValueError):
    """An incoming message is unusable (NaN/inf, wrong names or sizes, bad stamp). The text says why."""


# ---- logging -------------------------------------------------------------------------------------------------

class ThrottledLog:
    """Log at most one line per key per ``period_s`` (wall time), counting the suppressed ones."""

    def __init__(self, logger, period_s: float = 2.0):
        self._logger = logger
        self.period_s = period_s
        self._last: dict[str, float] = {}
        self._suppressed: dict[str, int] = {}
        self.counts: dict[str, int] = {}

    def _emit(self, key: str, msg: str) -> str | None:
        """The line to log now, or None (suppressed). The callers log it from their own line: rclpy caches
        the severity per call site and raises if one site logs at two severities."""
        self.counts[key] = self.counts.get(key, 0) + 1
        now = time.monotonic()
        last = self._last.get(key)
        if last is not None and now - last < self.period_s:
            self._suppressed[key] = self._suppressed.get(key, 0) + 1
            return None
        n = self._suppressed.pop(key, 0)
        self._last[key] = now
        return msg + (f" ({n} similar suppressed)" if n else "")

    def warn(self, key: str, msg: str) -> bool:
        line = self._emit(key, msg)
        if line is not None:
            self._logger.warning(line)
        return line is not None

    def error(self, key: str, msg: str) -> bool:
        line = self._emit(key, msg)
        if line is not None:
            self._logger.error(line)
        return line is not None

    def info(self, key: str, msg: str) -> bool:
        line = self._emit(key, msg)
        if line is not None:
            self._logger.info(line)
        return line is not None


# ---- diagnostics ---------------------------------------------------------------------------------------------

def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def diag_status(name: str, level: bytes, message: str, values: Mapping[str, object] | None = None,
                hardware_id: str = "peel_arm"):
    """A diagnostic_msgs/DiagnosticStatus (level one of OK, WARN, ERROR, STALE)."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

    st = DiagnosticStatus()
    st.level = level
    st.name = name
    st.message = message
    st.hardware_id = hardware_id
    st.values = [KeyValue(key=str(k), value=_fmt(v)) for k, v in (values or {}).items()]
    return st


def diag_array(node, statuses: Iterable):
    """A diagnostic_msgs/DiagnosticArray stamped with the node's clock."""
    from diagnostic_msgs.msg import DiagnosticArray

    arr = DiagnosticArray()
    arr.header.stamp = node.get_clock().now().to_msg()
    arr.status = list(statuses)
    return arr


def level_name(level: bytes) -> str:
    return _LEVEL_NAMES.get(level, repr(level))


# ---- time ----------------------------------------------------------------------------------------------------

def duration_to_float(d) -> float:
    """builtin_interfaces/Duration -> seconds."""
    return d.sec + d.nanosec * 1e-9


def float_to_duration(t: float):
    """seconds (>= 0) -> builtin_interfaces/Duration (rounded to the nanosecond)."""
    from builtin_interfaces.msg import Duration

    ns = int(round(t * 1e9))
    if ns < 0:
        raise ValueError(f"negative duration {t}")
    return Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def stamp_to_ns(s) -> int:
    """builtin_interfaces/Time -> integer nanoseconds."""
    return int(s.sec) * 1_000_000_000 + int(s.nanosec)


def stamp_to_float(s) -> float:
    return s.sec + s.nanosec * 1e-9


def ns_to_stamp(ns: int):
    from builtin_interfaces.msg import Time

    ns = int(ns)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def float_to_stamp(t: float):
    return ns_to_stamp(int(round(t * 1e9)))


def now_ns(node) -> int:
    return int(node.get_clock().now().nanoseconds)


# ---- validators ----------------------------------------------------------------------------------------------

def finite_array(values, n: int | None = None, what: str = "values") -> np.ndarray:
    """values as a float array; InvalidMessage unless all finite (and of length n if given)."""
    try:
        a = np.asarray(list(values) if not isinstance(values, np.ndarray) else values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidMessage(f"{what} are not numbers") from None
    if n is not None and len(a) != n:
        raise InvalidMessage(f"{what}: expected {n} values, got {len(a)}")
    if not np.all(np.isfinite(a)):
        raise InvalidMessage(f"{what} contain NaN/inf")
    return a


def joint_state_arrays(msg, names: tuple = JOINT_NAMES, require_velocity: bool = False, allow_extra: bool = True):
    """sensor_msgs/JointState -> (position (4,), velocity (4,) or None, effort (4,) or None) in ``names`` order.

    Raises InvalidMessage for missing/duplicate names, array sizes that do not match ``name``, NaN/inf.
    Extra joints are ignored if allow_extra (a real driver may publish more joints).
    """
    got = list(msg.name)
    if len(set(got)) != len(got):
        raise InvalidMessage(f"duplicate joint names {got}")
    missing = [n for n in names if n not in got]
    if missing:
        raise InvalidMessage(f"joint_states lacks {missing} (got {got})")
    if not allow_extra and len(got) != len(names):
        raise InvalidMessage(f"joint_states must name exactly {list(names)}, got {got}")
    idx = [got.index(n) for n in names]
    m = len(got)
    pos = finite_array(msg.position, m, "position")[idx]
    vel = None
    if len(msg.velocity):
        vel = finite_array(msg.velocity, m, "velocity")[idx]
    elif require_velocity:
        raise InvalidMessage("joint_states has no velocity")
    eff = None
    if len(msg.effort):
        eff = finite_array(msg.effort, m, "effort")[idx]
    return pos, vel, eff


def trajectory_arrays(msg, names: tuple = JOINT_NAMES):
    """trajectory_msgs/JointTrajectory -> (stamp_ns, tfs (n,), pos (n, 4), vel or None, acc or None).

    JTC rules (core.arm.jtc.check_trajectory, the check sim_robot's follower uses too); stamp_ns 0 means "now".
    Raises InvalidMessage.
    """
    try:
        tfs = [duration_to_float(p.time_from_start) for p in msg.points]
        out = check_trajectory(msg.joint_names, tfs, [p.positions for p in msg.points],
                               [p.velocities for p in msg.points], [p.accelerations for p in msg.points], names)
    except InvalidTrajectory as e:
        raise InvalidMessage(str(e)) from None
    return (stamp_to_ns(msg.header.stamp),) + tuple(out)


def valid_stamp_ns(stamp, what: str = "header.stamp") -> int:
    """builtin_interfaces/Time -> ns; InvalidMessage if nanosec is not below 1e9 (not a normalised time)."""
    if not (0 <= int(stamp.nanosec) < 1_000_000_000):
        raise InvalidMessage(f"{what}.nanosec {stamp.nanosec} is not in [0, 1e9)")
    return stamp_to_ns(stamp)


def check_stamp(stamp, now_ns_: int, max_age_s: float = 1.0, max_future_s: float = 0.5,
                allow_zero: bool = False) -> float:
    """Age (s) of a header stamp vs the clock; InvalidMessage if zero (unless allowed), too old or in the future."""
    ns = valid_stamp_ns(stamp)
    if ns == 0:
        if allow_zero:
            return 0.0
        raise InvalidMessage("header.stamp is zero")
    age = (now_ns_ - ns) * 1e-9
    if age > max_age_s:
        raise InvalidMessage(f"header.stamp is {age:.3f} s old (> {max_age_s} s)")
    if age < -max_future_s:
        raise InvalidMessage(f"header.stamp is {-age:.3f} s in the future (> {max_future_s} s)")
    return age


class StampGuard:
    """Header stamps of one input stream: within [now - max_age_s, now + max_future_s] of the node clock and
    strictly increasing. A zero stamp ("not stamped") passes if ``allow_zero``; the checks against the clock
    are skipped while it reads 0 (use_sim_time before the first /clock); a clock that jumped backwards (a
    simulation reset) restarts the ordering. :meth:`check` raises InvalidMessage, :meth:`accept` records a
    message that passed every other check too."""

    def __init__(self, max_age_s: float = 1.0, max_future_s: float = 0.5, allow_zero: bool = True):
        self.max_age_s, self.max_future_s, self.allow_zero = float(max_age_s), float(max_future_s), allow_zero
        self.last_ns: int | None = None
        self.last_now_ns = 0

    def check(self, stamp, now_ns_: int) -> int:
        ns = valid_stamp_ns(stamp)
        if ns == 0:
            if self.allow_zero:
                return 0
            raise InvalidMessage("header.stamp is zero")
        if now_ns_ < self.last_now_ns:
            self.last_ns = None  # the clock went back: a new time line
        if now_ns_ > 0:
            check_stamp(stamp, now_ns_, self.max_age_s, self.max_future_s)
        if self.last_ns is not None and ns <= self.last_ns:
            raise InvalidMessage(f"header.stamp {ns * 1e-9:.6f} s is not after the previous one "
                                 f"({self.last_ns * 1e-9:.6f} s)")
        return ns

    def accept(self, ns: int, now_ns_: int) -> None:
        if ns:
            self.last_ns = ns
        self.last_now_ns = now_ns_


# ---- messages ------------------------------------------------------------------------------------------------

def chunk_to_msg(chunk, stamp_ns: int):
    """core.arm.trajectory.Chunk -> trajectory_msgs/JointTrajectory with header.stamp = stamp_ns."""
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = JointTrajectory()
    msg.header.stamp = ns_to_stamp(stamp_ns)
    msg.joint_names = list(chunk.joint_names)
    pts = []
    tfs_ns = np.round(np.asarray(chunk.time_from_start) * 1e9).astype(np.int64)
    pos = chunk.positions.tolist()
    vel = chunk.velocities.tolist()
    acc = chunk.accelerations.tolist()
    from builtin_interfaces.msg import Duration

    for k in range(len(tfs_ns)):
        p = JointTrajectoryPoint()
        p.positions = pos[k]
        p.velocities = vel[k]
        p.accelerations = acc[k]
        ns = int(tfs_ns[k])
        p.time_from_start = Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
        pts.append(p)
    msg.points = pts
    return msg


# ---- main ----------------------------------------------------------------------------------------------------

def spin_node(node_cls, args=None, **kwargs) -> int:
    """rclpy init, construct node_cls(**kwargs), spin until Ctrl-C / external shutdown, clean up. Exit code."""
    import rclpy
    from rclpy.executors import ExternalShutdownException

    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    code = 0
    try:
        node = node_cls(**kwargs)
        _spin_guarded(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as e:  # a construction error (bad config): one clear line, non-zero exit
        print(f"{getattr(node_cls, '__name__', 'node')}: error: {e}", file=sys.stderr)
        code = 1
    finally:
        if node is not None:
            try:
                if hasattr(node, "on_shutdown"):
                    node.on_shutdown()
            except Exception:
                pass
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def _spin_guarded(node) -> None:
    """rclpy.spin, but an exception raised by a callback (e.g. rclpy's own /clock handler given a negative
    time) is logged (throttled) and counted in ``node.callback_errors`` instead of ending the process. A node
    whose ``stop_requested`` turns true (its own signal handler) ends the spin after the current callback."""
    import rclpy
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    kind = os.environ.get("PEEL_EXECUTOR") or getattr(node, "EXECUTOR", "single")
    if kind == "events":
        from rclpy.experimental import EventsExecutor

        executor = EventsExecutor(context=node.context)
    else:
        executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    node.callback_errors = 0
    log = ThrottledLog(node.get_logger(), 2.0)
    try:
        while rclpy.ok(context=node.context) and not getattr(node, "stop_requested", False):
            try:
                executor.spin_once(timeout_sec=0.1)
            except (KeyboardInterrupt, ExternalShutdownException):
                raise
            except Exception as e:  # never let one message end the node
                node.callback_errors += 1
                log.error(f"callback {type(e).__name__} {str(e)[:40]}",
                          f"a callback raised {type(e).__name__}: {e} (message dropped)")
    finally:
        executor.remove_node(node)
        executor.shutdown(timeout_sec=0.5)


__all__ = ["OK", "WARN", "ERROR", "STALE", "InvalidMessage", "ThrottledLog", "diag_status", "diag_array",
           "level_name", "duration_to_float", "float_to_duration", "stamp_to_ns", "stamp_to_float", "ns_to_stamp",
           "float_to_stamp", "now_ns", "finite_array", "joint_state_arrays", "trajectory_arrays", "check_stamp", "valid_stamp_ns", "StampGuard",
           "chunk_to_msg", "spin_node", "JOINT_NAMES"]
