"""The sensing family: how the vision's estimate of the object's cycle motion differs from the motion itself.

Without ground truth a sensing effect shows only through the object's centre fundamental at omega_p (the object
statistics' cx, cy): the observed one is the true one times a complex factor H(omega). The forms:

- ``delay``: the stamps are late (or early) by d: H = exp(-i w d);
- ``delay+jitter``: and Gaussian frame-time jitter of SD sigma, which averages the fundamental down:
  H = exp(-i w d) exp(-(w sigma)^2 / 2) (both from :mod:`peel_ros.core.gap.effects`);
- ``tracker``: the pose goes through a steady-state constant-velocity tracker (an alpha-beta filter, the steady
  Kalman filter of a white-noise-acceleration model) at the camera's frame period T, stamped at exposure.
  Its gains follow from the tracking index Lambda = sigma_a T^2 / sigma_m (Kalata 1984). A type-2 loop: a
  constant rate passes without lag, so omega_B is unchanged, but the cycle motion is amplified and lagged;
- ``tracker+delay``: the tracker and a stamp offset d;
- ``predictor``: latency compensation: each pose is carried ahead by a horizon h along the velocity of the last two
  frames, p_k = z_k + (h / T)(z_k - z_(k-1)): H = 1 + (h / T)(1 - exp(-i w T)). It leads: the cycle motion is
  amplified (|H| > 1) and advanced, omega_B unchanged;
- ``predictor+delay``: the predictor and a stamp offset d (a pipeline that predicts by h but stamps late by d);
- ``transform``: a world-fixed camera whose pose of the object is put into the plate frame with the plate's
  transform of another time than the exposure, t + delta (delta > 0: newer, a lookup of the latest transform
  for an image that arrives late; < 0: older, a transform buffer behind). The stamps are right, but the plate's
  own motion along the bar leaks into the pose: x_est(t) = x(t) + X(t) - X(t + delta), so the observed
  fundamental along the bar is the true one plus B (1 - exp(i w delta)), B the measured plate's X amplitude in
  the cycle statistics' phase reference (the plate X's own phase). Across the bar the leak is of second order
  in Theta and left out. It adds to the fundamental where the other forms multiply it.
- ``interpolated``: the same world-fixed camera, its pose put into the plate frame at the exposure's own time, but
  with a plate transform interpolated linearly between samples at a rate f_tf (a transform buffer fed by the joint
  states, looked up between two of them). The leak is X(t) - X_interp(t); linear interpolation is a triangle
  kernel one sample wide, whose gain at f is sinc^2(f / f_tf), so over the samples' phase against the frames the
  observed fundamental along the bar is the true one plus B (1 - sinc^2(f_p / f_tf)): a real gain on the plate's
  X, in phase with it, growing with omega_p (the transform form's leak is mostly in quadrature). Rates that are
  commensurate with the frames (60 fps against 30 Hz) do not average over the phase: there the share is off by up
  to 0.05 B.
- ``scale``: the camera's geometry is off: the image's metric scale from a mis-measured height or a datasheet's
  focal length, or a lens distortion left uncalibrated. The pose's positions are then a map of the true ones; over
  a cycle motion of a few mm the map is its Jacobian, which for a radial distortion averaged over a sheet spinning
  about its centre is close to a multiple s of the identity. So H = s, real and the same at every omega_p: the
  cycle motion and the drift shrink (s < 1, barrel) or grow (s > 1, pincushion, a camera set lower than
  assumed) with no lag, and omega_B is unchanged (a rigid fit to an evenly scaled sheet finds its true yaw).
- ``roll``: a world-fixed camera whose measure of the object's position moves with the plate's roll: the pose's
  position across the bar is shifted by l Theta, l a length (m per rad of roll). The camera's foot on the plate's
  plane (the point under it) moves across the bar by H Theta as the plate rolls under a camera H above it, so
  whatever in the pipeline is tied to the line of sight moves with it: the object's top seen through the plate
  plane's homography at a height z above the plane it was calibrated for (l = -(z - z_a), the parallax of a
  raised face), or a part of the object's mask lost or gained where the image is tied to the camera (a specular
  highlight about the foot taking a share kappa of the mask's area: l = -kappa H for a small roll). The observed
  fundamental across the bar is the true one plus l Theta_hat, Theta_hat the measured plate's Theta fundamental in
  the cycle statistics' phase reference (real l: in phase with the roll, the same at every omega_p); along the bar,
  omega_B and the drift are unchanged (a constant roll shifts the pose by a constant).
- ``marker``: the pose is a point's on the object a distance r off its centre, fixed on it and turning with it: a
  fiducial tag stuck on the sheet by hand, a feature the tracker locks on, a mask's centroid that is not the sheet's
  centre, p_obs = p + R(yaw) o. The cycle motion and omega_B are unchanged (a rigid offset does not move the yaw, and
  its slow turn leaks under 0.1 mm into the cycle's fit), but between the drift's two windows the sheet turns, and the
  drift's vector gains o du, du = <e^(i yaw)>_end - <e^(i yaw)>_start from the run's measured yaw (o is the offset in
  the frame of the measured yaw, which is the sheet's plus a constant: the same o in every run of one object). The
  run's own drift is then |D_obs - o du| (D_obs the measured drift's vector), which the model's drift is held
  against: the drift seen through the form is d + |D_obs| - |D_obs - o du|. o is measured, not fitted to the drifts:
  it is the part of the pose's path through the window that turns with the measured yaw (a line in t and the cycle
  motion taken out, path_terms), pooled over the runs. A sheet that walks further than the model's, along a line,
  leaves no such part: the form then moves nothing.
"""
from __future__ import annotations

