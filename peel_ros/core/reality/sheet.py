"""The reality's sheet simulator: parameters from the typed object config, the initial state, the run over a
sampled plate trajectory, and the object's pose (Kabsch fit of the layout onto the recorded tile centres)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from peel_ros.core.physics.layout import tile_grid_indices, tile_layout
from peel_ros.core.physics.params import DEG, ObjectConfig
from peel_ros.core.reality import kernel as K


@dataclass(frozen=True)
class RealityNumerics:
    """Discretisation of the reality (deliberately not the nominal simulator's)."""

    dt_s: float = 2.5e-5
    record_dt_s: float = 1.0e-3
    stick_frequency_hz: float = 400.0     # bristle: k_t from sqrt(4 k_t / m) = 2 pi f (4 points per tile)
    stick_damping_ratio: float = 0.7
    plate_size_mm: float = 100.0
    gravity_m_s2: float = 9.81
    perturb_position_mm: float = 0.5      # seeded start: the real object is never placed exactly
    perturb_yaw_deg: float = 2.0


@dataclass(frozen=True)
class ContactForms:
    """The reality's contact-side effects, and the one sheet property ObjectConfig has no field for (see
    reality.effects for the ranges and their reasons)."""

    adhesion: str = "none"                # none | exp_decay | break_off | meniscus | power_law | dwell | rate |
                                          # patch | pressure | cohesive | triboelectric | stefan | yield_bridge |
                                          # wiped_film | wetting (the uptake time in adhesion_tau_s, the
                                          # drying time in adhesion_dry_s) | pendular | bell (kinetic bonds:
                                          # adhesion_len_m the stretch at which full bonds pull adhesion_n) |
                                          # edge (a meniscus along the sheet's edge: adhesion_n per exposed tile
                                          # edge, adhesion_len_m its reach) | pinned (a capillary bridge with a
                                          # pinned contact line: adhesion_n its receding pull, adhesion_len_m its
                                          # rupture gap) | sheet_patch (a sticky smear on the sheet's underside:
                                          # adhesion_n per tile of the smear, adhesion_len_m its reach)
    adhesion_n: float = 0.0               # pull per tile at contact (N; dwell: of a fully aged bond; rate: at rest)
    adhesion_len_m: float = 0.0           # decay length (exp_decay) or break-off distance (break_off, dwell, rate)
    adhesion_tau_s: float = 0.0           # dwell: the bond's aging time constant
    adhesion_v0_m_s: float = 0.0          # rate: the separating speed at which the pull has doubled
    adhesion_exp: float = 0.0             # rate: the exponent n of F0 (1 + (u / v0)^n)
    adhesion_patch_m: tuple = (0.0, 0.0, 0.0)   # patch: the film's disc (centre x, y, radius; plate frame, m)
    adhesion_nsat_n: float = 0.0          # pressure: the peak contact force per tile at which the pull is full (N)
    adhesion_peak_m: float = 0.0          # cohesive: the gap of the peak pull (the rupture gap in adhesion_len_m)
    adhesion_slip_m: float = 0.0          # triboelectric: the slip path that charges a point (the leak time in
                                          # adhesion_tau_s, the pull's decay length in adhesion_len_m)
    friction: str = "coulomb"             # coulomb | stribeck_lorentz | log_strengthening | load_dependent |
                                          # stribeck_exp | anisotropic | dahl | slip_weakening | grain |
                                          # wet_film | ratchet | rate_state (a: the direct effect's a,
                                          # b: the memory length D_c (m)) | elliptic (a: the ellipse's
                                          # a, b: its axis' angle to the plate's x, rad) | area_lag
                                          # (a: the contact area's creep time, s, b: its creeping share) |
                                          # nap (a: the asymmetry, b: the nap's angle to the tile's x, rad) |
                                          # plough | derjaguin (a: the adhesive load over a point's resting load) |
                                          # hysteresis (a: the peak's rise of mu_k, b: its slip speed (m/s), the
                                          # width in friction_width_dec) | hersey (mixed lubrication: a the share
                                          # of mu_k the film takes, b its transition slip speed (m/s) at a point's
                                          # resting load)
    friction_a: float = 0.0               # v_s (m/s) | beta | gamma | v_s (m/s) | a (cos 2 phi amplitude; grain: of
                                          # cos 2 psi, psi to the tile's own x) |
                                          # dahl: the pre-sliding length F_c / sigma0 at a tile's resting load (m)
    friction_b: float = 0.0               # - | v_ref (m/s) | N0 (N, set from the tile's weight) | delta
                                          # slip_weakening: a the fall of mu, b the slip path D_c (m)
    friction_heal_s: float = 0.0          # slip_weakening: the film's healing time while a point sticks
    friction_film_n_s_per_m: float = 0.0  # wet_film: the film's viscous shear coefficient per tile (N s/m)
    squeeze_c_n_s_per_m: float = 0.0      # squeeze-film air between sheet and plate, c at h_ref
    squeeze_href_m: float = 2e-4
    squeeze_hmin_m: float = 5e-5
    bending_anisotropy: float = 0.0       # k_b, c_b x (1 + a) between x-neighbours, x (1 - a) between y-neighbours
    bending_rest_rad: float = 0.0         # every bending joint's rest angle (a warped sheet: > 0 dome, < 0 bowl)
    torn_tiles: int = 0                   # a torn sheet: this many tiles missing, those nearest the rim point
    torn_angle_rad: float = 0.0           # at this angle (sheet frame) beyond the layout's outer radius
    placement_m: tuple = (0.0, 0.0)       # the sheet laid this far off the plate's centre (plate frame, m)
    adhesion_c_n_s_per_m: float = 0.0     # stefan: the film's viscous pull coefficient per tile at contact (N s/m)
    adhesion_film_m: float = 0.0          # stefan: the film's thickness h_f (the bridge's rupture gap in
                                          # adhesion_len_m)
    friction_age_s: float = 1.0           # rate_state: the age at which a contact's static friction reaches mu_s
    friction_v0_m_s: float = 1e-3         # rate_state: the direct effect's reference slip speed
    plate_curvature_per_m: float = 0.0    # the plate's top surface z = k (x^2 + y^2) / 2 (> 0 dished, < 0 domed)
    bending_skin: float = 0.0             # k_b x (1 + a) bent rim-down, x (1 - a) rim-up (a skin on one face)
    adhesion_make_n: float = 0.0          # yield_bridge: the contact force per tile that makes a bridge (N)
    slots_m: tuple = (0.0, 0.0, 0.0)      # a slotted plate: slot width, pitch, offset (of the pitch's fraction)
    oval: tuple = (1.0, 0.0)              # an oval sheet: the layout cut to an ellipse of this aspect (< 1), its
                                          # short axis at this angle (sheet frame, rad)
    ring_hole: float = 0.0                # a ring sheet: the tiles within this share of the outer radius missing
    adhesion_dry_s: float = 0.0           # wetting: the wet underside's drying time while lifted
    mass_gradient: tuple = (0.0, 0.0)     # a lopsided sheet: each tile's mass x (1 + g d / d_max), d its centre's
                                          # distance from the layout's centre along the angle (sheet frame, rad)
    adhesion_volume_m: float = 0.0        # pendular: the bridge's volume length sqrt(V / (pi R)) (its rupture gap
                                          # in adhesion_len_m)
    flour_disc_m: tuple = (0.0, 0.0, 0.0)  # a floured disc of the plate: centre x, y, radius (plate frame, m)
    flour_factor: float = 1.0             # mu_s, mu_k x this over the floured disc
    adhesion_beta_m: float = 0.0          # bell: the stretch over which the bonds' rupture rate grows e-fold
    adhesion_k0_per_s: float = 0.0        # bell: the rupture rate of an unstretched bond
    adhesion_kon_per_s: float = 0.0       # bell: the bonding rate of a touching point
    crack: tuple = (0.0, 0.0, 0.0)        # a cracked sheet: the crack's length over the layout's diameter, the angle
                                          # of its rim end and its offset across (sheet frame, rad, m)
    friction_width_dec: float = 0.0       # hysteresis: the bell's width in decades of the slip speed
    crust: float = 0.0                    # a crusted sheet: its rim tiles (1 + this) x as thick as the others
    adhesion_pin_m: float = 0.0           # pinned: the separation over which the contact line turns from advancing
                                          # to receding
    adhesion_advancing: float = 1.0       # pinned: the advancing pull over the receding, cos theta_a / cos theta_r
    bending_yield_rad: float = 0.0        # a plastic sheet: each bending joint yields beyond this elastic angle
                                          # (its yield moment over k_b), taking a set (0: elastic)
    sheet_patch_m: tuple = (0.0, 0.0, 0.0)  # sheet_patch adhesion: the smear's disc on the sheet (centre x, y about
                                          # the layout's centre, radius; sheet frame, m)
    oil_patch_m: tuple = (0.0, 0.0, 0.0)  # an oily patch of the sheet's underside (centre x, y about the layout's
                                          # centre, radius; sheet frame, m): its tiles' mu_s, mu_k x oil_factor
    oil_factor: float = 1.0
    topping: tuple = (0.0, 0.0, 0.0, 0.0)  # a topping on the sheet: its mass (kg) spread evenly over the tiles within
                                          # a disc (centre x, y about the layout's centre, radius; sheet frame, m)


ADHESION_MODES = {"none": 0, "exp_decay": 1, "break_off": 2, "meniscus": 3, "power_law": 4, "dwell": 5, "rate": 6,
                  "patch": 7, "pressure": 8, "cohesive": 9, "triboelectric": 10, "stefan": 11,
                  "yield_bridge": 12, "wiped_film": 13, "wetting": 14, "pendular": 15, "bell": 16, "edge": 17,
                  "pinned": 18, "sheet_patch": 19}
FRICTION_MODES = {"coulomb": 0, "stribeck_lorentz": 1, "log_strengthening": 2, "load_dependent": 3,
                  "stribeck_exp": 4, "anisotropic": 5, "dahl": 6, "slip_weakening": 7,
                  "grain": 8, "wet_film": 9, "ratchet": 10, "rate_state": 11,
                  "elliptic": 12, "area_lag": 13, "nap": 14, "plough": 15, "derjaguin": 16, "hysteresis": 17,
                  "hersey": 18}
# the adhesion forms that keep a state per contact point in the memory slip weakening uses too
MEMORY_ADHESIONS = ("dwell", "pressure", "cohesive", "triboelectric", "stefan", "yield_bridge", "wiped_film",
                    "wetting", "pendular", "bell", "pinned")
# the frictions that keep a state per contact point there
MEMORY_FRICTIONS = ("slip_weakening", "rate_state", "area_lag")


def reality_params(obj: ObjectConfig, num: RealityNumerics, cf: ContactForms | None = None) -> np.ndarray:
    cf = cf or ContactForms()
    n = len(tile_grid_indices(obj))
    m = obj.mass_kg / n
    l, d = obj.tile_m, obj.thickness_m
    p = np.zeros(K.R_NPARAM)
    p[K.R_M] = m
    p[K.R_I0] = p[K.R_I1] = m * (l * l + d * d) / 12.0
    p[K.R_I2] = m * 2 * l * l / 12.0
    p[K.R_KC], p[K.R_CC] = obj.k_c_si, obj.c_c_si
    p[K.R_KSH] = obj.shear_stiffness_factor * obj.k_c_si
    p[K.R_CSH] = 2.0 * obj.shear_damping_ratio * math.sqrt(p[K.R_KSH] * m)
    p[K.R_KB], p[K.R_CB] = obj.k_b_si, obj.c_b_si
    p[K.R_KYAW] = p[K.R_KSH] * (l / 2) ** 2
    p[K.R_CYAW] = p[K.R_CSH] * (l / 2) ** 2
    p[K.R_KCON], p[K.R_CCON], p[K.R_EXP] = obj.k_contact_si, obj.c_contact_si, obj.contact_exponent
    p[K.R_MUS], p[K.R_MUK] = obj.mu_s, obj.mu_k
    wt = 2 * math.pi * num.stick_frequency_hz
    p[K.R_KT] = m * wt * wt / 4.0
    p[K.R_CT] = 2.0 * num.stick_damping_ratio * math.sqrt(4.0 * p[K.R_KT] * m) / 4.0
    p[K.R_HALF_D], p[K.R_HALF_L] = d / 2, l / 2
    p[K.R_GAUSS] = l / (2.0 * math.sqrt(3.0))
    p[K.R_HALF_PLATE] = num.plate_size_mm * 1e-3 / 2
    p[K.R_G] = num.gravity_m_s2
    p[K.R_ADH_MODE] = ADHESION_MODES[cf.adhesion]
    p[K.R_ADH_F], p[K.R_ADH_LEN] = cf.adhesion_n, cf.adhesion_len_m
    p[K.R_FRIC_MODE] = FRICTION_MODES[cf.friction]
    p[K.R_FRIC_A] = cf.friction_a
    p[K.R_FRIC_B] = cf.friction_b if cf.friction != "load_dependent" else m * num.gravity_m_s2 / 4.0
    p[K.R_SQ_C], p[K.R_SQ_HREF], p[K.R_SQ_HMIN] = cf.squeeze_c_n_s_per_m, cf.squeeze_href_m, cf.squeeze_hmin_m
    if cf.adhesion == "dwell" and not cf.adhesion_tau_s > 0:
        raise ValueError(f"dwell adhesion needs a positive aging time, got {cf.adhesion_tau_s}")
    p[K.R_ADH_TAU], p[K.R_DT] = cf.adhesion_tau_s, num.dt_s
    if not -1.0 < cf.bending_anisotropy < 1.0:
        raise ValueError(f"bending anisotropy {cf.bending_anisotropy} must be within (-1, 1)")
    p[K.R_KB_ANISO] = cf.bending_anisotropy
    if cf.adhesion == "rate" and not (cf.adhesion_v0_m_s > 0 and cf.adhesion_exp > 0):
        raise ValueError(f"rate adhesion needs v0 > 0 and n > 0, got {cf.adhesion_v0_m_s}, {cf.adhesion_exp}")
    p[K.R_ADH_V0], p[K.R_ADH_EXP] = cf.adhesion_v0_m_s, cf.adhesion_exp
    if cf.friction == "dahl":
        # sigma0 per contact point from the pre-sliding length at a tile's resting load (a quarter of its weight
        # at each point, F_c = mu_k of it); sigma1 damps the bristle-and-tile mode as the regularised law's spring
        if not cf.friction_a > 0:
            raise ValueError(f"Dahl friction needs a positive pre-sliding length, got {cf.friction_a}")
        s0 = obj.mu_k * m * num.gravity_m_s2 / 4.0 / cf.friction_a
        p[K.R_FRIC_A] = s0
        p[K.R_FRIC_B] = 2.0 * num.stick_damping_ratio * math.sqrt(4.0 * s0 * m) / 4.0
    p[K.R_KB_REST] = cf.bending_rest_rad
    p[K.R_PATCH_X], p[K.R_PATCH_Y], p[K.R_PATCH_R] = cf.adhesion_patch_m
    if cf.friction in MEMORY_FRICTIONS and cf.adhesion in MEMORY_ADHESIONS:
        raise ValueError(f"{cf.friction} friction and the {cf.adhesion} adhesion share the contact points' memory")
    if cf.friction == "slip_weakening":
        if not (0.0 <= cf.friction_a < 1.0 and cf.friction_b > 0 and cf.friction_heal_s > 0):
            raise ValueError(f"slip weakening needs 0 <= a < 1, D_c > 0 and a healing time > 0, got {cf.friction_a}, "
                             f"{cf.friction_b}, {cf.friction_heal_s}")
        p[K.R_FRIC_C] = cf.friction_heal_s
    if cf.friction == "grain" and not -1.0 < cf.friction_a < 1.0:
        raise ValueError(f"the grain's friction anisotropy {cf.friction_a} must be within (-1, 1)")
    if cf.adhesion == "pressure":
        if not cf.adhesion_nsat_n > 0:
            raise ValueError(f"pressure-sensitive adhesion needs a positive saturation load, got {cf.adhesion_nsat_n}")
        p[K.R_ADH_NSAT] = cf.adhesion_nsat_n
    if cf.adhesion == "cohesive":
        if not 0.0 < cf.adhesion_peak_m < cf.adhesion_len_m:
            raise ValueError(f"a cohesive zone needs 0 < h_peak < h_rupture, got {cf.adhesion_peak_m}, "
                             f"{cf.adhesion_len_m}")
        p[K.R_ADH_PEAK] = cf.adhesion_peak_m
    if cf.friction == "wet_film":
        if not cf.friction_film_n_s_per_m >= 0:
            raise ValueError(f"a wet film needs a shear coefficient >= 0, got {cf.friction_film_n_s_per_m}")
        p[K.R_FRIC_D] = cf.friction_film_n_s_per_m
    if cf.adhesion == "triboelectric":
        if not (cf.adhesion_slip_m > 0 and cf.adhesion_tau_s > 0 and cf.adhesion_len_m > 0):
            raise ValueError(f"triboelectric adhesion needs a positive charging path, leak time and decay length, got "
                             f"{cf.adhesion_slip_m}, {cf.adhesion_tau_s}, {cf.adhesion_len_m}")
        p[K.R_ADH_SLIP] = cf.adhesion_slip_m
    if cf.friction == "ratchet" and not -1.0 < cf.friction_a < 1.0:
        raise ValueError(f"the ratchet's friction asymmetry {cf.friction_a} must be within (-1, 1)")
    if cf.adhesion == "stefan":
        if not (cf.adhesion_c_n_s_per_m > 0 and 0 < cf.adhesion_film_m < cf.adhesion_len_m):
            raise ValueError(f"Stefan adhesion needs c > 0 and 0 < h_f < the rupture gap, got "
                             f"{cf.adhesion_c_n_s_per_m}, {cf.adhesion_film_m}, {cf.adhesion_len_m}")
        p[K.R_ADH_C], p[K.R_ADH_HF] = cf.adhesion_c_n_s_per_m, cf.adhesion_film_m
    if cf.friction == "rate_state":
        # b from the age at which a contact's static friction reaches mu_s (the breakaway after a rest)
        if not (cf.friction_a >= 0 and cf.friction_b > 0 and cf.friction_age_s > 0 and cf.friction_v0_m_s > 0):
            raise ValueError(f"rate and state friction needs a >= 0, D_c > 0, an age > 0 and v0 > 0, got "
                             f"{cf.friction_a}, {cf.friction_b}, {cf.friction_age_s}, {cf.friction_v0_m_s}")
        th0 = cf.friction_b / cf.friction_v0_m_s
        p[K.R_FRIC_B] = (obj.mu_s - obj.mu_k) / math.log(1.0 + cf.friction_age_s / th0)
        p[K.R_RS_DC], p[K.R_RS_TH0] = cf.friction_b, th0
    p[K.R_PLATE_CURV] = cf.plate_curvature_per_m
    if not -1.0 < cf.bending_skin < 1.0:
        raise ValueError(f"the skin's bending asymmetry {cf.bending_skin} must be within (-1, 1)")
    p[K.R_KB_SKIN] = cf.bending_skin
    if cf.adhesion == "yield_bridge":
        if not (cf.adhesion_n > 0 and cf.adhesion_make_n > 0 and cf.adhesion_len_m > 0):
            raise ValueError(f"a yield-stress bridge needs a pull, a make force and a break gap > 0, got "
                             f"{cf.adhesion_n}, {cf.adhesion_make_n}, {cf.adhesion_len_m}")
        p[K.R_ADH_MAKE] = cf.adhesion_make_n
    if cf.friction == "elliptic" and not 0.0 <= cf.friction_a < 1.0:
        raise ValueError(f"the friction ellipse's a {cf.friction_a} must be within [0, 1)")
    if cf.adhesion == "wiped_film":
        if not (cf.adhesion_n > 0 and cf.adhesion_slip_m > 0 and cf.adhesion_tau_s > 0 and cf.adhesion_len_m > 0):
            raise ValueError(f"a wiped film needs a pull, a wiping path, a re-wetting time and a break gap > 0, got "
                             f"{cf.adhesion_n}, {cf.adhesion_slip_m}, {cf.adhesion_tau_s}, {cf.adhesion_len_m}")
        p[K.R_ADH_SLIP] = cf.adhesion_slip_m
    if cf.friction == "area_lag" and not (cf.friction_a > 0 and 0.0 <= cf.friction_b <= 1.0):
        raise ValueError(f"the contact area's creep needs a time > 0 and a share within [0, 1], got "
                         f"{cf.friction_a}, {cf.friction_b}")
    if cf.adhesion == "wetting":
        if not (cf.adhesion_n > 0 and cf.adhesion_tau_s > 0 and cf.adhesion_dry_s > 0 and cf.adhesion_len_m > 0):
            raise ValueError(f"a wetting underside needs a pull, an uptake time, a drying time and a break gap > 0, "
                             f"got {cf.adhesion_n}, {cf.adhesion_tau_s}, {cf.adhesion_dry_s}, {cf.adhesion_len_m}")
        p[K.R_ADH_DRY] = cf.adhesion_dry_s
    if cf.friction == "nap" and not -1.0 < cf.friction_a < 1.0:
        raise ValueError(f"the nap's friction asymmetry {cf.friction_a} must be within (-1, 1)")
    if not -1.0 < cf.mass_gradient[0] < 1.0:
        raise ValueError(f"the sheet's mass gradient {cf.mass_gradient[0]} must be within (-1, 1)")
    if not 0.0 <= cf.ring_hole < 0.8:
        raise ValueError(f"the ring's hole {cf.ring_hole} must be within [0, 0.8) of the outer radius")
    if cf.slots_m[0] > 0.0:
        w_, pit, off = cf.slots_m
        if not w_ < pit:
            raise ValueError(f"the slots ({w_} m) must be narrower than their pitch ({pit} m)")
        p[K.R_SLOT_W], p[K.R_SLOT_P], p[K.R_SLOT_O] = w_, pit, off * pit
    if cf.adhesion == "pendular":
        if not (cf.adhesion_n > 0 and cf.adhesion_volume_m > 0 and cf.adhesion_len_m > 0):
            raise ValueError(f"a pendular bridge needs a pull, a volume length and a rupture gap > 0, got "
                             f"{cf.adhesion_n}, {cf.adhesion_volume_m}, {cf.adhesion_len_m}")
        p[K.R_ADH_VOL] = cf.adhesion_volume_m
    if cf.friction == "plough":
        # the ploughing term a at a point's static overlap under a tile's resting load (a quarter of its weight on
        # a quarter of the contact law: the tile's own static overlap)
        if not cf.friction_a >= 0:
            raise ValueError(f"ploughing friction needs a >= 0, got {cf.friction_a}")
        p[K.R_FRIC_B] = (m * num.gravity_m_s2 / obj.k_contact_si) ** (1.0 / obj.contact_exponent)
    if cf.flour_disc_m[2] > 0.0:
        if not 0.0 < cf.flour_factor <= 1.0:
            raise ValueError(f"the flour's friction factor {cf.flour_factor} must be within (0, 1]")
        p[K.R_FLOUR_X], p[K.R_FLOUR_Y], p[K.R_FLOUR_R] = cf.flour_disc_m
        p[K.R_FLOUR_K] = cf.flour_factor
    if cf.adhesion == "bell":
        if not (cf.adhesion_n > 0 and cf.adhesion_len_m > 0 and cf.adhesion_beta_m > 0 and cf.adhesion_k0_per_s >= 0
                and cf.adhesion_kon_per_s > 0):
            raise ValueError(f"kinetic bonds need a pull, a stretch, a rupture length and a bonding rate > 0 and a "
                             f"rupture rate >= 0, got {cf.adhesion_n}, {cf.adhesion_len_m}, {cf.adhesion_beta_m}, "
                             f"{cf.adhesion_kon_per_s}, {cf.adhesion_k0_per_s}")
        p[K.R_ADH_BETA], p[K.R_ADH_K0], p[K.R_ADH_KON] = (cf.adhesion_beta_m, cf.adhesion_k0_per_s,
                                                         cf.adhesion_kon_per_s)
    if not 0.0 <= cf.crack[0] < 1.0:
        raise ValueError(f"the crack's length {cf.crack[0]} must be within [0, 1) of the sheet's diameter")
    if cf.friction == "derjaguin":
        # the adhesive load per contact point, as a share of a point's resting load (a quarter of the tile's weight)
        if not cf.friction_a >= 0:
            raise ValueError(f"Derjaguin friction needs an adhesive load >= 0, got {cf.friction_a}")
        p[K.R_FRIC_B] = cf.friction_a * m * num.gravity_m_s2 / 4.0
    if cf.adhesion == "edge" and not (cf.adhesion_n > 0 and cf.adhesion_len_m > 0):
        raise ValueError(f"an edge meniscus needs a pull and a reach > 0, got {cf.adhesion_n}, {cf.adhesion_len_m}")
    if cf.friction == "hysteresis":
        if not (cf.friction_a >= 0 and cf.friction_b > 0 and cf.friction_width_dec > 0):
            raise ValueError(f"hysteresis friction needs a rise >= 0, a peak speed > 0 and a width > 0, got "
                             f"{cf.friction_a}, {cf.friction_b}, {cf.friction_width_dec}")
        p[K.R_FRIC_W] = cf.friction_width_dec
    if not 0.0 <= cf.crust < 4.0:
        raise ValueError(f"the crust's thickness excess {cf.crust} must be within [0, 4)")
    if cf.adhesion == "pinned":
        if not (cf.adhesion_n > 0 and cf.adhesion_len_m > 0 and cf.adhesion_pin_m > 0
                and 0.0 <= cf.adhesion_advancing <= 1.0):
            raise ValueError(f"a pinned bridge needs a pull, a rupture gap and a pinning length > 0 and an advancing "
                             f"share within [0, 1], got {cf.adhesion_n}, {cf.adhesion_len_m}, {cf.adhesion_pin_m}, "
                             f"{cf.adhesion_advancing}")
        p[K.R_ADH_PIN], p[K.R_ADH_CA] = cf.adhesion_pin_m, cf.adhesion_advancing
    if cf.friction == "hersey":
        # the transition speed per unit load: v_t at a point's resting load (a quarter of the tile's weight)
        if not (0.0 <= cf.friction_a < 1.0 and cf.friction_b > 0):
            raise ValueError(f"mixed lubrication needs a share within [0, 1) and a transition speed > 0, got "
                             f"{cf.friction_a}, {cf.friction_b}")
        p[K.R_FRIC_B] = cf.friction_b / (m * num.gravity_m_s2 / 4.0)
    if not cf.bending_yield_rad >= 0.0:
        raise ValueError(f"the sheet's yield angle {cf.bending_yield_rad} must be >= 0")
    if cf.bending_yield_rad > 0.0 and cf.bending_skin != 0.0:
        raise ValueError("a plastic sheet's joints have one elastic stiffness: no skin")
    p[K.R_KB_YIELD] = cf.bending_yield_rad
    if cf.adhesion == "sheet_patch" and not (cf.adhesion_n > 0 and cf.adhesion_len_m > 0 and cf.sheet_patch_m[2] > 0):
        raise ValueError(f"a sticky smear needs a pull, a reach and a radius > 0, got {cf.adhesion_n}, "
                         f"{cf.adhesion_len_m}, {cf.sheet_patch_m}")
    if not (cf.oil_factor > 0 and cf.oil_patch_m[2] >= 0):
        raise ValueError(f"an oily patch needs a factor > 0 and a radius >= 0, got {cf.oil_factor}, {cf.oil_patch_m}")
    if not (cf.topping[0] >= 0 and (cf.topping[0] == 0 or cf.topping[3] > 0)):
        raise ValueError(f"a topping needs a mass >= 0 and a radius > 0, got {cf.topping}")
    return p


def in_disc(xy0: np.ndarray, disc) -> np.ndarray:
    """Which tiles of the layout xy0 (n, 2) have their centres within the disc (centre x, y about the layout's
    centre, radius; sheet frame, m)."""
    d = xy0 - xy0.mean(axis=0) - np.asarray(disc[:2], dtype=float)
    return np.hypot(d[:, 0], d[:, 1]) <= disc[2] + 1e-12


def topping_scale(xy0: np.ndarray, topping, tile_kg: float) -> np.ndarray:
    """Each tile's mass over the mean tile's tile_kg with a topping of topping[0] kg spread evenly over the tiles
    within its disc (topping[1:]; none within it: the nearest tile carries it)."""
    under = in_disc(xy0, topping[1:])
    if not under.any():
        d = xy0 - xy0.mean(axis=0) - np.asarray(topping[1:3], dtype=float)
        under = np.arange(len(xy0)) == int(np.argmin(np.hypot(d[:, 0], d[:, 1])))
    return 1.0 + under * topping[0] / (under.sum() * tile_kg)


def rim_tiles(idx: np.ndarray) -> np.ndarray:
    """Which tiles of the grid indices idx (n, 2) lie on the sheet's rim: those missing one of their four grid
    neighbours."""
    have = {tuple(c) for c in idx.tolist()}
    return np.array([not all((ix + dx, iy + dy) in have for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1)))
                     for ix, iy in idx.tolist()], bool)


