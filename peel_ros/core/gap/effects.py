"""The library of candidate unmodelled effects, each a switchable, parameterised addition to the simulator.

Each effect acts on one stage of the chain:

- actuation (the plate the object sees differs from the commanded one; seen in /joint_states):
  ``actuator_lag``   per-joint first-order low-pass, H_j = 1 / (1 + i w tau_j);
  ``command_latency`` pure delay of the whole command, H = exp(-i w d).
  Both are fitted in closed form from the joint data; the object then sees the filtered sinusoid
  (amplitude |H|, X-vs-Theta phase from the joints' phases).
- object dynamics (sheet-side, in the compiled kernel's SheetEffects hooks, or the plate's own compliance):
  ``adhesion`` (N per tile, pull while in contact), ``air_drag`` (N s/m per tile along its normal),
  ``viscous_friction`` (N s/m per tile added to kinetic friction), ``plate_compliance`` (torsional
  resonance of bar/plate between joint4 and the plate: Theta_plate = Theta_joint / (1 - r^2 + 2 i zeta r),
  r = w / (2 pi f_c); invisible in the joint encoders; or the bar's lateral sway, which moves the plate along Y).
  Fitted by a 1-D scan of simulations.
- sensing: ``camera_latency`` (vision estimates delayed by d): the observed centre motion is the true one
  times exp(-i w d). Fitted in closed form against the simulation (or the ground truth when there is one).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from peel_ros.core.physics.params import PlateResidual, SheetEffects

EFFECTS = ("actuator_lag", "command_latency", "adhesion", "air_drag", "viscous_friction", "plate_compliance",
           "camera_latency")
STAGE = {"actuator_lag": "actuation", "command_latency": "actuation", "adhesion": "object_dynamics",
         "air_drag": "object_dynamics", "viscous_friction": "object_dynamics", "plate_compliance": "object_dynamics",
         "camera_latency": "sensing"}
GRID_EFFECTS = ("adhesion", "air_drag", "viscous_friction", "plate_compliance")
COMPLIANCE_REF_HZ = 10.0
# the forms of each object-stage family, each a 1-D grid in its strength (the fit picks form and strength):
#   adhesion: contact-only pull ("adhesion") or a pull reaching beyond contact, decaying over a range
#   viscous_friction: kinetic friction + c * slip speed ("viscous"), or a Stribeck fall from mu_s to mu_k
#   plate_compliance: torsional resonance of bar + plate driven by the angular acceleration, lightly or well
#   damped, a bending mode driven by the linear acceleration (X), or the bar's lateral sway driven by the
#   angular acceleration of the plate's mass above the bar's axis (moves the plate along Y), with the plate's mass
#   low (sway) or high (sway_high) above the axis
#   adhesion: ... or a pull that loads the contact while it touches (friction on weight + pull, Derjaguin)
#   air_drag: still air on each tile's normal velocity ("air_drag"), or the film squeezed between sheet and plate,
#   resisting the plate-relative normal velocity within ~0.1 mm of the plate ("film")
FORMS = {"adhesion": ("adhesion", "adhesion_range", "adhesion_load"), "air_drag": ("air_drag", "film"),
         "viscous_friction": ("viscous", "stribeck"),
         "plate_compliance": ("compliance", "compliance_damped", "bending", "sway", "sway_high")}
FORM_EFFECT = {f: e for e, fs in FORMS.items() for f in fs}
SWAY_FORMS = ("sway", "sway_high")


def sway_lever_mm(cfg, form: str) -> float:
    """The lever h of a sway form: the plate's mass above the bar's axis (mm)."""
    return cfg.sway_lever_mm if form == "sway" else cfg.sway_high_lever_mm


@dataclass(frozen=True)
class Plate:
    """The plate motion a simulation gets: A_p (deg), B_p (mm), relative phase of X vs -Theta (deg), and the
    measured motion beyond that sinusoid where the run's plate is driven so (None: the sinusoid alone)."""

    amplitude_deg: float
    linear_amplitude_mm: float
    x_phase_deg: float
    residual: PlateResidual | None = None
    # a lateral motion Y (mm), phase against -Theta (deg): 0 in the paper and for every measured plate
    lateral_amplitude_mm: float = 0.0
    lateral_phase_deg: float = 0.0

    def close_to(self, o: "Plate", amp_frac: float, phase_deg: float) -> bool:
        return (self.residual == o.residual
                and self.lateral_amplitude_mm == o.lateral_amplitude_mm
                and self.lateral_phase_deg == o.lateral_phase_deg
                and abs(self.amplitude_deg - o.amplitude_deg) <= amp_frac * max(o.amplitude_deg, 1e-9)
                and abs(self.linear_amplitude_mm - o.linear_amplitude_mm) <= amp_frac * max(o.linear_amplitude_mm, 1e-3) + 1e-4
                and abs(self.x_phase_deg - o.x_phase_deg) <= phase_deg)

    def sheet_effects(self, fx: SheetEffects) -> SheetEffects:
        """The kernel's ``fx`` carrying this plate's X phase and lateral motion (Theta and X amplitudes go into
        the PlateMotion)."""
        return replace(fx, x_phase_deg=self.x_phase_deg, lateral_amplitude_m=self.lateral_amplitude_mm * 1e-3,
                       lateral_phase_deg=self.lateral_phase_deg)