import math

import numpy as np

from peel_ros.core.gap import effects as E

# one parameter, then two: simplest first (a later form must beat the earlier ones)
FORMS = ("delay", "transform", "tracker", "predictor", "interpolated", "scale", "roll", "marker", "delay+jitter",
         "tracker+delay", "predictor+delay")
# Lambda from 0.01 (a tracker so sluggish it halves a 1 Hz wobble at 30 fps: its lag would be seen by eye) to
# 100 (alpha > 0.999: no filtering at all); log-spaced, refined around the best node
TRACKING_INDEX_RANGE = (0.01, 100.0)
_LAMBDA_NODES = np.geomspace(*TRACKING_INDEX_RANGE, 161)
# a predictor's horizon 0-200 ms: it compensates a camera pipeline's latency (10-100 ms for USB/GigE capture,
# marker detection and transport; 200 ms is beyond any pipeline that still tracks an 8-14 Hz motion)
HORIZON_RANGE_S = (0.0, 0.2)
# the transform's time against the exposure: newer by up to 150 ms (the camera's own latency range: an image that
# arrives that late, put into the plate frame with the newest transform), older by up to 50 ms (a transform
# buffer fed at 20 Hz or more)
TRANSFORM_RANGE_S = (-0.05, 0.15)
# the interpolated transform's sample rate: 10 Hz (joint_state_publisher's default rate) to 1 kHz (a ros2_control
# loop's joint_state_broadcaster; there the leak at 14 Hz is below 0.1 % of B); log-spaced, refined around the best
TF_RATE_RANGE_HZ = (10.0, 1000.0)
_TF_RATE_NODES = np.geomspace(*TF_RATE_RANGE_HZ, 321)
# the image's scale against the truth: 0.8-1.25. A camera 0.1-0.5 m above the plate whose height is taken a few cm
# off (up to 10 %), a focal length from a datasheet (5 %), and the barrel distortion of a 90-120 deg lens
# (k1 -0.2..-0.4) over a sheet 0.4-0.5 of the normalised image radius across (up to 15 %): together at most a
# fifth, either way
SCALE_RANGE = (0.8, 1.25)
# the roll form's length l: -40..40 mm per rad of roll (0.7 mm/deg). A parallax is the object's height above the plane
# the homography was corrected to: its thickness (1-5 mm) and a lifted rim, under 10 mm; a highlight or a shadow
# tied to the line of sight takes at most a tenth of the mask (its share kappa, a disc of a quarter of the sheet's
# radius is 6 %) from a camera up to 0.4 m above the plate: kappa H up to 40 mm
ROLL_LEAK_RANGE_M = (-0.04, 0.04)
ROLL_MM_PER_DEG = 1e3 * math.pi / 180.0   # l in mm per deg of roll for l = 1 m per rad (the effects file's unit)
# the marker's offset r from the object's centre: 0-20 mm. A tag stuck by hand on an 80 mm sheet lands within half its
# radius of the centre; a mask's centroid moves off the centre of mass by a few mm where a fold or a highlight takes a
# part of it
MARKER_OFFSET_RANGE_M = (0.0, 0.02)