def edge_pulls(idx: np.ndarray, pull_n: float) -> np.ndarray:
    """An edge meniscus' pull at each contact point (4 n, the kernel's order: point c of tile i at 4 i + c, its x side
    + where c & 1, its y side + where c & 2) of the tiles at grid indices idx (n, 2): a tile's exposed side (no
    neighbour there: the sheet's edge) pulled by pull_n, half at each of its two points on that side."""
    have = {tuple(c) for c in idx.tolist()}
    pf = np.zeros(4 * len(idx))
    for i, (ix, iy) in enumerate(idx.tolist()):
        for c in range(4):
            sx, sy = (1 if c & 1 else -1), (1 if c & 2 else -1)
            pf[4 * i + c] = 0.5 * pull_n * (((ix + sx, iy) not in have) + ((ix, iy + sy) not in have))
    return pf


def crust_scales(rim: np.ndarray, pi: np.ndarray, pj: np.ndarray, crust: float) -> tuple[np.ndarray, np.ndarray]:
    """A crusted sheet: its rim tiles (rim (n,) bool) 1 + crust x as thick as the others, the sheet's mass kept.
    Returns each tile's mass over the mean tile's (n,) and each joint's (pi, pj) stiffness over the nominal (joints,
    2): in-plane (compression, shear) as the thickness, bending as its cube; a joint between a rim tile and an inner
    one two half-length springs in series, 2 k_a k_b / (k_a + k_b)."""
    t = 1.0 + crust
    ms = np.where(rim, t, 1.0)
    ms = ms / ms.mean()

    def joint(k):   # the stiffness ratio k of a rim tile's half of the joint
        ka = np.where(rim[pi], k, 1.0)
        kb = np.where(rim[pj], k, 1.0)
        return 2.0 * ka * kb / (ka + kb)
    return ms, np.ascontiguousarray(np.column_stack([joint(t), joint(t ** 3)]))


