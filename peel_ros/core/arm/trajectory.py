"""Plate trajectories as joint samples, with JointTrajectoryController (JTC) chunk semantics (no rclpy).

Motion, eqs. (10)-(11) with an amplitude envelope e(t) in [0, 1]:
    Theta(t) = -e(t) A_p sin(w_p (t - t0)),    X(t) = e(t) B_p sin(w_p (t - t0)).
e(t) rises with a quintic smoothstep over ramp_s (C2: e, e', e'' continuous, zero at both ends), stays 1 and
falls the same way; its derivatives enter the velocities/accelerations. The plate path goes through
``kinematics.ik_derivatives`` to (q, qdot, qddot).

A :class:`MotionPlan` is a list of segments on one time axis (seconds, the *plan time*, mapped to a
clock by the caller): joint-space quintic moves (to the nominal pose before a start) and oscillations.
``stop(t)`` replaces the envelope from t by a quintic Hermite from (e, e', e'')(t) to (0, 0, 0) over
ramp_s, so position, velocity and acceleration stay continuous and the arm ends at rest at the nominal
pose. A parameter change is a stop followed by a start of the new motion at the instant of rest.

Chunks follow ros2_controllers' JTC (Jazzy) rules: every message names all four joints, time_from_start
strictly increasing from header.stamp, never empty; a new message replaces the rest of the old one (a
future stamp makes the JTC interpolate from its current state to the first point); after the last point
the JTC holds it. Each chunk covers the next ``lookahead_s`` and, with ``stop_tail``, ends with the
ramp-down that a stop at the chunk's end would produce: if the sender dies the arm comes to rest smoothly
instead of freezing mid-swing. So every chunk ends at rest (zero velocity).

The consumer side (message validation and a JTC follower with the same semantics, used by sim_robot, the
nodes and the tests) is :mod:`peel_ros.core.arm.jtc`.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field

import numpy as np

from peel_ros.config import check
from peel_ros.core.arm.kinematics import JOINT_NAMES, ArmConfig, ik_derivatives, nominal_q

DEG = math.pi / 180.0
MIN_RATE_HZ = 500.0
QUANTITIES = ("position", "velocity", "acceleration")


class LimitError(ValueError):
    """A motion would exceed a joint limit (the message names joint, quantity, value, limit, time)."""


# ---- polynomials ---------------------------------------------------------------------------------------------

def hermite5(t, t0: float, t1: float, y0, y1):
    """Quintic Hermite through y0 = (p, v, a) at t0 and y1 at t1; returns (p, v, a) at t.

    p, v, a may be scalars or arrays (e.g. (4,)); t is (n,) -> outputs (n, ...). t is clipped to [t0, t1].
    """
    T = float(t1 - t0)
    p0, v0, a0 = (np.asarray(x, float) for x in y0)
    p1, v1, a1 = (np.asarray(x, float) for x in y1)
    t = np.asarray(t, float)
    u = np.clip((t - t0) / T, 0.0, 1.0).reshape(t.shape + (1,) * p0.ndim)
    D, V0, V1, A0, A1 = p1 - p0, v0 * T, v1 * T, a0 * T * T, a1 * T * T
    c3 = 10 * D - 6 * V0 - 4 * V1 - 1.5 * A0 + 0.5 * A1
    c4 = -15 * D + 8 * V0 + 7 * V1 + 1.5 * A0 - A1
    c5 = 6 * D - 3 * V0 - 3 * V1 - 0.5 * A0 + 0.5 * A1
    p = p0 + u * (V0 + u * (0.5 * A0 + u * (c3 + u * (c4 + u * c5))))
    dp = V0 + u * (A0 + u * (3 * c3 + u * (4 * c4 + u * 5 * c5)))
    ddp = A0 + u * (6 * c3 + u * (12 * c4 + u * 20 * c5))
    return p, dp / T, ddp / (T * T)


def hermite3(t, t0: float, t1: float, y0, y1):
    """Cubic Hermite through (p, v) at t0 and t1 (the JTC's interpolation when no accelerations are given)."""
    T = float(t1 - t0)
    p0, v0 = (np.asarray(x, float) for x in y0)
    p1, v1 = (np.asarray(x, float) for x in y1)
    t = np.asarray(t, float)
    u = np.clip((t - t0) / T, 0.0, 1.0).reshape(t.shape + (1,) * p0.ndim)
    D, V0, V1 = p1 - p0, v0 * T, v1 * T
    c2 = 3 * D - 2 * V0 - V1
    c3 = -2 * D + V0 + V1
    p = p0 + u * (V0 + u * (c2 + u * c3))
    dp = V0 + u * (2 * c2 + u * 3 * c3)
    ddp = 2 * c2 + u * 6 * c3
    return p, dp / T, ddp / (T * T)


# ---- motion description --------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Oscillation:
    """One plate oscillation (eqs. 10-11) with ramps. duration_s = total incl. both ramps; 0 = until stopped."""

    amplitude_rad: float = 12.0 * DEG      # A_p
    linear_amplitude_m: float = 3.0e-3     # B_p
    omega_rad_s: float = 24.0 * math.pi    # w_p
    ramp_s: float = 0.5
    duration_s: float = 0.0

    def __post_init__(self) -> None:
        for n in ("amplitude_rad", "linear_amplitude_m", "omega_rad_s", "ramp_s", "duration_s"):
            v = getattr(self, n)
            check(isinstance(v, (int, float)) and math.isfinite(v) and v >= 0, f"Oscillation.{n}",
                  f"must be a finite number >= 0, got {v!r}")
        check(self.omega_rad_s > 0, "Oscillation.omega_rad_s", "must be > 0")
        check(self.ramp_s > 0, "Oscillation.ramp_s", "must be > 0 (a jump in amplitude is a jump in velocity)")
        check(self.duration_s == 0 or self.duration_s >= 2 * self.ramp_s, "Oscillation.duration_s",
              f"must be 0 (until stopped) or >= 2 ramp_s = {2 * self.ramp_s:g} s, got {self.duration_s:g}")

    @classmethod
    def from_params(cls, amplitude_deg: float, linear_amplitude_mm: float, frequency_hz: float, ramp_s: float,
                    duration_s: float = 0.0) -> "Oscillation":
        """From the node parameters (paper units)."""
        return cls(amplitude_deg * DEG, linear_amplitude_mm * 1e-3, 2 * math.pi * frequency_hz, ramp_s, duration_s)

    @classmethod
    def from_plate_motion(cls, pm, duration_s: float = 0.0, ramp_s: float | None = None) -> "Oscillation":
        """From params.PlateMotion (its ramp_s if > 0, else 0.5 s)."""
        r = ramp_s if ramp_s is not None else (pm.ramp_s if pm.ramp_s > 0 else 0.5)
        return cls(pm.amplitude_deg * DEG, pm.linear_amplitude_mm * 1e-3, pm.omega_p_rad_s, r, duration_s)

    @property
    def frequency_hz(self) -> float:
        return self.omega_rad_s / (2 * math.pi)

    @property
    def finite(self) -> bool:
        return self.duration_s > 0


@dataclass
class _Move:
    """Joint-space quintic (rest to rest) from q_from to q_to over [t0, t1]."""

    t0: float
    t1: float
    q_from: np.ndarray
    q_to: np.ndarray

    def sample(self, arm, t):
        z = np.zeros(4)
        return hermite5(t, self.t0, self.t1, (self.q_from, z, z), (self.q_to, z, z))

    @property
    def t_end(self) -> float:
        return self.t1

    def kind(self, t) -> str:
        return "moving"


@dataclass
class _Osc:
    """An oscillation with phase origin t0 and a piecewise-quintic envelope.

    pieces: (ta, tb, (e, e', e'') at ta, (e, e', e'') at tb, t_cut): Hermite on [ta, min(tb, t_cut)]; between
    pieces e is constant (the previous piece's end value); after the last piece e keeps its end value
    (1 for an unbounded motion). A stop cuts the current piece at ts and appends a ramp to zero.
    """

    t0: float
    osc: Oscillation
    pieces: list = field(default_factory=list)

    @staticmethod
    def make(t0: float, osc: Oscillation) -> "_Osc":
        r = osc.ramp_s
        pieces = [(t0, t0 + r, (0.0, 0.0, 0.0), (1.0, 0.0, 0.0), t0 + r)]
        if osc.finite:
            te = t0 + osc.duration_s
            pieces.append((te - r, te, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), te))
        return _Osc(t0, osc, pieces)

    @property
    def t_end(self) -> float:
        last = self.pieces[-1]
        return last[4] if last[3][0] == 0.0 else math.inf

    def envelope(self, t):
        t = np.asarray(t, float)
        e = np.zeros_like(t)
        ed = np.zeros_like(t)
        edd = np.zeros_like(t)
        prev_val, prev_end = 0.0, -math.inf
        for ta, tb, y0, y1, tc in self.pieces:
            gap = (t > prev_end) & (t < ta)
            e[gap] = prev_val
            m = (t >= ta) & (t <= tc)
            if np.any(m):
                e[m], ed[m], edd[m] = hermite5(t[m], ta, tb, y0, y1)
            prev_val, prev_end = (y1[0] if tc >= tb else None), tc
        if prev_val is not None:
            e[t > prev_end] = prev_val
        e[t < self.t0] = 0.0
        ed[t < self.t0] = 0.0
        edd[t < self.t0] = 0.0
        return e, ed, edd

    def plate(self, t):
        """X, Xd, Xdd, Theta, Thetad, Thetadd at plan times t (eqs. 10-11 times the envelope)."""
        e, ed, edd = self.envelope(t)
        w = self.osc.omega_rad_s
        ph = w * (np.asarray(t, float) - self.t0)
        g, gd, gdd = np.sin(ph), w * np.cos(ph), -w * w * np.sin(ph)
        f = e * g
        fd = ed * g + e * gd
        fdd = edd * g + 2 * ed * gd + e * gdd
        A, B = self.osc.amplitude_rad, self.osc.linear_amplitude_m
        return B * f, B * fd, B * fdd, -A * f, -A * fd, -A * fdd

    def sample(self, arm, t):
        X, Xd, Xdd, th, thd, thdd = self.plate(t)
        return ik_derivatives(arm, X, Xd, Xdd, th, thd, thdd)

    def stop_at(self, ts: float, ramp_s: float) -> float:
        """Replace the envelope from ts by a Hermite ramp from its state at ts to zero; returns the time of rest."""
        if ts >= self.t_end:
            return self.t_end
        ts = max(ts, self.t0)
        e, ed, edd = (float(v[0]) for v in self.envelope(np.array([ts])))
        kept = []
        for ta, tb, y0, y1, tc in self.pieces:
            if tc <= ts:
                kept.append((ta, tb, y0, y1, tc))
            elif ta < ts:
                kept.append((ta, tb, y0, y1, ts))
        if e == 0.0 and ed == 0.0 and edd == 0.0:   # not moving yet: at rest now
            kept.append((ts, ts + 1e-9, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), ts))
            self.pieces = kept
            return ts
        kept.append((ts, ts + ramp_s, (e, ed, edd), (0.0, 0.0, 0.0), ts + ramp_s))
        self.pieces = kept
        return ts + ramp_s

    def kind(self, t) -> str:
        if t >= self.t_end:
            return "done"
        for ta, tb, y0, y1, tc in self.pieces:
            if ta <= t <= tc:
                return "ramp_out" if y1[0] == 0.0 else "ramp_in"
        return "running"