def interpolation_leak(omega, tf_rate_hz) -> np.ndarray:
    """The share of the plate's X fundamental that a transform interpolated linearly between samples at tf_rate_hz
    leaks into the pose: 1 - sinc^2(f / f_tf), f = omega / 2 pi (broadcasts)."""
    return 1.0 - np.sinc(np.asarray(omega, float) / (2.0 * np.pi) / np.asarray(tf_rate_hz, float)) ** 2


def _kalata(lam):
    """(alpha, beta) arrays for tracking indices Lambda (broadcasts): r = (4 + L - sqrt(8 L + L^2)) / 4,
    alpha = 1 - r^2, beta = 2 (2 - alpha) - 4 sqrt(1 - alpha)."""
    lam = np.asarray(lam, float)
    r = (4.0 + lam - np.sqrt(8.0 * lam + lam * lam)) / 4.0
    a = 1.0 - r * r
    return a, 2.0 * (2.0 - a) - 4.0 * np.sqrt(np.maximum(1.0 - a, 0.0))


def tracker_gains(tracking_index: float) -> tuple[float, float]:
    """Steady-state (alpha, beta) of the constant-velocity tracker for the tracking index Lambda (Kalata 1984)."""
    a, b = _kalata(tracking_index)
    return float(a), float(b)


def tracker_H(omega, frame_s: float, tracking_index) -> np.ndarray:
    """Frequency response of the tracker's filtered position (update after the prediction, every frame T):
    H(z) = z (alpha z + beta - alpha) / (z^2 + (alpha + beta - 2) z + 1 - alpha), z = exp(i w T).
    Broadcasts over omega and tracking_index."""
    a, b = _kalata(tracking_index)
    z = np.exp(1j * np.asarray(omega, float) * frame_s)
    return z * (a * z + b - a) / (z * z + (a + b - 2.0) * z + 1.0 - a)


def predictor_H(omega, frame_s: float, horizon_s) -> np.ndarray:
    """Frequency response of the two-frame predictor p_k = z_k + (h / T)(z_k - z_(k-1)); broadcasts."""
    return 1.0 + np.asarray(horizon_s, float) / frame_s * (1.0 - np.exp(-1j * np.asarray(omega, float) * frame_s))


class CameraFit(E.CamFit):
    """A fitted camera of the sensing family: the stamp offset d (s, the float value, so it reads as the latency),
    the jitter SD sigma (s), for the tracker forms the tracking index, for the predictor forms the horizon (s),
    and for both the frame period (s); the transform form's delta (s), the interpolated form's sample rate
    (Hz), the scale form's image scale s, the roll form's length l (m per rad of the plate's roll) and the marker
    form's offset r (m) at its angle (rad) in the frame of the measured yaw."""

    def __new__(cls, form: str, d: float, sigma: float = 0.0, tracking_index: float | None = None,
                frame_s: float | None = None, horizon_s: float | None = None, transform_s: float | None = None,
                tf_rate_hz: float | None = None, scale: float | None = None, roll_m: float | None = None,
                marker_m: float | None = None, marker_angle_rad: float | None = None):
        o = E.CamFit.__new__(cls, d, sigma)
        o.form = form
        o.tracking_index = None if tracking_index is None else float(tracking_index)
        o.frame_s = None if frame_s is None else float(frame_s)
        o.horizon_s = None if horizon_s is None else float(horizon_s)
        o.transform_s = None if transform_s is None else float(transform_s)
        o.tf_rate_hz = None if tf_rate_hz is None else float(tf_rate_hz)
        o.scale = None if scale is None else float(scale)
        o.roll_m = None if roll_m is None else float(roll_m)
        o.marker_m = None if marker_m is None else float(marker_m)
        o.marker_angle_rad = None if marker_m is None else float(marker_angle_rad or 0.0)
        return o

    def __reduce__(self):
        return (CameraFit, (self.form, float(self), self.sigma, self.tracking_index, self.frame_s, self.horizon_s,
                            self.transform_s, self.tf_rate_hz, self.scale, self.roll_m, self.marker_m,
                            self.marker_angle_rad))

    def gains(self) -> tuple[float, float] | None:
        return None if self.tracking_index is None else tracker_gains(self.tracking_index)


