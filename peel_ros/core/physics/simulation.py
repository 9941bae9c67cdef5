"""One run of the sheet on the plate and what it measures (paper section VI).

- omega_B: mean angular velocity of the object about the plate normal, in the plate frame: the slope of a
  least-squares line through the unwrapped ground-truth yaw over [settle_s, end] (deg/s).
- phase per plate cycle (paper VI-A), the object split through its centre into two "legs" along the plate's
  tilt axis (left: plate-frame y above the centre's y, right: below):
  sliding = both halves touch at every instant; walking = at every instant at least one half touches (but not
  always both); running = both halves airborne at some instant of the cycle. The run's phase is the most
  frequent cycle phase over the measurement window; failure overrides it (``phase_before_failure`` keeps the
  phase of the cycles before the failure).
- failure (paper VI): the centre slips more than failure_slip_mm from where it started, or the object turns
  over; a numerical blow-up is reported as phase "diverged", never as a number. Kept apart from these, because
  the paper's rule does not tell them apart: "thrown_off", more than half of the tiles beyond the plate's edge
  or no tile touching the plate for longer than one plate period. ``failure`` is the first kind to trip;
  ``failure_times_s`` holds the first time of each kind seen while the run went on (with stop_on_failure the run
  ends at the first).
- per plate cycle k (t in [kT, (k+1)T], T = 2 pi / omega_p): omega_B = (yaw((k+1)T) - yaw(kT)) / T from the
  unwrapped yaw, the flight height (highest tile above the plate) and the clearance (lowest tile above the plate:
  > 0 when the whole object is airborne).
- pre-failure omega_B: the mean of the per-cycle omega_B over the complete cycles inside the window
  [window_start_s, min(window_stop_s, first failure, end)]; window_start_s = 0.3 s by default: the 0.2 s
  amplitude ramp plus one plate cycle (T <= 0.1 s from ratio 2.0 on); the per-cycle rate reaches its running
  level in the first cycle after the ramp at ratios 2.0-3.2 (docs/peak.md). At least MIN_WINDOW_CYCLES
  complete cycles, else None (no pre-failure window).
- the wander: the centre's time-averaged mean squared displacement MSD(lag) over the path before any
  thrown_off / turned_over, its growth rate (least-squares slope of MSD against lag over MSD_LAGS_S, mm^2/s) and
  its log-log exponent (1: diffusive, 2: ballistic drift); None for a path shorter than MIN_MSD_PATH_S.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from peel_ros.core.physics.params import DEG, ObjectConfig, PlateMotion, PlateResidual, SheetEffects, SimConfig
from peel_ros.core.physics.sheet import DivergenceError, SheetSim

PHASES = ("sliding", "walking", "running")
FAILURE_KINDS = ("slip", "turned_over", "thrown_off", "diverged")
WINDOW_START_S = 0.3       # default start of the pre-failure window (after the 0.2 s ramp and the spin-up)
MIN_WINDOW_CYCLES = 3      # fewer complete cycles before the failure: no pre-failure omega_B
MSD_LAGS_S = (0.1, 1.0)    # lag range of the MSD growth-rate fit
MIN_MSD_PATH_S = 1.0       # shorter paths (lags < 0.5 s) give no MSD growth: the in-cycle oscillation dominates


@dataclass
class RunResult:
    object: str
    amplitude_deg: float
    linear_amplitude_mm: float
    omega_p_rad_s: float
    ratio: float | None
    omega_n_rad_s: float | None
    seed: int
    dt_s: float
    duration_s: float
    omega_b_deg_s: float | None
    phase: str
    phase_fractions: dict
    phase_before_failure: str
    failed: bool
    failure: str | None
    failure_time_s: float | None
    center_slip_mm: float
    max_center_slip_mm: float
    turned_over: bool
    contact_fraction: float
    max_height_mm: float
    wall_s: float
    realtime_factor: float
    samples: dict = field(default_factory=dict, repr=False)
    # added measurements (defaults keep older constructors valid)
    failure_times_s: dict = field(default_factory=dict)
    window_s: list | None = None
    window_cycles: int = 0
    omega_b_window_deg_s: float | None = None
    omega_b_window_std_deg_s: float | None = None
    cycle_period_s: float | None = None
    cycle_start_s: list = field(default_factory=list)
    omega_b_cycles_deg_s: list = field(default_factory=list)
    flight_height_cycles_mm: list = field(default_factory=list)
    clearance_cycles_mm: list = field(default_factory=list)
    flight_height_window_mm: float | None = None
    msd_slope_mm2_s: float | None = None
    msd_exponent: float | None = None
    msd_path_s: float = 0.0
    path: dict | None = None

    def to_json(self) -> dict:
        d = asdict(self)
        d.pop("samples", None)
        if d.get("path") is None:
            d.pop("path", None)
        return d


def classify_cycles(t: np.ndarray, both_air: np.ndarray, one_air: np.ndarray, omega_p: float,
                    t0: float, t1: float = math.inf) -> dict:
    """Fractions of the complete plate cycles within [t0, t1] in each phase (paper VI-A)."""
    period = 2 * math.pi / omega_p
    counts = {p: 0 for p in PHASES}
    k0 = math.ceil(t0 / period - 1e-9)
    k = k0
    t_last = min(t[-1], t1)
    while (k + 1) * period <= t_last + 1e-12:
        sel = (t > k * period) & (t <= (k + 1) * period)
        if sel.any():
            if both_air[sel].any():
                counts["running"] += 1
            elif one_air[sel].any():
                counts["walking"] += 1
            else:
                counts["sliding"] += 1
        k += 1
    n = sum(counts.values())
    return {p: (c / n if n else 0.0) for p, c in counts.items()}


def per_cycle(t: np.ndarray, yaw: np.ndarray, omega_p: float, t_end: float | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """Complete plate cycles [kT, (k+1)T] within [t[0], t_end]: (start times, omega_B per cycle in rad/s), from the
    unwrapped yaw interpolated linearly at the cycle boundaries."""
    if len(t) < 2:
        return np.zeros(0), np.zeros(0)
    period = 2 * math.pi / omega_p
    t_end = t[-1] if t_end is None else min(t_end, t[-1])
    k0 = math.ceil(t[0] / period - 1e-9)
    k1 = math.floor(t_end / period + 1e-9)
    if k1 <= k0:
        return np.zeros(0), np.zeros(0)
    edges = np.arange(k0, k1 + 1) * period
    y = np.interp(edges, t, yaw)
    return edges[:-1], np.diff(y) / period


def cycle_max(t: np.ndarray, values: np.ndarray, starts: np.ndarray, period: float) -> np.ndarray:
    """Maximum of ``values`` over the samples in each cycle (start, start + period]."""
    out = np.full(len(starts), np.nan)
    for i, a in enumerate(starts):
        sel = (t > a) & (t <= a + period + 1e-12)
        if sel.any():
            out[i] = values[sel].max()
    return out


def window_rate(starts: np.ndarray, omega: np.ndarray, period: float, t0: float, t1: float
                ) -> tuple[float | None, float | None, int]:
    """Mean and std (rad/s) of the per-cycle omega_B over the complete cycles inside [t0, t1], and their count;
    None when fewer than MIN_WINDOW_CYCLES."""
    sel = (starts >= t0 - 1e-9) & (starts + period <= t1 + 1e-9)
    n = int(sel.sum())
    if n < MIN_WINDOW_CYCLES:
        return None, None, n
    w = omega[sel]
    return float(w.mean()), float(w.std(ddof=1)) if n > 1 else 0.0, n


def centre_msd(t: np.ndarray, x_m: np.ndarray, y_m: np.ndarray, lags_s=MSD_LAGS_S, n_lags: int = 10
               ) -> tuple[np.ndarray, np.ndarray]:
    """Time-averaged mean squared displacement of the centre, MSD(lag) = <|r(t + lag) - r(t)|^2>_t (mm^2), at
    n_lags lags spaced evenly in [lags_s[0], min(lags_s[1], half the path)] (uniform sampling assumed)."""
    if len(t) < 3:
        return np.zeros(0), np.zeros(0)
    dt = float(np.median(np.diff(t)))
    span = t[-1] - t[0]
    hi = min(lags_s[1], span / 2)
    if hi < lags_s[0]:
        return np.zeros(0), np.zeros(0)
    lags = np.unique(np.round(np.linspace(lags_s[0], hi, n_lags) / dt).astype(int))
    lags = lags[lags >= 1]
    xm, ym = x_m * 1e3, y_m * 1e3
    msd = np.array([np.mean((xm[k:] - xm[:-k]) ** 2 + (ym[k:] - ym[:-k]) ** 2) for k in lags])
    return lags * dt, msd


def msd_growth(lags_s: np.ndarray, msd_mm2: np.ndarray) -> tuple[float | None, float | None]:
    """(slope of MSD against lag by least squares [mm^2/s], log-log exponent) or (None, None)."""
    if len(lags_s) < 3:
        return None, None
    slope = float(np.polyfit(lags_s, msd_mm2, 1)[0])
    ok = msd_mm2 > 0
    expo = float(np.polyfit(np.log(lags_s[ok]), np.log(msd_mm2[ok]), 1)[0]) if ok.sum() >= 3 else None
    return slope, expo


def thrown_off_now(loc: np.ndarray, half_plate_m: float) -> bool:
    """More than half of the tile centres (plate frame, (N, 3)) beyond the plate's edge."""
    out = (np.abs(loc[:, 0]) > half_plate_m) | (np.abs(loc[:, 1]) > half_plate_m)
    return bool(out.sum() * 2 > len(loc))


