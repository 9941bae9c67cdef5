"""Physical parameters of the object, the plate motion and the simulation numerics.

Field names carry the paper's names and their (non-SI) units; the ``*_si`` properties give
SI values for the physics. Defaults are the paper's values (section V-B and VI):

- cheese: r = 40 mm, d = 2.5 mm, M = 13.6 g, 52 tiles of l = 10 mm;
  k_b = 2.72e-3 N mm/deg, c_b = 4.23e-6 N mm/(deg/s), k_c = 0.79 N/mm, c_c = 4.9e-4 N/(mm/s);
  mu_s = 0.75, mu_k = 0.4; k_contact = 11.86 N/mm^2.2, c_contact = 7.65e-3 N/(mm/s).

Interpretation of the contact law (eq. 1), stated once here: f = k_contact a^2.2 + c_contact da/dt with
a in mm and f in N, i.e. k_contact in N/mm^2.2 and c_contact in N/(mm/s). In SI:
k = 11.86 * 1000**2.2 N/m^2.2, c = 7.65 N/(m/s). The force is clamped at f >= 0 (no adhesion).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from peel_ros.config import ConfigError, check, check_positive, config_dir, from_dict, load_yaml

DEG = math.pi / 180.0
G = 9.81
SHEET_BACKENDS = ("kernel", "bullet")
CONTACT_POINTS = ("lowest_point", "node", "corners")


@dataclass(frozen=True)
class ObjectConfig:
    """The sheet-like object (paper section IV-VI). Viscoelastic parameters in the paper's units."""

    name: str = "cheese"
    radius_mm: float = 40.0
    thickness_mm: float = 2.5
    mass_g: float = 13.6
    tile_mm: float = 10.0
    # bending joint (Kelvin-Voigt), per joint unit
    k_b_nmm_per_deg: float = 2.72e-3
    c_b_nmm_s_per_deg: float = 4.23e-6
    # compression/tension joint (Kelvin-Voigt), per joint unit
    k_c_n_per_mm: float = 0.79
    c_c_n_s_per_mm: float = 4.9e-4
    # plate contact, eq. (1)-(2)
    k_contact_n_per_mm_pow: float = 11.86
    contact_exponent: float = 2.2
    c_contact_n_s_per_mm: float = 7.65e-3
    mu_s: float = 0.75
    mu_k: float = 0.4
    # multiply k_b by this factor (used for the omega_n variants of Fig. 13 and the rigid disk)
    bending_stiffness_scale: float = 1.0
    # "rigid" relative motions of the joint unit (shear, yaw): stiffness as a multiple of k_c / of k_b
    # scale. They are not in the paper (there they are kinematic constraints); shown not to matter
    # in test_physics.py::test_rigid_directions_do_not_matter.
    shear_stiffness_factor: float = 10.0
    # damping of those stiff directions as a fraction of the critical damping of one tile on that spring
    # (numerical, keeps their fast oscillation from ringing; the tiles' rotational inertia is tiny, so a
    # multiple of c_c would be far beyond explicit stability)
    shear_damping_ratio: float = 0.03
    # an asymmetric mark on the top face (tile grid indices (ix, iy) around the centre), for vision
    mark_tiles: tuple[tuple[int, int], ...] = ((1, 0), (2, 0), (3, 0), (1, 1))

    def __post_init__(self) -> None:
        check_positive(self, "radius_mm", "thickness_mm", "mass_g", "tile_mm", "k_b_nmm_per_deg",
                       "k_c_n_per_mm", "k_contact_n_per_mm_pow", "contact_exponent",
                       "bending_stiffness_scale", "shear_stiffness_factor")
        check_positive(self, "shear_damping_ratio", allow_zero=True)
        check_positive(self, "c_b_nmm_s_per_deg", "c_c_n_s_per_mm", "c_contact_n_s_per_mm", "mu_s", "mu_k",
                       allow_zero=True)
        check(self.mu_k <= self.mu_s, "ObjectConfig.mu_k", f"kinetic friction {self.mu_k} exceeds static {self.mu_s}")
        check(self.radius_mm >= self.tile_mm * 0.7072, "ObjectConfig.radius_mm",
              f"{self.radius_mm} mm holds no {self.tile_mm} mm tile (needs >= tile_mm / sqrt(2))")

    # ---- SI views -------------------------------------------------------------------------------------
    @property
    def k_b_si(self) -> float:
        """Bending stiffness, N m / rad."""
        return self.k_b_nmm_per_deg * 1e-3 / DEG * self.bending_stiffness_scale

    @property
    def c_b_si(self) -> float:
        """Bending viscosity, N m s / rad."""
        return self.c_b_nmm_s_per_deg * 1e-3 / DEG

    @property
    def k_c_si(self) -> float:
        return self.k_c_n_per_mm * 1e3

    @property
    def c_c_si(self) -> float:
        return self.c_c_n_s_per_mm * 1e3

    @property
    def k_contact_si(self) -> float:
        """N / m^exponent (a in m)."""
        return self.k_contact_n_per_mm_pow * 1000.0 ** self.contact_exponent

    @property
    def c_contact_si(self) -> float:
        return self.c_contact_n_s_per_mm * 1e3

    @property
    def tile_m(self) -> float:
        return self.tile_mm * 1e-3

    @property
    def thickness_m(self) -> float:
        return self.thickness_mm * 1e-3

    @property
    def mass_kg(self) -> float:
        return self.mass_g * 1e-3

    def with_omega_n(self, omega_n_base: float, omega_n_target: float) -> "ObjectConfig":
        """Scale the bending elasticity so omega_n -> target (omega_n ~ sqrt(k_b); same mass, Fig. 13)."""
        check(omega_n_target > 0, "omega_n_target", "must be > 0")
        s = self.bending_stiffness_scale * (omega_n_target / omega_n_base) ** 2
        return replace(self, bending_stiffness_scale=s, name=f"{self.name}_wn{omega_n_target / math.pi:g}pi")