def camera_H(omega: float, fit) -> complex:
    """The factor a fitted camera (a CameraFit, an E.CamFit or a plain delay in s) puts on the cycle motion."""
    h = E.camera_H(omega, fit)
    lam = getattr(fit, "tracking_index", None)
    if lam is not None:
        h *= complex(tracker_H(omega, fit.frame_s, lam))
    hz = getattr(fit, "horizon_s", None)
    if hz is not None:
        h *= complex(predictor_H(omega, fit.frame_s, hz))
    return h * camera_scale(fit)


def camera_scale(fit) -> float:
    """The factor a fitted camera puts on every displacement it sees (the drift too): the scale form's s, else 1."""
    sc = getattr(fit, "scale", None)
    return 1.0 if sc is None else float(sc)


def camera_added(omega: float, fit, plate_x_mm: float, plate_theta_rad: complex = 0j) -> np.ndarray:
    """What a fitted camera adds to the cycle motion's fundamental (mm, the cycle statistics' phase reference), along
    and across the bar: B (1 - exp(i w delta)) along it for the transform form, B (1 - sinc^2(f / f_tf)) for the
    interpolated one (plate_x_mm = B), l Theta_hat across it for the roll form (plate_theta_rad = Theta_hat, the
    measured plate's Theta fundamental), else 0."""
    out = np.zeros(2, complex)
    fr = getattr(fit, "tf_rate_hz", None)
    dt = getattr(fit, "transform_s", None)
    if fr is not None:
        out[0] = plate_x_mm * float(interpolation_leak(omega, fr))
    elif dt is not None:
        out[0] = plate_x_mm * (1.0 - np.exp(1j * omega * dt))
    lr = getattr(fit, "roll_m", None)
    if lr is not None:
        out[1] = 1e3 * lr * complex(plate_theta_rad)
    return out


def drift_turn(t: np.ndarray, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, window_end_s: float,
               tail_s: float) -> tuple[complex, complex]:
    """(D, du) of a pose series: the drift's vector (mm, complex: along + i across the bar) between the windows of
    stages.object_stats (the mean before the motion's start, or the first sample, and the mean over the last tail_s
    of the window; written out here because that module's source keys the simulation cache) and the change du of
    the mean e^(i yaw) between the same windows, which a body-fixed offset o adds o du to the drift."""
    t = np.asarray(t, float)
    p = np.asarray(x, float) + 1j * np.asarray(y, float)
    u = np.exp(1j * np.asarray(yaw, float))
    pre = t < 0
    tail = (t >= window_end_s - tail_s) & (t <= window_end_s + 1e-9)
    start = (lambda v: v[pre].mean()) if pre.sum() >= 2 else (lambda v: v[0])
    return complex(1e3 * (p[tail].mean() - start(p))), complex(u[tail].mean() - start(u))


def marker_offset(fit) -> complex | None:
    """The marker form's offset o = r e^(i angle) (m, complex), or None for another form."""
    r = getattr(fit, "marker_m", None)
    return None if r is None else r * complex(math.cos(fit.marker_angle_rad), math.sin(fit.marker_angle_rad))