def grid(cfg, name: str) -> tuple[float, ...]:
    """Strength nodes u of a grid effect or form (0 = the paper's model first). Compliance: u = (10 Hz / f_c)^2;
    sway: u = (10 Hz / f_s)^2 too; Stribeck: u = the Stribeck velocity (m/s)."""
    if name in ("adhesion", "adhesion_range", "adhesion_load"):
        g = cfg.adhesion_grid_n
    elif name == "air_drag":
        g = cfg.air_drag_grid_n_s_per_m
    elif name == "film":
        g = cfg.film_grid_n_s_per_m
    elif name in ("viscous_friction", "viscous"):
        g = cfg.viscous_grid_n_s_per_m
    elif name == "stribeck":
        g = cfg.stribeck_grid_m_s
    elif name in ("plate_compliance", "compliance", "compliance_damped", "bending"):
        g = tuple((COMPLIANCE_REF_HZ / f) ** 2 for f in cfg.compliance_grid_hz)
    elif name in SWAY_FORMS:
        g = tuple((COMPLIANCE_REF_HZ / f) ** 2 for f in cfg.sway_grid_hz)
    else:
        raise KeyError(name)
    return (0.0,) + tuple(sorted(g))


def sheet_effects(name: str, u: float, cfg=None) -> SheetEffects:
    if name == "adhesion":
        return SheetEffects(adhesion_n=u)
    if name == "adhesion_range":
        return SheetEffects(adhesion_n=u, adhesion_range_m=cfg.adhesion_range_mm * 1e-3)
    if name == "adhesion_load":
        return SheetEffects(adhesion_n=u, adhesion_range_m=cfg.adhesion_load_range_mm * 1e-3, adhesion_load=True)
    if name == "air_drag":
        return SheetEffects(drag_lin_n_s_per_m=u)
    if name == "film":
        return SheetEffects(film_n_s_per_m=u, film_range_m=cfg.film_range_mm * 1e-3)
    if name in ("viscous_friction", "viscous"):
        return SheetEffects(viscous_n_s_per_m=u)
    if name == "stribeck":
        return SheetEffects(stribeck_velocity_m_s=u)
    return SheetEffects()


def form_damping(cfg, name: str) -> float:
    return cfg.compliance_damped_ratio if name == "compliance_damped" else cfg.compliance_damping_ratio


def compliance_H(omega: float, u: float, zeta: float) -> complex:
    if u <= 0:
        return 1.0 + 0j
    f_c = COMPLIANCE_REF_HZ / math.sqrt(u)
    r = omega / (2 * math.pi * f_c)
    return 1.0 / complex(1.0 - r * r, 2.0 * zeta * r)


def sway_H(omega: float, f_s_hz: float, zeta: float) -> complex:
    """Lateral deflection of the bar's tip per unit lever and Theta, y / (-h Theta) = r^2 / (1 - r^2 + 2 i zeta r),
    r = omega / (2 pi f_s): the plate's mass at height h above the bar's axis is accelerated sideways by
    -h Theta'' (rigid) and the bar's lateral mode (f_s, zeta) answers it (base excitation)."""
    r = omega / (2 * math.pi * f_s_hz)
    return r * r / complex(1.0 - r * r, 2.0 * zeta * r)


def sway_plate(plate: Plate, omega: float, lever_mm: float, f_s_hz: float, zeta: float) -> Plate:
    """The plate with the bar's lateral sway: Y = -h Theta H_s (sway_H), from the plate's own Theta amplitude."""
    H = sway_H(omega, f_s_hz, zeta) * lever_mm * math.radians(plate.amplitude_deg)
    return replace(plate, lateral_amplitude_mm=abs(H), lateral_phase_deg=math.degrees(np.angle(H)))


