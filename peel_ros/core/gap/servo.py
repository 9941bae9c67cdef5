"""The actuation family: per-joint servo up to second order (or a rate-limited loop) plus a pure delay shared by the
whole command.

    H_j(w) = exp(-i w d) * S_j(w),   S_j = 1                                   (form "delay")
                                      S_j = 1 / (1 + i w tau_j)                (first order)
                                      S_j = (1 + i w T_z_j) / (1 + i w tau_j)  (lead-lag)
                                      S_j = 1 / (1 - (w/w_j)^2 + 2 i zeta_j w/w_j),  w_j = 2 pi f_n_j  (second order)
                                      S_j = N(A_j w / v_max_j, w tau_j)        (rate limit)
                                      S_j = 1 + kappa_j (w/w_j)^2 / (1 - (w/w_j)^2 + 2 i zeta_j w/w_j)
                                                                               (feed-forward)

identified from the measured/commanded joint ratios H_j of every run together (one run = one frequency point).
``command_latency`` and ``actuator_lag`` are the delay- and bandwidth-dominated ends of the family. The lead-lag
form is a first-order loop with a zero: a position loop of time constant tau with velocity feed-forward of gain
k_ff has T_z = k_ff tau below its velocity loop's bandwidth; T_z > tau leads the command (a feed-forward set above
100 %), T_z < tau lags less than the plain loop; its phase leads with a gain above 1. The rate-limited form is
the first-order loop whose speed saturates, q' = clip((x - q) / tau, -v_max, v_max) (a drive at its motor's top
speed or its profile velocity): not linear, its ratio N is the describing function of the commanded sinusoid
(amplitude A_j), which falls and lags more the faster the joint is asked to move; below the limit it is the
first-order loop. Runs at different omega_p and A_p ask for different speeds, which tells a slower loop from a
lower limit. The feed-forward form is a second-order loop that is fed the command's velocity and acceleration,
q'' + 2 zeta w_j (q' - x') + w_j^2 (q - x) = (1 - kappa_j) x'': with the whole inertial load fed forward (kappa 0) the
joint tracks exactly; kappa_j is the share of the load's acceleration the feed-forward misses, the joint's own
inertia mis-modelled (a payload, a rotor's reflected inertia) or the other joints' accelerations thrown onto it
through the arm's inertia (decentralised loops each tuned on its own axis: kappa_j = sum_k (M_jk / M_jj) c_k / c_j,
the runs' commanded joint motion c having one shape along the bar). It loses gain with a lead where the feed-forward
falls short (kappa < 0 for a coupling that pushes back), which no other form does; kappa 1 is the loop with
velocity feed-forward alone.
``ActuationFilter`` is the same model in discrete time, for a joint command stream (sim_robot), and
``plate_through_servo`` the steady plate motion a commanded sinusoid becomes through it (peel simulate).

Parameter ranges (physical, docs/gap.md): delay 0-200 ms (a ROS command pipeline is 1-50 ms; 200 ms is far beyond
any controller that still tracks the motion); tau 0-200 ms; T_z 0-200 ms (k_ff 0-2 on the slowest loop, 0 being
no feed-forward); f_n 0.5-200 Hz (joint servos of light arms sit at 2-30 Hz; above 200 Hz a servo is
indistinguishable from ideal at omega_p <= 15 Hz); damping ratio 0.05-3 (a lightly damped gear resonance to an
overdamped loop that is nearly first order); v_max 0.05-100 rad/s (the motion asks joint 4 for 8-16 rad/s and
joints 1-3 for 0.5-2 rad/s at their peaks; 100 rad/s is beyond any geared joint, i.e. no limit); kappa -3..3 (1:
no acceleration feed-forward at all, -1: twice the load fed forward; the inertia matrix is positive definite, so a
coupling M_jk / M_jj is at most sqrt(M_kk / M_jj), about 1.5 for the elbow's on the shoulder of a light arm, times
the commanded motion's |c_k / c_j|, which is 0.5-2 along the bar at the nominal pose).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FORMS = ("delay", "first_order", "first_order+delay", "lead_lag", "lead_lag+delay", "second_order",
         "second_order+delay", "rate_limit", "rate_limit+delay", "feedforward", "feedforward+delay")
JOINT_PARAMS = {"delay": (), "first_order": ("tau_s",), "lead_lag": ("tau_s", "t_z_s"),
                "second_order": ("f_n_hz", "damping_ratio"), "rate_limit": ("tau_s", "v_max_rad_s"),
                "feedforward": ("f_n_hz", "damping_ratio", "ff_miss")}
RANGES = {"delay_s": (0.0, 0.2), "tau_s": (0.0, 0.2), "t_z_s": (0.0, 0.2), "f_n_hz": (0.5, 200.0),
          "damping_ratio": (0.05, 3.0), "v_max_rad_s": (0.05, 100.0), "ff_miss": (-3.0, 3.0)}
AMPLITUDE_FORMS = ("rate_limit",)   # servo kinds whose ratio depends on the commanded amplitude
# a joint servo parameter in people's units: (name, unit, display units per SI unit); its report key is
# "<name>_joint<j>", its effects.yaml key param_key(...)
DISPLAY = {"tau_s": ("tau", "ms", 1e3), "t_z_s": ("t_z", "ms", 1e3), "f_n_hz": ("f_n", "Hz", 1.0),
           "damping_ratio": ("damping_ratio", "1", 1.0), "v_max_rad_s": ("v_max", "rad/s", 1.0),
           "ff_miss": ("ff_miss", "1", 1.0)}
MOVING_FRAC = 0.02   # a joint whose commanded amplitude is below 2 % of the largest one is "not moving"


def has_delay(form: str) -> bool:
    return form == "delay" or form.endswith("+delay")


def servo_kind(form: str) -> str:
    """The joint servo of a form without its delay: delay, first_order, lead_lag, second_order, rate_limit or
    feedforward."""
    return form[:-len("+delay")] if form.endswith("+delay") else form


def joint_params(form: str) -> tuple:
    """Names of one joint's servo parameters in a form (in the order of ServoModel.joints[j])."""
    return JOINT_PARAMS[servo_kind(form)]