def camera_drift(fit, drift_mm: float, drift_var_mm2: float, drift_obs: complex = 0j, turn: complex = 0j) -> tuple:
    """The drift (mm) and its variance (mm^2) a model's drift d (variance v) is seen with through a fitted camera: the
    scale form's s d (s^2 v); the marker form's d + |D_obs| - |D_obs - o du| (D_obs, du the run's drift_turn: the
    measured drift less the offset's turn is the sheet's own, the variance as it is); else as it is."""
    o = marker_offset(fit)
    if o is None:
        sc = camera_scale(fit)
        return drift_mm * sc, drift_var_mm2 * sc * sc
    return drift_mm + abs(drift_obs) - abs(drift_obs - 1e3 * o * turn), drift_var_mm2


def path_terms(t: np.ndarray, x: np.ndarray, y: np.ndarray, yaw: np.ndarray, omega_p: float, settle_s: float,
               window_end_s: float) -> tuple[complex, float]:
    """(num, den) of a run's pose path over the measurement window regressed on e^(i yaw(t)) (mm): the part of the
    path p = x + i y that turns with the measured yaw, once a line in t and the cycle motion (omega_p and its second
    harmonic, either sense) are taken out; a body-fixed offset o gives num = o den. Runs pool as o = sum num / sum
    den."""
    t = np.asarray(t, float)
    m = (t >= settle_s) & (t <= window_end_s + 1e-9)
    tm = t[m] - t[m].mean()
    p = 1e3 * (np.asarray(x, float) + 1j * np.asarray(y, float))[m]
    u = np.exp(1j * np.asarray(yaw, float))[m]
    N = np.stack([np.ones_like(tm), tm] + [np.exp(s_ * 1j * k * omega_p * tm) for k in (1, 2) for s_ in (1, -1)], 1)
    Q, _ = np.linalg.qr(N.astype(complex))
    u_, p_ = u - Q @ (Q.conj().T @ u), p - Q @ (Q.conj().T @ p)
    return complex(np.vdot(u_, p_)), float(np.vdot(u_, u_).real)


def fit_marker(terms, idx) -> CameraFit:
    """The marker form's offset o (one for every run, in the frame of the measured yaw) in closed form from the runs'
    path terms (path_terms, one (num, den) per run) over runs idx (repeats counted): o = sum num / sum den, its length
    clipped to MARKER_OFFSET_RANGE_M."""
    num = sum(terms[int(i)][0] for i in idx)
    den = sum(terms[int(i)][1] for i in idx)
    o = 1e-3 * num / den if den > 0 else 0j
    r = float(np.clip(abs(o), *MARKER_OFFSET_RANGE_M))
    return CameraFit("marker", 0.0, 0.0, marker_m=r, marker_angle_rad=float(np.mod(np.angle(o), 2 * np.pi)))


def plate_theta_hat(plate_meas) -> complex:
    """The measured plate's Theta fundamental (rad) in the cycle statistics' phase reference (the plate X's own
    phase) from (A_deg, B_mm, x_phase_deg), x_phase the phase of X against -Theta."""
    a_deg, _, xph_deg = plate_meas
    return complex(-math.radians(a_deg) * np.exp(-1j * math.radians(xph_deg)))


def frame_period(stamp_series) -> float:
    """The vision's frame period (s): the median interval of its stamps over all runs."""
    dts = np.concatenate([np.diff(np.sort(np.asarray(t, float))) for t in stamp_series if len(t) > 1])
    dts = dts[dts > 0]
    if not len(dts):
        raise ValueError("vision stamps: fewer than two distinct frames, no frame period")
    return float(np.median(dts))


