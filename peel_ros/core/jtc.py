"""ROS-free core of a joint trajectory follower with the semantics of ros2_controllers' JointTrajectoryController.

Semantics (what the ``sim_robot`` node offers on /joint_trajectory_controller/joint_trajectory):

- A trajectory starts at its ``start_time_s`` (the message's header.stamp; zero = "now", the time it is
  received). A new trajectory replaces the rest of the older ones from its start time on: an older one runs
  until then, everything scheduled at or after that time is dropped (ROS 1 JTC "trajectory replacement";
  the Jazzy JTC replaces at once on reception, which is the same thing for the usual zero/now stamp).
- Before its first point's time a trajectory interpolates from the command at its start (the state it takes
  over, position and velocity); between points: cubic Hermite when both points carry velocities, else
  linear; after the last point: hold the last position with zero velocity. With no trajectory: hold.
- :func:`validate_trajectory` refuses a bad trajectory with a reason string; a refused trajectory leaves the
  current command untouched.
- :class:`SafetyFilter` bounds the command sent to the joints (position, velocity and acceleration limits); :meth:`JointTrajectoryFollower.sample`
  falls back to holding the last safe command on any internal error.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np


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
        """From a ``peel_ros.core.kinematics.ArmConfig`` (its ``joints`` list)."""
        js = arm.joints
        return cls(tuple(j.name for j in js), tuple(j.lower_rad for j in js), tuple(j.upper_rad for j in js),
                   tuple(j.velocity_rad_s for j in js), tuple(j.acceleration_rad_s2 for j in js))

    @property
    def n(self) -> int:
        return len(self.names)


@dataclass(frozen=True)
class Trajectory:
    """A validated trajectory in the follower's joint order. ``qd`` is None for position-only points."""

    start_time_s: float
    t: np.ndarray            # (M,) time_from_start, strictly increasing, >= 0
    q: np.ndarray            # (M, n)
    qd: np.ndarray | None    # (M, n) or None

    @property
    def end_time_s(self) -> float:
        return self.start_time_s + float(self.t[-1])


def validate_trajectory(joint_names: Sequence[str], points: Sequence[tuple], stamp_s: float, now_s: float,
                        limits: JointLimits, max_stamp_offset_s: float = 1.0, position_tolerance: float = 1e-6
                        ) -> tuple[Trajectory | None, str | None]:
    """Check a trajectory and map it to the follower's joint order.

    ``points``: sequence of ``(time_from_start_s, positions, velocities)`` (velocities may be empty);
    ``stamp_s``: header.stamp in seconds (0 = now). Returns ``(trajectory, None)`` or ``(None, reason)``.
    """
    names = list(joint_names)
    n = limits.n
    if len(names) != n or len(set(names)) != n or set(names) != set(limits.names):
        return None, f"joint_names must be the {n} joints {list(limits.names)} (any order), got {names}"
    if len(points) == 0:
        return None, "trajectory has no points"
    perm = [names.index(j) for j in limits.names]  # message column for each follower joint
    if not math.isfinite(stamp_s) or stamp_s < 0:
        return None, f"header.stamp is not a valid time ({stamp_s})"
    if stamp_s == 0.0:
        start = now_s
    else:
        if abs(stamp_s - now_s) > max_stamp_offset_s:
            return None, (f"header.stamp {stamp_s:.3f} s is {stamp_s - now_s:+.3f} s from now ({now_s:.3f} s); "
                          f"allowed +-{max_stamp_offset_s} s")
        start = stamp_s
    ts, qs, vs = [], [], []
    has_v = None
    for k, p in enumerate(points):
        try:
            tfs, pos, vel = p
            tfs = float(tfs)
            pos = np.asarray(pos, dtype=float).reshape(-1)
            vel = np.asarray(vel, dtype=float).reshape(-1)
        except (TypeError, ValueError) as e:
            return None, f"point {k}: malformed ({e})"
        if pos.size != n:
            return None, f"point {k}: {pos.size} positions for {n} joints"
        if vel.size not in (0, n):
            return None, f"point {k}: {vel.size} velocities for {n} joints (give {n} or none)"
        if has_v is None:
            has_v = vel.size == n
        elif has_v != (vel.size == n):
            return None, f"point {k}: velocities given for some points and not others"
        ts.append(tfs)
        qs.append(pos)
        vs.append(vel)
    t = np.asarray(ts, dtype=float)
    q = np.asarray(qs, dtype=float)[:, perm]
    v = np.asarray(vs, dtype=float)[:, perm] if has_v else None
    bad = np.flatnonzero(~np.isfinite(t) | (t < 0))
    if bad.size:
        k = int(bad[0])
        return None, f"point {k}: time_from_start {t[k]} must be finite and >= 0"
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        return None, f"point {k}: time_from_start {t[k]:.6f} s not strictly increasing (previous {t[k - 1]:.6f} s)"
    fin = np.all(np.isfinite(q), axis=1) & (np.all(np.isfinite(v), axis=1) if v is not None else True)
    bad = np.flatnonzero(~fin)
    if bad.size:
        return None, f"point {int(bad[0])}: non-finite position or velocity"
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
    traj = Trajectory(start, t, q, v)
    if traj.end_time_s < now_s - 1e-9:
        return None, f"trajectory ends at {traj.end_time_s:.3f} s, before now ({now_s:.3f} s)"
    return traj, None