def param_key(name: str) -> str:
    """A joint servo parameter's key in effects.yaml: its display name with its unit (tau_ms, f_n_hz,
    damping_ratio)."""
    base, unit, _ = DISPLAY[name]
    return base if unit == "1" else f"{base}_{unit.lower().replace('/', '_')}"


def reduced_forms(without) -> tuple:
    """FORMS without the given forms (a counterfactual); ValueError naming any that is not a removable form
    (the pure delay is the family's reference and stays)."""
    bad = [f for f in without if f not in FORMS or f == "delay"]
    if bad:
        raise ValueError(f"{', '.join(bad)} is not a removable servo form "
                         f"(choose among {', '.join(f for f in FORMS if f != 'delay')})")
    return tuple(f for f in FORMS if f not in without)


def order(form: str) -> int:
    """The order of the joint servo's denominator (0 for a pure delay)."""
    return {"delay": 0, "first_order": 1, "lead_lag": 1, "second_order": 2, "rate_limit": 1,
            "feedforward": 2}[servo_kind(form)]


def needs_amplitude(form: str) -> bool:
    """Whether the form's ratio depends on the commanded amplitude (then H needs it)."""
    return servo_kind(form) in AMPLITUDE_FORMS


# ---- the rate-limited loop's describing function -----------------------------------------------------------
# In units of the motion (omega = 1, amplitude 1): q' = clip((sin t - q) / theta, -rho, rho), theta = omega tau,
# rho = v_max / (A omega). A first-order system with a clipped rate is a contraction, so every start settles on one
# periodic orbit; N(rho, theta) is its fundamental over the input's, tabulated on a log grid by RK4 (384 steps a
# period; halving the step moves N by < 1e-3) after 40 periods (the last two differ by < 1e-5).
_RL_RHO = np.geomspace(0.05, 1.0, 49)
_RL_THETA = np.geomspace(0.02, 20.0, 49)


def rate_limit_orbit(rho, theta, steps: int = 384, periods: int = 40) -> np.ndarray:
    """N for arrays rho, theta (same shape) by integration (see above)."""
    R = np.asarray(rho, float).ravel()
    TH = np.asarray(theta, float).ravel()
    h = 2 * math.pi / steps
    q = (1.0 / (1.0 + 1j * TH)).imag   # the linear loop's steady state at t = 0 (clipping makes it a transient)

    def f(t, q):
        return np.clip((math.sin(t) - q) / TH, -R, R)

    for p in range(periods):
        s = np.zeros_like(R, complex)
        for k in range(steps):
            t = (p * steps + k) * h
            k1 = f(t, q)
            k2 = f(t + h / 2, q + h / 2 * k1)
            k3 = f(t + h / 2, q + h / 2 * k2)
            k4 = f(t + h, q + h * k3)
            q = q + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            s += q * np.exp(-1j * (t + h))
    return (2j * s / steps).reshape(np.shape(rho))