@dataclass(frozen=True)
class PlateMotion:
    """Plate motion, eqs. (10)-(11): Theta(t) = -A_p sin(w_p t), X(t) = B_p sin(w_p t)."""

    amplitude_deg: float = 12.0          # A_p
    linear_amplitude_mm: float = 3.0     # B_p
    omega_p_rad_s: float = 24.0 * math.pi  # w_p (paper Fig. 9: w_p/w_n = 2.4 with w_n = 10 pi)
    ramp_s: float = 0.2                  # amplitude ramp-in (cosine); the paper does not state one
    phase_rad: float = 0.0               # start phase (perturbed starts)

    def __post_init__(self) -> None:
        check_positive(self, "omega_p_rad_s")
        check_positive(self, "amplitude_deg", "linear_amplitude_mm", "ramp_s", allow_zero=True)
        check(self.amplitude_deg < 90.0, "PlateMotion.amplitude_deg", "must be < 90 deg")

    @property
    def frequency_hz(self) -> float:
        return self.omega_p_rad_s / (2 * math.pi)

    @property
    def angular_acceleration_rad_s2(self) -> float:
        """A_p w_p^2 (Fig. 13)."""
        return self.amplitude_deg * DEG * self.omega_p_rad_s ** 2


@dataclass(frozen=True)
class SimConfig:
    """Numerics of the sheet integrator and what a run measures."""

    dt_s: float = 2.0e-5                 # sheet substep
    output_dt_s: float = 1.0e-3          # sample period of recorded state (integer multiple of dt_s)
    duration_s: float = 3.0
    settle_s: float = 1.0                # omega_B is the mean over [settle_s, duration_s]
    gravity_m_s2: float = G
    plate_size_mm: float = 100.0
    # below this slip speed a sliding node's kinetic friction opposes the net force instead of the (ill-defined)
    # slip direction
    stick_velocity_m_s: float = 1.0e-4
    # where eq. (1)'s overlap a is measured and where its force acts (docs/physics.md, "At and above the peak"):
    # "node" (default): a = the link's lower surface under the node, force at the node (paper IV: "the contact
    #   force applied to the node"); conservative;
    # "corners": each of the tile's 4 lower corners carries k/4, c/4 of eq. (1), force at the corner (with its
    #   torque); conservative; a variant (the force is no longer applied to the node);
    # "lowest_point": a at the tile's lowest corner, force at the node without the torque that pairs with it:
    #   NOT conservative (a tile turning while it touches gains energy); kept as a documented variant only.
    contact_point: str = "node"
    # the normal force f of eq. (2)'s mu f: "total" (eq. (1) whole, elastic + damping: the paper) or "elastic"
    # (k a^2.2 only, a variant: landings then transmit no damping-sized friction impulse)
    friction_normal: str = "total"
    # the sheet's integrator: "kernel" (the compiled loop, peel_ros.core.physics.sheet.SheetSim) or "bullet" (every tile a
    # PyBullet body integrated by Bullet under the same laws, peel_ros.sim.bullet_sheet; ~50-60x slower)
    sheet_backend: str = "kernel"
    # failure criteria (paper VI): centre slips more than this, or the object turns over
    failure_slip_mm: float = 10.0
    stop_on_failure: bool = True
    # initial-condition perturbation for seeded starts
    perturb_position_mm: float = 0.5
    perturb_yaw_deg: float = 2.0
    seed: int = 0

    def __post_init__(self) -> None:
        check_positive(self, "dt_s", "output_dt_s", "duration_s", "plate_size_mm", "failure_slip_mm")
        check_positive(self, "settle_s", "gravity_m_s2", "stick_velocity_m_s",
                       "perturb_position_mm", "perturb_yaw_deg", allow_zero=True)
        n = self.output_dt_s / self.dt_s
        check(abs(n - round(n)) < 1e-6 and round(n) >= 1, "SimConfig.output_dt_s",
              f"must be an integer multiple of dt_s ({self.dt_s}), got ratio {n:.4f}")
        check(self.settle_s < self.duration_s, "SimConfig.settle_s", "must be shorter than duration_s")
        check(self.seed >= 0, "SimConfig.seed", "must be >= 0")
        check(self.contact_point in CONTACT_POINTS, "SimConfig.contact_point",
              f"must be one of {', '.join(CONTACT_POINTS)}, got {self.contact_point!r}")
        check(self.friction_normal in ("total", "elastic"), "SimConfig.friction_normal",
              f"must be 'total' or 'elastic', got {self.friction_normal!r}")
        check(self.sheet_backend in SHEET_BACKENDS, "SimConfig.sheet_backend",
              f"must be one of {', '.join(SHEET_BACKENDS)}, got {self.sheet_backend!r}")

    @property
    def substeps(self) -> int:
        return int(round(self.output_dt_s / self.dt_s))