# ---- limits --------------------------------------------------------------------------------------------------

def limit_usage(arm: ArmConfig, q, qd, qdd) -> np.ndarray:
    """(3, 4) max over time of |value| / limit for velocity and acceleration; for position the max of
    (q - mid) / half-range (1 = at a limit)."""
    q, qd, qdd = (np.asarray(a, float).reshape(-1, 4) for a in (q, qd, qdd))
    mid = 0.5 * (arm.upper + arm.lower)
    half = 0.5 * (arm.upper - arm.lower)
    u = np.empty((3, 4))
    u[0] = np.max(np.abs(q - mid) / half, axis=0)
    u[1] = np.max(np.abs(qd) / arm.velocity_limits, axis=0)
    u[2] = np.max(np.abs(qdd) / arm.acceleration_limits, axis=0)
    return u


def check_limits(arm: ArmConfig, t, q, qd, qdd, margin: float | None = None, what: str = "motion") -> np.ndarray:
    """Raise LimitError at the first joint/quantity that exceeds (1 - margin) of its limit; returns usage (3, 4)."""
    margin = arm.limit_margin if margin is None else margin
    t = np.asarray(t, float).reshape(-1)
    q, qd, qdd = (np.asarray(a, float).reshape(-1, 4) for a in (q, qd, qdd))
    for name, arr in zip(QUANTITIES, (q, qd, qdd)):
        if not np.all(np.isfinite(arr)):
            k, j = np.argwhere(~np.isfinite(arr))[0]
            raise LimitError(f"{what}: {JOINT_NAMES[j]} {name} is not finite at t = {t[k]:.4f} s")
    usage = limit_usage(arm, q, qd, qdd)
    lim = 1.0 - margin
    units = ("rad", "rad/s", "rad/s^2")
    for i, (name, arr) in enumerate(zip(QUANTITIES, (q, qd, qdd))):
        for j, jl in enumerate(arm.joints):
            if usage[i, j] <= lim:
                continue
            if i == 0:
                lo = jl.lower_rad + margin * (jl.upper_rad - jl.lower_rad) / 2
                hi = jl.upper_rad - margin * (jl.upper_rad - jl.lower_rad) / 2
                k = int(np.argmax(np.maximum(arr[:, j] - hi, lo - arr[:, j])))
                raise LimitError(
                    f"{what}: {jl.name} position {arr[k, j]:.4f} rad at t = {t[k]:.3f} s is outside the limits "
                    f"[{jl.lower_rad}, {jl.upper_rad}] rad (with the {margin:.0%} margin: [{lo:.4f}, {hi:.4f}])")
            limit = (jl.velocity_rad_s, jl.acceleration_rad_s2)[i - 1]
            k = int(np.argmax(np.abs(arr[:, j])))
            raise LimitError(
                f"{what}: {jl.name} {name} {arr[k, j]:.4g} {units[i]} at t = {t[k]:.3f} s exceeds the limit "
                f"{limit:g} {units[i]} (with the {margin:.0%} margin: {lim * limit:.4g})")
    return usage