def torn_keep(xy0: np.ndarray, n_torn: int, angle_rad: float) -> np.ndarray:
    """Indices of the tiles a torn sheet keeps: the n_torn tiles nearest the point 1.2 x the layout's outer radius
    out at angle_rad (about the layout's centre) are missing."""
    if n_torn <= 0:
        return np.arange(len(xy0))
    c = xy0.mean(axis=0)
    r = 1.2 * np.max(np.linalg.norm(xy0 - c, axis=1))
    d = np.linalg.norm(xy0 - (c + r * np.array([math.cos(angle_rad), math.sin(angle_rad)])), axis=1)
    return np.sort(np.argsort(d, kind="stable")[n_torn:])


def oval_keep(xy0: np.ndarray, aspect: float, angle_rad: float) -> np.ndarray:
    """Indices of the tiles an oval sheet keeps: those whose centres lie in the ellipse of the layout's outer
    radius along its long axis and aspect x that along its short axis (at angle_rad, about the layout's centre)."""
    c = xy0.mean(axis=0)
    d = xy0 - c
    r = np.max(np.linalg.norm(d, axis=1))
    ca, sa = math.cos(angle_rad), math.sin(angle_rad)
    s_ = d @ np.array([ca, sa])          # along the short axis
    l_ = d @ np.array([-sa, ca])
    return np.flatnonzero((l_ / r) ** 2 + (s_ / (aspect * r)) ** 2 <= 1.0 + 1e-9)