def fit_camera(form: str, omegas: np.ndarray, C_obs: np.ndarray, C_ref: np.ndarray, w: np.ndarray,
               frame_s: float, d_max: float = 0.15, plate_x_mm: np.ndarray | None = None,
               plate_theta_rad: np.ndarray | None = None) -> CameraFit:
    """The form's parameters minimising sum w |C_obs - (C_ref H + added)|^2 (C: (runs, k) complex, column 0
    along the bar), on grids: d from E.CAMERA_OFFSET_MIN_S to d_max in 0.25 ms steps, Lambda over
    TRACKING_INDEX_RANGE (log), the horizon over HORIZON_RANGE_S in 2 ms steps (with d in 2 ms steps), the
    transform's time over TRANSFORM_RANGE_S in 0.25 ms steps, then refined to 0.1 ms (0.0125 ms for the
    transform), the interpolated transform's rate over TF_RATE_RANGE_HZ (log, 321 nodes, then 41 between the best
    node's neighbours), the scale and the roll's length in closed form (clipped to SCALE_RANGE, ROLL_LEAK_RANGE_M).
    plate_x_mm (runs,): the measured plate's X amplitudes, which the plate-frame forms need; plate_theta_rad (runs,
    complex): the measured plate's Theta fundamentals (plate_theta_hat), which the roll form needs."""
    if form in ("delay", "delay+jitter"):
        f = E.fit_camera(omegas, C_obs, C_ref, w, form == "delay+jitter", d_max)
        return CameraFit(form, float(f), f.sigma)
    if form not in FORMS:
        raise ValueError(f"{form!r} is not a camera form ({', '.join(FORMS)})")
    if form == "marker":
        raise ValueError("the marker form is measured on the runs' paths (fit_marker), not fitted on their fundamentals")
    om = np.asarray(omegas, float)
    d_min = E.CAMERA_OFFSET_MIN_S
    if form == "scale":
        # a real gain s on both components: s = Re sum w C_obs conj(C_ref) / sum w |C_ref|^2
        den = float(np.sum(w * np.abs(C_ref) ** 2))
        s = float(np.sum(w * (C_obs * np.conj(C_ref)).real)) / den if den > 0 else 1.0
        return CameraFit(form, 0.0, 0.0, scale=float(np.clip(s, *SCALE_RANGE)))
    if form == "roll":
        if plate_theta_rad is None or len(plate_theta_rad) != len(om):
            raise ValueError("the roll form needs each run's measured plate Theta fundamental (plate_theta_rad)")
        # a real length l on Theta_hat across the bar:
        # l = Re sum w conj(Theta_hat) (C_obs - C_ref) / sum w |Theta_hat|^2
        th = np.asarray(plate_theta_rad, complex)
        wy = np.asarray(w, float)[:, 1]
        den = float(np.sum(wy * np.abs(th) ** 2))
        lm = float(np.sum(wy * (np.conj(th) * (C_obs[:, 1] - C_ref[:, 1])).real)) / den * 1e-3 if den > 0 else 0.0
        return CameraFit(form, 0.0, 0.0, roll_m=float(np.clip(lm, *ROLL_LEAK_RANGE_M)))
    if form in ("transform", "interpolated"):
        if plate_x_mm is None or len(plate_x_mm) != len(om):
            raise ValueError(f"the {form} form needs each run's measured plate X amplitude (plate_x_mm)")
        B = np.asarray(plate_x_mm, float)
        leak = (lambda ts: 1.0 - np.exp(1j * ts[:, None] * om[None, :])) if form == "transform" \
            else (lambda fs: interpolation_leak(om[None, :], fs[:, None]))

        def best_t(ts):
            add = B[None, :] * leak(ts)                                                    # (T, R)
            res = C_obs[None] - C_ref[None]
            res = res - np.stack([add, np.zeros_like(add)], axis=-1)[..., :C_obs.shape[1]]
            return float(ts[int(np.argmin(np.sum(w * np.abs(res) ** 2, axis=(1, 2))))])
        if form == "interpolated":
            f0 = best_t(_TF_RATE_NODES)
            step = _TF_RATE_NODES[1] / _TF_RATE_NODES[0]
            lo, hi = max(f0 / step, TF_RATE_RANGE_HZ[0]), min(f0 * step, TF_RATE_RANGE_HZ[1])
            return CameraFit(form, 0.0, 0.0, tf_rate_hz=best_t(np.geomspace(lo, hi, 41)))
        lo, hi = TRANSFORM_RANGE_S
        t0 = best_t(np.linspace(lo, hi, int(round((hi - lo) / 2.5e-4)) + 1))
        t1 = best_t(np.linspace(max(lo, t0 - 2.5e-4), min(hi, t0 + 2.5e-4), 41))
        return CameraFit(form, 0.0, 0.0, transform_s=t1)
    def grid_best(resp, ds, ps):
        """(d, p) of least cost on the grid ds x ps; resp(ps) the filter's response (P, R) at the runs' omegas."""
        Hf = resp(np.asarray(ps)[:, None])                                              # (P, R)
        rot = np.exp(-1j * np.asarray(ds)[:, None] * om[None, :])                        # (D, R)
        pred = C_ref[None, None, :, :] * (rot[:, None, :, None] * Hf[None, :, :, None])  # (D, P, R, k)
        cost = np.sum(w * np.abs(C_obs - pred) ** 2, axis=(2, 3))
        i, j = np.unravel_index(int(np.argmin(cost)), cost.shape)
        return float(np.asarray(ds)[i]), float(np.asarray(ps)[j])

    if form.startswith("predictor"):
        best_h = lambda ds, hs: grid_best(lambda h: predictor_H(om[None, :], frame_s, h), ds, hs)
        h_lo, h_hi = HORIZON_RANGE_S
        with_d = form == "predictor+delay"
        ds = np.linspace(d_min, d_max, int(round((d_max - d_min) / 2e-3)) + 1) if with_d else np.zeros(1)
        d0, h0 = best_h(ds, np.linspace(h_lo, h_hi, int(round((h_hi - h_lo) / 2e-3)) + 1))
        fine_d = np.linspace(max(d_min, d0 - 2e-3), min(d_max, d0 + 2e-3), 41) if with_d else np.zeros(1)
        d1, h1 = best_h(fine_d, np.linspace(max(h_lo, h0 - 2e-3), min(h_hi, h0 + 2e-3), 41))
        return CameraFit(form, d1, 0.0, None, frame_s, h1)

    best = lambda ds, lams: grid_best(lambda lam: tracker_H(om[None, :], frame_s, lam), ds, lams)

    ds = np.linspace(d_min, d_max, int(round((d_max - d_min) / 2.5e-4)) + 1) if form == "tracker+delay" \
        else np.zeros(1)
    d0, l0 = best(ds, _LAMBDA_NODES)
    step = _LAMBDA_NODES[1] / _LAMBDA_NODES[0]
    lo, hi = max(l0 / step, TRACKING_INDEX_RANGE[0]), min(l0 * step, TRACKING_INDEX_RANGE[1])
    fine_d = np.linspace(max(d_min, d0 - 2.5e-4), d0 + 2.5e-4, 21) if form == "tracker+delay" else np.zeros(1)
    d1, l1 = best(fine_d, np.geomspace(lo, hi, 21))
    return CameraFit(form, d1, 0.0, l1, frame_s)