_RL_TABLE: list = []


def _rate_limit_table() -> np.ndarray:
    if not _RL_TABLE:
        R, TH = np.meshgrid(_RL_RHO, _RL_THETA, indexing="ij")
        _RL_TABLE.append(rate_limit_orbit(R, TH))
    return _RL_TABLE[0]


def rate_limit_H(omega, amplitude, tau_s, v_max):
    """The rate-limited first-order loop's describing function at omega (rad/s) for a commanded joint amplitude
    (rad); broadcasts. Bilinear in (log rho, log theta) on the table; rho >= 1 (the limit never reached) is the
    linear loop; below the table's rho the saturated loop's ratio scales with rho (a triangle wave: N -> 4 rho / pi);
    theta is held in [0.02, 20] (a loop 50 times faster than the motion is ideal below its limit)."""
    w = np.asarray(omega, float)
    A = np.asarray(amplitude, float)
    tau = np.asarray(tau_s, float)
    vm = np.asarray(v_max, float)
    w, A, tau, vm = np.broadcast_arrays(w, A, tau, vm)
    rho = vm / np.maximum(A * w, 1e-300)
    lin = 1.0 / (1.0 + 1j * w * tau)
    th = np.clip(w * tau, _RL_THETA[0], _RL_THETA[-1])
    lr, lt = np.log(_RL_RHO), np.log(_RL_THETA)
    x = np.log(np.clip(rho, _RL_RHO[0], _RL_RHO[-1]))
    y = np.log(th)
    i = np.clip(np.searchsorted(lr, x) - 1, 0, len(lr) - 2)
    j = np.clip(np.searchsorted(lt, y) - 1, 0, len(lt) - 2)
    u = (x - lr[i]) / (lr[i + 1] - lr[i])
    v = (y - lt[j]) / (lt[j + 1] - lt[j])
    T = _rate_limit_table()
    N = ((1 - u) * (1 - v) * T[i, j] + u * (1 - v) * T[i + 1, j] + (1 - u) * v * T[i, j + 1] + u * v * T[i + 1, j + 1])
    N = N * np.where(rho < _RL_RHO[0], rho / _RL_RHO[0], 1.0)
    out = np.where(rho >= 1.0, lin, N)
    return out if out.ndim else complex(out)


def kind_H(kind: str, omega, p0, p1=None, p2=None, amplitude=None):
    """A joint servo's transfer function at omega (rad/s) from its parameters (``joint_params``): first order
    (tau_s), lead-lag (tau_s, t_z_s), second order (f_n_hz, damping_ratio), rate limit (tau_s, v_max_rad_s, at
    the commanded amplitude in rad) or feed-forward (f_n_hz, damping_ratio, ff_miss); numbers or broadcasting
    arrays."""
    if kind == "rate_limit":
        if amplitude is None:
            raise ValueError("the rate-limited servo's ratio depends on the commanded amplitude: give it")
        return rate_limit_H(omega, amplitude, p0, p1)
    if kind == "first_order":
        return 1.0 / (1.0 + 1j * omega * p0)
    if kind == "lead_lag":
        return (1.0 + 1j * omega * p1) / (1.0 + 1j * omega * p0)
    r = omega / (2 * math.pi * p0)
    if kind == "feedforward":
        return 1.0 + p2 * r * r / ((1.0 - r * r) + 2j * p1 * r)
    return 1.0 / ((1.0 - r * r) + 2j * p1 * r)


