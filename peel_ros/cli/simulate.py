"""peel simulate: one run of the object on the plate (paper VI), printing what it measures."""
from __future__ import annotations

import math
from dataclasses import replace

from peel_ros.cli import UserError, emit_json


def add_common_sim_args(p) -> None:
    p.add_argument("--object", default="cheese", help="cheese | pancake | rigid | path to an object YAML")
    p.add_argument("--omega-n-variant", type=float, default=None, metavar="W_PI",
                   help="scale the bending elasticity so omega_n = W_PI * pi rad/s (paper Fig. 13)")
    p.add_argument("--linear-amplitude-mm", type=float, default=3.0, help="B_p [mm] (default 3)")
    p.add_argument("--duration-s", type=float, default=None, help="simulated time [s] (config/sim.yaml)")
    p.add_argument("--settle-s", type=float, default=None, help="omega_B is averaged after this time [s]")
    p.add_argument("--dt-s", type=float, default=None, help="integration substep [s] (config/sim.yaml)")
    p.add_argument("--seed", type=int, default=None, help="seed of the start perturbation")
    p.add_argument("--sim-config", default=None, help="a SimConfig YAML instead of config/sim.yaml")
    p.add_argument("--no-stop-on-failure", action="store_true", help="keep simulating after a failure")
    p.add_argument("--effects", default=None, metavar="FILE",
                   help="effects.yaml written by `peel gap diagnose` (fitted actuation/object effects; docs/gap.md)")
    p.add_argument("--sheet-backend", default=None, metavar="NAME",
                   help="integrator of the sheet: kernel (compiled, fast) | bullet (every tile a PyBullet body, "
                        "~50-60x slower) (default: config/sim.yaml)")


def add_window_args(p) -> None:
    """The pre-failure window of omega_B (peel simulate, peel sweep)."""
    p.add_argument("--window-start-s", type=float, default=None,
                   help="start of the pre-failure omega_B window [s] (default 0.3: after the 0.2 s ramp and the spin-up)")
    p.add_argument("--window-stop-s", type=float, default=None,
                   help="latest end of the pre-failure window [s] (default: the first failure or the run's end)")


def window_args(args) -> tuple[float, float | None]:
    """(window_start_s, window_stop_s) from --window-start-s/--window-stop-s; errors name the flag."""
    from peel_ros.core.physics.simulation import WINDOW_START_S

    a = WINDOW_START_S if args.window_start_s is None else args.window_start_s
    if not (math.isfinite(a) and a >= 0):
        raise UserError(f"--window-start-s: must be a finite number >= 0, got {a}")
    b = args.window_stop_s
    if b is not None and not (math.isfinite(b) and b > a):
        raise UserError(f"--window-stop-s: must be a finite number > the window start ({a:g} s), got {b}")
    return a, b


def build_common(args):
    """(object config, omega_n used for ratios, sim config) from the common arguments; errors name the flag."""
    from peel_ros.core.physics.params import load_object, load_sim
    from peel_ros.core.studies.sweep import OMEGA_N_CHEESE_PAPER

    obj = load_object(args.object)
    if args.omega_n_variant is not None:
        if not (args.omega_n_variant > 0 and math.isfinite(args.omega_n_variant)):
            raise UserError(f"--omega-n-variant: must be > 0, got {args.omega_n_variant}")
        obj = obj.with_omega_n(OMEGA_N_CHEESE_PAPER, args.omega_n_variant * math.pi)
        wn_ref = args.omega_n_variant * math.pi
    elif obj.name == "cheese" and obj.bending_stiffness_scale == 1.0:
        wn_ref = OMEGA_N_CHEESE_PAPER
    else:
        from peel_ros.core.physics.omega_n import measured_omega_n

        wn_ref = measured_omega_n(obj)
    over = {}
    for flag, field in (("duration_s", "duration_s"), ("settle_s", "settle_s"), ("dt_s", "dt_s"), ("seed", "seed")):
        v = getattr(args, flag)
        if v is not None:
            if flag != "seed" and not (isinstance(v, float) and math.isfinite(v) and v > 0):
                raise UserError(f"--{flag.replace('_', '-')}: must be a finite number > 0, got {v}")
            over[field] = v
    sim = load_sim(args.sim_config)
    if "dt_s" in over:
        n = max(1, round(sim.output_dt_s / over["dt_s"]))
        over["output_dt_s"] = n * over["dt_s"]
    if "duration_s" in over and "settle_s" not in over and sim.settle_s >= over["duration_s"]:
        over["settle_s"] = over["duration_s"] / 3
    if args.no_stop_on_failure:
        over["stop_on_failure"] = False
    if getattr(args, "sheet_backend", None) is not None:
        from peel_ros.core.physics.params import SHEET_BACKENDS

        if args.sheet_backend not in SHEET_BACKENDS:
            raise UserError(f"--sheet-backend (sheet_backend): unknown backend {args.sheet_backend!r}; "
                            f"choose one of {', '.join(SHEET_BACKENDS)}")
        over["sheet_backend"] = args.sheet_backend
    sim = replace(sim, **over) if over else sim
    return obj, wn_ref, sim