def ring_keep(xy0: np.ndarray, hole: float) -> np.ndarray:
    """Indices of the tiles a ring sheet keeps: those whose centres lie at least hole x the layout's outer radius
    from its centre."""
    d = np.linalg.norm(xy0 - xy0.mean(axis=0), axis=1)
    return np.flatnonzero(d >= hole * np.max(d) - 1e-12)


def mass_scale(xy0: np.ndarray, gradient: float, angle_rad: float) -> np.ndarray:
    """Each tile's mass over the mean tile's in a lopsided sheet: 1 + g d / max |d|, d the tile centre's distance
    from the layout's centre along angle_rad (the sheet's mass kept: d averages to zero)."""
    d = (xy0 - xy0.mean(axis=0)) @ np.array([math.cos(angle_rad), math.sin(angle_rad)])
    return 1.0 + gradient * d / np.max(np.abs(d))


def crack_cut(xy0: np.ndarray, pi: np.ndarray, pj: np.ndarray, frac: float, angle_rad: float,
              offset_m: float) -> np.ndarray:
    """Which joints (pairs pi, pj of the layout xy0) a straight crack cuts: the crack runs from beyond the rim at
    angle_rad (about the layout's centre, offset_m across its direction) towards the centre, frac x the layout's
    diameter (the outer radius plus half a tile, each side) long; a joint is cut where the segment between its two
    tiles' centres crosses it."""
    c = xy0.mean(axis=0)
    r = np.max(np.linalg.norm(xy0 - c, axis=1)) + 0.5 * float(np.min(np.linalg.norm(xy0[1:] - xy0[0], axis=1)))
    u = np.array([math.cos(angle_rad), math.sin(angle_rad)])
    a = c + r * u + offset_m * np.array([-u[1], u[0]])
    b = a - 2.0 * r * frac * u

    def side(p, q, s_):   # the sign of the turn p -> q -> s_
        return np.sign((q[..., 0] - p[..., 0]) * (s_[..., 1] - p[..., 1]) - (q[..., 1] - p[..., 1]) * (s_[..., 0]
                                                                                                         - p[..., 0]))
    p1, p2 = xy0[pi], xy0[pj]
    return (side(a, b, p1) * side(a, b, p2) < 0) & (side(p1, p2, a) * side(p1, p2, b) < 0)


