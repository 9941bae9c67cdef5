"""One run of the sheet on the plate and what it measures (issue #2, paper section VI).

- omega_B: mean angular velocity of the object about the plate normal, in the plate frame: the slope of a
  least-squares line through the unwrapped ground-truth yaw over [settle_s, end] (deg/s).
- phase per plate cycle (paper VI-A), the object split through its centre into two "legs" along the plate's
  tilt axis (left: plate-frame y above the centre's y, right: below):
  sliding = both halves touch at every instant; walking = at every instant at least one half touches (but not
  always both); running = both halves airborne at some instant of the cycle. The run's phase is the most
  frequent cycle phase over the measurement window; failure overrides it (``phase_before_failure`` keeps the
  phase of the cycles before the failure).
- failure (paper VI): the centre slips more than failure_slip_mm from where it started, or the object turns
  over; a numerical blow-up is reported as phase "diverged", never as a number.
"""
from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from peel_ros.core.params import DEG, ObjectConfig, PlateMotion, SheetEffects, SimConfig
from peel_ros.core.sheet import DivergenceError, SheetSim

PHASES = ("sliding", "walking", "running")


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

    def to_json(self) -> dict:
        d = asdict(self)
        d.pop("samples", None)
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


def simulate(obj: ObjectConfig, motion: PlateMotion, sim: SimConfig, seed: int | None = None,
             omega_n_rad_s: float | None = None, record: bool = False, progress=None,
             effects: SheetEffects | None = None, sheet_factory=None) -> RunResult:
    """Run the object on the plate under eqs. (10)-(11) for sim.duration_s and measure it.

    sheet_factory(obj, sim, seed=, effects=) builds the sheet (default: by ``sim.sheet_backend``, the kernel's
    ``SheetSim`` or, loaded only when asked for, ``peel_ros.sim.sheet_backends.make_sheet``)."""
    seed = sim.seed if seed is None else seed
    if sheet_factory is None and sim.sheet_backend != "kernel":
        from peel_ros.sim.sheet_backends import make_sheet  # PyBullet lives outside core/

        def sheet_factory(o, c, seed=None, effects=None):
            return make_sheet(c.sheet_backend, o, c, seed=seed, effects=effects)
    s = (sheet_factory or SheetSim)(obj, sim, seed=seed, effects=effects)  # a BulletSheet closes when collected
    n_out = int(round(sim.duration_s / sim.output_dt_s))
    t = np.zeros(n_out)
    yaw = np.zeros(n_out)
    cx = np.zeros(n_out)
    cy = np.zeros(n_out)
    both_air = np.zeros(n_out, bool)
    one_air = np.zeros(n_out, bool)
    contact = np.zeros(n_out)
    zmax = np.zeros(n_out)
    failure = None
    failure_time = None
    diverged = False
    k_end = n_out
    wall0 = time.perf_counter()
    for k in range(n_out):
        try:
            s.step_sinusoid(motion, 1)
        except DivergenceError:
            diverged = True
            failure, failure_time, k_end = "diverged", s.time_s, k
            break
        x, y, th = s.object_pose_in_plate()
        t[k], cx[k], cy[k], yaw[k] = s.time_s, x, y, th
        ba, oa, _, nsum = s.phase_flags()
        both_air[k], one_air[k] = ba, oa
        contact[k] = nsum / (s.n * sim.substeps)
        zmax[k] = s.tiles_in_plate()[:, 2].max()
        if failure is None:
            f = s.check_failure()
            if f is not None:
                failure, failure_time = f, s.time_s
                if sim.stop_on_failure:
                    k_end = k + 1
                    break
        if progress is not None and k % 100 == 0:
            progress(k / n_out)
    wall = time.perf_counter() - wall0
    t, yaw, cx, cy = t[:k_end], yaw[:k_end], cx[:k_end], cy[:k_end]
    both_air, one_air, contact, zmax = both_air[:k_end], one_air[:k_end], contact[:k_end], zmax[:k_end]
    # measurement window: [settle_s, end]; a run that failed is measured over its valid part before the
    # failure ([min(settle_s, t_fail / 2), t_fail]) and flagged failed
    t_start = sim.settle_s
    if failure_time is not None and failure != "diverged":
        t_start = min(sim.settle_s, 0.5 * failure_time)
    t_stop = failure_time if failure_time is not None else float("inf")
    sel = (t >= t_start) & (t <= t_stop)
    omega_b = None
    if not diverged and sel.sum() >= 10:
        omega_b = float(np.polyfit(t[sel], yaw[sel], 1)[0] / DEG)
    fr = classify_cycles(t, both_air, one_air, motion.omega_p_rad_s, t_start, t_stop) if len(t) else \
        {p: 0.0 for p in PHASES}
    phase_before = max(PHASES, key=lambda p: fr[p]) if sum(fr.values()) > 0 else "undetermined"
    if diverged:
        phase = "diverged"
    elif failure is not None:
        phase = "failure"
    elif sum(fr.values()) == 0:
        phase = "undetermined"
    else:
        phase = max(PHASES, key=lambda p: fr[p])
    slip = np.hypot(cx - s._pose_ref[0], cy - s._pose_ref[1]) * 1e3 if len(t) else np.array([0.0])
    sim_time = t[-1] if len(t) else 0.0
    res = RunResult(
        object=obj.name, amplitude_deg=motion.amplitude_deg, linear_amplitude_mm=motion.linear_amplitude_mm,
        omega_p_rad_s=motion.omega_p_rad_s,
        ratio=(motion.omega_p_rad_s / omega_n_rad_s) if omega_n_rad_s else None,
        omega_n_rad_s=omega_n_rad_s, seed=seed, dt_s=sim.dt_s, duration_s=float(sim_time),
        omega_b_deg_s=omega_b, phase=phase, phase_fractions=fr, phase_before_failure=phase_before, failed=failure is not None, failure=failure,
        failure_time_s=failure_time, center_slip_mm=float(slip[-1]), max_center_slip_mm=float(slip.max()),
        turned_over=failure == "turned_over",
        contact_fraction=float(contact[sel].mean()) if sel.any() else float(contact.mean() if len(contact) else 0),
        max_height_mm=float((zmax.max() - obj.thickness_m / 2) * 1e3) if len(zmax) else 0.0,
        wall_s=wall, realtime_factor=float(sim_time / wall) if wall > 0 else float("nan"))
    if record:
        res.samples = dict(t=t, yaw=yaw, x=cx, y=cy, both_air=both_air, one_air=one_air, contact=contact)
    return res