def check_oscillation(arm: ArmConfig, osc: Oscillation, rate_hz: float = 1000.0,
                      margin: float | None = None) -> np.ndarray:
    """Refuse (LimitError) an oscillation that would exceed a limit anywhere, ramps included.

    Sampled at rate_hz over ramp-in, two periods at full amplitude (the motion is periodic) and a ramp-out
    started at four phases; a finite motion shorter than that is sampled whole. Returns the usage (3, 4).
    """
    T = 2 * math.pi / osc.omega_rad_s
    steady = 2 * T
    if osc.finite and osc.duration_s <= 2 * osc.ramp_s + steady + T:
        probes = [osc]
    else:
        probes = [Oscillation(osc.amplitude_rad, osc.linear_amplitude_m, osc.omega_rad_s, osc.ramp_s,
                              2 * osc.ramp_s + steady + k * T / 4) for k in range(4)]
    dt = 1.0 / max(rate_hz, 4 * osc.omega_rad_s / math.pi)  # >= 8 samples per period
    usage = np.zeros((3, 4))
    what = (f"motion A_p = {osc.amplitude_rad / DEG:g} deg, B_p = {osc.linear_amplitude_m * 1e3:g} mm, "
            f"f = {osc.frequency_hz:g} Hz, ramp {osc.ramp_s:g} s")
    for p in probes:
        seg = _Osc.make(0.0, p)
        t = np.arange(0.0, p.duration_s + dt / 2, dt)
        q, qd, qdd = seg.sample(arm, t)
        usage = np.maximum(usage, check_limits(arm, t, q, qd, qdd, margin, what))
    return usage