def _pairs(obj: ObjectConfig, keep: np.ndarray | None = None):
    idx = tile_grid_indices(obj)
    if keep is not None:
        idx = idx[keep]
    where = {tuple(c): k for k, c in enumerate(idx.tolist())}
    pi, pj, e = [], [], []
    for k, (ix, iy) in enumerate(idx.tolist()):
        for dx, dy in ((1, 0), (0, 1)):
            j = where.get((ix + dx, iy + dy))
            if j is not None:
                pi.append(k)
                pj.append(j)
                e.append((dx, dy, 0.0))
    return np.array(pi, np.int64), np.array(pj, np.int64), np.array(e, float)


def _rot_to_quat(R: np.ndarray) -> np.ndarray:
    w = math.sqrt(max(1e-12, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2.0
    q = np.array([w, (R[2, 1] - R[1, 2]) / (4 * w), (R[0, 2] - R[2, 0]) / (4 * w), (R[1, 0] - R[0, 1]) / (4 * w)])
    return q / np.linalg.norm(q)


class DivergedError(RuntimeError):
    """The reality's integration became non-finite (reported, never turned into a number)."""


def simulate_reality(obj: ObjectConfig, traj: np.ndarray, num: RealityNumerics | None = None,
                     cf: ContactForms | None = None, seed: int = 0) -> dict:
    """Run the sheet over the plate trajectory ``traj`` (one row per dt step, columns: X, Y, Z, Theta, beta,
    their first and second derivatives). Returns the record times (s from row 0), the tiles' centres in the
    plate frame (nrec, n, 3), the object pose (x, y, yaw unwrapped) of each record and the tiles' final world
    positions and orientations (final: x (n, 3), q (n, 4) quaternions w, x, y, z)."""
    num = num or RealityNumerics()
    prm = reality_params(obj, num, cf)   # the tile's mass from the whole sheet (a torn sheet's tiles are as heavy)
    xy0, _ = tile_layout(obj)
    keep = None
    if cf is not None and cf.torn_tiles > 0:
        keep = torn_keep(xy0, cf.torn_tiles, cf.torn_angle_rad)
        xy0 = xy0[keep]
    if cf is not None and cf.oval[0] < 1.0:
        ko = oval_keep(xy0, *cf.oval)
        keep = ko if keep is None else keep[ko]
        xy0 = xy0[ko]
    if cf is not None and cf.ring_hole > 0.0:
        kr = ring_keep(xy0, cf.ring_hole)
        keep = kr if keep is None else keep[kr]
        xy0 = xy0[kr]
    n = len(xy0)
    ms = np.ones(n) if cf is None or cf.mass_gradient[0] == 0.0 else mass_scale(xy0, *cf.mass_gradient)
    pi, pj, eloc = _pairs(obj, keep)
    idx = tile_grid_indices(obj) if keep is None else tile_grid_indices(obj)[keep]
    js = pf = None
    if cf is not None and cf.crust > 0.0:
        mc, js = crust_scales(rim_tiles(idx), pi, pj, cf.crust)
        ms = ms * mc
    if cf is not None and cf.adhesion == "edge":
        pf = edge_pulls(idx, cf.adhesion_n)
    if cf is not None and cf.adhesion == "sheet_patch":   # a quarter of the smear's pull per tile at each point
        pf = np.repeat(np.where(in_disc(xy0, cf.sheet_patch_m), 0.25 * cf.adhesion_n, 0.0), 4)
    mf = None
    if cf is not None and cf.oil_patch_m[2] > 0.0 and cf.oil_factor != 1.0:
        mf = np.where(in_disc(xy0, cf.oil_patch_m), cf.oil_factor, 1.0)
    if cf is not None and cf.topping[0] > 0.0:
        ms = ms * topping_scale(xy0, cf.topping, prm[K.R_M])
    rng = np.random.default_rng(seed)
    dxy = rng.uniform(-1, 1, 2) * num.perturb_position_mm * 1e-3
    if cf is not None and cf.placement_m != (0.0, 0.0):
        dxy = dxy + np.asarray(cf.placement_m, dtype=float)
    dyaw = rng.uniform(-1, 1) * num.perturb_yaw_deg * DEG
    c, s = math.cos(dyaw), math.sin(dyaw)
    xy = xy0 @ np.array([[c, s], [-s, c]]) + dxy
    m = prm[K.R_M]
    a0 = np.full(n, (m * num.gravity_m_s2 / obj.k_contact_si) ** (1.0 / obj.contact_exponent))
    if np.any(ms != 1.0):   # each tile settled at its own static overlap
        a0 = (m * ms * num.gravity_m_s2 / obj.k_contact_si) ** (1.0 / obj.contact_exponent)
    pp, Rp, vp, wp = np.empty(3), np.empty((3, 3)), np.empty(3), np.empty(3)
    K.plate_frame(np.ascontiguousarray(traj[0]), pp, Rp, vp, wp)
    loc = np.column_stack([xy, np.full(n, obj.thickness_m / 2 - a0)])
    Rt = Rp @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    q = np.ascontiguousarray(np.tile(_rot_to_quat(Rt), (n, 1)))
    if cf is not None and cf.plate_curvature_per_m != 0.0:
        # laid on the curved surface: each tile on it, tilted to its local normal (-k x, -k y, 1)
        kc = cf.plate_curvature_per_m
        Rt0 = Rp.T @ Rt
        for i in range(n):
            nrm = np.array([-kc * xy[i, 0], -kc * xy[i, 1], 1.0])
            nrm /= np.linalg.norm(nrm)
            loc[i] = [xy[i, 0], xy[i, 1], 0.5 * kc * (xy[i] @ xy[i])] + (obj.thickness_m / 2 - a0[i]) * nrm
            ax = np.array([-nrm[1], nrm[0], 0.0])       # z x n
            sa, ca = np.linalg.norm(ax), nrm[2]
            Kx = np.array([[0, -ax[2], ax[1]], [ax[2], 0, -ax[0]], [-ax[1], ax[0], 0]]) / max(sa, 1e-300)
            Rn = np.eye(3) + sa * Kx + (1 - ca) * Kx @ Kx
            q[i] = _rot_to_quat(Rp @ Rn @ Rt0)
    x = np.ascontiguousarray(loc @ Rp.T + pp)
    v = np.ascontiguousarray(vp + np.cross(wp, x - pp))
    w = np.ascontiguousarray(np.tile(wp, (n, 1)))
    anc = np.zeros((4 * n, 2))
    slide = np.zeros(4 * n, np.int64)
    incont = np.zeros(4 * n, np.int64)
    bond = np.zeros(4 * n)
    every = int(round(num.record_dt_s / num.dt_s))
    nrec = (len(traj) - 1) // every
    rec = np.zeros((nrec, n, 3))
    if cf is not None and cf.crack[0] > 0.0:
        whole = ~crack_cut(xy0, pi, pj, *cf.crack)
        pi, pj, eloc = pi[whole], pj[whole], np.ascontiguousarray(eloc[whole])
        js = None if js is None else np.ascontiguousarray(js[whole])
    F, T, Rw = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3, 3))
    args = (x, v, q, w, anc, slide, incont, bond, prm, pi, pj, eloc, np.ascontiguousarray(traj), num.dt_s, every, rec,
            F, T, Rw, ms)
    jp = np.zeros(len(pi)) if cf is not None and cf.bending_yield_rad > 0.0 else None   # a plastic sheet's sets
    if mf is not None:   # an oily patch: each tile's friction factor
        got = K.run(*args, js, pf, jp, mf)
    elif jp is not None:   # a plastic sheet: every bending joint's set, from flat
        got = K.run(*args, js, pf, jp)
    else:
        got = K.run(*args) if js is None and pf is None else K.run(*args, js, pf)
    if got < 0:
        raise DivergedError(f"reality sheet diverged (dt {num.dt_s:g} s, object {obj.name})")
    t = (np.arange(1, got + 1) * every) * num.dt_s
    px, py, yaw = pose_from_tiles(xy0, rec[:got, :, :2])
    return dict(t=t, tiles=rec[:got], x=px, y=py, yaw=yaw, layout=xy0, final=dict(x=x, q=q))


def pose_from_tiles(ref: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares 2-D rigid fit of the layout ``ref`` (n, 2) onto tile centres P (..., n, 2), vectorised;
    yaw unwrapped along the first axis."""
    cs = ref.mean(axis=0)
    cd = P.mean(axis=-2)
    a = ref - cs
    bq = P - cd[..., None, :]
    sn = np.sum(a[:, 0] * bq[..., 1] - a[:, 1] * bq[..., 0], axis=-1)
    cn = np.sum(a[:, 0] * bq[..., 0] + a[:, 1] * bq[..., 1], axis=-1)
    yaw = np.arctan2(sn, cn)
    if yaw.ndim == 1:
        yaw = np.unwrap(yaw)
    cy, sy = np.cos(yaw), np.sin(yaw)
    tx = cd[..., 0] - (cy * cs[0] - sy * cs[1])
    ty = cd[..., 1] - (sy * cs[0] + cy * cs[1])
    return tx, ty, yaw
