"""Read, validate and split rosbag2 recordings of the contract's topics (``rosbags``), and write synthetic ones.

One bag holds one or several runs; runs are split at the rests of the commanded motion (the trajectory
generator always ramps down to rest before a new motion). Each run's plate motion (A_p, B_p, omega_p) is
recovered from the commanded joint trajectory through the arm's kinematics (eqs. 10-11). Every problem
raises :class:`BagError` naming the bag and what is wrong.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from peel_ros.core.arm.kinematics import JOINT_NAMES, ArmConfig, plate_xtheta, wrist_point
from peel_ros.core.physics.params import PlateResidual

T_CMD = "/joint_trajectory_controller/joint_trajectory"
T_JS = "/joint_states"
T_POSE = "/peel/object_pose"
T_VEL = "/peel/object_velocity"
T_GT_POSE = "/peel/ground_truth/object_pose"
T_GT_VEL = "/peel/ground_truth/object_velocity"
REQUIRED = (T_CMD, T_JS, T_POSE, T_VEL)
TYPES = {T_CMD: "trajectory_msgs/msg/JointTrajectory", T_JS: "sensor_msgs/msg/JointState",
         T_POSE: "geometry_msgs/msg/PoseStamped", T_VEL: "geometry_msgs/msg/TwistStamped",
         T_GT_POSE: "geometry_msgs/msg/PoseStamped", T_GT_VEL: "geometry_msgs/msg/TwistStamped"}
CMD_RATE_HZ = 1000.0


class BagError(ValueError):
    """A bag cannot be diagnosed (missing topic, corrupt file, run too short, not the paper's sinusoid)."""


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


# ---- reading ----------------------------------------------------------------------------------------------

def _stamp(h, fallback_ns: int) -> float:
    s = h.stamp.sec + h.stamp.nanosec * 1e-9
    return s if s > 0 else fallback_ns * 1e-9


def _yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


@dataclass
class BagData:
    path: str
    cmd: list = field(default_factory=list)       # (start_s, tfs (n,), pos (n, 4))
    js_t: np.ndarray = None
    js_q: np.ndarray = None
    pose: np.ndarray = None                       # (n, 4): t, x_m, y_m, yaw_rad (unwrapped)
    vel: np.ndarray = None                        # (n, 2): t, omega_z rad/s
    gt_pose: np.ndarray | None = None


def read_bag(path: str | Path) -> BagData:
    """All contract topics of one bag as arrays (header stamps; bag time where a stamp is zero)."""
    from rosbags.rosbag2 import Reader

    p = Path(path)
    name = str(p)
    if not p.exists():
        raise BagError(f"{name}: no such bag")
    ts = _typestore()
    try:
        reader = Reader(p)
        reader.open()
    except Exception as e:  # rosbags raises several types for corrupt/missing metadata or storage
        raise BagError(f"{name}: cannot open the bag ({type(e).__name__}: {e})") from None
    try:
        topics = {c.topic: c for c in reader.connections}
        missing = [t for t in REQUIRED if t not in topics]
        empty = [t for t in REQUIRED if t in topics and sum(c.msgcount for c in reader.connections if c.topic == t) == 0]
        if missing or empty:
            what = []
            if missing:
                what.append("missing topic(s) " + ", ".join(missing))
            if empty:
                what.append("no messages on " + ", ".join(empty))
            raise BagError(f"{name}: {'; '.join(what)}")
        for t, c in topics.items():
            if t in TYPES and c.msgtype != TYPES[t]:
                raise BagError(f"{name}: topic {t} has type {c.msgtype}, expected {TYPES[t]}")
        conns = [c for c in reader.connections if c.topic in TYPES]
        bd = BagData(name)
        js_t, js_q, pose, vel, gt = [], [], [], [], []
        order = None
        try:
            for conn, tns, raw in reader.messages(connections=conns):
                msg = ts.deserialize_cdr(raw, conn.msgtype)
                if conn.topic == T_CMD:
                    names = list(msg.joint_names)
                    if sorted(names) != sorted(JOINT_NAMES):
                        raise BagError(f"{name}: {T_CMD} names joints {names}, expected {list(JOINT_NAMES)}")
                    idx = [names.index(j) for j in JOINT_NAMES]
                    if not msg.points:
                        continue
                    tfs = np.array([pt.time_from_start.sec + pt.time_from_start.nanosec * 1e-9 for pt in msg.points])
                    pos = np.array([np.asarray(pt.positions, float) for pt in msg.points])
                    if pos.ndim != 2 or pos.shape[1] != 4 or not np.all(np.isfinite(pos)):
                        raise BagError(f"{name}: {T_CMD} message at {tns * 1e-9:.3f} s has malformed positions")
                    bd.cmd.append((_stamp(msg.header, tns), tfs, pos[:, idx]))
                elif conn.topic == T_JS:
                    names = list(msg.name)
                    if order is None or len(names) != len(order[0]) or names != order[0]:
                        if not all(j in names for j in JOINT_NAMES):
                            raise BagError(f"{name}: {T_JS} names {names}, lacks one of {list(JOINT_NAMES)}")
                        order = (names, [names.index(j) for j in JOINT_NAMES])
                    q = np.asarray(msg.position, float)
                    if len(q) != len(order[0]) or not np.all(np.isfinite(q)):
                        continue  # a malformed sample is skipped (as the nodes do)
                    js_t.append(_stamp(msg.header, tns))
                    js_q.append(q[order[1]])
                elif conn.topic in (T_POSE, T_GT_POSE):
                    o = msg.pose.orientation
                    row = (_stamp(msg.header, tns), msg.pose.position.x, msg.pose.position.y, _yaw(o))
                    if all(math.isfinite(v) for v in row):
                        (pose if conn.topic == T_POSE else gt).append(row)
                elif conn.topic == T_VEL:
                    wz = msg.twist.angular.z
                    if math.isfinite(wz):
                        vel.append((_stamp(msg.header, tns), wz))
        except BagError:
            raise
        except Exception as e:
            raise BagError(f"{name}: corrupt or truncated bag ({type(e).__name__}: {e})") from None
    finally:
        try:
            reader.close()
        except Exception:
            pass
    if len(js_t) < 10 or len(pose) < 10 or not bd.cmd:
        raise BagError(f"{name}: too few valid messages (joint_states {len(js_t)}, object_pose {len(pose)}, "
                       f"trajectories {len(bd.cmd)})")
    o = np.argsort(js_t, kind="stable")
    bd.js_t, bd.js_q = np.asarray(js_t)[o], np.asarray(js_q)[o]
    bd.pose = _sorted_unwrapped(np.asarray(pose))
    bd.vel = np.asarray(vel) if vel else np.zeros((0, 2))
    bd.gt_pose = _sorted_unwrapped(np.asarray(gt)) if len(gt) >= 10 else None
    bd.cmd.sort(key=lambda c: c[0])
    return bd


def _sorted_unwrapped(a: np.ndarray) -> np.ndarray:
    a = a[np.argsort(a[:, 0], kind="stable")]
    a[:, 3] = np.unwrap(a[:, 3])
    return a


def commanded_samples(bd: BagData, rate_hz: float = CMD_RATE_HZ) -> tuple[np.ndarray, np.ndarray]:
    """The commanded joint positions on a uniform grid, with JTC semantics: a new message replaces the rest
    of the previous one from its start; after its last point the JTC holds it (linear between points)."""
    t_first = bd.cmd[0][0] + bd.cmd[0][1][0]
    t_last = max(s + tfs[-1] for s, tfs, _ in bd.cmd)
    t = np.arange(t_first, t_last + 0.5 / rate_hz, 1.0 / rate_hz)
    q = np.empty((len(t), 4))
    starts = np.array([c[0] for c in bd.cmd])
    for i, (s, tfs, pos) in enumerate(bd.cmd):
        t_next = starts[i + 1] if i + 1 < len(bd.cmd) else math.inf
        m = (t >= (s + tfs[0] if i == 0 else s)) & (t < t_next)
        if not m.any():
            continue
        ta = s + tfs
        for j in range(4):
            q[m, j] = np.interp(t[m], ta, pos[:, j])
    return t, q


# ---- sinusoids ---------------------------------------------------------------------------------------------

def fit_sinusoid(t: np.ndarray, v: np.ndarray, w: float, t_ref: float, trend: bool = False):
    """Least squares v = a (+ b t) + Im(c e^{i w (t - t_ref)}); returns (a, b, c complex, rms residual)."""
    ph = w * (t - t_ref)
    cols = [np.ones_like(t)] + ([t - t_ref] if trend else []) + [np.sin(ph), np.cos(ph)]
    M = np.column_stack(cols)
    coef, *_ = np.linalg.lstsq(M, v, rcond=None)
    res = v - M @ coef
    b = coef[1] if trend else 0.0
    return float(coef[0]), float(b), complex(coef[-2], coef[-1]), float(np.sqrt(np.mean(res ** 2)))


def plate_measured(c_theta: complex, c_x: complex) -> tuple[tuple, float]:
    """The measured plate's fundamentals (fit_sinusoid's c of Theta in rad and of X in m) as (A_deg, B_mm,
    x_phase_deg), x_phase the phase of X against -Theta, and the cycle statistics' phase reference x_ref (rad): the
    phase of X (of -Theta for a plate that does not move along the bar)."""
    moves = abs(c_x) > 1e-6
    meas = (math.degrees(abs(c_theta)), abs(c_x) * 1e3, math.degrees(np.angle(c_x / (-c_theta))) if moves else 0.0)
    return meas, float(np.angle(c_x)) if moves else float(np.angle(-c_theta))


def plate_harmonic_accel(t: np.ndarray, theta: np.ndarray, w: float, t_ref: float, a: float, c: complex) -> float:
    """RMS acceleration of theta beyond its fitted fundamental a + Im(c e^{i w (t - t_ref)}), over the
    fundamental's RMS acceleration |c| w^2 / sqrt(2). Second differences on the samples (uniform enough at a
    fixed joint-state rate). A staircase command (a zero-order hold at the update rate) gives several; a smooth
    servo, only its encoder noise."""
    if len(t) < 5 or abs(c) < 1e-9:
        return float("nan")
    res = theta - (a + np.imag(c * np.exp(1j * w * (t - t_ref))))
    h1, h2 = np.diff(t)[:-1], np.diff(t)[1:]
    if np.any(h1 <= 0) or np.any(h2 <= 0):
        return float("nan")
    acc = 2.0 * (h1 * res[2:] - (h1 + h2) * res[1:-1] + h2 * res[:-2]) / (h1 * h2 * (h1 + h2))
    return float(np.sqrt(np.mean(acc ** 2)) / (abs(c) * w * w / math.sqrt(2.0)))


def plate_off_axes(arm: ArmConfig, t: np.ndarray, q: np.ndarray, w: float, t_ref: float) -> tuple[float, float]:
    """The measured plate's motion about the axes the object stage does not simulate (eqs. 10-11 move it along
    the bar, X, and about it, Theta, only): the fundamentals at w of the bar's yaw psi = q1 + q2 + q3 (deg; the
    inverse kinematics keeps it 0) and of the plate centre's position across the bar, world y (mm; 0 likewise).
    Joints that do not follow their commands alike (a slip, a per-joint limit) move the plate so."""
    psi = q[:, 0] + q[:, 1] + q[:, 2]
    y = wrist_point(arm, q)[:, 1] + arm.bar_length_m * np.sin(psi)
    return (math.degrees(abs(fit_sinusoid(t, psi, w, t_ref)[2])), abs(fit_sinusoid(t, y, w, t_ref)[2]) * 1e3)


UPSAMPLE = 4   # rows of a plate residual per joint-state sample


def plate_residual(t: np.ndarray, theta: np.ndarray, x: np.ndarray, w: float, t_ref: float, fit_th: tuple,
                   fit_x: tuple, ramp_s: float, settle_s: float, duration_s: float, cutoff_hz: float,
                   use_x: bool = False) -> PlateResidual | None:
    """The measured plate's motion beyond its fitted fundamentals fit_th = (a, c) of Theta and fit_x of X
    (a + Im(c e^{i w (t - t_ref)})), from the end of the ramp on, in the simulation's time: its t = 0 is where
    the simulated sinusoid Theta = -A sin(w t) has the phase of the measured one. Resampled to the joint-state
    rate, low-passed (zero phase, the magnitude of a 4th-order Butterworth at cutoff_hz: encoder noise above it)
    and differentiated in the frequency domain (exact for a band-limited motion up to the Nyquist rate, where
    finite differences lose most of a 200 Hz staircase), faded in with a cosine from the end of the ramp to
    settle_s. X's part only with use_x: through the forward kinematics of three joints, 1e-4 rad of encoder
    noise is ~12 um of X below 150 Hz, whose acceleration is of the order of the fundamental's. None where too
    few samples."""
    m = t - t_ref >= ramp_s
    if m.sum() < 50 or abs(fit_th[1]) < 1e-9:
        return None
    t, theta, x = t[m], theta[m], x[m]
    dt = float(np.median(np.diff(t)))
    if not (dt > 0):
        return None
    tau = np.arange(t[0] - t_ref, t[-1] - t_ref, dt)
    n = len(tau)
    ph = np.exp(1j * w * (t - t_ref))
    r = np.column_stack([theta - (fit_th[0] + np.imag(fit_th[1] * ph)), x - (fit_x[0] + np.imag(fit_x[1] * ph))])
    r = np.column_stack([np.interp(tau, t - t_ref, r[:, j]) for j in range(2)])
    r -= np.column_stack([np.polyval(np.polyfit(tau, r[:, j], 1), tau) for j in range(2)])
    if not use_x:
        r[:, 1] = 0.0
    edge = np.ones(n)
    ne = max(int(0.05 * n), 1)
    edge[:ne] = edge[-ne:][::-1] = 0.5 - 0.5 * np.cos(math.pi * np.arange(ne) / ne)
    T = 2 * math.pi / w
    delay = (np.angle(fit_th[1]) - math.pi) / w          # t_sim = tau + delay
    delay = (delay + T / 2) % T - T / 2
    # band-limited resampling onto the simulation's grid, UPSAMPLE x finer than the joint states (the kernel
    # interpolates linearly between rows): shifted by eps so that its samples fall on multiples of dtf
    dtf = dt / UPSAMPLE
    eps = (-delay - tau[0]) % dtf
    k0 = int(round((tau[0] + eps + delay) / dtf))
    nf = 2 * n
    f = np.fft.rfftfreq(nf, dt)
    Rf = np.fft.rfft(r * edge[:, None], nf, axis=0) / np.sqrt(1.0 + (f / cutoff_hz) ** 8)[:, None]
    Rf *= np.exp(2j * math.pi * f * eps)[:, None]
    iw = (2j * math.pi * f)[:, None]
    ts = np.arange(0.0, duration_s + 2 * dt, dtf)
    idx = np.arange(len(ts)) - k0
    ok = (idx >= 0) & (idx < n * UPSAMPLE)
    v, dv, ddv = (np.zeros((2, len(ts))) for _ in range(3))
    for k, a in enumerate((v, dv, ddv)):
        a[:, ok] = (UPSAMPLE * np.fft.irfft(Rf * iw ** k, nf * UPSAMPLE, axis=0))[idx[ok]].T
    L = max(settle_s - ramp_s, dt)
    u = np.clip((ts - ramp_s) / L, 0.0, 1.0)
    inside = (u > 0) & (u < 1)
    W = 0.5 - 0.5 * np.cos(math.pi * u)
    dW = np.where(inside, 0.5 * math.pi / L * np.sin(math.pi * u), 0.0)
    ddW = np.where(inside, 0.5 * (math.pi / L) ** 2 * np.cos(math.pi * u), 0.0)
    # rows (Theta, Theta', Theta'', X, X', X'') of W r, the fade-in W times the residual r
    out = np.column_stack([c for j in range(2) for c in
                           (W * v[j], dW * v[j] + W * dv[j], ddW * v[j] + 2 * dW * dv[j] + W * ddv[j])])
    return PlateResidual(dtf, tuple(map(tuple, out.tolist())))


def _refine_omega(t: np.ndarray, v: np.ndarray) -> float:
    """Frequency of the dominant sinusoid: FFT peak refined by a 1-D least-squares search."""
    v = v - v.mean()
    n = len(v)
    dt = float(np.median(np.diff(t)))
    spec = np.abs(np.fft.rfft(v * np.hanning(n), 8 * n))
    f = np.fft.rfftfreq(8 * n, dt)
    k = int(np.argmax(spec[1:]) + 1)
    w0 = 2 * math.pi * f[k]
    best = (math.inf, w0)
    for w in np.linspace(w0 * 0.98, w0 * 1.02, 81):
        r = fit_sinusoid(t, v, w, t[0])[3]
        if r < best[0]:
            best = (r, w)
    return float(best[1])


@dataclass
class RunData:
    """One run: the commanded sinusoid and the measured data inside the analysis window."""

    bag: str
    index: int
    t0: float                    # motion start (s, bag clock)
    ramp_s: float
    omega_p_rad_s: float
    amplitude_deg: float         # commanded A_p
    linear_amplitude_mm: float   # commanded B_p
    steady_s: float              # duration of the full-amplitude part
    c_cmd: np.ndarray            # (4,) complex joint amplitudes, commanded (steady part)
    c_js: np.ndarray             # (4,) measured
    js_resid: np.ndarray         # (4,) rms residual of the measured fit (rad)
    js_n: int
    plate_meas: tuple            # (A_deg, B_mm, x_phase_deg) of the measured plate (FK of joint_states)
    plate_cmd: tuple             # (A_deg, B_mm, x_phase_deg) commanded
    x_phase_ref_rad: float       # phase of measured X at t0 (reference of the cycle statistics)
    pose: np.ndarray             # (n, 4) t - t0, x, y, yaw within [-0.3, window]
    vel: np.ndarray
    gt_pose: np.ndarray | None
    # RMS of the measured plate Theta's acceleration beyond its fundamental / the fundamental's RMS acceleration
    # (second differences of the fit residual at the /joint_states rate; encoder noise alone gives ~0.1-0.2)
    plate_harmonic_accel: float = float("nan")
    # the measured plate beyond its fundamentals, in the simulation's time (plate_residual); None: too few samples
    plate_residual: PlateResidual | None = None
    # the measured plate's mean Theta (deg; the object stage's sinusoid has none), its yaw's fundamental (deg) and
    # its fundamental across the bar (mm) (plate_off_axes)
    plate_theta_offset_deg: float = float("nan")
    plate_yaw_deg: float = float("nan")
    plate_lateral_mm: float = float("nan")

    @property
    def label(self) -> str:
        return f"{Path(self.bag).name}#{self.index}"

    def ratio(self, omega_n: float) -> float:
        return self.omega_p_rad_s / omega_n


def _segments(t: np.ndarray, q: np.ndarray, gap_s: float = 0.06) -> list[tuple[int, int]]:
    """Index ranges where the commanded motion moves (rests shorter than gap_s are bridged)."""
    dq = np.abs(np.gradient(q, t, axis=0))
    moving = (dq[:, 3] > 2e-3) | (dq[:, 0] > 2e-4) | (dq[:, 1] > 2e-4)
    idx = np.flatnonzero(moving)
    if len(idx) == 0:
        return []
    segs, a, prev = [], idx[0], idx[0]
    for i in idx[1:]:
        if t[i] - t[prev] > gap_s:
            segs.append((a, prev))
            a = i
        prev = i
    segs.append((a, prev))
    return segs


def split_runs(bd: BagData, arm: ArmConfig, cfg) -> list[RunData]:
    """The oscillation runs of a bag (joint-space moves between them are skipped)."""
    t, q = commanded_samples(bd)
    runs: list[RunData] = []
    for a, b in _segments(t, q):
        ts, qs = t[a:b + 1], q[a:b + 1]
        if ts[-1] - ts[0] < 0.2:
            continue
        # oscillation or a single move? count reversals of joint4 (and of joint1)
        d = np.diff(qs, axis=0)
        rev = max(int(np.sum(np.diff(np.sign(d[np.abs(d[:, j]) > 1e-9, j])) != 0)) for j in (0, 3))
        if rev <= 2:
            continue  # a rest-to-rest move (e.g. to the nominal pose)
        run = _analyse_segment(bd, arm, cfg, len(runs), ts, qs)
        runs.append(run)
    if not runs:
        raise BagError(f"{bd.path}: no oscillating commanded motion on {T_CMD}")
    return runs


def _analyse_segment(bd: BagData, arm: ArmConfig, cfg, k: int, ts, qs) -> RunData:
    name = f"{bd.path} run {k} (t = {ts[0]:.2f} s)"
    t0 = float(ts[0])
    X, Th = plate_xtheta(arm, qs)
    sig = Th if np.ptp(Th) > 1e-4 else X
    w = _refine_omega(ts, sig)
    T = 2 * math.pi / w
    # amplitude per period -> ramp-in end and the steady part
    nper = int((ts[-1] - ts[0]) / T)
    if nper < 4:
        raise BagError(f"{name}: only {nper} periods of commanded motion; need >= 4")
    amps = []
    for i in range(nper):
        m = (ts >= t0 + i * T) & (ts < t0 + (i + 1) * T)
        amps.append(abs(fit_sinusoid(ts[m], sig[m], w, t0)[2]))
    amps = np.array(amps)
    full = np.median(amps[amps >= 0.9 * amps.max()])
    ok = np.flatnonzero(amps >= 0.97 * full)
    i0, i1 = ok[0], ok[-1]
    # ramp duration: both the cosine and the quintic ramp pass half amplitude at half their length
    centres = (np.arange(nper) + 0.5) * T
    k50 = int(np.argmax(amps >= 0.5 * full))
    if k50 == 0:
        t50 = 0.5 * T * amps[0] / (0.5 * full) * 0.5
    else:
        a0, a1 = amps[k50 - 1], amps[k50]
        t50 = centres[k50 - 1] + (0.5 * full - a0) / max(a1 - a0, 1e-12) * T
    ramp_s = float(np.clip(2.0 * t50, 0.05, max(0.05, (i0 + 1) * T)))
    steady_s = (i1 - i0 + 1) * T
    m = (ts >= t0 + i0 * T) & (ts < t0 + (i1 + 1) * T)
    if m.sum() > 20:  # refine the frequency on the full-amplitude part only (the ramps bias it)
        cand = np.linspace(w * 0.99, w * 1.01, 201)
        w = float(cand[int(np.argmin([fit_sinusoid(ts[m], sig[m], wc, t0)[3] for wc in cand]))])
    _, _, cth, rth = fit_sinusoid(ts[m], Th[m], w, t0)
    _, _, cx, rx = fit_sinusoid(ts[m], X[m], w, t0)
    A = abs(cth)
    if A < 0.5 * math.pi / 180:
        raise BagError(f"{name}: commanded Theta amplitude {math.degrees(A):.2f} deg; the paper's motion "
                       f"(eq. 10) needs A_p > 0.5 deg")
    resid = max(rth / A, rx / max(abs(cx), 1e-9) if abs(cx) > 1e-5 else 0.0)
    if resid > cfg.max_sinusoid_residual:
        raise BagError(f"{name}: commanded motion is not the paper's sinusoid (eqs. 10-11): steady-part residual "
                       f"{resid:.1%} of the amplitude (allowed {cfg.max_sinusoid_residual:.0%})")
    xph = 0.0
    if abs(cx) > 1e-5:
        xph = math.degrees(np.angle(cx / (-cth)))
        if abs(xph) > cfg.max_relative_phase_deg:
            raise BagError(f"{name}: commanded X and Theta are {xph:.1f} deg out of phase; eqs. (10)-(11) "
                           f"need X = B_p sin, Theta = -A_p sin (allowed {cfg.max_relative_phase_deg} deg)")
    need = cfg.sim_duration_s
    if ts[-1] - t0 < need:
        raise BagError(f"{name}: run too short to fit: {ts[-1] - t0:.2f} s of motion, needs >= {need:.2f} s "
                       f"(GapConfig.sim_duration_s)")
    if ramp_s > cfg.settle_s:
        raise BagError(f"{name}: ramp-in {ramp_s:.2f} s is longer than the settle time {cfg.settle_s} s "
                       f"(raise settle_s/sim_duration_s in the gap config)")
    c_cmd = np.array([fit_sinusoid(ts[m], qs[m, j], w, t0)[2] for j in range(4)])
    # measured joints over the same steady part (inside the analysis window)
    lo, hi = t0 + max(i0 * T, 0.0), min(t0 + (i1 + 1) * T, t0 + cfg.sim_duration_s)
    mj = (bd.js_t >= lo) & (bd.js_t <= hi)
    if mj.sum() < cfg.min_joint_samples:
        raise BagError(f"{name}: {int(mj.sum())} {T_JS} samples in the analysis window; need >= "
                       f"{cfg.min_joint_samples}")
    tj, qj = bd.js_t[mj], bd.js_q[mj]
    fits = [fit_sinusoid(tj, qj[:, j], w, t0) for j in range(4)]
    c_js = np.array([f[2] for f in fits])
    Xm, Thm = plate_xtheta(arm, qj)
    a_th, _, cthm, _ = fit_sinusoid(tj, Thm, w, t0)
    harm = plate_harmonic_accel(tj, Thm, w, t0, a_th, cthm)
    yaw_deg, lateral_mm = plate_off_axes(arm, tj, qj, w, t0)
    a_x, _, cxm, _ = fit_sinusoid(tj, Xm, w, t0)
    # the plate's motion beyond the fundamentals over the simulated window (one period either side: its phase
    # shift), for a run whose plate is driven so
    mr = (bd.js_t >= t0 + ramp_s - T) & (bd.js_t <= t0 + cfg.sim_duration_s + T)
    Xr, Thr = plate_xtheta(arm, bd.js_q[mr])
    resid = plate_residual(bd.js_t[mr], Thr, Xr, w, t0, (a_th, cthm), (a_x, cxm), ramp_s, cfg.settle_s,
                           cfg.sim_duration_s, cfg.plate_residual_cutoff_hz)
    plate_meas, x_ref = plate_measured(cthm, cxm)
    plate_cmd = (math.degrees(A), abs(cx) * 1e3, xph)
    mv = (bd.pose[:, 0] >= t0 - 0.3) & (bd.pose[:, 0] <= t0 + cfg.sim_duration_s + 1e-9)
    pose = bd.pose[mv].copy()
    pose[:, 0] -= t0
    if (pose[:, 0] >= cfg.settle_s).sum() < cfg.min_vision_samples:
        raise BagError(f"{name}: {int((pose[:, 0] >= cfg.settle_s).sum())} {T_POSE} samples in the measurement "
                       f"window; need >= {cfg.min_vision_samples}")
    vel = bd.vel[(bd.vel[:, 0] >= t0) & (bd.vel[:, 0] <= t0 + cfg.sim_duration_s)].copy() if len(bd.vel) else bd.vel
    if len(vel):
        vel[:, 0] -= t0
    gt = None
    if bd.gt_pose is not None:
        mg = (bd.gt_pose[:, 0] >= t0 - 0.3) & (bd.gt_pose[:, 0] <= t0 + cfg.sim_duration_s)
        if mg.sum() >= cfg.min_vision_samples:
            gt = bd.gt_pose[mg].copy()
            gt[:, 0] -= t0
    return RunData(bd.path, k, t0, float(ramp_s), float(w), math.degrees(A), abs(cx) * 1e3, float(steady_s),
                   c_cmd, c_js, np.array([f[3] for f in fits]), int(mj.sum()), plate_meas, plate_cmd, x_ref,
                   pose, vel, gt, harm, resid, math.degrees(a_th), yaw_deg, lateral_mm)


def load_runs(paths, arm: ArmConfig, cfg) -> list[RunData]:
    runs = []
    for p in paths:
        runs.extend(split_runs(read_bag(p), arm, cfg))
    return runs


# ---- writing (synthetic "real" bags, tests) ------------------------------------------------------------------

class BagWriter:
    """Write contract topics with rosbags (ROS2_JAZZY typestore, CDR), like peel_ros.nodes.recorder."""

    def __init__(self, path: str | Path, storage: str = "sqlite3", ground_truth: bool = False):
        from rosbags.rosbag2 import StoragePlugin, Writer

        self.ts = _typestore()
        plugin = StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP
        self.w = Writer(Path(path), version=9, storage_plugin=plugin)
        self.w.open()
        topics = list(REQUIRED) + ([T_GT_POSE, T_GT_VEL] if ground_truth else [])
        self.conn = {t: self.w.add_connection(t, TYPES[t], typestore=self.ts) for t in topics}
        T = self.ts.types
        self.Header, self.Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
        self.Dur = T["builtin_interfaces/msg/Duration"]
        self.JT, self.JTP = T["trajectory_msgs/msg/JointTrajectory"], T["trajectory_msgs/msg/JointTrajectoryPoint"]
        self.JS = T["sensor_msgs/msg/JointState"]
        self.PS, self.Pose = T["geometry_msgs/msg/PoseStamped"], T["geometry_msgs/msg/Pose"]
        self.P, self.Q = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/Quaternion"]
        self.TS, self.Tw, self.V3 = (T["geometry_msgs/msg/TwistStamped"], T["geometry_msgs/msg/Twist"],
                                     T["geometry_msgs/msg/Vector3"])

    @staticmethod
    def _split_ns(t: float) -> tuple[int, int]:
        ns = int(round(t * 1e9))  # round once, then split (t = 15.9999999997 must give 16 s, 0 ns)
        return ns // 1000000000, ns % 1000000000

    def _hdr(self, t: float, frame: str = ""):
        sec, nsec = self._split_ns(t)
        return self.Header(stamp=self.Time(sec=sec, nanosec=nsec), frame_id=frame)

    def _write(self, topic: str, t: float, msg) -> None:
        self.w.write(self.conn[topic], int(round(t * 1e9)), self.ts.serialize_cdr(msg, TYPES[topic]))

    def trajectory(self, t: float, tfs: np.ndarray, pos: np.ndarray) -> None:
        pts = []
        for k in range(len(tfs)):
            sec, nsec = self._split_ns(float(tfs[k]))
            pts.append(self.JTP(positions=np.asarray(pos[k], float), velocities=np.zeros(0), accelerations=np.zeros(0),
                                effort=np.zeros(0), time_from_start=self.Dur(sec=sec, nanosec=nsec)))
        self._write(T_CMD, t, self.JT(header=self._hdr(t), joint_names=list(JOINT_NAMES), points=pts))

    def joint_state(self, t: float, q: np.ndarray) -> None:
        self._write(T_JS, t, self.JS(header=self._hdr(t), name=list(JOINT_NAMES), position=np.asarray(q, float),
                                     velocity=np.zeros(0), effort=np.zeros(0)))

    def pose(self, t: float, x: float, y: float, yaw: float, truth: bool = False) -> None:
        msg = self.PS(header=self._hdr(t, "plate"), pose=self.Pose(
            position=self.P(x=float(x), y=float(y), z=0.0),
            orientation=self.Q(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))))
        self._write(T_GT_POSE if truth else T_POSE, t, msg)

    def velocity(self, t: float, vx: float, vy: float, wz: float, truth: bool = False) -> None:
        msg = self.TS(header=self._hdr(t, "plate"), twist=self.Tw(linear=self.V3(x=float(vx), y=float(vy), z=0.0),
                                                                  angular=self.V3(x=0.0, y=0.0, z=float(wz))))
        self._write(T_GT_VEL if truth else T_VEL, t, msg)

    def close(self) -> None:
        self.w.close()