@dataclass(frozen=True)
class ServoModel:
    """Fitted actuation: form, shared delay (s), per joint None (ideal / not identified) or the joint's
    parameters in the order of ``joint_params(form)``: (tau_s,), (tau_s, t_z_s), (f_n_hz, damping_ratio),
    (tau_s, v_max_rad_s) or (f_n_hz, damping_ratio, ff_miss)."""

    form: str
    delay_s: float
    joints: tuple

    def __post_init__(self):
        if self.form not in FORMS:
            raise ValueError(f"actuation form {self.form!r}: choose one of {', '.join(FORMS)}")

    def joint_H(self, omega: float, j: int, amplitude: float | None = None) -> complex:
        p = self.joints[j]
        kind = servo_kind(self.form)
        if p is None or kind == "delay":
            return 1.0 + 0j
        return complex(kind_H(kind, omega, *p, amplitude=amplitude))

    def H(self, omega: float, amplitudes=None) -> np.ndarray:
        """(4,) complex joint ratios at omega (rad/s); the rate-limited forms need the commanded joint amplitudes
        (4,) in rad (the others ignore them)."""
        dl = np.exp(-1j * omega * self.delay_s)
        if amplitudes is None and needs_amplitude(self.form):
            raise ValueError(f"actuation form {self.form!r}: its ratio depends on the commanded joint amplitudes")
        a = [None] * len(self.joints) if amplitudes is None else [float(v) for v in np.abs(amplitudes)]
        return np.array([dl * self.joint_H(omega, j, a[j]) for j in range(len(self.joints))])

    # ---- parameter vector <-> model (for the fit) -------------------------------------------------------
    @staticmethod
    def layout(form: str, moving) -> list:
        names = []
        if has_delay(form):
            names.append(("delay_s", None))
        for j, mv in enumerate(moving):
            if mv:
                names += [(n, j) for n in joint_params(form)]
        return names

    @classmethod
    def from_vector(cls, form: str, moving, x) -> "ServoModel":
        d = 0.0
        joints = [None] * len(moving)
        k = 0
        if has_delay(form):
            d = float(x[0])
            k = 1
        for j, mv in enumerate(moving):
            n = len(joint_params(form))
            if not mv or n == 0:
                continue
            joints[j] = tuple(float(v) for v in x[k:k + n])
            k += n
        return cls(form, d, tuple(joints))

    def vector(self, moving) -> np.ndarray:
        x = [self.delay_s] if has_delay(self.form) else []
        for j, mv in enumerate(moving):
            if mv and joint_params(self.form):
                x += list(self.joints[j])
        return np.array(x, float)


def moving_joints(c_cmd: np.ndarray) -> np.ndarray:
    """(4,) bool: joints whose commanded amplitude (median over runs) is >= 2 % of the largest joint's."""
    a = np.median(np.abs(np.atleast_2d(c_cmd)), axis=0)
    return a >= MOVING_FRAC * max(float(a.max()), 1e-12)


def _starts(form: str, moving, omegas, amps=None):
    nm = int(np.sum(moving))
    dl = [0.0, 0.02, 0.06] if has_delay(form) else [None]
    kind = servo_kind(form)
    if kind == "rate_limit":
        # the limit about the joints' commanded peak speeds (median over runs), each joint its own
        peak = np.median(np.abs(np.asarray(amps, float))[:, np.asarray(moving, bool)]
                         * np.asarray(omegas, float)[:, None], axis=0)
        for d in dl:
            for t in (0.003, 0.02):
                for k in (0.4, 0.7, 1.2):
                    yield np.array(([d] if d is not None else []) + [v for pk in peak for v in (t, k * pk)], float)
        return
    per = {"delay": [()], "first_order": [(0.003,), (0.02,), (0.08,)],
           "lead_lag": [(t, k * t) for t in (0.003, 0.02, 0.08) for k in (0.5, 1.5)],
           "second_order": [(f, z) for f in (3.0, 8.0, 20.0, 60.0) for z in (0.3, 0.8, 1.6)],
           "feedforward": [(f, z, k) for f in (5.0, 15.0, 40.0) for z in (0.5, 1.2) for k in (-0.5, 0.5)]}[kind]
    for d in dl:
        for p in per:
            yield np.array(([d] if d is not None else []) + list(p) * nm, float)


