"""Compiled integrator of the reality's sheet (paper section IV), written apart from the nominal kernel.

Same physical model -- 52 rigid tiles (virtual links) joined by viscoelastic joint units (compression k_c,
c_c; bending k_b, c_b; torsion free; shear and yaw stiff) on a plate with the contact law (1) and friction
(2) -- but discretised differently on purpose, so that a "no effect" case carries a realistic structural
difference from the nominal simulator:

* contact: each tile touches the plate at FOUR points of its lower face (the 2x2 Gauss points
  (+-l/(2 sqrt 3), +-l/(2 sqrt 3), -d/2) of the face), each with a quarter of eq. (1), k/4 a^2.2 + c/4 da/dt
  (same static overlap as one node with k), applied at the point (so contact exerts torques on the tile);
  the damping term is explicit;
* friction: eq. (2) regularised with a tangential stick spring (a bristle per contact point, k_t, c_t):
  the point sticks while the spring force stays within mu_s f (mu_k f once sliding), else it slides with
  mu_k f against the slip velocity and the bristle's anchor is dragged along;
* integrator: velocity Verlet (kick-drift-kick), angular velocity in the WORLD frame, dt 25 us;
* the plate's motion is a sampled trajectory (position, rotation about x then y, and their derivatives at
  every step) computed in the time domain from the actuated joints, not a steady sinusoid.

Effects on the contact (all 0 = the paper) are selected by mode parameters; see ``reality.effects``.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

(R_M, R_I0, R_I1, R_I2, R_KC, R_CC, R_KSH, R_CSH, R_KB, R_CB, R_KYAW, R_CYAW, R_KCON, R_CCON, R_EXP,
 R_MUS, R_MUK, R_KT, R_CT, R_HALF_D, R_HALF_L, R_GAUSS, R_HALF_PLATE, R_G,
 R_ADH_MODE, R_ADH_F, R_ADH_LEN,            # adhesion: 1 = exp(-h / len), 2 = constant up to h < len,
                                            # 3 = meniscus F (1 - h / len) up to its rupture at h = len,
                                            # 4 = power law F / (1 + h / len)^2, cut at h = 20 len,
                                            # 5 = a bond aging with dwell: F b, b' = (1 - b) / tau while
                                            # touching, held while lifted below len, 0 from h >= len on,
                                            # 6 = rate dependent (viscoelastic peel): F (1 + (u / v0)^n) up to
                                            # h < len, u the point's separating speed (>= 0)
 R_FRIC_MODE, R_FRIC_A, R_FRIC_B,           # friction: 1 Stribeck-Lorentz (v_s), 2 log-strengthening (beta,
                                            # v_ref), 3 load-dependent (gamma, N0), 4 generalised Stribeck
                                            # exp(-(v / v_s)^delta) (v_s, delta), 5 anisotropic: mu_s, mu_k
                                            # x (1 - a cos 2 phi), phi the force's angle to the plate's x (a),
                                            # 6 Dahl: a bristle z per point (anc), z' = u - |u| sigma0 z / F_c,
                                            # F_c = mu_k f, force -(sigma0 z + sigma1 z') (sigma0, sigma1)
 R_SQ_C, R_SQ_HREF, R_SQ_HMIN,              # squeeze-film air: c (h_ref / h)^3 on the normal velocity
 R_ADH_TAU, R_DT,                           # the dwell bond's time constant (mode 5); the step (its growth)
 R_KB_ANISO,                                # bending k_b, c_b x (1 + a) for joints of x-neighbours, (1 - a)
                                            # for y-neighbours (the sheet's own axes: a fibrous slice)
 R_ADH_V0, R_ADH_EXP,                       # the rate-dependent adhesion's reference speed v0 and exponent n
 R_KB_REST,                                 # every bending joint's rest angle about its bending axis (a warped
                                            # sheet: > 0 a dome, rim down; < 0 a bowl, rim up)
 R_PATCH_X, R_PATCH_Y, R_PATCH_R,           # adhesion mode 7 (a patchy film): constant F up to h < len, only at
                                            # points within the disc of radius R about (X, Y) (plate frame, m)
 R_FRIC_C,                                  # friction 7 (slip weakening): mu_s, mu_k x (1 - a (1 - exp(-D / b))),
                                            # D a point's slip path (in bond), healing as exp(-t / c) while stuck;
                                            # friction 8 (the sheet's grain): mu_s, mu_k x (1 - a cos 2 psi), psi the
                                            # force's angle to the TILE's own x axis (a, as mode 5 in the plate's)
 R_ADH_NSAT,                                # adhesion mode 8 (pressure-sensitive): F min(N_max / N_sat, 1) up to
                                            # h < len, N_max the point's peak contact force since its touch-down
                                            # (in bond), N_sat per point
 R_ADH_PEAK,                                # adhesion mode 9 (a cohesive zone: stretched strands): the pull rises
                                            # as F h / h_p to its peak at h_p, then falls to 0 at len (damage,
                                            # unloading along the secant; the point's largest gap since it last
                                            # touched in bond, as 1 + h_max; 0 = broken)
 R_FRIC_D,                                  # friction 9 (a wet film): Coulomb plus the film's viscous shear -c v_t
                                            # at a point in contact, c per tile here (a quarter at each point)
 R_ADH_SLIP,                                # adhesion mode 10 (triboelectric): a charge b per point (in bond), b' =
                                            # (1 - b) |u| / s_c while the point slides, leaking as exp(-t / tau);
                                            # pull F b^2 / (1 + h / len)^2 (touching too), cut at h = 4 len;
                                            # friction 10 (a ratchet texture): mu_s, mu_k x (1 + a cos psi), psi
                                            # the slip's angle to the plate's +x (a)
 R_ADH_C, R_ADH_HF,                         # adhesion mode 11 (Stefan: a liquid film's viscous pull): -c (h_f / (h_f +
                                            # h))^3 u while the point separates (u > 0), c per tile at contact, h_f the
                                            # film; only after the point touched (bond 1) and below h = len
 R_RS_DC, R_RS_TH0,                         # friction 11 (rate and state): mu = mu_k + a ln(1 + v / v0) + b ln(1 +
                                            # theta / theta0) (a, b), theta the contact's age (in bond), theta' = 1 -
                                            # v theta / D_c, theta0 = D_c / v0; the stick cap min(mu_s, that at v = 0)
 R_PLATE_CURV,                              # the plate's top surface curved: z = curv (x^2 + y^2) / 2 (1 / R; > 0 a
                                            # dish, < 0 a dome), the contact along its local normal
 R_KB_SKIN,                                 # bending k_b x (1 + a) for a joint bent rim-down (angle > 0), (1 - a)
                                            # rim-up (a skin on one face: stiff in tension, buckling in compression)
 R_ADH_MAKE,                                # adhesion mode 12 (a yield-stress bridge): made at a point whose contact
                                            # force exceeds this (N), -F min(u / 1 mm/s, 1) while it separates (u >
                                            # 0) and the bridge holds (h < len), nothing while it closes or rests;
                                            # friction 12 (elliptic, orthotropic): the limit ellipse mu (1 + a), mu
                                            # (1 - a) along and across axes turned b (rad) from the plate's x, the
                                            # sliding force by maximum dissipation (not opposite to the slip)
 R_SLOT_W, R_SLOT_P, R_SLOT_O,              # a slotted plate: no support where (y - offset) mod pitch < width
                                            # adhesion mode 13 (a wiped film): F (1 - w) up to h < len, w the
                                            # wiped share (in bond, 0 at touch-down), w += (1 - w) |u| dt / s
                                            # (R_ADH_SLIP) while sliding, x exp(-dt / tau) (R_ADH_TAU) while stuck;
                                            # friction 13 (the contact area creeping): the caps on (1 - b) N + b
                                            # N_a, N_a (in bond) -> N with tau = a while N > N_a, = N once N falls
 R_ADH_DRY,                                 # adhesion mode 14 (the sheet's underside wetting): F w up to h < len,
                                            # w the point's wetness (in bond), w -> 1 with tau (R_ADH_TAU) while
                                            # touching, x exp(-dt / R_ADH_DRY) while lifted (kept, never broken);
                                            # friction 14 (a nap on the sheet): mu_s, mu_k x (1 + a cos psi), psi the
                                            # slip's angle to the nap, turned b (rad) from the TILE's own x axis
 R_ADH_VOL,                                 # adhesion mode 15 (a pendular capillary bridge of fixed volume): F (1 - h /
                                            # sqrt(h^2 + s_v^2)), s_v = sqrt(V / (pi R)) this, made at touch-down (in
                                            # bond), broken at its rupture gap len until the point touches again;
                                            # friction 15 (ploughing): mu_s, mu_k + a sqrt(overlap / b), b the static
                                            # overlap of a point at a tile's resting load
 R_FLOUR_X, R_FLOUR_Y, R_FLOUR_R, R_FLOUR_K,  # a floured disc of the plate (centre, radius; plate frame, m): mu_s, mu_k
                                            # x K at the points over it (the regularised Coulomb law's caps)
 R_ADH_BETA, R_ADH_K0, R_ADH_KON,           # adhesion mode 16 (kinetic bonds, Bell's law): a bonded share n per point
                                            # (in bond), n -> 1 at K_ON while touching, n' = -K0 exp(h / BETA) n while
                                            # lifted by h; pull F n h / len (the bonds stretched by the gap);
                                            # friction 16 (Derjaguin's two-term law): the caps mu (N + b), b the
                                            # adhesive load per point (N)
 R_FRIC_W,                                  # friction 17 (viscoelastic hysteresis, Grosch): mu_k + a exp(-(log10(v /
                                            # b))^2 / (2 w^2)), w this (decades), b the peak's slip speed;
                                            # adhesion mode 17 (an edge meniscus): each contact point's own pull
                                            # (forces' pf) x (1 - h / len) up to h < len;
                                            # friction 18 (mixed lubrication, in the Hersey number): mu_k (1 - a (1 -
                                            # exp(-v / (b N)))), b the film's transition speed per unit load
 R_ADH_PIN, R_ADH_CA,                       # adhesion mode 18 (a capillary bridge with a pinned contact line): F (c_a +
                                            # (1 - c_a) s) (1 - h / len), s in [0, 1] (in bond as 1 + s, 0 = no
                                            # bridge) moved by the point's separation over PIN (receding: s -> 1,
                                            # advancing: s -> 0), made at touch-down at s = 0, ruptured at h = len
 R_KB_YIELD,                                # a plastic sheet: each bending joint's elastic angle held within +-this
                                            # (rad), its set (forces' jp) taking the rest (0: elastic);
                                            # adhesion mode 19 (a sticky smear on the sheet's underside): each contact
                                            # point's own pull (forces' pf, the smear's points only) up to h < len;
                                            # forces' mf: each tile's friction factor (an oily patch of the underside)
 R_NPARAM) = range(71)

# plate trajectory columns: coordinates X, Y, Z (m), Theta (about x), beta (about y, applied after Theta)
P_COLS = 15  # value(5), first derivative(5), second derivative(5)


@nb.njit(cache=True)
def _qmat(q, R):
    w, x, y, z = q[0], q[1], q[2], q[3]
    R[0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 1] = 2 * (x * y - z * w)
    R[0, 2] = 2 * (x * z + y * w)
    R[1, 0] = 2 * (x * y + z * w)
    R[1, 1] = 1 - 2 * (x * x + z * z)
    R[1, 2] = 2 * (y * z - x * w)
    R[2, 0] = 2 * (x * z - y * w)
    R[2, 1] = 2 * (y * z + x * w)
    R[2, 2] = 1 - 2 * (x * x + y * y)


@nb.njit(cache=True)
def plate_frame(row, pp, Rp, vp, wp):
    """Plate origin, rotation Rx(Theta) Ry(beta), linear and angular velocity (world) of one trajectory row."""
    th, be = row[3], row[4]
    dth, dbe = row[8], row[9]
    ct, st, cb, sb = math.cos(th), math.sin(th), math.cos(be), math.sin(be)
    pp[0], pp[1], pp[2] = row[0], row[1], row[2]
    Rp[0, 0], Rp[0, 1], Rp[0, 2] = cb, 0.0, sb
    Rp[1, 0], Rp[1, 1], Rp[1, 2] = st * sb, ct, -st * cb
    Rp[2, 0], Rp[2, 1], Rp[2, 2] = -ct * sb, st, ct * cb
    vp[0], vp[1], vp[2] = row[5], row[6], row[7]
    wp[0] = dth
    wp[1] = dbe * ct
    wp[2] = dbe * st


@nb.njit(cache=True)
def forces(x, v, q, w, anc, slide, incont, bond, prm, pi, pj, eloc, row, F, T, Rt, ms=None, js=None, pf=None,
           jp=None, mf=None):
    """Forces F and torques T (world) on every tile for the state (x, v, q, w) and the plate row; updates
    the bristle anchors anc (plate frame), slide and contact flags and the dwell bonds (adhesion mode 5, one step
    of growth a call) of the 4 contact points per tile. ms: each tile's mass over prm's (None: all alike); js (joints,
    2): each joint's in-plane (compression, shear, yaw) and bending stiffness and damping over prm's (None: alike); pf
    (4 n): each contact point's own pull at contact (N; adhesion mode 17, an edge meniscus; None: none); jp (joints):
    each bending joint's plastic set (rad; a plastic sheet, updated where the joint yields; None: elastic); mf (n):
    each tile's mu_s, mu_k factor (an oily patch of the sheet's underside; None: alike)."""
    n = x.shape[0]
    m = prm[R_M]
    for i in range(n):
        _qmat(q[i], Rt[i])
        F[i, 0] = 0.0
        F[i, 1] = 0.0
        F[i, 2] = -(m if ms is None else m * ms[i]) * prm[R_G]
        T[i, 0] = 0.0
        T[i, 1] = 0.0
        T[i, 2] = 0.0
    h = prm[R_HALF_L]
    kc, cc, ksh, csh = prm[R_KC], prm[R_CC], prm[R_KSH], prm[R_CSH]
    kb0, cb0, kyaw, cyaw = prm[R_KB], prm[R_CB], prm[R_KYAW], prm[R_CYAW]
    aniso = prm[R_KB_ANISO]
    kb_rest = prm[R_KB_REST]
    kb_skin = prm[R_KB_SKIN]
    kb_yield = prm[R_KB_YIELD]
    ri = np.empty(3)
    rj = np.empty(3)
    e = np.empty(3)
    nn = np.empty(3)
    b = np.empty(3)
    d = np.empty(3)
    vd = np.empty(3)
    f = np.empty(3)
    A = np.empty((3, 3))
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        fac = 1.0 + aniso if eloc[k, 0] != 0.0 else 1.0 - aniso
        kb, cb = kb0 * fac, cb0 * fac
        if js is not None:   # a sheet whose thickness varies (a crust): this joint's own stiffness
            kb, cb = kb * js[k, 1], cb * js[k, 1]
            kc, cc = prm[R_KC] * js[k, 0], prm[R_CC] * js[k, 0]
            ksh, csh = prm[R_KSH] * js[k, 0], prm[R_CSH] * js[k, 0]
            kyaw, cyaw = prm[R_KYAW] * js[k, 0], prm[R_CYAW] * js[k, 0]
        Ri = Rt[i]
        Rj = Rt[j]
        for a in range(3):
            ri[a] = h * (Ri[a, 0] * eloc[k, 0] + Ri[a, 1] * eloc[k, 1] + Ri[a, 2] * eloc[k, 2])
            rj[a] = -h * (Rj[a, 0] * eloc[k, 0] + Rj[a, 1] * eloc[k, 1] + Rj[a, 2] * eloc[k, 2])
            e[a] = ri[a] - rj[a]
            nn[a] = Ri[a, 2] + Rj[a, 2]
        s = math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
        for a in range(3):
            e[a] /= s
        dn = nn[0] * e[0] + nn[1] * e[1] + nn[2] * e[2]
        for a in range(3):
            nn[a] -= dn * e[a]
        s = math.sqrt(nn[0] ** 2 + nn[1] ** 2 + nn[2] ** 2)
        for a in range(3):
            nn[a] /= s
        b[0] = nn[1] * e[2] - nn[2] * e[1]
        b[1] = nn[2] * e[0] - nn[0] * e[2]
        b[2] = nn[0] * e[1] - nn[1] * e[0]
        # attachment points' separation and its rate (angular velocities are world-frame here)
        d[0] = x[j, 0] + rj[0] - x[i, 0] - ri[0]
        d[1] = x[j, 1] + rj[1] - x[i, 1] - ri[1]
        d[2] = x[j, 2] + rj[2] - x[i, 2] - ri[2]
        vd[0] = v[j, 0] + w[j, 1] * rj[2] - w[j, 2] * rj[1] - v[i, 0] - (w[i, 1] * ri[2] - w[i, 2] * ri[1])
        vd[1] = v[j, 1] + w[j, 2] * rj[0] - w[j, 0] * rj[2] - v[i, 1] - (w[i, 2] * ri[0] - w[i, 0] * ri[2])
        vd[2] = v[j, 2] + w[j, 0] * rj[1] - w[j, 1] * rj[0] - v[i, 2] - (w[i, 0] * ri[1] - w[i, 1] * ri[0])
        fe = -(kc * (d[0] * e[0] + d[1] * e[1] + d[2] * e[2]) + cc * (vd[0] * e[0] + vd[1] * e[1] + vd[2] * e[2]))
        fb = -(ksh * (d[0] * b[0] + d[1] * b[1] + d[2] * b[2]) + csh * (vd[0] * b[0] + vd[1] * b[1] + vd[2] * b[2]))
        fn = -(ksh * (d[0] * nn[0] + d[1] * nn[1] + d[2] * nn[2])
               + csh * (vd[0] * nn[0] + vd[1] * nn[1] + vd[2] * nn[2]))
        for a in range(3):
            f[a] = fe * e[a] + fb * b[a] + fn * nn[a]
            F[j, a] += f[a]
            F[i, a] -= f[a]
        T[j, 0] += rj[1] * f[2] - rj[2] * f[1]
        T[j, 1] += rj[2] * f[0] - rj[0] * f[2]
        T[j, 2] += rj[0] * f[1] - rj[1] * f[0]
        T[i, 0] -= ri[1] * f[2] - ri[2] * f[1]
        T[i, 1] -= ri[2] * f[0] - ri[0] * f[2]
        T[i, 2] -= ri[0] * f[1] - ri[1] * f[0]
        # relative rotation Ri^T Rj -> rotation vector (log map of the matrix), to world
        for a in range(3):
            for c in range(3):
                A[a, c] = Ri[0, a] * Rj[0, c] + Ri[1, a] * Rj[1, c] + Ri[2, a] * Rj[2, c]
        vx = 0.5 * (A[2, 1] - A[1, 2])
        vy = 0.5 * (A[0, 2] - A[2, 0])
        vz = 0.5 * (A[1, 0] - A[0, 1])
        sn = math.sqrt(vx * vx + vy * vy + vz * vz)
        cs = 0.5 * (A[0, 0] + A[1, 1] + A[2, 2] - 1.0)
        sc = math.atan2(sn, cs) / sn if sn > 1e-12 else 1.0
        px = sc * (Ri[0, 0] * vx + Ri[0, 1] * vy + Ri[0, 2] * vz)
        py = sc * (Ri[1, 0] * vx + Ri[1, 1] * vy + Ri[1, 2] * vz)
        pz = sc * (Ri[2, 0] * vx + Ri[2, 1] * vy + Ri[2, 2] * vz)
        wr0 = w[j, 0] - w[i, 0]
        wr1 = w[j, 1] - w[i, 1]
        wr2 = w[j, 2] - w[i, 2]
        if jp is not None:   # a plastic sheet: the elastic part held within the yield angle, the set takes the rest
            ang = px * b[0] + py * b[1] + pz * b[2] - kb_rest
            if ang - jp[k] > kb_yield:
                jp[k] = ang - kb_yield
            elif ang - jp[k] < -kb_yield:
                jp[k] = ang + kb_yield
            tb = -(kb * (ang - jp[k]) + cb * (wr0 * b[0] + wr1 * b[1] + wr2 * b[2]))
        elif kb_skin != 0.0:   # a skinned sheet: the spring stiffer bent one way than the other
            ang = px * b[0] + py * b[1] + pz * b[2] - kb_rest
            kbs = kb * (1.0 + kb_skin) if ang > 0.0 else kb * (1.0 - kb_skin)
            tb = -(kbs * ang + cb * (wr0 * b[0] + wr1 * b[1] + wr2 * b[2]))
        elif kb_rest == 0.0:
            tb = -(kb * (px * b[0] + py * b[1] + pz * b[2]) + cb * (wr0 * b[0] + wr1 * b[1] + wr2 * b[2]))
        else:   # a warped sheet: the joint's spring relaxes at its rest angle
            tb = -(kb * (px * b[0] + py * b[1] + pz * b[2] - kb_rest)
                   + cb * (wr0 * b[0] + wr1 * b[1] + wr2 * b[2]))
        tn = -(kyaw * (px * nn[0] + py * nn[1] + pz * nn[2]) + cyaw * (wr0 * nn[0] + wr1 * nn[1] + wr2 * nn[2]))
        for a in range(3):
            tt = tb * b[a] + tn * nn[a]
            T[j, a] += tt
            T[i, a] -= tt

    # ---- contact at 4 points per tile: eq. (1) split in quarters, eq. (2) with a stick spring ----------
    pp = np.empty(3)
    Rp = np.empty((3, 3))
    vp = np.empty(3)
    wp = np.empty(3)
    plate_frame(row, pp, Rp, vp, wp)
    kq = 0.25 * prm[R_KCON]
    cq = 0.25 * prm[R_CCON]
    pex = prm[R_EXP]
    mus, muk = prm[R_MUS], prm[R_MUK]
    kt, ct = prm[R_KT], prm[R_CT]
    hd = prm[R_HALF_D]
    g = prm[R_GAUSS]
    hp = prm[R_HALF_PLATE]
    adh_mode = int(prm[R_ADH_MODE])
    adh_f = 0.25 * prm[R_ADH_F]
    adh_len = prm[R_ADH_LEN]
    bond_keep = math.exp(-prm[R_DT] / prm[R_ADH_TAU]) if adh_mode == 5 else 1.0
    adh_v0, adh_exp = prm[R_ADH_V0], prm[R_ADH_EXP]
    dtk = prm[R_DT]
    patch_x, patch_y, patch_r2 = prm[R_PATCH_X], prm[R_PATCH_Y], prm[R_PATCH_R] ** 2
    fr_mode = int(prm[R_FRIC_MODE])
    heal_keep = math.exp(-dtk / prm[R_FRIC_C]) if fr_mode == 7 else 1.0
    adh_nsat = 0.25 * prm[R_ADH_NSAT]
    fa_, fb_ = prm[R_FRIC_A], prm[R_FRIC_B]
    sq_c = 0.25 * prm[R_SQ_C]
    sq_href, sq_hmin = prm[R_SQ_HREF], prm[R_SQ_HMIN]
    reach = 2e-3 if sq_c > 0.0 else 0.0
    if adh_mode == 1:
        reach = max(reach, 8.0 * adh_len)
    elif adh_mode == 2 or adh_mode == 3 or adh_mode == 5 or adh_mode == 6 or adh_mode == 7 or adh_mode == 8:
        reach = max(reach, adh_len)
    elif adh_mode == 4:
        reach = max(reach, 20.0 * adh_len)
    elif adh_mode == 9:
        reach = max(reach, adh_len)
    elif adh_mode == 10:
        reach = max(reach, 4.0 * adh_len)
    elif adh_mode == 11 or adh_mode == 12 or adh_mode == 13 or adh_mode == 14:
        reach = max(reach, adh_len)
    elif adh_mode == 15:
        reach = max(reach, adh_len)
    elif adh_mode == 16:
        reach = max(reach, 20.0 * prm[R_ADH_BETA])   # beyond: Bell's rate breaks every bond within the step
    elif adh_mode == 17 or adh_mode == 18 or adh_mode == 19:
        reach = max(reach, adh_len)
    leak_keep = math.exp(-dtk / prm[R_ADH_TAU]) if adh_mode == 10 or adh_mode == 13 or adh_mode == 14 else 1.0
    dry_keep = math.exp(-dtk / prm[R_ADH_DRY]) if adh_mode == 14 else 1.0
    area_keep = math.exp(-dtk / fa_) if fr_mode == 13 else 0.0
    tribo_s = prm[R_ADH_SLIP]
    adh_peak = prm[R_ADH_PEAK]
    film_c = 0.25 * prm[R_FRIC_D]
    stefan_c, stefan_hf = 0.25 * prm[R_ADH_C], prm[R_ADH_HF]
    rs_dc, rs_th0 = prm[R_RS_DC], prm[R_RS_TH0]
    curv = prm[R_PLATE_CURV]
    adh_make = 0.25 * prm[R_ADH_MAKE]
    slot_w, slot_p, slot_o = prm[R_SLOT_W], prm[R_SLOT_P], prm[R_SLOT_O]
    el_c, el_s = (math.cos(fb_), math.sin(fb_)) if fr_mode == 12 else (1.0, 0.0)
    adh_vol2 = prm[R_ADH_VOL] ** 2
    flour_x, flour_y, flour_r2, flour_k = prm[R_FLOUR_X], prm[R_FLOUR_Y], prm[R_FLOUR_R] ** 2, prm[R_FLOUR_K]
    bell_beta, bell_k0 = prm[R_ADH_BETA], prm[R_ADH_K0]
    kon_keep = math.exp(-dtk * prm[R_ADH_KON]) if adh_mode == 16 else 1.0
    hy_w2 = 2.0 * prm[R_FRIC_W] ** 2
    pin_h, pin_ca = prm[R_ADH_PIN], prm[R_ADH_CA]
    P = np.empty(3)
    rp = np.empty(3)
    for i in range(n):
        Ri = Rt[i]
        for c in range(4):
            gx = g if (c & 1) else -g
            gy = g if (c & 2) else -g
            for a in range(3):
                rp[a] = Ri[a, 0] * gx + Ri[a, 1] * gy - Ri[a, 2] * hd
                P[a] = x[i, a] + rp[a]
            r0, r1, r2 = P[0] - pp[0], P[1] - pp[1], P[2] - pp[2]
            lx = Rp[0, 0] * r0 + Rp[1, 0] * r1 + Rp[2, 0] * r2
            ly = Rp[0, 1] * r0 + Rp[1, 1] * r1 + Rp[2, 1] * r2
            lz = Rp[0, 2] * r0 + Rp[1, 2] * r1 + Rp[2, 2] * r2
            snx, sny, snz = 0.0, 0.0, 1.0
            if curv != 0.0:   # a curved plate: the gap from its surface, the contact along its local normal
                lz -= 0.5 * curv * (lx * lx + ly * ly)
                snx, sny = -curv * lx, -curv * ly
                sn_ = 1.0 / math.sqrt(1.0 + snx * snx + sny * sny)
                snx, sny, snz = snx * sn_, sny * sn_, sn_
            ov = -lz  # overlap a of eq. (1) at this point
            ic = i * 4 + c
            over_slot = False
            if slot_w > 0.0:   # a slotted plate: the point over a slot has no support
                fr_ = (ly - slot_o) / slot_p
                over_slot = (fr_ - math.floor(fr_)) * slot_p < slot_w
            if (abs(lx) > hp or abs(ly) > hp or ov > 4.0 * hd or ov < -reach or (ov <= 0.0 and reach == 0.0)
                    or over_slot):
                incont[ic] = 0
                if adh_mode == 10:
                    bond[ic] *= leak_keep   # the charge stays on the lifted tile, leaking
                elif adh_mode == 14:
                    bond[ic] *= dry_keep    # the sheet's wet underside drying while lifted
                else:
                    bond[ic] = 0.0
                continue
            # relative velocity of the point with respect to the plate surface, plate frame
            vr0 = v[i, 0] + w[i, 1] * rp[2] - w[i, 2] * rp[1] - (vp[0] + wp[1] * r2 - wp[2] * r1)
            vr1 = v[i, 1] + w[i, 2] * rp[0] - w[i, 0] * rp[2] - (vp[1] + wp[2] * r0 - wp[0] * r2)
            vr2 = v[i, 2] + w[i, 0] * rp[1] - w[i, 1] * rp[0] - (vp[2] + wp[0] * r1 - wp[1] * r0)
            vtx = Rp[0, 0] * vr0 + Rp[1, 0] * vr1 + Rp[2, 0] * vr2
            vty = Rp[0, 1] * vr0 + Rp[1, 1] * vr1 + Rp[2, 1] * vr2
            un = Rp[0, 2] * vr0 + Rp[1, 2] * vr1 + Rp[2, 2] * vr2  # separating speed = -da/dt
            if curv != 0.0:
                un = snx * vtx + sny * vty + snz * un
            fnc = 0.0
            if ov > 0.0:
                fnc = kq * ov ** pex - cq * un
                if fnc < 0.0:
                    fnc = 0.0
            fz = fnc
            gap = -ov if ov < 0.0 else 0.0
            if adh_mode == 1:
                fz -= adh_f * math.exp(-gap / adh_len)
            elif adh_mode == 2 and gap < adh_len:
                fz -= adh_f
            elif adh_mode == 3 and gap < adh_len:
                fz -= adh_f * (1.0 - gap / adh_len)
            elif adh_mode == 4 and gap < 20.0 * adh_len:
                fz -= adh_f / (1.0 + gap / adh_len) ** 2
            elif adh_mode == 5:
                if gap >= adh_len:
                    bond[ic] = 0.0
                else:
                    if ov > 0.0:   # touching: the bond ages towards full strength (exact over the step)
                        bond[ic] = 1.0 - (1.0 - bond[ic]) * bond_keep
                    fz -= adh_f * bond[ic]
            elif adh_mode == 6 and gap < adh_len:
                fz -= adh_f * (1.0 + ((un if un > 0.0 else 0.0) / adh_v0) ** adh_exp)
            elif adh_mode == 7 and gap < adh_len and (lx - patch_x) ** 2 + (ly - patch_y) ** 2 < patch_r2:
                fz -= adh_f
            elif adh_mode == 8:
                if gap >= adh_len:
                    bond[ic] = 0.0
                else:
                    if fnc > bond[ic]:   # the peak contact force since touch-down: how far the film was pressed
                        bond[ic] = fnc
                    fz -= adh_f * min(bond[ic] / adh_nsat, 1.0)
            elif adh_mode == 9:
                if gap >= adh_len:
                    bond[ic] = 0.0     # the strands broke: no pull until the point touches again
                elif ov > 0.0:
                    bond[ic] = 1.0     # touching: a fresh bond (no gap, no pull)
                elif bond[ic] > 0.0:
                    hm = bond[ic] - 1.0
                    if gap > hm:
                        hm = gap
                    bond[ic] = 1.0 + hm
                    if hm <= adh_peak:   # the rising (elastic) branch
                        fz -= adh_f * gap / adh_peak
                    else:                # damaged: along the secant to the envelope at the largest gap
                        fz -= adh_f * (adh_len - hm) / (adh_len - adh_peak) * gap / hm
            elif adh_mode == 10:
                bond[ic] *= leak_keep
                fz -= adh_f * bond[ic] * bond[ic] / (1.0 + gap / adh_len) ** 2
            elif adh_mode == 11:
                if gap >= adh_len:
                    bond[ic] = 0.0     # the film's bridge broke: none until the point touches again
                else:
                    if ov > 0.0:
                        bond[ic] = 1.0
                    if bond[ic] > 0.0 and un > 0.0:   # Stefan: the film resists its thickening only
                        fz -= stefan_c * (stefan_hf / (stefan_hf + gap)) ** 3 * un
            elif adh_mode == 12:
                if gap >= adh_len:
                    bond[ic] = 0.0     # the bridge broke: none until the point is pressed on again
                else:
                    if fnc > adh_make:
                        bond[ic] = 1.0     # pressed hard enough: the paste wets the plate, a bridge is made
                    if bond[ic] > 0.0 and un > 0.0:   # a yield stress: the pull only against separation
                        fz -= adh_f * min(un / 1e-3, 1.0)
            elif adh_mode == 13 and gap < adh_len:
                fz -= adh_f * (1.0 - bond[ic])   # a film wiped by sliding (bond: the wiped share, 0 fresh)
            elif adh_mode == 14:
                if ov > 0.0:   # touching the wet plate: the underside takes up water (exact over the step)
                    bond[ic] = 1.0 - (1.0 - bond[ic]) * leak_keep
                else:          # lifted: it dries, the wetness kept on the sheet
                    bond[ic] *= dry_keep
                if gap < adh_len:
                    fz -= adh_f * bond[ic]
            elif adh_mode == 15:
                if gap >= adh_len:
                    bond[ic] = 0.0     # the bridge ruptured: none until the point touches the plate again
                else:
                    if ov > 0.0:
                        bond[ic] = 1.0     # touching: the liquid wets the plate, a bridge forms
                    if bond[ic] > 0.0:     # its volume fixed: the pull falls as the neck thins with the gap
                        fz -= adh_f * (1.0 - gap / math.sqrt(gap * gap + adh_vol2))
            elif adh_mode == 16:
                if ov > 0.0:   # touching: the bonds form (exact over the step); unstretched, they pull nothing
                    bond[ic] = 1.0 - (1.0 - bond[ic]) * kon_keep
                else:          # lifted: the bonds stretched by the gap rupture at Bell's rate k0 exp(h / h_beta)
                    bond[ic] *= math.exp(-bell_k0 * math.exp(gap / bell_beta) * dtk)
                    fz -= adh_f * bond[ic] * gap / adh_len
            elif adh_mode == 17 and gap < adh_len and pf is not None:
                # the meniscus along the sheet's wetted edge: its line force at the edge's points, shrinking as the
                # edge rises out of it
                fz -= pf[ic] * (1.0 - gap / adh_len)
            elif adh_mode == 18:
                if gap >= adh_len:
                    bond[ic] = 0.0     # the bridge ruptured: none until the point touches the plate again
                else:
                    if ov > 0.0 and bond[ic] == 0.0:
                        bond[ic] = 1.0     # touching: a bridge forms, its contact line advancing (s = 0)
                    if bond[ic] > 0.0:     # the pinned line: separating turns it to receding, closing to advancing
                        sp = bond[ic] - 1.0 + un * dtk / pin_h
                        sp = min(max(sp, 0.0), 1.0)
                        bond[ic] = 1.0 + sp
                        fz -= adh_f * (pin_ca + (1.0 - pin_ca) * sp) * (1.0 - gap / adh_len)
            elif adh_mode == 19 and gap < adh_len and pf is not None:
                fz -= pf[ic]           # a sticky smear on the sheet's underside: its own points pull, up to len
            if sq_c > 0.0:
                hh = gap if gap > sq_hmin else sq_hmin
                fz -= sq_c * (sq_href / hh) ** 3 * un
            ftx = 0.0
            fty = 0.0
            if fnc > 0.0 and fr_mode == 6:
                # Dahl: the bristle's deflection z (in anc, plate frame) from 0 at each touch-down; over the step
                # z' = u - |u| (sigma0 / F_c) z is linear in z at the step's slip velocity u: solved exactly
                if incont[ic] == 0:
                    anc[ic, 0] = 0.0
                    anc[ic, 1] = 0.0
                    incont[ic] = 1
                    slide[ic] = 0
                fc_ = muk * fnc
                vm = math.sqrt(vtx * vtx + vty * vty)
                zx, zy = anc[ic, 0], anc[ic, 1]
                if fc_ <= 0.0:     # no Coulomb level (mu_k = 0): no friction
                    zx, zy, vm = 0.0, 0.0, 0.0
                elif vm > 0.0:
                    lam = fa_ * vm / fc_
                    ex = math.exp(-lam * dtk)
                    sx, sy = vtx / lam, vty / lam     # the steady deflection F_c u / (sigma0 |u|)
                    zx = sx + (zx - sx) * ex
                    zy = sy + (zy - sy) * ex
                zm = math.sqrt(zx * zx + zy * zy)
                if fa_ * zm > fc_ and zm > 0.0:   # the load fell: the bristle holds no more than F_c
                    zx *= fc_ / (fa_ * zm)
                    zy *= fc_ / (fa_ * zm)
                anc[ic, 0], anc[ic, 1] = zx, zy
                dzx = vtx - vm * fa_ * zx / fc_ if fc_ > 0.0 else 0.0
                dzy = vty - vm * fa_ * zy / fc_ if fc_ > 0.0 else 0.0
                ftx = -(fa_ * zx + fb_ * dzx)
                fty = -(fa_ * zy + fb_ * dzy)
            elif fnc > 0.0:
                if incont[ic] == 0:
                    anc[ic, 0] = lx
                    anc[ic, 1] = ly
                    incont[ic] = 1
                    slide[ic] = 0
                    if fr_mode == 11 or fr_mode == 13:
                        bond[ic] = 0.0   # a fresh contact: no age, no retarded area
                vm = math.sqrt(vtx * vtx + vty * vty)
                mus_e, muk_e = mus, muk
                if fr_mode == 11:     # rate and state: the direct effect and the contact's age
                    mu_age = muk + fb_ * math.log(1.0 + bond[ic] / rs_th0)
                    mus_e = min(mus, mu_age)
                    muk_e = mu_age + fa_ * math.log(1.0 + vm / (rs_dc / rs_th0))
                    if muk_e > mus_e:
                        mus_e = muk_e
                if fr_mode == 1:      # Stribeck, Lorentzian fall from mu_s to mu_k over v_s
                    muk_e = muk + (mus - muk) / (1.0 + (vm / fa_) ** 2)
                elif fr_mode == 2:    # velocity strengthening, logarithmic (rate-dependent)
                    muk_e = muk * (1.0 + fa_ * math.log(1.0 + vm / fb_))
                    if muk_e > mus_e:
                        mus_e = muk_e
                elif fr_mode == 4:    # generalised Stribeck (Armstrong-Helouvry): exp(-(v / v_s)^delta)
                    muk_e = muk + (mus - muk) * math.exp(-((vm / fa_) ** fb_))
                elif fr_mode == 3:    # load dependent: mu ~ (N / N0)^-gamma (soft Hertzian contact)
                    fac = (fnc / fb_) ** (-fa_)
                    fac = min(max(fac, 0.5), 2.0)
                    mus_e *= fac
                    muk_e *= fac
                elif fr_mode == 7:    # slip weakening: a lubricating film smeared out along the slip path
                    fac = 1.0 - fa_ * (1.0 - math.exp(-bond[ic] / fb_))
                    mus_e *= fac
                    muk_e *= fac
                elif fr_mode == 17:   # viscoelastic hysteresis (Grosch): a bell in log speed about the peak's
                    if vm > 0.0:
                        muk_e = muk + fa_ * math.exp(-math.log10(vm / fb_) ** 2 / hy_w2)
                    if muk_e > mus_e:
                        mus_e = muk_e
                elif fr_mode == 18:   # mixed lubrication: the film carries more of the load as v / N rises
                    muk_e = muk * (1.0 - fa_ * (1.0 - math.exp(-vm / (fb_ * fnc))))
                elif fr_mode == 15 and ov > 0.0:   # ploughing: the plate's asperities furrow the soft underside
                    fac = fa_ * math.sqrt(ov / fb_)
                    mus_e += fac
                    muk_e += fac
                if flour_r2 > 0.0 and (lx - flour_x) ** 2 + (ly - flour_y) ** 2 < flour_r2:
                    mus_e *= flour_k   # over the floured disc: the grains roll between sheet and plate
                    muk_e *= flour_k
                if mf is not None:     # the tile's own underside (an oily patch of the sheet)
                    mus_e *= mf[i]
                    muk_e *= mf[i]
                dx = lx - anc[ic, 0]
                dy = ly - anc[ic, 1]
                ftx = -kt * dx - ct * vtx
                fty = -kt * dy - ct * vty
                fm = math.sqrt(ftx * ftx + fty * fty)
                muk_b = muk_e
                if fr_mode == 5 and fm > 0.0:   # grooved plate: the cap depends on the force's direction
                    c2 = (ftx * ftx - fty * fty) / (fm * fm)   # cos 2 phi
                    mus_e *= 1.0 - fa_ * c2
                    muk_e *= 1.0 - fa_ * c2
                gx_ = 1.0
                gy_ = 0.0
                if fr_mode == 10 and fm > 0.0:   # a ratchet texture: the cap by the impending slip's direction
                    mus_e *= 1.0 - fa_ * ftx / fm
                    muk_e *= 1.0 - fa_ * ftx / fm
                if fr_mode == 8:      # the tile's own x axis in the plate frame (the sheet's grain turns with it)
                    gx_ = Rp[0, 0] * Ri[0, 0] + Rp[1, 0] * Ri[1, 0] + Rp[2, 0] * Ri[2, 0]
                    gy_ = Rp[0, 1] * Ri[0, 0] + Rp[1, 1] * Ri[1, 0] + Rp[2, 1] * Ri[2, 0]
                    gn_ = math.sqrt(gx_ * gx_ + gy_ * gy_)
                    gx_ /= gn_
                    gy_ /= gn_
                    if fm > 0.0:
                        fg = (ftx * gx_ + fty * gy_) / fm
                        c2 = 2.0 * fg * fg - 1.0   # cos 2 psi
                        mus_e *= 1.0 - fa_ * c2
                        muk_e *= 1.0 - fa_ * c2
                if fr_mode == 14:     # the nap's direction, b from the tile's own x axis, in the plate frame
                    cb_, sb_ = math.cos(fb_), math.sin(fb_)
                    gx_ = 0.0
                    gy_ = 0.0
                    for a in range(3):
                        na = cb_ * Ri[a, 0] + sb_ * Ri[a, 1]
                        gx_ += Rp[a, 0] * na
                        gy_ += Rp[a, 1] * na
                    gn_ = math.sqrt(gx_ * gx_ + gy_ * gy_)
                    gx_ /= gn_
                    gy_ /= gn_
                    if fm > 0.0:      # the cap by the impending slip's direction (against the force) to the nap
                        mus_e *= 1.0 - fa_ * (ftx * gx_ + fty * gy_) / fm
                        muk_e *= 1.0 - fa_ * (ftx * gx_ + fty * gy_) / fm
                fnf = fnc
                if fr_mode == 16:     # Derjaguin: the adhesive load adds to the contact's (a friction at no load)
                    fnf = fnc + fb_
                if fr_mode == 13:     # the area's creeping share b follows the load with tau, shrinks at once
                    if fnc > bond[ic]:
                        bond[ic] = fnc + (bond[ic] - fnc) * area_keep
                    else:
                        bond[ic] = fnc
                    fnf = (1.0 - fb_) * fnc + fb_ * bond[ic]
                lim = (muk_e if slide[ic] == 1 else mus_e) * fnf
                if fr_mode == 12:
                    # the limit ellipse in its axes (1, 2): (f1 / (1 + a))^2 + (f2 / (1 - a))^2 <= (mu N)^2
                    m1, m2 = 1.0 + fa_, 1.0 - fa_
                    f1 = el_c * ftx + el_s * fty
                    f2 = -el_s * ftx + el_c * fty
                    re_ = math.sqrt((f1 / m1) ** 2 + (f2 / m2) ** 2)
                    if re_ <= lim:
                        slide[ic] = 0
                    else:
                        slide[ic] = 1
                        lk = muk_e * fnc
                        if vm > 1e-5:   # maximum dissipation: f_i ~ m_i^2 (-v_i), on the ellipse
                            w1 = -(el_c * vtx + el_s * vty)
                            w2 = -(-el_s * vtx + el_c * vty)
                            dn_ = math.sqrt((m1 * w1) ** 2 + (m2 * w2) ** 2)
                            f1, f2 = lk * m1 * m1 * w1 / dn_, lk * m2 * m2 * w2 / dn_
                        else:           # at a slip's onset: the trial force scaled onto the ellipse
                            f1, f2 = f1 * lk / re_, f2 * lk / re_
                        ftx = el_c * f1 - el_s * f2
                        fty = el_s * f1 + el_c * f2
                        anc[ic, 0] = lx + ftx / kt
                        anc[ic, 1] = ly + fty / kt
                elif fm <= lim:
                    slide[ic] = 0
                else:
                    slide[ic] = 1
                    if vm > 1e-5:
                        ux, uy = -vtx / vm, -vty / vm
                    else:
                        ux, uy = ftx / fm, fty / fm
                    if fr_mode == 5:   # sliding: the cap along the slip direction
                        muk_e = muk_b * (1.0 - fa_ * (ux * ux - uy * uy))
                    elif fr_mode == 8:
                        ug = ux * gx_ + uy * gy_
                        muk_e = muk_b * (1.0 - fa_ * (2.0 * ug * ug - 1.0))
                    elif fr_mode == 10:   # sliding: the cap along the slip direction (-ux)
                        muk_e = muk_b * (1.0 - fa_ * ux)
                    elif fr_mode == 14:   # sliding: the cap by the slip's direction (-u) to the nap
                        muk_e = muk_b * (1.0 - fa_ * (ux * gx_ + uy * gy_))
                    ftx = muk_e * fnf * ux
                    fty = muk_e * fnf * uy
                    anc[ic, 0] = lx + ftx / kt
                    anc[ic, 1] = ly + fty / kt
                if fr_mode == 7:      # the slip path grows while sliding, heals while stuck
                    if slide[ic] == 1:
                        bond[ic] += vm * dtk
                    else:
                        bond[ic] *= heal_keep
                elif fr_mode == 9:    # the film's viscous shear, on top of the asperities' Coulomb friction
                    ftx -= film_c * vtx
                    fty -= film_c * vty
                elif fr_mode == 11:   # the age: theta' = 1 - v theta / D_c, exact over the step at the point's v
                    lam = vm / rs_dc
                    if lam * dtk > 1e-12:
                        bond[ic] = 1.0 / lam + (bond[ic] - 1.0 / lam) * math.exp(-lam * dtk)
                    else:
                        bond[ic] += dtk
                if adh_mode == 10 and slide[ic] == 1:   # rubbing charges the point towards saturation
                    bond[ic] += (1.0 - bond[ic]) * min(vm * dtk / tribo_s, 1.0)
                if adh_mode == 13:    # sliding wipes the film (over tribo_s of slip), sticking lets it wet again
                    if slide[ic] == 1:
                        bond[ic] += (1.0 - bond[ic]) * min(vm * dtk / tribo_s, 1.0)
                    else:
                        bond[ic] *= leak_keep
            else:
                incont[ic] = 0

            if curv != 0.0:   # the normal force along the surface's normal (friction kept in the plate's plane)
                ftx += fz * snx
                fty += fz * sny
                fz *= snz
            fw0 = Rp[0, 0] * ftx + Rp[0, 1] * fty + Rp[0, 2] * fz
            fw1 = Rp[1, 0] * ftx + Rp[1, 1] * fty + Rp[1, 2] * fz
            fw2 = Rp[2, 0] * ftx + Rp[2, 1] * fty + Rp[2, 2] * fz
            F[i, 0] += fw0
            F[i, 1] += fw1
            F[i, 2] += fw2
            T[i, 0] += rp[1] * fw2 - rp[2] * fw1
            T[i, 1] += rp[2] * fw0 - rp[0] * fw2
            T[i, 2] += rp[0] * fw1 - rp[1] * fw0


@nb.njit(cache=True)
def _kick(v, w, F, T, Rt, prm, h, ms):
    """Half kick: v += h F/m, w += h I_w^-1 (T - w x I_w w), I_w = R diag(I) R^T (world frame); each tile's mass
    and inertia x ms."""
    for i in range(v.shape[0]):
        m = prm[R_M] * ms[i]
        I = (prm[R_I0] * ms[i], prm[R_I1] * ms[i], prm[R_I2] * ms[i])
        R = Rt[i]
        for a in range(3):
            v[i, a] += h * F[i, a] / m
        # body-frame angular velocity and torque
        wb0 = R[0, 0] * w[i, 0] + R[1, 0] * w[i, 1] + R[2, 0] * w[i, 2]
        wb1 = R[0, 1] * w[i, 0] + R[1, 1] * w[i, 1] + R[2, 1] * w[i, 2]
        wb2 = R[0, 2] * w[i, 0] + R[1, 2] * w[i, 1] + R[2, 2] * w[i, 2]
        tb0 = R[0, 0] * T[i, 0] + R[1, 0] * T[i, 1] + R[2, 0] * T[i, 2]
        tb1 = R[0, 1] * T[i, 0] + R[1, 1] * T[i, 1] + R[2, 1] * T[i, 2]
        tb2 = R[0, 2] * T[i, 0] + R[1, 2] * T[i, 1] + R[2, 2] * T[i, 2]
        a0 = (tb0 - (wb1 * I[2] * wb2 - wb2 * I[1] * wb1)) / I[0]
        a1 = (tb1 - (wb2 * I[0] * wb0 - wb0 * I[2] * wb2)) / I[1]
        a2 = (tb2 - (wb0 * I[1] * wb1 - wb1 * I[0] * wb0)) / I[2]
        for a in range(3):
            w[i, a] += h * (R[a, 0] * a0 + R[a, 1] * a1 + R[a, 2] * a2)


@nb.njit(cache=True)
def _drift(x, v, q, w, dt):
    for i in range(x.shape[0]):
        for a in range(3):
            x[i, a] += dt * v[i, a]
        # q <- exp(w_world dt) * q
        w0, w1, w2 = w[i, 0], w[i, 1], w[i, 2]
        om = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
        if om * dt > 1e-14:
            s = math.sin(0.5 * om * dt) / om
            dw, dx, dy, dz = math.cos(0.5 * om * dt), w0 * s, w1 * s, w2 * s
        else:
            dw, dx, dy, dz = 1.0, 0.5 * w0 * dt, 0.5 * w1 * dt, 0.5 * w2 * dt
        qw, qx, qy, qz = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        nw = dw * qw - dx * qx - dy * qy - dz * qz
        nx = dw * qx + dx * qw + dy * qz - dz * qy
        ny = dw * qy - dx * qz + dy * qw + dz * qx
        nz = dw * qz + dx * qy - dy * qx + dz * qw
        inv = 1.0 / math.sqrt(nw * nw + nx * nx + ny * ny + nz * nz)
        q[i, 0], q[i, 1], q[i, 2], q[i, 3] = nw * inv, nx * inv, ny * inv, nz * inv


@nb.njit(cache=True)
def run(x, v, q, w, anc, slide, incont, bond, prm, pi, pj, eloc, traj, dt, rec_every, rec, F, T, Rt, ms, js=None,
        pf=None, jp=None, mf=None):
    """Velocity Verlet over the plate trajectory traj (one row per step, row 0 = the current time); ms each tile's
    mass (and inertia) over prm's, js each joint's stiffness (in-plane, bending) over prm's (None: alike), pf each
    contact point's own pull (adhesion mode 17; None: none), jp each bending joint's plastic set (a plastic sheet,
    updated as it yields; None: elastic), mf each tile's friction factor (None: alike).

    Records every rec_every steps the tiles' centres in the plate frame (rec[k] = (n, 3)). Returns the
    number of records written, or -1 if the state became non-finite (the caller raises)."""
    nsteps = traj.shape[0] - 1
    n = x.shape[0]
    forces(x, v, q, w, anc, slide, incont, bond, prm, pi, pj, eloc, traj[0], F, T, Rt, ms, js, pf, jp, mf)
    pp = np.empty(3)
    Rp = np.empty((3, 3))
    vp = np.empty(3)
    wp = np.empty(3)
    nrec = 0
    for k in range(nsteps):
        _kick(v, w, F, T, Rt, prm, 0.5 * dt, ms)
        _drift(x, v, q, w, dt)
        forces(x, v, q, w, anc, slide, incont, bond, prm, pi, pj, eloc, traj[k + 1], F, T, Rt, ms, js, pf, jp, mf)
        _kick(v, w, F, T, Rt, prm, 0.5 * dt, ms)
        if (k + 1) % rec_every == 0 and nrec < rec.shape[0]:
            plate_frame(traj[k + 1], pp, Rp, vp, wp)
            for i in range(n):
                r0, r1, r2 = x[i, 0] - pp[0], x[i, 1] - pp[1], x[i, 2] - pp[2]
                for a in range(3):
                    rec[nrec, i, a] = Rp[0, a] * r0 + Rp[1, a] * r1 + Rp[2, a] * r2
            nrec += 1
            if not (math.isfinite(x[0, 0]) and math.isfinite(w[0, 0])):
                return -1
    for i in range(n):
        if not (math.isfinite(x[i, 0]) and math.isfinite(x[i, 1]) and math.isfinite(x[i, 2])
                and math.isfinite(w[i, 0])):
            return -1
    return nrec
