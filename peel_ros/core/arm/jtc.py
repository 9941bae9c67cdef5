"""ROS-free core of ros2_controllers' JointTrajectoryController (JTC, Jazzy): validation and following.

The one implementation of these semantics in peel_ros: ``sim_robot`` (through ``peel_ros.sim.world``),
the nodes' message checks (``peel_ros.nodes.common.trajectory_arrays``) and the tests' simulated drivers.

- :func:`check_trajectory`: the JTC's structural rules (raises :class:`InvalidTrajectory`): all joints named
  once (any order; mapped to the expected order), >= 1 point, ``time_from_start`` finite, >= 0 and strictly
  increasing, positions on every point, velocities/accelerations on every point or on none (accelerations
  only with velocities), sizes matching the names, no NaN/inf.
- :func:`validate_trajectory`: that plus what the simulated arm needs: the stamp (zero = now; a non-zero
  stamp at most ``max_stamp_offset_s`` from now), a trajectory that ends in the past is refused (as the JTC
  does), position and velocity limits. Returns ``(trajectory, None)`` or ``(None, reason)``; a refused
  trajectory leaves the current command untouched.
- :class:`JointTrajectoryFollower`: a new trajectory replaces the current one at once, on arrival (Jazzy;
  the rest of the old one never runs, whatever the new stamp). From its arrival to its first point it
  interpolates from the reference at arrival (position, velocity, acceleration); between points quintic
  when the points carry velocities and accelerations, cubic Hermite with velocities only, linear with
  positions only; after the last point it holds that point at rest. With no trajectory: hold.
- :class:`SafetyFilter` bounds the command sent to the joints (position, velocity and acceleration limits);
  :meth:`JointTrajectoryFollower.sample` falls back to holding the last safe command on any internal error.
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import NamedTuple, Sequence

import numba as nb
import numpy as np

from peel_ros.core.arm.kinematics import JOINT_NAMES
from peel_ros.core.arm.trajectory import hermite3


class InvalidTrajectory(ValueError):
    """A trajectory message a JTC would reject (the message says why)."""


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits in the follower's joint order (rad, rad/s, rad/s^2)."""

    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    velocity: tuple[float, ...]
    acceleration: tuple[float, ...]

    def __post_init__(self) -> None:
        n = len(self.names)
        if len(set(self.names)) != n or n == 0:
            raise ValueError(f"JointLimits.names: need distinct names, got {self.names}")
        for f in ("lower", "upper", "velocity", "acceleration"):
            v = getattr(self, f)
            if len(v) != n or not all(math.isfinite(x) for x in v):
                raise ValueError(f"JointLimits.{f}: need {n} finite values, got {v}")
        for i in range(n):
            if not self.lower[i] < self.upper[i]:
                raise ValueError(f"JointLimits: {self.names[i]} lower >= upper")
            if self.velocity[i] <= 0 or self.acceleration[i] <= 0:
                raise ValueError(f"JointLimits: {self.names[i]} velocity/acceleration limits must be > 0")

    @classmethod
    def from_arm(cls, arm) -> "JointLimits":
        """From a ``peel_ros.core.arm.kinematics.ArmConfig`` (its ``joints`` list)."""
        js = arm.joints
        return cls(tuple(j.name for j in js), tuple(j.lower_rad for j in js), tuple(j.upper_rad for j in js),
                   tuple(j.velocity_rad_s for j in js), tuple(j.acceleration_rad_s2 for j in js))

    @property
    def n(self) -> int:
        return len(self.names)


@dataclass(frozen=True)
class Trajectory:
    """A validated trajectory in the follower's joint order; ``qd``/``qdd`` are None when not given."""

    start_time_s: float
    t: np.ndarray               # (M,) time_from_start, strictly increasing, >= 0
    q: np.ndarray               # (M, n)
    qd: np.ndarray | None = None     # (M, n) or None
    qdd: np.ndarray | None = None    # (M, n) or None (only with qd)

    @property
    def end_time_s(self) -> float:
        return self.start_time_s + float(self.t[-1])