@dataclass(frozen=True)
class PlateResidual:
    """A measured plate's motion beyond the sinusoid of eqs. (10)-(11): rows (Theta (rad), Theta', Theta'',
    X (m), X', X'') every dt_s from t = 0 of the simulation, added to the sinusoid (0 outside the rows).
    A real servo that steps, holds or rings moves the plate so; the object then feels it."""

    dt_s: float
    rows: tuple      # tuple of 6-tuples of float

    def __post_init__(self) -> None:
        check(math.isfinite(self.dt_s) and self.dt_s > 0, "PlateResidual.dt_s", f"must be > 0, got {self.dt_s}")
        check(len(self.rows) >= 2 and all(len(r) == 6 and all(math.isfinite(v) for v in r) for r in self.rows),
              "PlateResidual.rows", "must be >= 2 rows of 6 finite numbers")

    @property
    def digest(self) -> str:
        import hashlib
        import struct
        return hashlib.sha1(struct.pack(f"<{1 + 6 * len(self.rows)}d", self.dt_s,
                                        *(v for r in self.rows for v in r))).hexdigest()[:16]


@dataclass(frozen=True)
class SheetEffects:
    """Switchable additions to the paper's model (the sim-to-real gap library). All 0 = the paper.

    adhesion_n: max pull per tile node while in contact; air drag on each tile along its normal,
    -(drag_lin + drag_quad |v_n|) v_n; viscous friction adds viscous_n_s_per_m * slip speed to kinetic friction;
    stribeck_velocity_m_s > 0 makes kinetic friction fall from mu_s to mu_k over that speed;
    x_phase_deg shifts X(t) against Theta(t) (actuation effects on the ideal sinusoid); lateral_amplitude_m
    moves the plate along Y too, Y(t) = lateral_amplitude_m sin(omega_p t + lateral_phase_deg), in phase with
    -Theta(t) at phase 0 (a lateral sway of the bar; the paper's plate has no Y motion)."""

    adhesion_n: float = 0.0
    drag_lin_n_s_per_m: float = 0.0
    drag_quad_n_s2_per_m2: float = 0.0
    viscous_n_s_per_m: float = 0.0
    stribeck_velocity_m_s: float = 0.0
    x_phase_deg: float = 0.0
    adhesion_range_m: float = 0.0   # > 0: the adhesion pull reaches beyond contact, decaying as exp(-gap / range)
    # True: the pull acts on a touching node as a force of its own, so the contact carries weight + pull and
    # friction grows with it (Derjaguin, F = mu (N + A)); False: it only lets the contact pull (a tensile cap)
    adhesion_load: bool = False
    # squeeze film: -film_c exp(-gap / film_range) v_n on each tile's plate-relative normal velocity (N s/m per tile)
    film_n_s_per_m: float = 0.0
    film_range_m: float = 1.0e-4
    lateral_amplitude_m: float = 0.0
    lateral_phase_deg: float = 0.0

    def __post_init__(self) -> None:
        check_positive(self, "adhesion_n", "drag_lin_n_s_per_m", "drag_quad_n_s2_per_m2", "viscous_n_s_per_m",
                       "stribeck_velocity_m_s", "adhesion_range_m", "film_n_s_per_m", "lateral_amplitude_m",
                       allow_zero=True)
        check_positive(self, "film_range_m")
        check(math.isfinite(self.lateral_phase_deg), "SheetEffects.lateral_phase_deg",
              f"must be finite, got {self.lateral_phase_deg}")


OBJECT_VARIANTS = ("cheese", "pancake", "rigid")


def object_path(name: str) -> Path:
    return config_dir() / "objects" / f"{name}.yaml"


def load_object(name_or_path: str) -> ObjectConfig:
    """An object by variant name (cheese, pancake, rigid) or a YAML path (e.g. written by ``peel estimate``)."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml"):
        return load_yaml(ObjectConfig, p)
    if name_or_path not in OBJECT_VARIANTS:
        raise ConfigError(f"--object: unknown variant {name_or_path!r}; choose one of {', '.join(OBJECT_VARIANTS)} "
                          f"or give a YAML file")
    return load_yaml(ObjectConfig, object_path(name_or_path))


def load_sim(path: str | None = None, **overrides) -> SimConfig:
    base = load_yaml(SimConfig, path or (config_dir() / "sim.yaml"))
    return replace(base, **overrides) if overrides else base


__all__ = ["ObjectConfig", "PlateMotion", "SimConfig", "SheetEffects", "ConfigError", "load_object", "load_sim", "from_dict",
           "DEG", "G", "OBJECT_VARIANTS", "SHEET_BACKENDS"]
