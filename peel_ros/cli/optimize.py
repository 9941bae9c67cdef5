"""peel optimize: the optimum plate motion under a robot specification (paper VI-B)."""
from __future__ import annotations

import json
from pathlib import Path

from peel_ros.cli import UserError, emit_json
from peel_ros.cli.simulate import add_common_sim_args, build_common


def add_parser(sub) -> None:
    p = sub.add_parser("optimize", help="optimum (A_p, omega_p) maximising omega_B without failure",
                       description="Search the feasible (A_p, omega_p) set of the robot (max frequency, max "
                                   "angular acceleration, joint limits of config/arm.yaml) for the largest "
                                   "omega_B with no failing seed; report the optimum A_p omega_p^2.")
    p.add_argument("--amplitude-deg", default="4:24:4", help="A_p grid [deg] (default 4:24:4)")
    p.add_argument("--ratios", default="1.0:4.0:0.4", help="omega_p/omega_n grid (default 1.0:4.0:0.4)")
    p.add_argument("--max-frequency-hz", type=float, default=25.0, help="robot's max plate frequency [Hz]")
    p.add_argument("--max-angular-acceleration", type=float, default=6000.0,
                   help="robot's max plate angular acceleration A_p omega_p^2 [rad/s^2]")
    p.add_argument("--arm", default=None, help="arm YAML with joint limits (default config/arm.yaml)")
    p.add_argument("--no-joint-limits", action="store_true", help="ignore the arm's joint limits")
    p.add_argument("--seeds", type=int, default=3, help="seeded starts per point (default 3)")
    p.add_argument("--no-refine", action="store_true", help="skip the refinement grid")
    p.add_argument("--workers", type=int, default=None)
    p.add_argument("--scheduler", default=None, help="Dask scheduler address")
    p.add_argument("--out", default=None, help="write optimize.json (+ fig12.png) here")
    add_common_sim_args(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run)


def run(args) -> int:
    from peel_ros.core.arm.kinematics import load_arm
    from peel_ros.core.studies.optimize import RobotSpec, optimize
    from peel_ros.core.studies.sweep import object_variants, parse_range

    for flag in ("max_frequency_hz", "max_angular_acceleration"):
        v = getattr(args, flag)
        if not v > 0:
            raise UserError(f"--{flag.replace('_', '-')}: must be > 0, got {v}")
    if args.seeds < 1:
        raise UserError(f"--seeds: must be >= 1, got {args.seeds}")
    amps = parse_range(args.amplitude_deg, "--amplitude-deg")
    ratios = parse_range(args.ratios, "--ratios")
    if any(a <= 0 for a in amps) or any(r <= 0 for r in ratios):
        raise UserError("--amplitude-deg/--ratios: values must be > 0")
    _, _, sim = build_common(args)
    variant = object_variants(args.object, [args.omega_n_variant] if args.omega_n_variant else None)[0]
    arm = None if args.no_joint_limits else load_arm(args.arm)
    spec = RobotSpec(args.max_frequency_hz, args.max_angular_acceleration, not args.no_joint_limits)
    res = optimize(variant, spec, arm, amps, ratios, args.seeds, args.linear_amplitude_mm, sim,
                   workers=args.workers, scheduler=args.scheduler, refine=not args.no_refine)
    if args.out:
        from peel_ros.core.studies import plots

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "optimize.json").write_text(json.dumps(res, indent=2, default=float))
        if res["points"]:
            img = plots.fig12(res["points"], out / "fig12.png")
            plots.html_report(out / "report.html", "peel optimize", {k: v for k, v in res.items()
                              if k not in ("points", "infeasible", "best_per_amplitude")}, [img],
                              res["best_per_amplitude"] or None)
    if args.json:
        emit_json({k: v for k, v in res.items() if k != "points"})
        return 0
    o = res["optimum"]
    if o is None:
        print("no feasible point without failure on this grid")
        return 1
    print(f"optimum for {res['object']}: A_p {o['amplitude_deg']:g} deg, omega_p {o['omega_p_rad_s']:.1f} rad/s "
          f"({o['frequency_hz']:.2f} Hz, ratio {o['ratio']:.2f}) -> omega_B {o['omega_b_deg_s']:.1f} "
          f"+- {o['omega_b_std_deg_s']:.1f} deg/s ({o['phase']}), A_p omega_p^2 = {o['angular_acceleration_rad_s2']:.0f} rad/s^2")
    print(f"best A_p omega_p^2 per amplitude: median {res['optimum_angular_acceleration_rad_s2']:.0f}, spread "
          f"{res['optimum_angular_acceleration_spread_rad_s2']:.0f} rad/s^2 over {len(res['best_per_amplitude'])} amplitudes")
    print(f"{len(res['infeasible'])} grid points infeasible for the robot")
    return 0