def check_trajectory(joint_names, time_from_start, positions, velocities=None, accelerations=None,
                     expected: Sequence[str] = JOINT_NAMES):
    """Check a trajectory against the JTC's structural rules and reorder it to ``expected``.

    ``positions``/``velocities``/``accelerations``: one sequence per point (velocities/accelerations may be
    None or empty on every point). Returns (tfs (M,), pos (M, n), vel (M, n) or None, acc (M, n) or None);
    raises InvalidTrajectory naming the problem.
    """
    names = list(joint_names)
    expected = list(expected)
    if not names:
        raise InvalidTrajectory("empty joint_names")
    if len(set(names)) != len(names):
        raise InvalidTrajectory(f"duplicate joint_names {names}")
    if sorted(names) != sorted(expected):
        raise InvalidTrajectory(f"joint_names {names} must be exactly {expected} (any order)")
    try:
        tfs = np.asarray(time_from_start, float).reshape(-1)
    except (TypeError, ValueError):
        raise InvalidTrajectory("time_from_start are not numbers") from None
    m = len(tfs)
    if m == 0:
        raise InvalidTrajectory("empty trajectory (no points)")
    bad = np.flatnonzero(~np.isfinite(tfs) | (tfs < 0))
    if bad.size:
        k = int(bad[0])
        raise InvalidTrajectory(f"time_from_start must be finite and >= 0 (point {k}: {tfs[k]})")
    if m > 1 and np.any(np.diff(tfs) <= 0):
        k = int(np.argmax(np.diff(tfs) <= 0))
        raise InvalidTrajectory(f"time_from_start is not strictly increasing between points {k} and {k + 1}")
    order = [names.index(j) for j in expected]

    def arr(x, what, required):
        if isinstance(x, np.ndarray) and x.ndim == 2:  # one row per point: the same checks without a loop
            a, sizes = x, [x.shape[1]] * x.shape[0]
        else:
            try:
                a = [] if x is None else [list(p) for p in x]
            except TypeError:
                raise InvalidTrajectory(f"{what} are not sequences of numbers") from None
            sizes = [len(p) for p in a]
        if len(a) not in (0, m):
            raise InvalidTrajectory(f"{len(a)} {what} entries for {m} points")
        if not any(sizes):
            if required:
                raise InvalidTrajectory(f"{what} missing")
            return None
        if not required and not all(sizes):
            raise InvalidTrajectory(f"{what} given for some points and not others")
        wrong = [k for k, s in enumerate(sizes) if s != len(names)]
        if wrong:
            k = wrong[0]
            raise InvalidTrajectory(f"every point's {what} must have {len(names)} values (point {k}: {sizes[k]})")
        try:
            a = np.asarray(a, float)
        except (TypeError, ValueError):
            raise InvalidTrajectory(f"{what} are not numbers") from None
        bad = np.flatnonzero(~np.all(np.isfinite(a), axis=1))
        if bad.size:
            raise InvalidTrajectory(f"{what} contain NaN/inf (non-finite at point {int(bad[0])})")
        return a[:, order]

    pos = arr(positions, "positions", True)
    vel = arr(velocities, "velocities", False)
    acc = arr(accelerations, "accelerations", False)
    if acc is not None and vel is None:
        raise InvalidTrajectory("accelerations given without velocities")
    return tfs, pos, vel, acc


class PointArrays(NamedTuple):
    """A trajectory's points as arrays, which :func:`validate_trajectory` takes in place of a list of points:
    time_from_start (M,) s, positions (M, n), velocities and accelerations (M, n) or (M, 0)."""

    time_from_start: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray


def validate_trajectory(joint_names: Sequence[str], points: Sequence[tuple], stamp_s: float, now_s: float,
                        limits: "JointLimits", max_stamp_offset_s: float = 1.0, position_tolerance: float = 1e-6
                        ) -> tuple[Trajectory | None, str | None]:
    """:func:`check_trajectory` plus stamp, end-in-the-past and limit checks, mapped to ``limits.names``.

    ``points``: a :class:`PointArrays`, or a sequence of ``(time_from_start_s, positions, velocities[, accelerations])`` (velocities and
    accelerations may be empty); ``stamp_s``: header.stamp in seconds (0 = now).
    Returns ``(trajectory, None)`` or ``(None, reason)``.
    """
    if isinstance(points, PointArrays):
        tfs, pos, vel, acc = points
        points = ()
    else:
        tfs, pos, vel, acc = [], [], [], []
    for k, p in enumerate(points):
        try:
            if len(p) not in (3, 4):
                raise ValueError(f"{len(p)} fields, expected (time_from_start, positions, velocities"
                                 "[, accelerations])")
            tfs.append(float(p[0]))
            pos.append(np.asarray(p[1], dtype=float).reshape(-1))
            vel.append(np.asarray(p[2], dtype=float).reshape(-1))
            acc.append(np.asarray(p[3] if len(p) == 4 else [], dtype=float).reshape(-1))
        except (TypeError, ValueError) as e:
            return None, f"point {k}: malformed ({e})"
    try:
        t, q, v, a = check_trajectory(joint_names, tfs, pos, vel, acc, limits.names)
    except InvalidTrajectory as e:
        return None, str(e)
    if not math.isfinite(stamp_s) or stamp_s < 0:
        return None, f"header.stamp is not a valid time ({stamp_s})"
    if stamp_s == 0.0:
        start = now_s
    else:
        if abs(stamp_s - now_s) > max_stamp_offset_s:
            return None, (f"header.stamp {stamp_s:.3f} s is {stamp_s - now_s:+.3f} s from now ({now_s:.3f} s); "
                          f"allowed +-{max_stamp_offset_s} s")
        start = stamp_s
    lo, hi = np.asarray(limits.lower), np.asarray(limits.upper)
    out = (q < lo - position_tolerance) | (q > hi + position_tolerance)
    if out.any():
        k, i = map(int, np.argwhere(out)[0])
        return None, f"point {k}: {limits.names[i]} target {q[k, i]:.4f} rad outside [{limits.lower[i]}, {limits.upper[i]}]"
    if v is not None:
        over = np.abs(v) > np.asarray(limits.velocity) * (1 + 1e-9)
        if over.any():
            k, i = map(int, np.argwhere(over)[0])
            return None, f"point {k}: {limits.names[i]} velocity {v[k, i]:.4f} rad/s beyond limit {limits.velocity[i]}"
    traj = Trajectory(start, t, q, v, a)
    if traj.end_time_s < now_s - 1e-9:
        return None, f"trajectory ends in the past: at {traj.end_time_s:.3f} s, before now ({now_s:.3f} s)"
    return traj, None


@nb.njit(cache=True)
def _hermite5_at(t, t0, t1, p0, v0, a0, p1, v1, a1):
    """trajectory.hermite5 at one time t for (n,) states, compiled (the follower samples it every control step);
    the same formulas in the same order, so the same numbers."""
    T = t1 - t0
    u = min(max((t - t0) / T, 0.0), 1.0)
    n = p0.shape[0]
    p = np.empty(n)
    dp = np.empty(n)
    ddp = np.empty(n)
    for j in range(n):
        D = p1[j] - p0[j]
        V0 = v0[j] * T
        V1 = v1[j] * T
        A0 = a0[j] * T * T
        A1 = a1[j] * T * T
        c3 = 10 * D - 6 * V0 - 4 * V1 - 1.5 * A0 + 0.5 * A1
        c4 = -15 * D + 8 * V0 + 7 * V1 + 1.5 * A0 - A1
        c5 = 6 * D - 3 * V0 - 3 * V1 - 0.5 * A0 + 0.5 * A1
        p[j] = p0[j] + u * (V0 + u * (0.5 * A0 + u * (c3 + u * (c4 + u * c5))))
        dp[j] = (V0 + u * (A0 + u * (3 * c3 + u * (4 * c4 + u * 5 * c5)))) / T
        ddp[j] = (A0 + u * (6 * c3 + u * (12 * c4 + u * 20 * c5))) / (T * T)
    return p, dp, ddp


def _segment(t: float, t0: float, y0: tuple, t1: float, y1: tuple, order: int):
    """(q, qd, qdd) at t between states y0 = (q, qd, qdd) at t0 and y1 at t1: quintic (order 5), cubic
    Hermite (3) or linear (1)."""
    if t1 <= t0:
        return y1[0].copy(), np.zeros_like(y1[0]), np.zeros_like(y1[0])
    if order == 5:
        return _hermite5_at(float(t), float(t0), float(t1), y0[0], y0[1], y0[2], y1[0], y1[1], y1[2])
    if order == 3:
        return hermite3(t, t0, t1, y0[:2], y1[:2])
    u = min(max((t - t0) / (t1 - t0), 0.0), 1.0)
    return y0[0] + u * (y1[0] - y0[0]), (y1[0] - y0[0]) / (t1 - t0), np.zeros_like(y0[0])


