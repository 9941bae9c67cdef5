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
    p.add_argument("--sheet-backend", default=None, metavar="NAME",
                   help="integrator of the sheet: kernel (compiled, fast) | bullet (every tile a PyBullet body, "
                        "~50-60x slower) (default: config/sim.yaml)")


def build_common(args):
    """(object config, omega_n used for ratios, sim config) from the common arguments; errors name the flag."""
    from peel_ros.core.params import load_object, load_sim
    from peel_ros.core.sweep import OMEGA_N_CHEESE_PAPER

    obj = load_object(args.object)
    if args.omega_n_variant is not None:
        if not (args.omega_n_variant > 0 and math.isfinite(args.omega_n_variant)):
            raise UserError(f"--omega-n-variant: must be > 0, got {args.omega_n_variant}")
        obj = obj.with_omega_n(OMEGA_N_CHEESE_PAPER, args.omega_n_variant * math.pi)
        wn_ref = args.omega_n_variant * math.pi
    elif obj.name == "cheese" and obj.bending_stiffness_scale == 1.0:
        wn_ref = OMEGA_N_CHEESE_PAPER
    else:
        from peel_ros.core.omega_n import measured_omega_n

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
        from peel_ros.core.params import SHEET_BACKENDS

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
    p.add_argument("--json", action="store_true", help="print the result as a JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from tqdm import tqdm

    from peel_ros.core.omega_n import measured_omega_n
    from peel_ros.core.params import PlateMotion
    from peel_ros.core.simulation import simulate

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
    bar = tqdm(total=100, desc="simulate", unit="%", disable=None, leave=False)
    last = [0]

    def prog(frac):
        k = int(frac * 100)
        bar.update(k - last[0])
        last[0] = k

    res = simulate(obj, motion, sim, omega_n_rad_s=wn_ref, progress=prog)
    bar.close()
    out = res.to_json()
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
        print(f"omega_n (model) {out['omega_n_rad_s'] / math.pi:.2f} pi rad/s; wall {res.wall_s:.1f} s "
              f"({res.realtime_factor:.2f}x real time)")
    return 0