def add_parser(sub) -> None:
    p = sub.add_parser("simulate", help="one run of the object on the plate",
                       description="Simulate the sheet on the plate moved by Theta = -A_p sin(w t), "
                                   "X = B_p sin(w t) (paper eqs. 10-11) and report omega_B and the phase.")
    p.add_argument("--amplitude-deg", type=float, default=12.0, help="A_p [deg] (default 12)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--ratio", type=float, default=None, help="omega_p / omega_n (default 2.4)")
    g.add_argument("--frequency-hz", type=float, default=None, help="plate frequency omega_p / 2 pi [Hz]")
    add_common_sim_args(p)
    add_window_args(p)
    p.add_argument("--json", action="store_true", help="print the result as a JSON object")
    p.add_argument("--record", nargs="?", type=float, const=0.01, default=None, metavar="DT_S",
                   help="put the centre's path (x, y, yaw, tile heights) sampled every DT_S [s] (default 0.01) "
                        "in the JSON under 'path'")
    p.set_defaults(func=run)


def run(args) -> int:
    from tqdm import tqdm

    from peel_ros.core.physics.omega_n import measured_omega_n
    from peel_ros.core.physics.params import PlateMotion
    from peel_ros.core.physics.simulation import simulate

    obj, wn_ref, sim = build_common(args)
    if args.frequency_hz is not None:
        if not (math.isfinite(args.frequency_hz) and args.frequency_hz > 0):
            raise UserError(f"--frequency-hz: must be > 0, got {args.frequency_hz}")
        omega_p = 2 * math.pi * args.frequency_hz
    else:
        ratio = 2.4 if args.ratio is None else args.ratio
        if not (math.isfinite(ratio) and ratio > 0):
            raise UserError(f"--ratio: omega_p/omega_n must be > 0, got {ratio}")
        omega_p = ratio * wn_ref
    for flag in ("amplitude_deg", "linear_amplitude_mm"):
        v = getattr(args, flag)
        if not (math.isfinite(v) and v >= 0):
            raise UserError(f"--{flag.replace('_', '-')}: must be a finite number >= 0, got {v}")
    motion = PlateMotion(amplitude_deg=args.amplitude_deg, linear_amplitude_mm=args.linear_amplitude_mm,
                         omega_p_rad_s=omega_p)
    w0, w1 = window_args(args)
    if args.record is not None and not (math.isfinite(args.record) and args.record > 0):
        raise UserError(f"--record: the sample period must be a finite number > 0 s, got {args.record}")
    bar = tqdm(total=100, desc="simulate", unit="%", disable=None, leave=False)
    last = [0]

    def prog(frac):
        k = int(frac * 100)
        bar.update(k - last[0])
        last[0] = k

    fx, names = None, []
    if args.effects:
        from peel_ros.core.gap.effects_file import load_effects
        from peel_ros.core.arm.kinematics import load_arm

        ef = load_effects(args.effects)
        motion, fx = ef.for_simulation(motion, load_arm())
        names = ef.names()
    res = simulate(obj, motion, sim, omega_n_rad_s=wn_ref, progress=prog, window_start_s=w0, window_stop_s=w1,
                   path_dt_s=args.record, effects=fx)
    bar.close()
    out = res.to_json()
    out["effects"] = names
    out["omega_n_ref_rad_s"] = wn_ref
    out["omega_n_rad_s"] = measured_omega_n(obj)
    out["frequency_hz"] = omega_p / (2 * math.pi)
    out["angular_acceleration_rad_s2"] = motion.angular_acceleration_rad_s2
    if args.json:
        emit_json(out)
    else:
        wb = "n/a (diverged)" if res.omega_b_deg_s is None else f"{res.omega_b_deg_s:.1f} deg/s"
        print(f"object {obj.name}: A_p {motion.amplitude_deg:g} deg, B_p {motion.linear_amplitude_mm:g} mm, "
              f"omega_p {omega_p:.2f} rad/s ({out['frequency_hz']:.2f} Hz, ratio {omega_p / wn_ref:.2f})")
        print(f"omega_B {wb}; phase {res.phase}; failure {res.failure or 'none'}"
              f"{'' if res.failure_time_s is None else f' at {res.failure_time_s:.2f} s'}; "
              f"centre slip {res.center_slip_mm:.1f} mm; contact {res.contact_fraction:.2f}")
        wpre = ("n/a (fewer than 3 plate cycles before the failure)" if res.omega_b_window_deg_s is None else
                f"{res.omega_b_window_deg_s:.1f} +- {res.omega_b_window_std_deg_s:.1f} deg/s (sd over cycles)")
        print(f"pre-failure omega_B over [{res.window_s[0]:.2f}, {res.window_s[1]:.2f}] s, {res.window_cycles} "
              f"cycles: {wpre}")
        kinds = ", ".join(f"{k} at {v:.2f} s" for k, v in res.failure_times_s.items()) or "none"
        fh = "n/a" if res.flight_height_window_mm is None else f"{res.flight_height_window_mm:.1f} mm"
        msd = "n/a" if res.msd_slope_mm2_s is None else f"{res.msd_slope_mm2_s:.0f} mm^2/s (exponent {res.msd_exponent:.2f})"
        print(f"failures seen: {kinds}; flight height (window mean of the per-cycle max) {fh}; "
              f"centre MSD growth {msd}")
        print(f"omega_n (model) {out['omega_n_rad_s'] / math.pi:.2f} pi rad/s; wall {res.wall_s:.1f} s "
              f"({res.realtime_factor:.2f}x real time)")
    return 0