class _Active:
    """The trajectory being followed, with the reference it took over on arrival (t, (q, qd, qdd))."""

    def __init__(self, traj: Trajectory, t_before: float, before: tuple) -> None:
        self.traj = traj
        self.t_before = float(t_before)
        self.before = tuple(np.asarray(x, float).copy() for x in before)
        self.order = 5 if traj.qdd is not None else (3 if traj.qd is not None else 1)
        self._t_list = traj.t.tolist()  # bisect on floats: the per-step search without NumPy's call overhead
        z = np.zeros_like(traj.q)
        self._qd = z if traj.qd is None else np.ascontiguousarray(traj.qd, np.float64)
        self._qdd = z if traj.qdd is None else np.ascontiguousarray(traj.qdd, np.float64)
        self._q = np.ascontiguousarray(traj.q, np.float64)

    def _point(self, k: int) -> tuple:
        return (self._q[k], self._qd[k], self._qdd[k])

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tr = self.traj
        if t <= self.t_before:
            return tuple(x.copy() for x in self.before)
        rel = t - tr.start_time_s
        if rel >= tr.t[-1]:
            z = np.zeros(tr.q.shape[1])
            return tr.q[-1].copy(), z, z.copy()
        if rel < tr.t[0]:
            t_first = tr.start_time_s + float(tr.t[0])
            return _segment(t, self.t_before, self.before, t_first, self._point(0), self.order)
        k = bisect.bisect_right(self._t_list, rel) - 1
        return _segment(rel, float(tr.t[k]), self._point(k), float(tr.t[k + 1]), self._point(k + 1), self.order)