def move_duration(arm: ArmConfig, q_from, q_to, min_s: float = 0.5, usage: float = 0.5) -> float:
    """Duration of a rest-to-rest quintic move using at most ``usage`` of the velocity/acceleration limits."""
    d = np.abs(np.asarray(q_to, float) - np.asarray(q_from, float))
    tv = np.max(1.875 * d / (usage * arm.velocity_limits))
    ta = np.max(np.sqrt(5.7735 * d / (usage * arm.acceleration_limits)))
    return float(max(min_s, tv, ta))


# ---- plan ----------------------------------------------------------------------------------------------------

class MotionPlan:
    """Segments on one time axis; sample(t) -> (q, qd, qdd) (n, 4) each. Idle = hold at the rest pose."""

    def __init__(self, arm: ArmConfig, q_rest=None, rate_hz: float = 1000.0, move_tolerance_rad: float = 1e-3):
        check(rate_hz >= MIN_RATE_HZ, "rate_hz", f"must be >= {MIN_RATE_HZ:g} Hz, got {rate_hz}")
        self.arm = arm
        self.rate_hz = float(rate_hz)
        self.move_tolerance_rad = move_tolerance_rad
        self.q_nominal = nominal_q(arm)
        self.q_rest0 = np.array(self.q_nominal if q_rest is None else q_rest, float)
        self.segments: list = []

    # -- queries
    @property
    def t_end(self) -> float:
        """Plan time at which everything is at rest (inf while an unbounded oscillation runs; -inf if empty)."""
        return max((s.t_end for s in self.segments), default=-math.inf)

    def active(self, t: float):
        for s in reversed(self.segments):
            if s.t0 <= t:
                return s
        return None

    def state(self, t: float) -> str:
        """idle | moving | ramp_in | running | ramp_out."""
        if t >= self.t_end:
            return "idle"
        s = self.active(t)
        if s is None:
            return "idle"
        k = s.kind(t)
        return "idle" if k == "done" else k

    def busy(self, t: float) -> bool:
        return t < self.t_end

    def rest_pose(self) -> np.ndarray:
        if not self.segments:
            return self.q_rest0.copy()
        last = self.segments[-1]
        return last.q_to.copy() if isinstance(last, _Move) else self.q_nominal.copy()

    def sample(self, t):
        t = np.atleast_1d(np.asarray(t, float))
        q = np.empty(t.shape + (4,))
        qd = np.zeros_like(q)
        qdd = np.zeros_like(q)
        q[:] = self.q_rest0
        for i, s in enumerate(self.segments):
            t_next = self.segments[i + 1].t0 if i + 1 < len(self.segments) else math.inf
            m = (t >= s.t0) & (t < t_next)
            if np.any(m):
                a, b, c = s.sample(self.arm, t[m])
                q[m], qd[m], qdd[m] = a, b, c
                if isinstance(s, _Move):
                    after = m & (t > s.t1)
                    q[after], qd[after], qdd[after] = s.q_to, 0.0, 0.0
        return q, qd, qdd

    def grid(self, t_from: float, t_to: float) -> np.ndarray:
        """Sample times k / rate_hz in [t_from, t_to]."""
        k0 = math.ceil(t_from * self.rate_hz - 1e-9)
        k1 = math.floor(t_to * self.rate_hz + 1e-9)
        return np.arange(k0, k1 + 1) / self.rate_hz

    # -- edits
    def _drop_after(self, t: float) -> None:
        self.segments = [s for s in self.segments if s.t0 <= t]

    def start(self, t: float, osc: Oscillation, q_current=None) -> float:
        """Start osc at plan time t (after a move to the nominal pose if needed). Returns the oscillation's t0.

        Raises LimitError (nothing changes) if osc would exceed a limit. If the plan is busy at t, it is
        first stopped smoothly and the new motion starts at rest.
        """
        check_oscillation(self.arm, osc, self.rate_hz)
        if self.busy(t):
            t = self.stop(t)
            q_now = self.rest_pose()
        else:
            q_now = np.asarray(q_current if q_current is not None else self.rest_pose(), float)
        if not np.all(np.isfinite(q_now)) or q_now.shape != (4,):
            raise ValueError(f"current joint position must be 4 finite values, got {q_now!r}")
        t_osc = t
        if np.max(np.abs(q_now - self.q_nominal)) > self.move_tolerance_rad:
            T = move_duration(self.arm, q_now, self.q_nominal)
            self.segments.append(_Move(t, t + T, q_now.copy(), self.q_nominal.copy()))
            t_osc = t + T
        t_osc = math.ceil(t_osc * self.rate_hz - 1e-9) / self.rate_hz  # on the sample grid
        self.segments.append(_Osc.make(t_osc, osc))
        return t_osc

    def stop(self, t: float, ramp_s: float | None = None) -> float:
        """Ramp down smoothly from t; returns the plan time of rest (t if already at rest).

        A move in progress finishes (it ends at rest); an oscillation ramps down over ramp_s (the motion's
        own by default), lengthened if the ramp would exceed a limit (a stop is never refused).
        """
        if not self.busy(t):
            self._drop_after(t)
            return t
        s = self.active(t)
        if s is None:  # only future segments: drop them
            self._drop_after(t)
            return t
        if isinstance(s, _Move):
            self.segments = [x for x in self.segments if x.t0 <= s.t0]
            return s.t1
        # oscillation
        base = ramp_s if ramp_s is not None else s.osc.ramp_s
        for factor in (1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0):
            trial = copy.deepcopy(s)
            t_rest = trial.stop_at(t, base * factor)
            tt = np.arange(t, t_rest + 0.5 / self.rate_hz, 1.0 / self.rate_hz)
            q, qd, qdd = trial.sample(self.arm, tt)
            try:
                check_limits(self.arm, tt, q, qd, qdd, margin=0.0, what="stop")
                break
            except LimitError:
                continue
        s.pieces = trial.pieces
        self.segments = [x for x in self.segments if x.t0 <= s.t0]
        return t_rest

    def change(self, t: float, osc: Oscillation) -> float:
        """Smooth change of motion: ramp down from t, then ramp the new motion up. Returns the new t0."""
        check_oscillation(self.arm, osc, self.rate_hz)
        t_rest = self.stop(t)
        return self.start(t_rest, osc, q_current=self.rest_pose())