def apply_plate_effect(name: str, u: float, plate: Plate, omega: float, cfg) -> Plate:
    """The plate the object sees under a plate-side object-stage effect: a torsional resonance on Theta
    (plate_compliance / compliance / compliance_damped), a bending mode on X (bending), or the bar's lateral
    sway along Y (sway, sway_high: u = (10 Hz / f_s)^2, the lever sway_lever_mm)."""
    if (name != "plate_compliance" and FORM_EFFECT.get(name) != "plate_compliance") or u <= 0:
        return plate
    if name in SWAY_FORMS:
        return sway_plate(plate, omega, sway_lever_mm(cfg, name), COMPLIANCE_REF_HZ / math.sqrt(u),
                          cfg.compliance_damping_ratio)
    H = compliance_H(omega, u, form_damping(cfg, name))
    # the mode acts on the fundamental; a measured residual is kept as it is
    if name == "bending":
        return replace(plate, linear_amplitude_mm=plate.linear_amplitude_mm * abs(H),
                       x_phase_deg=plate.x_phase_deg + math.degrees(np.angle(H)))
    return replace(plate, amplitude_deg=plate.amplitude_deg * abs(H),
                   x_phase_deg=plate.x_phase_deg - math.degrees(np.angle(H)))


def params_of(name: str, u, form: str | None = None, cfg=None) -> dict:
    """Human-readable fitted parameters."""
    if name == "plate_compliance" and form in SWAY_FORMS:
        return {"natural_frequency_hz": (COMPLIANCE_REF_HZ / math.sqrt(u)) if u > 0 else None,
                "lever_mm": sway_lever_mm(cfg, form) if cfg is not None else None, "damping_ratio": None}
    if name == "adhesion":
        return {"adhesion_n_per_tile": u}
    if name == "air_drag":
        return {"drag_n_s_per_m_per_tile": u}
    if name == "viscous_friction":
        return {"viscous_n_s_per_m_per_tile": u}
    if name == "plate_compliance":
        return {"natural_frequency_hz": (COMPLIANCE_REF_HZ / math.sqrt(u)) if u > 0 else None,
                "damping_ratio": None}
    if name == "actuator_lag":
        return {f"tau_joint{j + 1}_s": float(v) for j, v in enumerate(u)}
    if name in ("command_latency", "camera_latency"):
        return {"delay_s": float(u)}
    return {}


# ---- actuation: closed-form fits ---------------------------------------------------------------------------

def lag_H(omega: float, tau: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + 1j * omega * np.asarray(tau, float))


def delay_H(omega: float, d: float) -> np.ndarray:
    return np.full(4, np.exp(-1j * omega * d))