def choose_form(per_run: dict, cfg) -> str:
    """The camera form kept: the simplest (FORMS order) that no form beats on held-out error by more than
    ambiguity_se standard errors and by at least min_heldout_improvement (per_run: form -> per-run squared z)."""
    names = [f for f in FORMS if f in per_run]
    best = min(names, key=lambda f: float(np.mean(per_run[f])))
    R = len(per_run[best])
    for f in names:
        d = np.asarray(per_run[best]) - np.asarray(per_run[f])
        se = float(d.std(ddof=1) / math.sqrt(R)) if R > 1 else 0.0
        if not (d.mean() < -max(cfg.ambiguity_se * se, 1e-9) and -d.mean() >= cfg.min_heldout_improvement):
            return f
    return best


class PoseRollLeak:
    """The roll form's camera on a pose (x, y, yaw in the plate frame): y shifted by l Theta, Theta the plate's roll
    at the frame (rad) from roll_rad(), a callable read at each step."""

    def __init__(self, roll_m: float, roll_rad):
        if not (ROLL_LEAK_RANGE_M[0] <= roll_m <= ROLL_LEAK_RANGE_M[1]):
            raise ValueError(f"roll leak {roll_m * 1e3:g} mm/rad is outside {ROLL_LEAK_RANGE_M[0] * 1e3:g}-"
                             f"{ROLL_LEAK_RANGE_M[1] * 1e3:g} mm/rad")
        self.roll_m, self._roll = float(roll_m), roll_rad

    def step(self, t: float, z) -> np.ndarray:
        out = np.array(z, float)
        out[1] += self.roll_m * float(self._roll())
        return out

    def reset(self) -> None:
        pass