def fit_servo(form: str, omegas: np.ndarray, H: np.ndarray, sig: np.ndarray, moving, start=None,
              amps=None) -> dict:
    """Weighted least squares of the form on the runs' joint ratios H (runs, 4), SE sig (runs, 4); amps (runs, 4)
    the commanded joint amplitudes (rad), which the rate-limited forms need.

    Returns model, chi2, n_res, n_par, se {param: SE} (from the Jacobian), identifiable {param: bool}."""
    from scipy.optimize import least_squares

    moving = np.asarray(moving, bool)
    lay = ServoModel.layout(form, moving)
    lo = np.array([RANGES[n][0] for n, _ in lay])
    hi = np.array([RANGES[n][1] for n, _ in lay])
    js = np.flatnonzero(moving)

    kind, k0, npj = servo_kind(form), int(has_delay(form)), len(joint_params(form))
    om = np.asarray(omegas, float)[:, None]
    Hm, Sm = H[:, js], sig[:, js]
    if kind in AMPLITUDE_FORMS:
        if amps is None:
            raise ValueError(f"actuation form {form!r}: the fit needs the commanded joint amplitudes")
        Am = np.abs(np.asarray(amps, float))[:, js]

    def resid(x):
        # ServoModel.H of the moving joints at every run's omega_p at once (x laid out as ServoModel.layout)
        dl = np.exp(-1j * om * (float(x[0]) if k0 else 0.0))
        if npj == 0 or kind == "delay":
            Hj = np.ones((len(om), len(js)), complex)
        else:
            P = np.asarray(x[k0:], float).reshape(len(js), npj)
            Hj = kind_H(kind, om, *P.T, amplitude=Am if kind in AMPLITUDE_FORMS else None)
        e = (Hm - dl * Hj) / Sm
        return np.concatenate([e.real.ravel(), e.imag.ravel()])

    n_res = 2 * len(omegas) * len(js)
    if not lay:
        r = resid(np.zeros(0))
        return dict(model=ServoModel.from_vector(form, moving, []), chi2=float(r @ r), n_res=n_res, n_par=0,
                    se={}, layout=lay)
    starts = [np.clip(start, lo, hi)] if start is not None else list(_starts(form, moving, omegas, amps))
    best = None
    for x0 in starts:
        x0 = np.clip(x0, lo + 1e-12 * (hi - lo), hi - 1e-12 * (hi - lo))
        try:
            res = least_squares(resid, x0, bounds=(lo, hi), method="trf", x_scale=np.maximum(np.abs(x0), 1e-3),
                                max_nfev=200)
        except ValueError:
            continue
        if best is None or res.cost < best.cost:
            best = res
    x = best.x
    J = best.jac
    chi2 = float(2 * best.cost)
    dof = n_res - len(x)
    s2 = max(1.0, chi2 / dof) if dof > 0 else float("inf")
    cov = null_V = None
    try:
        cov = np.linalg.pinv(J.T @ J, rcond=1e-10) * s2
        se = np.sqrt(np.maximum(np.diag(cov), 0.0))
        # a direction the data do not see (singular J^T J) has infinite SE, not the pinv's 0
        w, V = np.linalg.eigh(J.T @ J)
        null = w < 1e-10 * max(float(w.max()), 1e-300)
        null_V = V[:, null]
        if null.any():
            se = np.where(np.any(np.abs(null_V) > 1e-3, axis=1), np.inf, se)
    except np.linalg.LinAlgError:
        se = np.full(len(x), np.inf)
        cov = None
    if dof < 0:
        se = np.full(len(x), np.inf)
        cov = None
    return dict(model=ServoModel.from_vector(form, moving, x), chi2=chi2, n_res=n_res, n_par=len(x),
                se={(n, j): float(s) for (n, j), s in zip(lay, se)}, layout=lay, x=x, cov=cov, null_V=null_V)


def combination_se(fit: dict, coeffs: dict) -> float:
    """SE (from the Jacobian, as fit_servo's) of the linear combination sum c * p of fitted parameters, coeffs
    {(name, joint): c}: a combination can be determined where its terms are not (a lead-lag's net lead
    T_z - tau - delay at low frequency). Infinite where the data do not see it."""
    if fit.get("cov") is None:
        return float("inf")
    c = np.array([coeffs.get(k, 0.0) for k in fit["layout"]], float)
    nv = fit.get("null_V")
    if nv is not None and nv.size and np.any(np.abs(c @ nv) > 1e-3 * np.linalg.norm(c)):
        return float("inf")
    return float(math.sqrt(max(float(c @ fit["cov"] @ c), 0.0)))