class FailureTracker:
    """The first time of each failure kind over a run's samples (paper VI: slip > failure_slip_mm, turned over;
    here also thrown off: more than half the tiles beyond the plate's edge, or no tile touching the plate for
    longer than one plate period)."""

    def __init__(self, failure_slip_mm: float, half_plate_m: float, period_s: float):
        self.slip_m = failure_slip_mm * 1e-3
        self.half_plate_m = half_plate_m
        self.period_s = period_s
        self.times: dict = {}
        self._air_since = None

    def update(self, t_s: float, sample_dt_s: float, center_slip_m: float, normal_z: float, tiles_in_plate,
               contacts: int) -> dict:
        """One sample: t_s its end, contacts the tile-contacts summed over the sample's substeps."""
        if "slip" not in self.times and center_slip_m > self.slip_m:
            self.times["slip"] = t_s
        if "turned_over" not in self.times and normal_z < 0.0:
            self.times["turned_over"] = t_s
        if contacts == 0:
            self._air_since = t_s - sample_dt_s if self._air_since is None else self._air_since
        else:
            self._air_since = None
        if "thrown_off" not in self.times and (
                thrown_off_now(tiles_in_plate, self.half_plate_m) or
                (self._air_since is not None and t_s - self._air_since > self.period_s + 1e-12)):
            self.times["thrown_off"] = t_s
        return self.times

    def first(self) -> tuple[str | None, float | None]:
        """(kind, time) of the earliest failure (ties: slip, turned_over, thrown_off, diverged)."""
        if not self.times:
            return None, None
        k = min(self.times, key=lambda kk: (self.times[kk], FAILURE_KINDS.index(kk)))
        return k, self.times[k]