class PoseMarker:
    """The marker form's camera on a pose (x, y, yaw in the plate frame): the position of a point r off the object's
    centre at an angle on it, p + r (cos(yaw + angle), sin(yaw + angle))."""

    def __init__(self, marker_m: float, angle_rad: float = 0.0):
        if not (MARKER_OFFSET_RANGE_M[0] <= marker_m <= MARKER_OFFSET_RANGE_M[1]):
            raise ValueError(f"marker offset {marker_m * 1e3:g} mm is outside {MARKER_OFFSET_RANGE_M[0] * 1e3:g}-"
                             f"{MARKER_OFFSET_RANGE_M[1] * 1e3:g} mm")
        self.marker_m, self.angle_rad = float(marker_m), float(angle_rad)

    def step(self, t: float, z) -> np.ndarray:
        out = np.array(z, float)
        out[:2] += self.marker_m * np.array([math.cos(out[2] + self.angle_rad), math.sin(out[2] + self.angle_rad)])
        return out

    def reset(self) -> None:
        pass


class PoseScale:
    """The scale form's camera on a pose (x, y, yaw in the plate frame): the position scaled by s about the
    plate's centre, the yaw as it is."""

    def __init__(self, scale: float):
        if not (SCALE_RANGE[0] <= scale <= SCALE_RANGE[1]):
            raise ValueError(f"image scale {scale:g} is outside {SCALE_RANGE[0]:g}-{SCALE_RANGE[1]:g}")
        self.scale = float(scale)

    def step(self, t: float, z) -> np.ndarray:
        out = np.array(z, float)
        out[:2] *= self.scale
        return out

    def reset(self) -> None:
        pass


class PosePredictor:
    """The predictor forms' filter on a pose (any vector): each frame carried ahead by the horizon h along the last
    two frames' velocity, z + h (z - z_prev) / (t - t_prev) (the first frame as it is)."""

    def __init__(self, horizon_s: float):
        if not (HORIZON_RANGE_S[0] <= horizon_s <= HORIZON_RANGE_S[1]):
            raise ValueError(f"predictor horizon {horizon_s * 1e3:g} ms is outside "
                             f"{HORIZON_RANGE_S[0] * 1e3:g}-{HORIZON_RANGE_S[1] * 1e3:g} ms")
        self.horizon_s = float(horizon_s)
        self._z = self._t = self._out = None

    def step(self, t: float, z) -> np.ndarray:
        z = np.asarray(z, float)
        if self._z is None:
            self._z, self._t, self._out = z.copy(), float(t), z.copy()
        elif float(t) > self._t:   # a repeated stamp keeps the last prediction
            self._out = z + self.horizon_s * (z - self._z) / (float(t) - self._t)
            self._z, self._t = z.copy(), float(t)
        return self._out.copy()

    def reset(self) -> None:
        self._z = self._t = self._out = None


class PoseTracker:
    """The tracker forms' filter on a pose (x, y, yaw unwrapped; any vector), one step a frame: the prediction
    x + T v, then x += alpha r, v += beta r / T on the residual r (started on the first frame, at rest)."""

    def __init__(self, alpha: float, beta: float):
        if not (0.0 < alpha <= 1.0 and 0.0 <= beta < 4.0 - 2.0 * alpha):
            raise ValueError(f"tracker gains alpha {alpha:g}, beta {beta:g} are outside the stable region")
        self.alpha, self.beta = float(alpha), float(beta)
        self._x = self._v = None
        self._t = None

    def step(self, t: float, z) -> np.ndarray:
        z = np.asarray(z, float)
        if self._x is None:
            self._x, self._v, self._t = z.copy(), np.zeros_like(z), float(t)
            return z.copy()
        T = float(t) - self._t
        if T <= 0.0:
            return self._x.copy()
        self._t = float(t)
        pred = self._x + T * self._v
        r = z - pred
        self._x = pred + self.alpha * r
        self._v = self._v + self.beta / T * r
        return self._x.copy()

    def reset(self) -> None:
        self._x = self._v = self._t = None