def identifiable(name: str, value: float, se: float, peak_speed: float | None = None,
                 boot_sd: float | None = None) -> tuple[bool, str]:
    """Whether a fitted parameter (or "net_lead_s", a lead-lag's T_z - tau - delay) is determined by the data
    (SE from the Jacobian), and why not (the reason without the figure, so that a report says it once for every
    parameter it holds for; the SE itself goes with the parameter). peak_speed (rad/s): for a speed limit, the
    fastest the runs ask of the joint; a limit at or above it is never reached, so the data bound it from below
    only. boot_sd (SI): the
    spread of the resampled fits; a speed limit they spread by half its value or more (one fitted just below the
    demand, which resampled runs put past it, where nothing bounds it) is a lower bound too."""
    if name == "v_max_rad_s" and peak_speed is not None and value >= peak_speed:
        return False, f"only a lower bound (no run asks the joint for more than {peak_speed:.3g} rad/s)"
    if not math.isfinite(se):
        return False, "the data do not constrain it (too few frequency points for the form)"
    if name in ("delay_s", "tau_s", "t_z_s", "net_lead_s"):
        ok = se < max(0.5 * abs(value), 0.002)
        return ok, "" if ok else "the SE exceeds half the value"
    ok = se < 0.5 * abs(value)
    if not ok:
        return False, "the SE exceeds half the value"
    if name == "v_max_rad_s" and boot_sd is not None and boot_sd >= 0.5 * abs(value):
        return False, (f"only a lower bound (resampled fits spread it by {boot_sd:.3g} rad/s"
                       + (f", past the runs' fastest demand of {peak_speed:.3g} rad/s)" if peak_speed else ")"))
    if name == "f_n_hz" and value > 0.9 * RANGES[name][1]:
        return False, "only a lower bound (the servo is far faster than the motion)"
    return True, ""


def delay_share(model: ServoModel, omegas, c_cmd) -> float:
    """Share of the actuation phase error (at the runs' frequencies, moving joints weighted by amplitude) that is
    pure delay: 1 = command latency only, 0 = servo dynamics only (a lead-lag's lead counts by its size)."""
    num = den = 0.0
    for i, w in enumerate(omegas):
        a = np.abs(np.atleast_2d(c_cmd)[min(i, len(np.atleast_2d(c_cmd)) - 1)])
        for j in range(len(model.joints)):
            pd = w * model.delay_s
            ps = -float(np.angle(model.joint_H(w, j, a[j])))
            num += a[j] * pd
            den += a[j] * (pd + abs(ps))
    return num / den if den > 0 else 1.0


# ---- discrete-time servo for a joint command stream --------------------------------------------------------