class SafetyFilter:
    """Bounds a joint command: position limits, |v| <= v_max, |a| <= a_max.

    A reference that can be followed within the limits passes through unchanged (dead-beat, per joint);
    otherwise (a jump, a too-fast reference) the command tracks it with a stiff, critically damped
    second-order law (natural frequency ``0.2 / dt``, feed-forward velocity and acceleration) whose
    acceleration and velocity are clamped to the limits (overshoot after a jump: ~0.1 % of the jump).
    """

    def __init__(self, limits: JointLimits, dt_s: float, q0: np.ndarray) -> None:
        self.lim = limits
        self.dt = float(dt_s)
        self.lo, self.hi = np.asarray(limits.lower, float), np.asarray(limits.upper, float)
        self.vmax, self.amax = np.asarray(limits.velocity, float), np.asarray(limits.acceleration, float)
        wn = 0.2 / self.dt
        self.kp, self.kd = wn * wn, 2.0 * wn
        self.reset(q0)

    def reset(self, q0: np.ndarray, v0: np.ndarray | None = None) -> None:
        self.q = np.clip(np.asarray(q0, float).copy(), self.lo, self.hi)
        self.v = np.zeros(self.lim.n) if v0 is None else np.asarray(v0, float).copy()
        self.v_des_prev = self.v.copy()
        self.limited = np.zeros(self.lim.n, dtype=bool)

    def step(self, q_des: np.ndarray, v_des: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance one step towards (q_des, v_des) at the end of the step; returns the safe (q, v)."""
        q_des = np.asarray(q_des, np.float64)
        v_des = np.asarray(v_des, np.float64)
        n = self.lim.n
        q, v, v_cmd, vdes_c = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
        ok = np.empty(n, np.bool_)
        if not _safety_step(q_des, v_des, self.q, self.v, self.v_des_prev, self.lo, self.hi, self.vmax, self.amax,
                            float(self.kp), float(self.kd), self.dt, q, v, v_cmd, vdes_c, ok):
            raise FloatingPointError(f"non-finite reference q={q_des.tolist()} qd={v_des.tolist()}")
        self.q, self.v, self.v_des_prev, self.limited = q, v, vdes_c, ~ok
        return q.copy(), v_cmd


@nb.njit(cache=True)
def _safety_step(q_des, v_des, q0, v0, v_des_prev, lo, hi, vmax, amax, kp, kd, dt, q, v, v_cmd, vdes_c, ok):
    """SafetyFilter.step per joint, compiled: a reference within the limits is followed dead-beat (lands on
    q_des), otherwise a stiff critically damped law with clamped acceleration and velocity. False (and nothing
    written) for a non-finite reference."""
    for j in range(q0.shape[0]):
        if not (math.isfinite(q_des[j]) and math.isfinite(v_des[j])):
            return False
    for j in range(q0.shape[0]):
        qd = min(max(q_des[j], lo[j]), hi[j])
        vd = min(max(v_des[j], -vmax[j]), vmax[j])
        e = qd - q0[j]
        v_db = e / dt  # lands exactly on q_des
        okj = (abs(v_db - v0[j]) <= amax[j] * dt * (1 + 1e-9)) and (abs(v_db) <= vmax[j] * (1 + 1e-9))
        a_ff = (vd - v_des_prev[j]) / dt
        a = min(max(kp * (e - v0[j] * dt) + kd * (vd - v0[j]) + a_ff, -amax[j]), amax[j])
        v_pd = min(max(v0[j] + a * dt, -vmax[j]), vmax[j])
        q_pd = min(max(q0[j] + v_pd * dt, lo[j]), hi[j])
        q[j] = qd if okj else q_pd
        v[j] = v_db if okj else v_pd
        v_cmd[j] = vd if okj else v_pd
        vdes_c[j] = vd
        ok[j] = okj
    return True


class JointTrajectoryFollower:
    """The JTC core: the current trajectory, sampling, hold; output bounded by a :class:`SafetyFilter`."""

    def __init__(self, limits: JointLimits, q0: Sequence[float], dt_s: float, max_stamp_offset_s: float = 1.0) -> None:
        self.limits = limits
        self.dt = float(dt_s)
        self.max_stamp_offset_s = float(max_stamp_offset_s)
        self.safety = SafetyFilter(limits, dt_s, np.zeros(limits.n))
        self.accepted = 0
        self.rejected = 0
        self.last_reason: str | None = None
        self.internal_errors = 0
        self.reset(q0)

    # ---- input ---------------------------------------------------------------------------------------
    def submit(self, joint_names: Sequence[str], points: Sequence[tuple], stamp_s: float, now_s: float) -> str | None:
        """Validate a trajectory received at ``now_s`` and make it the current one (see :func:`validate_trajectory`
        for ``points``). Returns None when accepted, else the reason it was refused."""
        try:
            traj, reason = validate_trajectory(joint_names, points, stamp_s, now_s, self.limits,
                                               self.max_stamp_offset_s)
        except Exception as e:  # never let a malformed message through or up
            traj, reason = None, f"malformed trajectory ({type(e).__name__}: {e})"
        if traj is None:
            self.rejected += 1
            self.last_reason = reason
            return reason
        self.add(traj, now_s)
        self.accepted += 1
        return None

    def add(self, traj: Trajectory, now_s: float | None = None) -> None:
        """Replace the current trajectory by a validated one at ``now_s`` (default: the last sample time),
        taking over the reference there."""
        if now_s is None:
            now_s = self._t_last if self._t_last is not None else traj.start_time_s
        self._active = _Active(traj, now_s, self.reference_at(now_s))

    def hold(self, q: Sequence[float] | None = None) -> None:
        """Drop the trajectory and hold ``q`` (default: the last command)."""
        self._active = None
        q = np.asarray(self._last[0] if q is None else q, float).copy()
        self._hold = (q, np.zeros(self.limits.n), np.zeros(self.limits.n))

    def reset(self, q0: Sequence[float]) -> None:
        self._active: _Active | None = None
        q = np.clip(np.asarray(q0, float), self.limits.lower, self.limits.upper)
        self._hold = (q.copy(), np.zeros(self.limits.n), np.zeros(self.limits.n))
        self._last = (q.copy(), np.zeros(self.limits.n))
        self._t_last: float | None = None
        self.safety.reset(q)

    @property
    def reference(self) -> tuple[np.ndarray, np.ndarray]:
        """The unfiltered JTC reference (q, qd) of the last :meth:`sample`."""
        return self._last[0].copy(), self._last[1].copy()

    @property
    def active(self) -> bool:
        """A trajectory was accepted and not dropped (after its last point it holds that point)."""
        return self._active is not None

    # ---- output --------------------------------------------------------------------------------------
    def reference_at(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The unfiltered JTC reference (q, qd, qdd) at time t (no side effects)."""
        if self._active is None:
            return tuple(x.copy() for x in self._hold)
        return self._active.sample(t)

    def desired(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The unfiltered JTC reference (q, qd) at time t."""
        q, qd, _ = self.reference_at(t)
        return q, qd

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The safe command (q, qd) for time t (call once per control step, t advancing by dt)."""
        try:
            q, v = self.desired(t)
            out = self.safety.step(q, v)  # raises FloatingPointError on a non-finite reference, writes nothing
            self._last = (q, v)
        except Exception as e:  # stop path: hold the last safe command
            self.internal_errors += 1
            self.last_reason = f"internal error, holding: {type(e).__name__}: {e}"
            self._active = None
            z = np.zeros(self.limits.n)
            self._hold = (self.safety.q.copy(), z, z.copy())
            self._last = (self.safety.q.copy(), z.copy())
            self.safety.v = z.copy()
            out = (self.safety.q.copy(), z.copy())
        self._t_last = float(t)
        return out


__all__ = ["JointLimits", "Trajectory", "InvalidTrajectory", "check_trajectory", "validate_trajectory",
           "SafetyFilter", "JointTrajectoryFollower"]