def simulate(obj: ObjectConfig, motion: PlateMotion, sim: SimConfig, seed: int | None = None,
             omega_n_rad_s: float | None = None, record: bool = False, progress=None,
             effects: SheetEffects | None = None, window_start_s: float = WINDOW_START_S,
             window_stop_s: float | None = None, path_dt_s: float | None = None, sheet_factory=None,
             plate_residual: PlateResidual | None = None) -> RunResult:
    """Run the object on the plate under eqs. (10)-(11) for sim.duration_s and measure it.

    window_start_s / window_stop_s: the pre-failure window of omega_B (its stop is also cut at the first failure);
    path_dt_s: put the centre's path (and yaw, heights), sampled every path_dt_s, in ``RunResult.path``;
    sheet_factory(obj, sim, seed=, effects=) builds the sheet (default: by ``sim.sheet_backend``, the kernel's
    ``SheetSim`` or, loaded only when asked for, ``peel_ros.sim.sheet_backends.make_sheet``);
    plate_residual: a measured plate's motion beyond the sinusoid, added to it (the kernel's sheet only)."""
    if not (math.isfinite(window_start_s) and window_start_s >= 0):
        raise ValueError(f"window_start_s: must be a finite number >= 0, got {window_start_s}")
    if window_stop_s is not None and not (window_stop_s > window_start_s):
        raise ValueError(f"window_stop_s: must be > window_start_s ({window_start_s}), got {window_stop_s}")
    if path_dt_s is not None and not (math.isfinite(path_dt_s) and path_dt_s > 0):
        raise ValueError(f"path_dt_s: must be a finite number > 0, got {path_dt_s}")
    seed = sim.seed if seed is None else seed
    if sheet_factory is None and sim.sheet_backend != "kernel":
        from peel_ros.sim.sheet_backends import make_sheet  # PyBullet lives outside core/

        def sheet_factory(o, c, seed=None, effects=None):
            return make_sheet(c.sheet_backend, o, c, seed=seed, effects=effects)
    s = (sheet_factory or SheetSim)(obj, sim, seed=seed, effects=effects)  # a BulletSheet closes when collected
    if plate_residual is not None:
        if not hasattr(s, "set_plate_residual"):
            raise ValueError(f"plate_residual: the {sim.sheet_backend} sheet backend does not take a plate residual "
                             f"(the kernel's does)")
        s.set_plate_residual(plate_residual)
    n_out = int(round(sim.duration_s / sim.output_dt_s))
    period = 2 * math.pi / motion.omega_p_rad_s if motion.omega_p_rad_s > 0 else math.inf
    half_plate = sim.plate_size_mm * 1e-3 / 2
    half_d = obj.thickness_m / 2
    # sample 0 is the start (t = 0), then one sample per output period
    x0, y0, th0 = s._last_pose if s._last_pose is not None else s.object_pose_in_plate()
    t = np.zeros(n_out + 1)
    yaw = np.zeros(n_out + 1)
    cx = np.zeros(n_out + 1)
    cy = np.zeros(n_out + 1)
    both_air = np.zeros(n_out + 1, bool)
    one_air = np.zeros(n_out + 1, bool)
    contact = np.zeros(n_out + 1)
    zmax = np.zeros(n_out + 1)
    zmin = np.zeros(n_out + 1)
    loc0 = s.tiles_in_plate()
    yaw[0], cx[0], cy[0], zmax[0], zmin[0] = th0, x0, y0, loc0[:, 2].max(), loc0[:, 2].min()
    contact[0] = 1.0
    tracker = FailureTracker(sim.failure_slip_mm, half_plate, period)
    times = tracker.times
    failure = None
    failure_time = None
    diverged = False
    k_end = n_out + 1
    wall0 = time.perf_counter()
    for k in range(1, n_out + 1):
        try:
            s.step_sinusoid(motion, 1)
        except DivergenceError:
            diverged = True
            times["diverged"] = s.time_s
            k_end = k
            break
        loc, (x, y, th), normal_z = s.observe()
        t[k], cx[k], cy[k], yaw[k] = s.time_s, x, y, th
        ba, oa, _, nsum = s.phase_flags()
        both_air[k], one_air[k] = ba, oa
        contact[k] = nsum / (s.n * sim.substeps)
        zmax[k], zmin[k] = loc[:, 2].max(), loc[:, 2].min()
        # failure kinds, first time of each (paper VI's two, and thrown off the plate apart)
        tracker.update(s.time_s, sim.output_dt_s, s.center_slip_m(), normal_z, loc, nsum)
        if failure is None and times:
            failure, failure_time = tracker.first()
            if sim.stop_on_failure:
                k_end = k + 1
                break
        if progress is not None and k % 100 == 0:
            progress(k / n_out)
    wall = time.perf_counter() - wall0
    if diverged:
        failure, failure_time = "diverged", times["diverged"]
    t, yaw, cx, cy = t[:k_end], yaw[:k_end], cx[:k_end], cy[:k_end]
    both_air, one_air, contact = both_air[:k_end], one_air[:k_end], contact[:k_end]
    zmax, zmin = zmax[:k_end], zmin[:k_end]
    # the former measurement window: [settle_s, end]; a run that failed is measured over its valid part before
    # the failure ([min(settle_s, t_fail / 2), t_fail]) and flagged failed
    t_start = sim.settle_s
    if failure_time is not None and failure != "diverged":
        t_start = min(sim.settle_s, 0.5 * failure_time)
    t_stop = failure_time if failure_time is not None else float("inf")
    sel = (t >= t_start) & (t <= t_stop) & (t > 0)
    omega_b = None
    if not diverged and sel.sum() >= 10:
        omega_b = float(np.polyfit(t[sel], yaw[sel], 1)[0] / DEG)
    fr = classify_cycles(t[1:], both_air[1:], one_air[1:], motion.omega_p_rad_s, t_start, t_stop) \
        if len(t) > 1 else {p: 0.0 for p in PHASES}
    phase_before = max(PHASES, key=lambda p: fr[p]) if sum(fr.values()) > 0 else "undetermined"
    if diverged:
        phase = "diverged"
    elif failure is not None:
        phase = "failure"
    elif sum(fr.values()) == 0:
        phase = "undetermined"
    else:
        phase = max(PHASES, key=lambda p: fr[p])
    slip = np.hypot(cx - s._pose_ref[0], cy - s._pose_ref[1]) * 1e3
    sim_time = float(t[-1])
    valid = sel & (t > 0)
    # per plate cycle, and the pre-failure window
    t_valid_end = failure_time if (diverged and failure_time is not None) else sim_time
    starts, w_cyc = per_cycle(t, yaw, motion.omega_p_rad_s, t_valid_end)
    fh = cycle_max(t, (zmax - half_d) * 1e3, starts, period)
    cl = cycle_max(t, (zmin - half_d) * 1e3, starts, period)
    w_stop = min(window_stop_s if window_stop_s is not None else math.inf,
                 failure_time if failure_time is not None else math.inf, sim_time)
    wm, ws, nwin = window_rate(starts, w_cyc, period, window_start_s, w_stop)
    win_sel = (starts >= window_start_s - 1e-9) & (starts + period <= w_stop + 1e-9)
    # the wander: the path before the object left the plate or turned over, from the window start on
    t_path_end = min([times[k] for k in ("thrown_off", "turned_over", "diverged") if k in times] + [sim_time])
    psel = (t >= window_start_s) & (t <= t_path_end)
    lags, msd = centre_msd(t[psel], cx[psel], cy[psel])
    msd_slope, msd_exp = msd_growth(lags, msd) if t_path_end - window_start_s >= MIN_MSD_PATH_S - 1e-9 else \
        (None, None)
    res = RunResult(
        object=obj.name, amplitude_deg=motion.amplitude_deg, linear_amplitude_mm=motion.linear_amplitude_mm,
        omega_p_rad_s=motion.omega_p_rad_s,
        ratio=(motion.omega_p_rad_s / omega_n_rad_s) if omega_n_rad_s else None,
        omega_n_rad_s=omega_n_rad_s, seed=seed, dt_s=sim.dt_s, duration_s=sim_time,
        omega_b_deg_s=omega_b, phase=phase, phase_fractions=fr, phase_before_failure=phase_before,
        failed=failure is not None, failure=failure,
        failure_time_s=failure_time, center_slip_mm=float(slip[-1]), max_center_slip_mm=float(slip.max()),
        turned_over=failure == "turned_over",
        contact_fraction=float(contact[valid].mean()) if valid.any() else float(contact[1:].mean() if len(t) > 1 else 0),
        max_height_mm=float((zmax[1:].max() - half_d) * 1e3) if len(zmax) > 1 else 0.0,
        wall_s=wall, realtime_factor=float(sim_time / wall) if wall > 0 else float("nan"),
        failure_times_s={k: float(v) for k, v in sorted(times.items(), key=lambda kv: kv[1])},
        window_s=[float(window_start_s), float(w_stop)], window_cycles=nwin,
        omega_b_window_deg_s=None if wm is None else wm / DEG,
        omega_b_window_std_deg_s=None if ws is None else ws / DEG,
        cycle_period_s=float(period), cycle_start_s=[round(float(a), 6) for a in starts],
        omega_b_cycles_deg_s=[float(w / DEG) for w in w_cyc],
        flight_height_cycles_mm=[float(h) for h in fh], clearance_cycles_mm=[float(h) for h in cl],
        flight_height_window_mm=float(np.nanmean(fh[win_sel])) if win_sel.any() else None,
        msd_slope_mm2_s=msd_slope, msd_exponent=msd_exp,
        msd_path_s=float(max(0.0, t_path_end - window_start_s)) if psel.any() else 0.0)
    if path_dt_s is not None:
        step = max(1, int(round(path_dt_s / sim.output_dt_s)))
        idx = np.arange(0, len(t), step)
        res.path = dict(dt_s=float(step * sim.output_dt_s), t_s=[round(float(v), 6) for v in t[idx]],
                        x_mm=[round(float(v) * 1e3, 4) for v in cx[idx]],
                        y_mm=[round(float(v) * 1e3, 4) for v in cy[idx]],
                        yaw_deg=[round(float(v) / DEG, 3) for v in yaw[idx]],
                        max_tile_height_mm=[round(float(v - half_d) * 1e3, 4) for v in zmax[idx]],
                        min_tile_height_mm=[round(float(v - half_d) * 1e3, 4) for v in zmin[idx]])
    if record:
        res.samples = dict(t=t[1:], yaw=yaw[1:], x=cx[1:], y=cy[1:], both_air=both_air[1:], one_air=one_air[1:],
                           contact=contact[1:])
    return res
