"""Compiled (numba) integrator of the sheet-like object of the paper (section IV), 52 rigid tiles.

Why a kernel and not per-body PyBullet calls: measured on this machine (shared/notes/pybullet-probe.md),
per-step Python crossings (state reads, NumPy forces, force application) cost 550-700 us against
100-400 us for stepSimulation, and the paper's stiff contact (c_contact/m ~ 3e4 1/s) needs substeps of
tens of microseconds. So the tile dynamics -- the joint unit, the paper's contact law (1) and Coulomb
friction (2) -- are integrated here, in one compiled loop over many substeps per Python call. PyBullet
keeps the arm, the plate and the tile bodies (rendering, the robot interface): see peel_ros/sim/world.py.
A second backend integrates the very same forces with Bullet itself (peel_ros/sim/bullet_sheet.py).

State per tile i: position x (world, m), velocity v, orientation quaternion q = (w, x, y, z) (body->world),
angular velocity wb in the BODY frame, and a slide flag (friction state).

Joint unit between neighbours i, j (direction e from i to j in the tiles' rest frame), at the midpoint:
  - compression/tension (Kelvin-Voigt k_c, c_c) along e,
  - the two shear directions: stiff springs (the paper's joint is rigid there),
  - bending (Kelvin-Voigt k_b, c_b) about b = n x e, torsion about e: free (paper), yaw about n: stiff.
Contact (eq. 1), per tile (SimConfig.contact_point): f = k a^p + c da/dt for overlap a >= 0 of the link's lower
surface with the plate's top surface, clamped at f >= 0. "node" (default): a under the node, force at the node;
"corners": each lower corner carries k/4, c/4 with its own a, force (and torque) at the corner; "lowest_point":
a at the lowest corner, force at the node without the paired torque (not conservative, a documented variant).
The damping term is integrated implicitly (backward Euler in the contact point's normal velocity, with its
effective mass), stable at any dt. Friction (eq. 2): Coulomb with mu_s (stick) and mu_k (slide), opposite to
the contact point's slip velocity; the stick phase is solved implicitly at velocity level (no spring, no creep
below mu_s).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}  # no 'nnan'/'ninf': NaNs must propagate to checks

# indices into the parameter vector
(P_M, P_IXX, P_IYY, P_IZZ, P_KC, P_CC, P_KSH, P_CSH, P_KB, P_CB, P_KYAW, P_CYAW, P_KCON, P_CCON, P_EXP,
 P_MUS, P_MUK, P_VSTICK, P_HALF_D, P_HALF_L, P_HALF_PLATE, P_G, P_CONTACT_MODE,
 # unmodelled effects for the sim-to-real gap library (all 0 = the paper's model)
 P_ADHESION, P_DRAG_LIN, P_DRAG_QUAD, P_VISC, P_STRIBECK_V,
 # adhesion range (m): > 0 lets the pull reach beyond contact, decaying as exp(-gap / range)
 P_ADHESION_RANGE,
 # 1: eq. (2)'s mu f uses the elastic part of eq. (1) only (a variant; 0 = the whole contact force, the paper)
 P_FRICTION_ELASTIC,
 # 1: the adhesion pull P_ADHESION acts on a touching node as a force of its own (the contact then carries weight
 # + pull, so friction grows with it: Derjaguin's F = mu (N + A)); 0: it only lets the contact pull (tensile cap)
 P_ADHESION_LOAD,
 # squeeze film: air squeezed between a tile and the plate resists its plate-relative normal velocity,
 # -c exp(-gap / range) v_n (N s/m per tile at contact; range in m)
 P_FILM_C, P_FILM_RANGE, P_NPARAM) = range(34)

# P_CONTACT_MODE values: where eq. (1)'s overlap is measured and where its force acts
CONTACT_NODE = 0                  # under the node, force at the node
CONTACT_LOWEST_POINT_AT_NODE = 1  # at the tile's lowest corner, force at the node (no contact torque)
CONTACT_CORNERS = 2               # at each of the 4 lower corners (k/4, c/4 each), force at the corner
CONTACT_MODES = {"node": CONTACT_NODE, "lowest_point": CONTACT_LOWEST_POINT_AT_NODE, "corners": CONTACT_CORNERS}

# indices of the sinusoid plate-motion vector
# S_PHASE_X: extra phase of X(t) relative to Theta(t) (0 in eqs. (10)-(11); actuation effects shift it)
# S_RES_DT: sample period (s) of a plate residual table (kernel mode 2: the sinusoid plus the measured plate's
# motion beyond it, rows (Theta, Theta', Theta'', X, X', X'') at t = k S_RES_DT, 0 outside the table)
# S_BY, S_PHASE_Y: a lateral plate motion Y(t) = S_BY e(t) sin(omega_p t + phase + S_PHASE_Y) beside eqs.
# (10)-(11) (0 in the paper; the bar's lateral sway), in phase with -Theta(t) at S_PHASE_Y = 0
(S_A, S_B, S_W, S_RAMP, S_PHASE, S_PX, S_PY, S_PZ, S_PHASE_X, S_RES_DT, S_BY, S_PHASE_Y, S_N) = range(13)


@nb.njit(cache=True, fastmath=FASTMATH)
def _quat_to_mat(q, R):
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


@nb.njit(cache=True, fastmath=FASTMATH)
def _envelope(t, ramp):
    """Cosine amplitude ramp-in: value, 1st and 2nd time derivative."""
    if ramp <= 0.0 or t >= ramp:
        return 1.0, 0.0, 0.0
    if t <= 0.0:
        return 0.0, 0.0, 0.0
    k = math.pi / ramp
    return 0.5 * (1.0 - math.cos(k * t)), 0.5 * k * math.sin(k * t), 0.5 * k * k * math.cos(k * t)


@nb.njit(cache=True, fastmath=FASTMATH)
def sinusoid_plate(t, sp, pp, Rp, vp, wp, ap, alp):
    """Plate pose, twist and its derivative at time t for eqs. (10)-(11) with an amplitude ramp.

    The plate frame's origin is its top-surface centre at (PX + X(t), PY + Y(t), PZ); it rotates by Theta(t)
    about the world x axis (the bar axis lies in the top surface, REP 103 right-handed). Y(t) = 0 in the paper
    (S_BY = 0); a lateral sway of the bar sets it."""
    e, de, dde = _envelope(t, sp[S_RAMP])
    ph = sp[S_W] * t + sp[S_PHASE]
    s = math.sin(ph)
    c = math.cos(ph)
    w = sp[S_W]
    th = -sp[S_A] * e * s
    dth = -sp[S_A] * (de * s + e * w * c)
    ddth = -sp[S_A] * (dde * s + 2.0 * de * w * c - e * w * w * s)
    if sp[S_PHASE_X] != 0.0:
        s = math.sin(ph + sp[S_PHASE_X])
        c = math.cos(ph + sp[S_PHASE_X])
    X = sp[S_B] * e * s
    dX = sp[S_B] * (de * s + e * w * c)
    ddX = sp[S_B] * (dde * s + 2.0 * de * w * c - e * w * w * s)
    pp[0] = sp[S_PX] + X
    pp[1] = sp[S_PY]
    pp[2] = sp[S_PZ]
    Y = 0.0
    dY = 0.0
    ddY = 0.0
    if sp[S_BY] != 0.0:
        s = math.sin(ph + sp[S_PHASE_Y])
        c = math.cos(ph + sp[S_PHASE_Y])
        Y = sp[S_BY] * e * s
        dY = sp[S_BY] * (de * s + e * w * c)
        ddY = sp[S_BY] * (dde * s + 2.0 * de * w * c - e * w * w * s)
        pp[1] = sp[S_PY] + Y
    ct = math.cos(th)
    st = math.sin(th)
    Rp[0, 0] = 1.0
    Rp[0, 1] = 0.0
    Rp[0, 2] = 0.0
    Rp[1, 0] = 0.0
    Rp[1, 1] = ct
    Rp[1, 2] = -st
    Rp[2, 0] = 0.0
    Rp[2, 1] = st
    Rp[2, 2] = ct
    vp[0] = dX
    vp[1] = dY
    vp[2] = 0.0
    wp[0] = dth
    wp[1] = 0.0
    wp[2] = 0.0
    ap[0] = ddX
    ap[1] = ddY
    ap[2] = 0.0
    alp[0] = ddth
    alp[1] = 0.0
    alp[2] = 0.0


@nb.njit(cache=True, fastmath=FASTMATH)
def residual_plate(t, sp, tab, pp, Rp, vp, wp, ap, alp):
    """As :func:`sinusoid_plate`, plus the residual table tab (rows Theta, Theta', Theta'', X, X', X'' every
    sp[S_RES_DT] s from t = 0, linear between rows, 0 outside): a measured plate that is not a sinusoid."""
    sinusoid_plate(t, sp, pp, Rp, vp, wp, ap, alp)
    u = t / sp[S_RES_DT]
    k = int(math.floor(u))
    if k < 0 or k >= tab.shape[0] - 1:
        return
    f = u - k
    g = 1.0 - f
    th = math.atan2(Rp[2, 1], Rp[1, 1]) + g * tab[k, 0] + f * tab[k + 1, 0]
    wp[0] += g * tab[k, 1] + f * tab[k + 1, 1]
    alp[0] += g * tab[k, 2] + f * tab[k + 1, 2]
    pp[0] += g * tab[k, 3] + f * tab[k + 1, 3]
    vp[0] += g * tab[k, 4] + f * tab[k + 1, 4]
    ap[0] += g * tab[k, 5] + f * tab[k + 1, 5]
    ct = math.cos(th)
    st = math.sin(th)
    Rp[1, 1] = ct
    Rp[1, 2] = -st
    Rp[2, 1] = st
    Rp[2, 2] = ct


@nb.njit(cache=True, fastmath=FASTMATH, inline="always")
def _apply_at_node(F, react, i, fc0, fc1, fc2, r0, r1, r2):
    """Contact force (fc0, fc1, fc2) on node i, and its reaction (force, and moment about the plate frame's
    origin, the node at r) on the plate."""
    F[i, 0] += fc0
    F[i, 1] += fc1
    F[i, 2] += fc2
    react[0] -= fc0
    react[1] -= fc1
    react[2] -= fc2
    react[3] -= r1 * fc2 - r2 * fc1
    react[4] -= r2 * fc0 - r0 * fc2
    react[5] -= r0 * fc1 - r1 * fc0


@nb.njit(cache=True, fastmath=FASTMATH, inline="always")
def _apply_at_corner(F, T, react, i, fc0, fc1, fc2, rw0, rw1, rw2, r0, r1, r2):
    """Contact force at a corner of tile i: on the node with its torque about the node (lever rw), and its
    reaction on the plate (the corner at r in the plate frame). The corner contact mode's twin of
    :func:`_apply_at_node` plus the torque."""
    T[i, 0] += rw1 * fc2 - rw2 * fc1
    T[i, 1] += rw2 * fc0 - rw0 * fc2
    T[i, 2] += rw0 * fc1 - rw1 * fc0
    _apply_at_node(F, react, i, fc0, fc1, fc2, r0, r1, r2)


@nb.njit(cache=True, fastmath=FASTMATH, inline="always")
def _coulomb(ftx, fty, vtx, vty, ffr, slide, mus, muk, stribeck_v, vstick, visc):
    """Eq. (2) at one contact: the stick force (ftx, fty) that zeroes the slip (vtx, vty) at the end of the step
    is kept while it stays within mu f (mu_s from stick, mu_k while sliding: re-stick when kinetic friction can
    stop the slip); otherwise slide with mu_k f (+ the viscous term) opposite to the slip. Returns
    (ftx, fty, slide)."""
    ftm = math.sqrt(ftx * ftx + fty * fty)
    vm = math.sqrt(vtx * vtx + vty * vty)
    mukv = muk
    if stribeck_v > 0.0:
        # effect "viscous_friction" (Stribeck part): kinetic friction falls from mu_s to mu_k with speed
        mukv = muk + (mus - muk) * math.exp(-(vm / stribeck_v) ** 2)
    lim = (mukv if slide == 1 else mus) * ffr
    if ftm <= lim:
        return ftx, fty, 0
    if vm > vstick:
        return -(mukv * ffr + visc * vm) * vtx / vm, -(mukv * ffr + visc * vm) * vty / vm, 1
    sc2 = mukv * ffr / ftm
    return ftx * sc2, fty * sc2, 1


@nb.njit(cache=True, fastmath=FASTMATH)
def compute_forces(x, v, q, wb, fslide, pi, pj, eloc, prm, pp, Rp, vp, wp, ap, alp, dt,
                   F, T, Rt, flags, react, update_friction):
    """Forces F and torques T (world) on every tile; updates the friction state when update_friction.

    flags[0] = 1 if the left half (plate-frame y above the object's centre) touches, flags[1] for the right,
    flags[2] = number of tiles in contact. react[0:3] += force and react[3:6] += torque (about the plate
    origin) the sheet exerts on the plate."""
    n = x.shape[0]
    m = prm[P_M]
    g = prm[P_G]
    dlin = prm[P_DRAG_LIN]
    dquad = prm[P_DRAG_QUAD]
    for i in range(n):
        _quat_to_mat(q[i], Rt[i])
        F[i, 0] = 0.0
        F[i, 1] = 0.0
        F[i, 2] = -m * g
        T[i, 0] = 0.0
        T[i, 1] = 0.0
        T[i, 2] = 0.0
        if dlin != 0.0 or dquad != 0.0:
            # effect "air_drag": still air, force along the tile normal: -(c1 + c2 |v_n|) v_n
            Ri = Rt[i]
            vn = v[i, 0] * Ri[0, 2] + v[i, 1] * Ri[1, 2] + v[i, 2] * Ri[2, 2]
            fd = -(dlin + dquad * abs(vn)) * vn
            F[i, 0] += fd * Ri[0, 2]
            F[i, 1] += fd * Ri[1, 2]
            F[i, 2] += fd * Ri[2, 2]
    half_l = prm[P_HALF_L]
    kc = prm[P_KC]
    cc = prm[P_CC]
    ksh = prm[P_KSH]
    csh = prm[P_CSH]
    kb = prm[P_KB]
    cb = prm[P_CB]
    kyaw = prm[P_KYAW]
    cyaw = prm[P_CYAW]
    wi = np.empty(3)
    wj = np.empty(3)
    ri = np.empty(3)
    rj = np.empty(3)
    for k in range(pi.shape[0]):
        i = pi[k]
        j = pj[k]
        Ri = Rt[i]
        Rj = Rt[j]
        ex, ey, ez = eloc[k, 0], eloc[k, 1], eloc[k, 2]
        # world angular velocities
        for a in range(3):
            wi[a] = Ri[a, 0] * wb[i, 0] + Ri[a, 1] * wb[i, 1] + Ri[a, 2] * wb[i, 2]
            wj[a] = Rj[a, 0] * wb[j, 0] + Rj[a, 1] * wb[j, 1] + Rj[a, 2] * wb[j, 2]
            ri[a] = half_l * (Ri[a, 0] * ex + Ri[a, 1] * ey + Ri[a, 2] * ez)
            rj[a] = -half_l * (Rj[a, 0] * ex + Rj[a, 1] * ey + Rj[a, 2] * ez)
        # joint frame: e (mean bar direction), n (mean normal, orthogonalised), b = n x e
        e0 = ri[0] - rj[0]
        e1 = ri[1] - rj[1]
        e2 = ri[2] - rj[2]
        inv = 1.0 / math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
        e0 *= inv
        e1 *= inv
        e2 *= inv
        n0 = Ri[0, 2] + Rj[0, 2]
        n1 = Ri[1, 2] + Rj[1, 2]
        n2 = Ri[2, 2] + Rj[2, 2]
        dn = n0 * e0 + n1 * e1 + n2 * e2
        n0 -= dn * e0
        n1 -= dn * e1
        n2 -= dn * e2
        inv = 1.0 / math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        n0 *= inv
        n1 *= inv
        n2 *= inv
        b0 = n1 * e2 - n2 * e1
        b1 = n2 * e0 - n0 * e2
        b2 = n0 * e1 - n1 * e0
        # separation of the attachment points and its rate
        d0 = x[j, 0] + rj[0] - x[i, 0] - ri[0]
        d1 = x[j, 1] + rj[1] - x[i, 1] - ri[1]
        d2 = x[j, 2] + rj[2] - x[i, 2] - ri[2]
        vd0 = (v[j, 0] + wj[1] * rj[2] - wj[2] * rj[1]) - (v[i, 0] + wi[1] * ri[2] - wi[2] * ri[1])
        vd1 = (v[j, 1] + wj[2] * rj[0] - wj[0] * rj[2]) - (v[i, 1] + wi[2] * ri[0] - wi[0] * ri[2])
        vd2 = (v[j, 2] + wj[0] * rj[1] - wj[1] * rj[0]) - (v[i, 2] + wi[0] * ri[1] - wi[1] * ri[0])
        fe = -(kc * (d0 * e0 + d1 * e1 + d2 * e2) + cc * (vd0 * e0 + vd1 * e1 + vd2 * e2))
        fb = -(ksh * (d0 * b0 + d1 * b1 + d2 * b2) + csh * (vd0 * b0 + vd1 * b1 + vd2 * b2))
        fn = -(ksh * (d0 * n0 + d1 * n1 + d2 * n2) + csh * (vd0 * n0 + vd1 * n1 + vd2 * n2))
        f0 = fe * e0 + fb * b0 + fn * n0
        f1 = fe * e1 + fb * b1 + fn * n1
        f2 = fe * e2 + fb * b2 + fn * n2
        F[j, 0] += f0
        F[j, 1] += f1
        F[j, 2] += f2
        F[i, 0] -= f0
        F[i, 1] -= f1
        F[i, 2] -= f2
        T[j, 0] += rj[1] * f2 - rj[2] * f1
        T[j, 1] += rj[2] * f0 - rj[0] * f2
        T[j, 2] += rj[0] * f1 - rj[1] * f0
        T[i, 0] -= ri[1] * f2 - ri[2] * f1
        T[i, 1] -= ri[2] * f0 - ri[0] * f2
        T[i, 2] -= ri[0] * f1 - ri[1] * f0
        # relative rotation q_rel = conj(q_i) * q_j (in i's body frame) -> rotation vector -> world
        aw, ax, ay, az = q[i, 0], -q[i, 1], -q[i, 2], -q[i, 3]
        bw, bx, by, bz = q[j, 0], q[j, 1], q[j, 2], q[j, 3]
        rw = aw * bw - ax * bx - ay * by - az * bz
        rx = aw * bx + ax * bw + ay * bz - az * by
        ry = aw * by - ax * bz + ay * bw + az * bx
        rz = aw * bz + ax * by - ay * bx + az * bw
        if rw < 0.0:
            rw, rx, ry, rz = -rw, -rx, -ry, -rz
        sv = math.sqrt(rx * rx + ry * ry + rz * rz)
        if sv > 1e-12:
            sc = 2.0 * math.atan2(sv, rw) / sv
        else:
            sc = 2.0
        px = sc * rx
        py = sc * ry
        pz = sc * rz
        phw0 = Ri[0, 0] * px + Ri[0, 1] * py + Ri[0, 2] * pz
        phw1 = Ri[1, 0] * px + Ri[1, 1] * py + Ri[1, 2] * pz
        phw2 = Ri[2, 0] * px + Ri[2, 1] * py + Ri[2, 2] * pz
        wr0 = wj[0] - wi[0]
        wr1 = wj[1] - wi[1]
        wr2 = wj[2] - wi[2]
        tb = -(kb * (phw0 * b0 + phw1 * b1 + phw2 * b2) + cb * (wr0 * b0 + wr1 * b1 + wr2 * b2))
        tn = -(kyaw * (phw0 * n0 + phw1 * n1 + phw2 * n2) + cyaw * (wr0 * n0 + wr1 * n1 + wr2 * n2))
        t0 = tb * b0 + tn * n0
        t1 = tb * b1 + tn * n1
        t2 = tb * b2 + tn * n2
        T[j, 0] += t0
        T[j, 1] += t1
        T[j, 2] += t2
        T[i, 0] -= t0
        T[i, 1] -= t1
        T[i, 2] -= t2

    # ---- plate contact, eqs. (1)-(2) ----------------------------------------------------------------
    kcon = prm[P_KCON]
    ccon = prm[P_CCON]
    pexp = prm[P_EXP]
    mus = prm[P_MUS]
    muk = prm[P_MUK]
    vstick = prm[P_VSTICK]
    half_d = prm[P_HALF_D]
    half_plate = prm[P_HALF_PLATE]
    adhesion = prm[P_ADHESION]
    adh_range = prm[P_ADHESION_RANGE]
    adh_load = prm[P_ADHESION_LOAD] > 0.5
    film_c = prm[P_FILM_C]
    film_range = prm[P_FILM_RANGE]
    visc = prm[P_VISC]
    stribeck_v = prm[P_STRIBECK_V]
    # object centre's plate-frame y (for the two "legs")
    ymean = 0.0
    for i in range(n):
        ymean += Rp[0, 1] * (x[i, 0] - pp[0]) + Rp[1, 1] * (x[i, 1] - pp[1]) + Rp[2, 1] * (x[i, 2] - pp[2])
    ymean /= n
    left = 0
    right = 0
    ncon = 0
    nx, ny, nz = Rp[0, 2], Rp[1, 2], Rp[2, 2]
    mode = int(prm[P_CONTACT_MODE] + 0.5)
    fric_elastic = prm[P_FRICTION_ELASTIC] > 0.5
    cbuf = np.zeros((4, 12))  # per corner: touching, f, slip velocity (2), surface acceleration (2), lever, position
    I0 = prm[P_IXX]
    I1 = prm[P_IYY]
    I2 = prm[P_IZZ]
    lowest_point = mode == CONTACT_LOWEST_POINT_AT_NODE
    for i in range(n):
        if mode == CONTACT_CORNERS:
            # the four corners of the tile's lower face, each a contact point carrying a quarter of eq. (1)
            touch = 0
            Ri = Rt[i]
            hn = (x[i, 0] - pp[0]) * nx + (x[i, 1] - pp[1]) * ny + (x[i, 2] - pp[2]) * nz
            hu = Ri[0, 0] * nx + Ri[1, 0] * ny + Ri[2, 0] * nz
            hw = Ri[0, 1] * nx + Ri[1, 1] * ny + Ri[2, 1] * nz
            ht = Ri[0, 2] * nx + Ri[1, 2] * ny + Ri[2, 2] * nz
            # the tile's slip at the node and the plate surface's acceleration there: eq. (2) acts on the tile's
            # translation (its friction forces act at the corners, with their torques)
            q0 = x[i, 0] - pp[0]
            q1 = x[i, 1] - pp[1]
            q2 = x[i, 2] - pp[2]
            g0 = wp[1] * q2 - wp[2] * q1
            g1 = wp[2] * q0 - wp[0] * q2
            g2 = wp[0] * q1 - wp[1] * q0
            sv0 = v[i, 0] - vp[0] - g0
            sv1 = v[i, 1] - vp[1] - g1
            sv2 = v[i, 2] - vp[2] - g2
            sa0 = ap[0] + alp[1] * q2 - alp[2] * q1 + wp[1] * g2 - wp[2] * g1
            sa1 = ap[1] + alp[2] * q0 - alp[0] * q2 + wp[2] * g0 - wp[0] * g2
            sa2 = ap[2] + alp[0] * q1 - alp[1] * q0 + wp[0] * g1 - wp[1] * g0
            nvx = sv0 * Rp[0, 0] + sv1 * Rp[1, 0] + sv2 * Rp[2, 0]
            nvy = sv0 * Rp[0, 1] + sv1 * Rp[1, 1] + sv2 * Rp[2, 1]
            nax = sa0 * Rp[0, 0] + sa1 * Rp[1, 0] + sa2 * Rp[2, 0]
            nay = sa0 * Rp[0, 1] + sa1 * Rp[1, 1] + sa2 * Rp[2, 1]
            # the tangential forces on the tile before its contacts
            f0x = F[i, 0] * Rp[0, 0] + F[i, 1] * Rp[1, 0] + F[i, 2] * Rp[2, 0]
            f0y = F[i, 0] * Rp[0, 1] + F[i, 1] * Rp[1, 1] + F[i, 2] * Rp[2, 1]
            for cc_ in range(4):
                sx = half_l if (cc_ & 1) else -half_l
                sy = half_l if (cc_ & 2) else -half_l
                # cheap test first: the corner's height above the plate
                hz = hn + sx * hu + sy * hw - half_d * ht
                if hz >= 0.0:
                    if update_friction:
                        fslide[i] &= ~(1 << cc_)
                    continue
                c = cc_
                sz = -half_d
                ks = 0.25 * kcon
                cs = 0.25 * ccon
                R = Ri
                rw0 = R[0, 0] * sx + R[0, 1] * sy + R[0, 2] * sz
                rw1 = R[1, 0] * sx + R[1, 1] * sy + R[1, 2] * sz
                rw2 = R[2, 0] * sx + R[2, 1] * sy + R[2, 2] * sz
                r0 = x[i, 0] + rw0 - pp[0]
                r1 = x[i, 1] + rw1 - pp[1]
                r2 = x[i, 2] + rw2 - pp[2]
                lx = Rp[0, 0] * r0 + Rp[1, 0] * r1 + Rp[2, 0] * r2
                ly = Rp[0, 1] * r0 + Rp[1, 1] * r1 + Rp[2, 1] * r2
                lz = Rp[0, 2] * r0 + Rp[1, 2] * r1 + Rp[2, 2] * r2
                a = -lz
                hp = half_plate
                if a <= 0.0 or a > 2.0 * half_d or abs(lx) > hp or abs(ly) > hp:
                    if update_friction:
                        fslide[i] &= ~(1 << c)
                    continue
                touch = 1
                # tile angular velocity (world), angular acceleration from the torques already on it (body -> world)
                w0, w1, w2 = wb[i, 0], wb[i, 1], wb[i, 2]
                tb0 = R[0, 0] * T[i, 0] + R[1, 0] * T[i, 1] + R[2, 0] * T[i, 2]
                tb1 = R[0, 1] * T[i, 0] + R[1, 1] * T[i, 1] + R[2, 1] * T[i, 2]
                tb2 = R[0, 2] * T[i, 0] + R[1, 2] * T[i, 1] + R[2, 2] * T[i, 2]
                al0 = (tb0 - (w1 * I2 * w2 - w2 * I1 * w1)) / I0
                al1 = (tb1 - (w2 * I0 * w0 - w0 * I2 * w2)) / I1
                al2 = (tb2 - (w0 * I1 * w1 - w1 * I0 * w0)) / I2
                # rotational part of the point's acceleration in the body frame: al x rb + w x (w x rb)
                c0 = w1 * sz - w2 * sy
                c1 = w2 * sx - w0 * sz
                c2 = w0 * sy - w1 * sx
                qb0 = al1 * sz - al2 * sy + w1 * c2 - w2 * c1
                qb1 = al2 * sx - al0 * sz + w2 * c0 - w0 * c2
                qb2 = al0 * sy - al1 * sx + w0 * c1 - w1 * c0
                ao0 = F[i, 0] / m + R[0, 0] * qb0 + R[0, 1] * qb1 + R[0, 2] * qb2
                ao1 = F[i, 1] / m + R[1, 0] * qb0 + R[1, 1] * qb1 + R[1, 2] * qb2
                ao2 = F[i, 2] / m + R[2, 0] * qb0 + R[2, 1] * qb1 + R[2, 2] * qb2
                # the point's velocity (world): v + w x rw (w x rb in the body frame, rotated)
                vq0 = v[i, 0] + R[0, 0] * c0 + R[0, 1] * c1 + R[0, 2] * c2
                vq1 = v[i, 1] + R[1, 0] * c0 + R[1, 1] * c1 + R[1, 2] * c2
                vq2 = v[i, 2] + R[2, 0] * c0 + R[2, 1] * c1 + R[2, 2] * c2
                # plate surface velocity and acceleration at the point
                vs0 = vp[0] + wp[1] * r2 - wp[2] * r1
                vs1 = vp[1] + wp[2] * r0 - wp[0] * r2
                vs2 = vp[2] + wp[0] * r1 - wp[1] * r0
                d0 = wp[1] * r2 - wp[2] * r1
                d1 = wp[2] * r0 - wp[0] * r2
                d2 = wp[0] * r1 - wp[1] * r0
                as0 = ap[0] + alp[1] * r2 - alp[2] * r1 + wp[1] * d2 - wp[2] * d1
                as1 = ap[1] + alp[2] * r0 - alp[0] * r2 + wp[2] * d0 - wp[0] * d2
                as2 = ap[2] + alp[0] * r1 - alp[1] * r0 + wp[0] * d1 - wp[1] * d0
                vr0 = vq0 - vs0
                vr1 = vq1 - vs1
                vr2 = vq2 - vs2
                ra0 = ao0 - as0
                ra1 = ao1 - as1
                ra2 = ao2 - as2
                # inverse effective mass along the plate normal: 1/m + sum_k ((rb x n_b)_k)^2 / I_k
                db0 = R[0, 0] * Rp[0, 2] + R[1, 0] * Rp[1, 2] + R[2, 0] * Rp[2, 2]
                db1 = R[0, 1] * Rp[0, 2] + R[1, 1] * Rp[1, 2] + R[2, 1] * Rp[2, 2]
                db2 = R[0, 2] * Rp[0, 2] + R[1, 2] * Rp[1, 2] + R[2, 2] * Rp[2, 2]
                e0 = sy * db2 - sz * db1
                e1 = sz * db0 - sx * db2
                e2 = sx * db1 - sy * db0
                imz = 1.0 / m + e0 * e0 / I0 + e1 * e1 / I1 + e2 * e2 / I2
                vtx = vr0 * Rp[0, 0] + vr1 * Rp[1, 0] + vr2 * Rp[2, 0]
                vty = vr0 * Rp[0, 1] + vr1 * Rp[1, 1] + vr2 * Rp[2, 1]
                u = vr0 * Rp[0, 2] + vr1 * Rp[1, 2] + vr2 * Rp[2, 2]
                raz = ra0 * Rp[0, 2] + ra1 * Rp[1, 2] + ra2 * Rp[2, 2]
                fnrm = (ks * a ** pexp - cs * (u + dt * raz)) / (1.0 + cs * dt * imz)
                fadh = 0.0
                if fnrm < 0.0:
                    fadh = max(fnrm, -adhesion)
                    fnrm = 0.0
                ffr = min(fnrm, ks * a ** pexp) if fric_elastic else fnrm
                # the normal force now (its torque included); eq. (2) below, once the tile's corners are known
                fn = fnrm + fadh
                fc0 = fn * Rp[0, 2]
                fc1 = fn * Rp[1, 2]
                fc2 = fn * Rp[2, 2]
                _apply_at_corner(F, T, react, i, fc0, fc1, fc2, rw0, rw1, rw2, r0, r1, r2)
                cb = cbuf[c]
                cb[0] = 1.0
                cb[1] = ffr
                cb[2] = vtx
                cb[3] = vty
                cb[4] = as0 * Rp[0, 0] + as1 * Rp[1, 0] + as2 * Rp[2, 0]
                cb[5] = as0 * Rp[0, 1] + as1 * Rp[1, 1] + as2 * Rp[2, 1]
                cb[6] = rw0
                cb[7] = rw1
                cb[8] = rw2
                cb[9] = r0
                cb[10] = r1
                cb[11] = r2
            # eq. (2) at the corners: the stick force that zeroes the tile's slip at the end of the step, shared in
            # proportion to the corners' normal forces (so the corners hold together what mu_s sum f can hold:
            # Coulomb for the tile), each corner sliding with mu_k f_c opposite to the tile's slip otherwise
            fsum = 0.0
            for cc_ in range(4):
                if cbuf[cc_, 0] > 0.0:
                    fsum += cbuf[cc_, 1]
            for cc_ in range(4):
                cb = cbuf[cc_]
                if cb[0] == 0.0:
                    continue
                cb[0] = 0.0
                c = cc_
                ffr = cb[1]
                vtx = nvx
                vty = nvy
                share = ffr / fsum if fsum > 0.0 else 0.25
                ftx = share * (m * (nax - vtx / dt) - f0x)
                fty = share * (m * (nay - vty / dt) - f0y)
                ftx, fty, slide = _coulomb(ftx, fty, vtx, vty, ffr, (fslide[i] >> c) & 1, mus, muk, stribeck_v,
                                           vstick, visc)
                if update_friction:
                    if slide == 1:
                        fslide[i] |= (1 << c)
                    else:
                        fslide[i] &= ~(1 << c)
                fc0 = ftx * Rp[0, 0] + fty * Rp[0, 1]
                fc1 = ftx * Rp[1, 0] + fty * Rp[1, 1]
                fc2 = ftx * Rp[2, 0] + fty * Rp[2, 1]
                rw0, rw1, rw2, r0, r1, r2 = cb[6], cb[7], cb[8], cb[9], cb[10], cb[11]
                _apply_at_corner(F, T, react, i, fc0, fc1, fc2, rw0, rw1, rw2, r0, r1, r2)
            if touch:
                ncon += 1
                ly = Rp[0, 1] * (x[i, 0] - pp[0]) + Rp[1, 1] * (x[i, 1] - pp[1]) + Rp[2, 1] * (x[i, 2] - pp[2])
                if ly > ymean:
                    left = 1
                else:
                    right = 1
            continue
        r0 = x[i, 0] - pp[0]
        r1 = x[i, 1] - pp[1]
        r2 = x[i, 2] - pp[2]
        lx = Rp[0, 0] * r0 + Rp[1, 0] * r1 + Rp[2, 0] * r2
        ly = Rp[0, 1] * r0 + Rp[1, 1] * r1 + Rp[2, 1] * r2
        lz = Rp[0, 2] * r0 + Rp[1, 2] * r1 + Rp[2, 2] * r2
        Ri = Rt[i]
        if lowest_point:
            # eq. (1)'s a: gap between the plate's surface and the link's (lower) surface, i.e. its lowest
            # point: the tile's box corner nearest the plate (equals the node's for a flat tile)
            tn = Ri[0, 2] * nx + Ri[1, 2] * ny + Ri[2, 2] * nz
            un = Ri[0, 0] * nx + Ri[1, 0] * ny + Ri[2, 0] * nz
            wn = Ri[0, 1] * nx + Ri[1, 1] * ny + Ri[2, 1] * nz
            a = half_d * abs(tn) + half_l * (abs(un) + abs(wn)) - lz
        else:
            a = half_d - lz
        # no overlap, off the plate's top face, or deeper than the tile is thick (came from below the plate)
        if a <= 0.0 or a > 2.0 * half_d or abs(lx) > half_plate or abs(ly) > half_plate:
            if update_friction:
                fslide[i] = 0
            if adh_range > 0.0 and a <= 0.0 and a > -8.0 * adh_range and abs(lx) <= half_plate \
                    and abs(ly) <= half_plate:
                # effect "adhesion" with a range: a pull toward the plate that decays with the gap
                fp = -adhesion * math.exp(a / adh_range)
                _apply_at_node(F, react, i, fp * nx, fp * ny, fp * nz, r0, r1, r2)
            if film_c > 0.0 and a <= 0.0 and a > -8.0 * film_range and abs(lx) <= half_plate \
                    and abs(ly) <= half_plate:
                # effect "air_drag", squeeze-film form: the film resists the node's plate-relative normal speed
                un_f = (v[i, 0] - (vp[0] + wp[1] * r2 - wp[2] * r1)) * nx \
                    + (v[i, 1] - (vp[1] + wp[2] * r0 - wp[0] * r2)) * ny \
                    + (v[i, 2] - (vp[2] + wp[0] * r1 - wp[1] * r0)) * nz
                ff = -film_c * math.exp(a / film_range) * un_f
                _apply_at_node(F, react, i, ff * nx, ff * ny, ff * nz, r0, r1, r2)
            continue
        # plate surface point velocity and acceleration at the node
        vs0 = vp[0] + wp[1] * r2 - wp[2] * r1
        vs1 = vp[1] + wp[2] * r0 - wp[0] * r2
        vs2 = vp[2] + wp[0] * r1 - wp[1] * r0
        c0 = wp[1] * r2 - wp[2] * r1
        c1 = wp[2] * r0 - wp[0] * r2
        c2 = wp[0] * r1 - wp[1] * r0
        as0 = ap[0] + alp[1] * r2 - alp[2] * r1 + wp[1] * c2 - wp[2] * c1
        as1 = ap[1] + alp[2] * r0 - alp[0] * r2 + wp[2] * c0 - wp[0] * c2
        as2 = ap[2] + alp[0] * r1 - alp[1] * r0 + wp[0] * c1 - wp[1] * c0
        vr0 = v[i, 0] - vs0
        vr1 = v[i, 1] - vs1
        vr2 = v[i, 2] - vs2
        u = vr0 * nx + vr1 * ny + vr2 * nz          # separating normal velocity (= -da/dt)
        if adh_load and adhesion > 0.0:
            # effect "adhesion", load form: the pull acts on the touching node (before eq. (1) is solved for it)
            _apply_at_node(F, react, i, -adhesion * nx, -adhesion * ny, -adhesion * nz, r0, r1, r2)
        if film_c > 0.0:
            # effect "air_drag", squeeze-film form, at contact (gap 0)
            _apply_at_node(F, react, i, -film_c * u * nx, -film_c * u * ny, -film_c * u * nz, r0, r1, r2)
        fo = F[i, 0] * nx + F[i, 1] * ny + F[i, 2] * nz
        asn = as0 * nx + as1 * ny + as2 * nz
        # eq. (1), damping implicit in the node's normal velocity at the end of the step
        fnrm = (kcon * a ** pexp - ccon * (u + dt * (fo / m - asn))) / (1.0 + ccon * dt / m)
        fadh = 0.0
        if fnrm < 0.0:
            # effect "adhesion": the contact may pull, up to P_ADHESION newtons per node, while overlapping
            # (the load form's pull is already on the node)
            fadh = 0.0 if adh_load else max(fnrm, -adhesion)
            fnrm = 0.0
        ffr = min(fnrm, kcon * a ** pexp) if fric_elastic else fnrm
        ncon += 1
        if ly > ymean:
            left = 1
        else:
            right = 1
        # eq. (2): Coulomb friction. Stick = the tangential force that brings the node's slip velocity to zero
        # at the end of this step (implicit, like the normal force), accepted while it stays within mu f
        # (mu_s from stick, mu_k while sliding: re-stick when the slip can be stopped by kinetic friction);
        # otherwise slide with mu_k f opposite to the slip velocity.
        vtx = vr0 * Rp[0, 0] + vr1 * Rp[1, 0] + vr2 * Rp[2, 0]
        vty = vr0 * Rp[0, 1] + vr1 * Rp[1, 1] + vr2 * Rp[2, 1]
        fox = F[i, 0] * Rp[0, 0] + F[i, 1] * Rp[1, 0] + F[i, 2] * Rp[2, 0]
        foy = F[i, 0] * Rp[0, 1] + F[i, 1] * Rp[1, 1] + F[i, 2] * Rp[2, 1]
        asx = as0 * Rp[0, 0] + as1 * Rp[1, 0] + as2 * Rp[2, 0]
        asy = as0 * Rp[0, 1] + as1 * Rp[1, 1] + as2 * Rp[2, 1]
        ftx = m * (asx - vtx / dt) - fox
        fty = m * (asy - vty / dt) - foy
        ftx, fty, slide = _coulomb(ftx, fty, vtx, vty, ffr, fslide[i], mus, muk, stribeck_v, vstick, visc)
        if update_friction:
            fslide[i] = slide
        fnrm += fadh
        fc0 = fnrm * nx + ftx * Rp[0, 0] + fty * Rp[0, 1]
        fc1 = fnrm * ny + ftx * Rp[1, 0] + fty * Rp[1, 1]
        fc2 = fnrm * nz + ftx * Rp[2, 0] + fty * Rp[2, 1]
        _apply_at_node(F, react, i, fc0, fc1, fc2, r0, r1, r2)
    flags[0] = left
    flags[1] = right
    flags[2] = ncon


@nb.njit(cache=True, fastmath=FASTMATH)
def _integrate(x, v, q, wb, F, T, Rt, prm, dt):
    """Symplectic (semi-implicit) Euler for each tile; rotation in the body frame with gyroscopic term."""
    n = x.shape[0]
    m = prm[P_M]
    I0 = prm[P_IXX]
    I1 = prm[P_IYY]
    I2 = prm[P_IZZ]
    for i in range(n):
        R = Rt[i]
        for a in range(3):
            v[i, a] += dt * F[i, a] / m
            x[i, a] += dt * v[i, a]
        tb0 = R[0, 0] * T[i, 0] + R[1, 0] * T[i, 1] + R[2, 0] * T[i, 2]
        tb1 = R[0, 1] * T[i, 0] + R[1, 1] * T[i, 1] + R[2, 1] * T[i, 2]
        tb2 = R[0, 2] * T[i, 0] + R[1, 2] * T[i, 1] + R[2, 2] * T[i, 2]
        w0, w1, w2 = wb[i, 0], wb[i, 1], wb[i, 2]
        # tau - w x (I w)
        g0 = tb0 - (w1 * I2 * w2 - w2 * I1 * w1)
        g1 = tb1 - (w2 * I0 * w0 - w0 * I2 * w2)
        g2 = tb2 - (w0 * I1 * w1 - w1 * I0 * w0)
        w0 += dt * g0 / I0
        w1 += dt * g1 / I1
        w2 += dt * g2 / I2
        wb[i, 0] = w0
        wb[i, 1] = w1
        wb[i, 2] = w2
        # q <- q * exp(w dt / 2)
        ang = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2) * dt
        if ang > 1e-14:
            s = math.sin(0.5 * ang) / (ang / dt)
            dw = math.cos(0.5 * ang)
            dx, dy, dz = w0 * s, w1 * s, w2 * s
        else:
            dw, dx, dy, dz = 1.0, 0.5 * w0 * dt, 0.5 * w1 * dt, 0.5 * w2 * dt
        qw, qx, qy, qz = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        nw = qw * dw - qx * dx - qy * dy - qz * dz
        nx_ = qw * dx + qx * dw + qy * dz - qz * dy
        ny_ = qw * dy - qx * dz + qy * dw + qz * dx
        nz_ = qw * dz + qx * dy - qy * dx + qz * dw
        inv = 1.0 / math.sqrt(nw * nw + nx_ * nx_ + ny_ * ny_ + nz_ * nz_)
        q[i, 0] = nw * inv
        q[i, 1] = nx_ * inv
        q[i, 2] = ny_ * inv
        q[i, 3] = nz_ * inv


@nb.njit(cache=True, fastmath=FASTMATH, nogil=True)
def run_substeps(x, v, q, wb, fslide, pi, pj, eloc, prm, dt, nsub, t0, mode, sp, traj,
                 F, T, Rt, out_flags, react):
    """Advance nsub substeps of dt from time t0.

    mode 0: the plate follows eqs. (10)-(11) with parameters sp (see S_*).
    mode 2: as mode 0 plus the residual table traj (see :func:`residual_plate`).
    mode 1: the plate state at each substep is traj[k] = (p(3), R(9), v(3), w(3), a(3), alpha(3)).
    out_flags: [some instant with both halves airborne, some instant with at least one half airborne,
    min tiles in contact, sum of tiles in contact]; react accumulates the plate reaction (sum over substeps).
    Returns False if a non-finite value appeared (the caller raises DivergenceError)."""
    pp = np.empty(3)
    Rp = np.empty((3, 3))
    vp = np.empty(3)
    wp = np.empty(3)
    ap = np.empty(3)
    alp = np.empty(3)
    flags = np.zeros(3, dtype=np.int64)
    out_flags[0] = 0
    out_flags[1] = 0
    out_flags[2] = x.shape[0]
    out_flags[3] = 0
    for k in range(nsub):
        t = t0 + k * dt
        if mode == 0:
            sinusoid_plate(t, sp, pp, Rp, vp, wp, ap, alp)
        elif mode == 2:
            residual_plate(t, sp, traj, pp, Rp, vp, wp, ap, alp)
        else:
            for a in range(3):
                pp[a] = traj[k, a]
                vp[a] = traj[k, 12 + a]
                wp[a] = traj[k, 15 + a]
                ap[a] = traj[k, 18 + a]
                alp[a] = traj[k, 21 + a]
                for b in range(3):
                    Rp[a, b] = traj[k, 3 + 3 * a + b]
        compute_forces(x, v, q, wb, fslide, pi, pj, eloc, prm, pp, Rp, vp, wp, ap, alp, dt,
                       F, T, Rt, flags, react, True)
        if flags[0] == 0 and flags[1] == 0:
            out_flags[0] = 1
        if flags[0] == 0 or flags[1] == 0:
            out_flags[1] = 1
        if flags[2] < out_flags[2]:
            out_flags[2] = flags[2]
        out_flags[3] += flags[2]
        _integrate(x, v, q, wb, F, T, Rt, prm, dt)
    ok = True
    for i in range(x.shape[0]):
        if not (math.isfinite(x[i, 0]) and math.isfinite(x[i, 1]) and math.isfinite(x[i, 2])
                and math.isfinite(q[i, 0]) and math.isfinite(wb[i, 0]) and math.isfinite(wb[i, 1])):
            ok = False
    return ok


@nb.njit(cache=True)
def observe(x, q, pp, Rp, layout_xy, loc):
    """What a run records of the sheet after each output period, in one compiled call: the tile centres in the
    plate frame (written into loc, (N, 3)), the best-fit 2-D rigid transform of the layout onto them (the least
    squares of ``layout.kabsch_2d`` with equal weights) and the mean tile normal on the plate normal.
    Returns (tx, ty, yaw, normal_z); yaw in (-pi, pi]. No fastmath: the figures are those of the NumPy forms."""
    n = x.shape[0]
    for i in range(n):
        d0 = x[i, 0] - pp[0]
        d1 = x[i, 1] - pp[1]
        d2 = x[i, 2] - pp[2]
        for c in range(3):
            loc[i, c] = d0 * Rp[0, c] + d1 * Rp[1, c] + d2 * Rp[2, c]
    cs0 = cs1 = cd0 = cd1 = 0.0
    for i in range(n):
        cs0 += layout_xy[i, 0]
        cs1 += layout_xy[i, 1]
        cd0 += loc[i, 0]
        cd1 += loc[i, 1]
    cs0 /= n
    cs1 /= n
    cd0 /= n
    cd1 /= n
    s = c = nz = 0.0
    for i in range(n):
        a0 = layout_xy[i, 0] - cs0
        a1 = layout_xy[i, 1] - cs1
        b0 = loc[i, 0] - cd0
        b1 = loc[i, 1] - cd1
        s += a0 * b1 - a1 * b0
        c += a0 * b0 + a1 * b1
        w, qx, qy, qz = q[i, 0], q[i, 1], q[i, 2], q[i, 3]
        # the tile's normal (third column of its rotation) on the plate's normal
        nz += (2 * (qx * qz + qy * w) * Rp[0, 2] + 2 * (qy * qz - qx * w) * Rp[1, 2]
               + (1 - 2 * (qx * qx + qy * qy)) * Rp[2, 2])
    yaw = math.atan2(s, c)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return cd0 - (cy * cs0 - sy * cs1), cd1 - (sy * cs0 + cy * cs1), yaw, nz / n