def fit_lag(omegas: np.ndarray, H: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Per-joint tau >= 0 from H (runs, 4): 1/H - 1 = i w tau, weighted least squares (weights (runs, 4))."""
    y = (1.0 / H - 1.0).imag
    num = np.sum(w * omegas[:, None] * y, axis=0)
    den = np.sum(w * omegas[:, None] ** 2, axis=0)
    return np.maximum(num / np.maximum(den, 1e-30), 0.0)


def fit_delay(omegas: np.ndarray, H: np.ndarray, w: np.ndarray, d_max: float = 0.2) -> float:
    """d >= 0 minimising sum w |H - exp(-i w d)|^2 (coarse scan, then a fine one: no phase wrapping issue)."""
    def cost(d):
        return float(np.sum(w * np.abs(H - np.exp(-1j * omegas[:, None] * d)) ** 2))

    ds = np.linspace(0.0, d_max, 801)
    c = [cost(d) for d in ds]
    d0 = ds[int(np.argmin(c))]
    fine = np.linspace(max(0.0, d0 - d_max / 800), d0 + d_max / 800, 41)
    return float(fine[int(np.argmin([cost(d) for d in fine]))])


def plate_from_joints(c: np.ndarray, gx: np.ndarray) -> Plate:
    """Plate motion from complex joint amplitudes: X = gx . c (linearised FK at the nominal pose), Theta = c4."""
    cx = complex(np.dot(gx, c))
    cth = complex(c[3])
    xph = math.degrees(np.angle(cx / (-cth))) if abs(cx) > 1e-9 else 0.0
    return Plate(math.degrees(abs(cth)), abs(cx) * 1e3, xph)


def x_gradient(arm) -> np.ndarray:
    """dX/dq (4,) at the nominal pose (numerical; X depends on joint1, joint2)."""
    from peel_ros.core.arm.kinematics import nominal_q, plate_xtheta

    q0 = nominal_q(arm)
    g = np.zeros(4)
    for j in range(3):
        dq = np.zeros(4)
        dq[j] = 1e-6
        g[j] = (plate_xtheta(arm, q0 + dq)[0] - plate_xtheta(arm, q0 - dq)[0]) / 2e-6
    return g


# ---- sensing ---------------------------------------------------------------------------------------------------

def fit_camera_delay(omegas: np.ndarray, C_obs: np.ndarray, C_ref: np.ndarray, w: np.ndarray,
                     d_max: float = 0.15) -> float:
    """d >= 0 minimising sum w |C_obs - C_ref exp(-i w d)|^2 (C: (runs, k) complex)."""
    def cost(d):
        return float(np.sum(w * np.abs(C_obs - C_ref * np.exp(-1j * omegas[:, None] * d)) ** 2))

    ds = np.linspace(0.0, d_max, 601)
    c = [cost(d) for d in ds]
    d0 = ds[int(np.argmin(c))]
    fine = np.linspace(max(0.0, d0 - d_max / 600), d0 + d_max / 600, 41)
    return float(fine[int(np.argmin([cost(d) for d in fine]))])


class CamFit(float):
    """A fitted camera: the delay d (s; the float value, so it reads as the old latency) and the SD sigma (s) of
    the frame times' jitter. The observed cycle motion is the true one times exp(-i w d) exp(-(w sigma)^2 / 2)
    (a Gaussian timing error averages the fundamental down; the frame rate itself is in the vision's stamps,
    at which the simulator is sampled)."""

    def __new__(cls, d: float, sigma: float = 0.0):
        o = float.__new__(cls, d)
        o.sigma = float(sigma)
        return o

    def __reduce__(self):
        return (CamFit, (float(self), self.sigma))


def camera_H(omega: float, d) -> complex:
    s = getattr(d, "sigma", 0.0)
    return complex(np.exp(-1j * omega * float(d)) * math.exp(-0.5 * (omega * s) ** 2))


JITTER_MAX_S = 0.02   # 20 ms SD: beyond a frame period at 60 Hz, a camera that bad would be noticed
# the stamp may also be EARLY against the mean capture time: a frame stamped at the start of its exposure or of
# its readout (a rolling shutter reads the rows over 10-30 ms) is early by half the exposure plus half the
# readout, up to ~30 ms at 30 fps; so the fitted offset d spans -30 ms (early) to +150 ms (late)
CAMERA_OFFSET_MIN_S = -0.03


def fit_camera(omegas: np.ndarray, C_obs: np.ndarray, C_ref: np.ndarray, w: np.ndarray, jitter: bool,
               d_max: float = 0.15) -> CamFit:
    """(d, sigma) minimising sum w |C_obs - C_ref camera_H|^2 on a grid (d from CAMERA_OFFSET_MIN_S to d_max in
    0.25 ms steps then fine; sigma 0-20 ms)."""
    sig = np.linspace(0.0, JITTER_MAX_S, 41) if jitter else np.zeros(1)
    om = np.asarray(omegas, float)[:, None]

    def best(ds, ss):
        """The grid point (d, s) of least cost (the first in d, then s, of equal ones), the grid evaluated in
        blocks of d at once."""
        att = np.exp(-0.5 * (om[None] * ss[:, None, None]) ** 2)                      # (S, R, 1)
        lo = (math.inf, 0.0, 0.0)
        for a in range(0, len(ds), 64):
            rot = C_ref[None] * np.exp(-1j * om[None] * ds[a:a + 64, None, None])      # (D, R, k)
            cost = np.sum(w * np.abs(C_obs - rot[:, None] * att[None]) ** 2, axis=(2, 3))  # (D, S)
            i, j = np.unravel_index(int(np.argmin(cost)), cost.shape)
            if cost[i, j] < lo[0]:
                lo = (float(cost[i, j]), float(ds[a + i]), float(ss[j]))
        return lo[1], lo[2]

    d_min = CAMERA_OFFSET_MIN_S
    ds = np.linspace(d_min, d_max, int(round((d_max - d_min) / 2.5e-4)) + 1)
    d0, s0 = best(ds, sig)
    fine_d = np.linspace(max(d_min, d0 - 2.5e-4), d0 + 2.5e-4, 21)
    fine_s = np.linspace(max(0.0, s0 - JITTER_MAX_S / 40), min(JITTER_MAX_S, s0 + JITTER_MAX_S / 40), 9) if jitter \
        else np.zeros(1)
    d1, s1 = best(fine_d, fine_s)
    return CamFit(d1, s1)