# ---- chunks (JTC messages as arrays) -------------------------------------------------------------------------

@dataclass
class Chunk:
    """One JointTrajectory message as arrays: header.stamp = start_s (plan time), points at start_s + tfs."""

    start_s: float
    time_from_start: np.ndarray   # (n,), strictly increasing, >= 0
    positions: np.ndarray         # (n, 4) in JOINT_NAMES order
    velocities: np.ndarray
    accelerations: np.ndarray
    final: bool                   # the plan is at rest at the end of this chunk (not only its safety tail)
    joint_names: tuple = JOINT_NAMES

    def __len__(self) -> int:
        return len(self.time_from_start)


def make_chunk(plan: MotionPlan, t_from: float, lookahead_s: float, stop_tail: bool = True,
               tail_rate_hz: float = 200.0) -> Chunk | None:
    """The points of ``plan`` on its grid in [t_from, t_from + lookahead_s] (None if the plan is at rest).

    The last chunk of a finite motion ends exactly at the time of rest with zero velocity. With stop_tail
    an unfinished chunk continues with the ramp-down of a stop at its end (sampled at tail_rate_hz).
    """
    t_end = plan.t_end
    if not t_from < t_end:
        return None
    t_to = min(t_from + lookahead_s, t_end)
    t = plan.grid(t_from, t_to)
    final = t_end <= t_from + lookahead_s
    if final:
        if len(t) and t_end - t[-1] < 1e-6:
            t[-1] = t_end
        else:
            t = np.append(t, t_end)
    if len(t) == 0:
        t = np.array([t_from])
    q, qd, qdd = plan.sample(t)
    if final:
        q[-1], qd[-1], qdd[-1] = plan.rest_pose(), 0.0, 0.0
    elif stop_tail:
        trial = copy.deepcopy(plan)
        t_rest = trial.stop(float(t[-1]))
        if t_rest > t[-1]:
            tt = np.arange(t[-1] + 1.0 / tail_rate_hz, t_rest, 1.0 / tail_rate_hz)
            tt = np.append(tt[tt < t_rest - 1e-6], t_rest)
            q2, qd2, qdd2 = trial.sample(tt)
            q2[-1], qd2[-1], qdd2[-1] = trial.rest_pose(), 0.0, 0.0
            t = np.concatenate([t, tt])
            q, qd, qdd = (np.concatenate([a, b]) for a, b in ((q, q2), (qd, qd2), (qdd, qdd2)))
    return Chunk(float(t[0]), t - t[0], q, qd, qdd, final)


def hold_chunk(q, start_s: float = 0.0) -> Chunk:
    """Hold = one point at q (time_from_start 0, zero velocity)."""
    q = np.asarray(q, float).reshape(1, 4)
    z = np.zeros((1, 4))
    return Chunk(start_s, np.zeros(1), q.copy(), z, z.copy(), True)


__all__ = ["Oscillation", "MotionPlan", "Chunk", "make_chunk", "hold_chunk", "check_limits", "check_oscillation",
           "limit_usage", "move_duration", "LimitError", "hermite5", "hermite3", "MIN_RATE_HZ"]