class ActuationFilter:
    """The fitted actuation in discrete time at the control period dt_s: per joint, the command is delayed by
    delay_s (linear interpolation between samples) and passed through the joint's servo, discretised with the
    bilinear transform pre-warped at the servo's natural frequency (first order and lead-lag: at 1/tau; the
    feed-forward form's zeros go through the same transform as its poles; a lead-lag
    with tau below half the period is given tau = dt/2, so that its gain at the Nyquist frequency stays bounded);
    the rate-limited loop steps exactly on the mean of the step's commands, each step clipped at v_max dt.
    Unit DC gain.

    step(q_cmd) -> the joint positions the arm reaches (feed them to the simulated joints)."""

    def __init__(self, model: ServoModel, dt_s: float, q0) -> None:
        if dt_s <= 0:
            raise ValueError("ActuationFilter: dt_s must be > 0")
        self.model, self.dt = model, float(dt_s)
        q0 = np.asarray(q0, float)
        self.nj = len(q0)
        nd = model.delay_s / self.dt
        self._nd0 = int(math.floor(nd))
        self._frac = nd - self._nd0
        self._buf = [q0.copy() for _ in range(self._nd0 + 2)]
        self._coef = [self._design(j) for j in range(self.nj)]
        self._x1 = q0.copy()   # previous input
        self._x2 = q0.copy()
        self._y1 = q0.copy()   # previous output
        self._y2 = q0.copy()

    def _design(self, j):
        p = self.model.joints[j] if j < len(self.model.joints) else None
        T = self.dt
        kind = servo_kind(self.model.form)
        if p is None or kind == "delay":
            return None
        if kind == "rate_limit":
            # the first-order loop's exact step on the step's mean input, its change clipped at v_max dt
            return ("r", 1.0 - math.exp(-T / p[0]) if p[0] > 0 else 1.0, p[1] * T)
        if kind in ("first_order", "lead_lag"):
            tau = p[0]
            tz = p[1] if kind == "lead_lag" else 0.0
            if kind == "lead_lag":
                tau = max(tau, T / 2)
            elif tau <= 0:
                return None
            # y/x = (1 + tz s)/(1 + tau s), s = k (z-1)/(z+1), k pre-warped at 1/tau
            wc = 1.0 / tau
            k = wc / math.tan(wc * T / 2) if wc * T < math.pi * 0.99 else 2.0 / T
            a0 = 1 + tau * k
            return ("1", ((1 + tz * k) / a0, (1 - tz * k) / a0), ((1 - tau * k) / a0,))
        wn = 2 * math.pi * p[0]
        z = p[1]
        k = wn / math.tan(wn * T / 2) if wn * T < math.pi * 0.99 else 2.0 / T
        # H = wn^2 / (s^2 + 2 z wn s + wn^2)
        a0 = k * k + 2 * z * wn * k + wn * wn
        a1 = 2 * (wn * wn - k * k)
        a2 = k * k - 2 * z * wn * k + wn * wn
        g = wn * wn
        if kind == "feedforward":
            # numerator (1 - kappa) s^2 + 2 z wn s + wn^2 through the same transform
            n2, n1 = (1.0 - p[2]) * k * k, 2 * z * wn * k
            return ("2", ((n2 + n1 + g) / a0, 2 * (g - n2) / a0, (n2 - n1 + g) / a0), (a1 / a0, a2 / a0))
        return ("2", (g / a0, 2 * g / a0, g / a0), (a1 / a0, a2 / a0))

    def step(self, q_cmd) -> np.ndarray:
        x = np.asarray(q_cmd, float)
        self._buf.append(x.copy())
        self._buf.pop(0)
        # delayed input: buf[-1] is now, buf[-1-n] is n steps ago
        a = self._buf[-1 - self._nd0]
        b = self._buf[-2 - self._nd0]
        u = (1 - self._frac) * a + self._frac * b
        y = u.copy()
        for j, c in enumerate(self._coef):
            if c is None:
                continue
            kind, bb, aa = c
            if kind == "r":
                # toward the mean of this and the last command: a held input would lag by half a step
                y[j] = self._y1[j] + min(max(bb * (0.5 * (u[j] + self._x1[j]) - self._y1[j]), -aa), aa)
            elif kind == "1":
                y[j] = bb[0] * u[j] + bb[1] * self._x1[j] - aa[0] * self._y1[j]
            else:
                y[j] = (bb[0] * u[j] + bb[1] * self._x1[j] + bb[2] * self._x2[j]
                        - aa[0] * self._y1[j] - aa[1] * self._y2[j])
        self._x2, self._x1 = self._x1, u
        self._y2, self._y1 = self._y1, y
        return y.copy()


# ---- the plate motion a commanded sinusoid becomes ---------------------------------------------------------

def commanded_joint_amplitudes(arm, amplitude_deg: float, linear_amplitude_mm: float, omega_p: float) -> np.ndarray:
    """(4,) complex joint amplitudes (phase referred to sin(omega t)) of eqs. (10)-(11) about the nominal pose
    (inverse kinematics sampled over one period)."""
    from peel_ros.core.arm.kinematics import ik, nominal_q, plate_xtheta

    q0 = nominal_q(arm)
    X0, T0 = plate_xtheta(arm, q0)
    t = np.linspace(0, 2 * math.pi / omega_p, 64, endpoint=False)
    s = np.sin(omega_p * t)
    q = np.array([ik(arm, float(X0) + linear_amplitude_mm * 1e-3 * si, float(T0) - math.radians(amplitude_deg) * si)
                  for si in s])
    e = np.exp(-1j * omega_p * t)
    return np.array([2 * np.mean((q[:, j] - q[:, j].mean()) * e) * 1j for j in range(q.shape[1])])


def plate_through_servo(arm, model: ServoModel, amplitude_deg: float, linear_amplitude_mm: float,
                        omega_p: float):
    """(A_p deg, B_p mm, X phase deg) of the steady plate motion the arm reaches when commanded eqs. (10)-(11)."""
    from peel_ros.core.gap import effects as E

    c = commanded_joint_amplitudes(arm, amplitude_deg, linear_amplitude_mm, omega_p)
    gx = E.x_gradient(arm)
    Hp = model.H(omega_p, np.abs(c))
    cx0 = complex(np.dot(gx, c))
    hx = complex(np.dot(gx, c * Hp)) / cx0 if abs(cx0) > 1e-12 else 1.0
    h4 = complex(Hp[3])
    return (amplitude_deg * abs(h4), linear_amplitude_mm * abs(hx), math.degrees(np.angle(hx / h4)))