def _interp(t: float, ta: float, qa: np.ndarray, va: np.ndarray | None, tb: float, qb: np.ndarray,
            vb: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """Cubic Hermite between (ta, qa, va) and (tb, qb, vb) when both velocities exist, else linear."""
    T = tb - ta
    if T <= 0:
        return qb.copy(), (vb.copy() if vb is not None else np.zeros_like(qb))
    s = min(max((t - ta) / T, 0.0), 1.0)
    if va is None or vb is None:
        return qa + s * (qb - qa), (qb - qa) / T
    s2, s3 = s * s, s * s * s
    h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
    d00, d10, d01, d11 = 6 * s2 - 6 * s, 3 * s2 - 4 * s + 1, -6 * s2 + 6 * s, 3 * s2 - 2 * s
    q = h00 * qa + h10 * T * va + h01 * qb + h11 * T * vb
    v = (d00 * qa + d01 * qb) / T + d10 * va + d11 * vb
    return q, v


class _Active:
    """A trajectory being followed, with the state it took over (time, position, velocity)."""

    def __init__(self, traj: Trajectory) -> None:
        self.traj = traj
        self.before: tuple[float, np.ndarray, np.ndarray] | None = None

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        tr = self.traj
        tb0, qb, vb = self.before
        t_first = tr.start_time_s + float(tr.t[0])
        if t < t_first:
            return _interp(t, tb0, qb, vb, t_first, tr.q[0], None if tr.qd is None else tr.qd[0])
        rel = t - tr.start_time_s
        if rel >= tr.t[-1]:
            return tr.q[-1].copy(), np.zeros(tr.q.shape[1])
        k = int(np.searchsorted(tr.t, rel, side="right")) - 1
        va = None if tr.qd is None else tr.qd[k]
        vb_ = None if tr.qd is None else tr.qd[k + 1]
        return _interp(rel, float(tr.t[k]), tr.q[k], va, float(tr.t[k + 1]), tr.q[k + 1], vb_)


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
        dt = self.dt
        q_des = np.clip(np.asarray(q_des, float), self.lo, self.hi)
        v_des = np.clip(np.asarray(v_des, float), -self.vmax, self.vmax)
        e = q_des - self.q
        v_db = e / dt  # lands exactly on q_des
        ok = (np.abs(v_db - self.v) <= self.amax * dt * (1 + 1e-9)) & (np.abs(v_db) <= self.vmax * (1 + 1e-9))
        a_ff = (v_des - self.v_des_prev) / dt
        a = np.clip(self.kp * (e - self.v * dt) + self.kd * (v_des - self.v) + a_ff, -self.amax, self.amax)
        v_pd = np.clip(self.v + a * dt, -self.vmax, self.vmax)
        q_pd = np.clip(self.q + v_pd * dt, self.lo, self.hi)
        self.q = np.where(ok, q_des, q_pd)
        self.v = np.where(ok, v_db, v_pd)
        self.v_des_prev = v_des
        self.limited = ~ok
        return self.q.copy(), np.where(ok, v_des, v_pd)


class JointTrajectoryFollower:
    """The JTC core: schedule of trajectories, sampling, hold; output bounded by a :class:`SafetyFilter`."""

    def __init__(self, limits: JointLimits, q0: Sequence[float], dt_s: float, max_stamp_offset_s: float = 1.0) -> None:
        self.limits = limits
        self.dt = float(dt_s)
        self.max_stamp_offset_s = float(max_stamp_offset_s)
        self._schedule: list[_Active] = []
        self._hold_q = np.clip(np.asarray(q0, float), limits.lower, limits.upper)
        self._last = (self._hold_q.copy(), np.zeros(limits.n))
        self.safety = SafetyFilter(limits, dt_s, self._hold_q)
        self.accepted = 0
        self.rejected = 0
        self.last_reason: str | None = None
        self.internal_errors = 0

    # ---- input ---------------------------------------------------------------------------------------
    def submit(self, joint_names: Sequence[str], points: Sequence[tuple], stamp_s: float, now_s: float) -> str | None:
        """Validate and schedule a trajectory. Returns None when accepted, else the reason it was refused."""
        try:
            traj, reason = validate_trajectory(joint_names, points, stamp_s, now_s, self.limits,
                                               self.max_stamp_offset_s)
        except Exception as e:  # never let a malformed message through or up
            traj, reason = None, f"malformed trajectory ({type(e).__name__}: {e})"
        if traj is None:
            self.rejected += 1
            self.last_reason = reason
            return reason
        self.add(traj)
        self.accepted += 1
        return None

    def add(self, traj: Trajectory) -> None:
        """Schedule a validated trajectory: it replaces whatever was scheduled from its start time on."""
        keep = [a for a in self._schedule if a.traj.start_time_s < traj.start_time_s]
        keep.append(_Active(traj))
        self._schedule = keep

    def hold(self, q: Sequence[float] | None = None) -> None:
        """Drop every trajectory and hold ``q`` (default: the last command)."""
        self._schedule = []
        self._hold_q = np.asarray(self._last[0] if q is None else q, float).copy()

    def reset(self, q0: Sequence[float]) -> None:
        self._schedule = []
        self._hold_q = np.clip(np.asarray(q0, float), self.limits.lower, self.limits.upper)
        self._last = (self._hold_q.copy(), np.zeros(self.limits.n))
        self.safety.reset(self._hold_q)

    @property
    def reference(self) -> tuple[np.ndarray, np.ndarray]:
        """The unfiltered JTC reference (q, qd) of the last :meth:`sample`."""
        return self._last[0].copy(), self._last[1].copy()

    @property
    def active(self) -> bool:
        return bool(self._schedule)

    # ---- output --------------------------------------------------------------------------------------
    def desired(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The unfiltered JTC reference (q, qd) at time t (t must not decrease between calls)."""
        sched = self._schedule
        while len(sched) > 1 and sched[1].traj.start_time_s <= t:
            # the next one takes over from the current reference at its start time
            nxt = sched[1]
            if sched[0].before is None:
                sched[0].before = (sched[0].traj.start_time_s, *self._last)
            ts = nxt.traj.start_time_s
            nxt.before = (ts, *sched[0].sample(ts))
            sched.pop(0)
        if not sched or sched[0].traj.start_time_s > t:
            return self._hold_q.copy(), np.zeros(self.limits.n)
        cur = sched[0]
        if cur.before is None:
            cur.before = (cur.traj.start_time_s, *self._last)
        q, v = cur.sample(t)
        if t >= cur.traj.end_time_s:  # finished: hold its last point
            self._hold_q = cur.traj.q[-1].copy()
        return q, v

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The safe command (q, qd) for time t (call once per control step, t advancing by dt)."""
        try:
            q, v = self.desired(t)
            if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
                raise FloatingPointError("non-finite reference")
            self._last = (q, v)
            out = self.safety.step(q, v)
        except Exception as e:  # stop path: hold the last safe command
            self.internal_errors += 1
            self.last_reason = f"internal error, holding: {type(e).__name__}: {e}"
            self._schedule = []
            self._hold_q = self.safety.q.copy()
            self._last = (self._hold_q.copy(), np.zeros(self.limits.n))
            self.safety.v = np.zeros(self.limits.n)
            out = (self.safety.q.copy(), np.zeros(self.limits.n))
        return out


__all__ = ["JointLimits", "Trajectory", "validate_trajectory", "SafetyFilter", "JointTrajectoryFollower"]
