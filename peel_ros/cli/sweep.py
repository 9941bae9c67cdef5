"""peel sweep: a grid over A_p and omega_p/omega_n (or over omega_n variants), in parallel, with the paper's plots."""
from __future__ import annotations

import math
import time
from pathlib import Path

from peel_ros.cli import UserError, emit_json
from peel_ros.cli.simulate import add_common_sim_args, build_common


def add_parser(sub) -> None:
    p = sub.add_parser("sweep", help="grid of runs over A_p x omega_p/omega_n (Fig. 11-13)",
                       description="Run a grid of simulations in parallel (local processes, or a Dask cluster "
                                   "with --scheduler) and write sweep.csv, sweep.json, fig11/12/13.png, report.html.")
    p.add_argument("--amplitude-deg", default="12", help="A_p list or range START:STOP:STEP [deg] (default 12)")
    p.add_argument("--ratios", default="1.0:4.0:0.2", help="omega_p/omega_n range or list (default 1.0:4.0:0.2)")
    p.add_argument("--omega-n-variants", default=None, metavar="LIST",
                   help="sweep over omega_n variants, in units of pi rad/s (e.g. 3.5,10,33,320 as Fig. 13)")
    p.add_argument("--seeds", type=int, default=3, help="seeded, perturbed starts per grid point (default 3)")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: one per core)")
    p.add_argument("--scheduler", default=None, help="Dask distributed scheduler address (tcp://host:port)")
    p.add_argument("--out", required=True, help="output directory")
    add_common_sim_args(p)
    p.add_argument("--json", action="store_true", help="print the aggregated points as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from peel_ros.core import plots
    from peel_ros.core.sweep import aggregate, build_tasks, object_variants, parse_range, run_tasks, run_task, \
        write_outputs

    if args.seeds < 1:
        raise UserError(f"--seeds: must be >= 1, got {args.seeds}")
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers: must be >= 1, got {args.workers}")
    amps = parse_range(args.amplitude_deg, "--amplitude-deg")
    if any(a < 0 or a >= 90 for a in amps):
        raise UserError(f"--amplitude-deg: values must be in [0, 90), got {amps}")
    ratios = parse_range(args.ratios, "--ratios")
    if any(r <= 0 for r in ratios):
        raise UserError(f"--ratios: omega_p/omega_n must be > 0, got {ratios}")
    wn_variants = parse_range(args.omega_n_variants, "--omega-n-variants") if args.omega_n_variants else None
    if args.omega_n_variant is not None:
        raise UserError("--omega-n-variant: use --omega-n-variants for sweeps")
    _, _, sim = build_common(args)
    variants = object_variants(args.object, wn_variants)
    tasks = build_tasks(variants, amps, ratios, args.seeds, args.linear_amplitude_mm, sim)
    out = Path(args.out)
    t0 = time.perf_counter()
    if getattr(args, "effects", None):
        from peel_ros.core.gap.effects_file import EffectsTask, effects_to_dict, load_effects, run_effects_task

        efd = effects_to_dict(load_effects(args.effects))
        tasks = [EffectsTask(t, efd, None) for t in tasks]
        rows = run_tasks(run_effects_task, tasks, workers=args.workers, scheduler=args.scheduler, desc="sweep")
    else:
        rows = run_tasks(run_task, tasks, workers=args.workers, scheduler=args.scheduler, desc="sweep")
    wall = time.perf_counter() - t0
    points = aggregate(rows)
    meta = dict(object=args.object, variants=[(n, w) for n, _, w in variants], amplitudes_deg=amps, ratios=ratios,
                seeds=args.seeds, linear_amplitude_mm=args.linear_amplitude_mm, dt_s=sim.dt_s,
                duration_s=sim.duration_s, settle_s=sim.settle_s, runs=len(rows), wall_s=wall,
                sim_seconds=sum(r["duration_s"] for r in rows), scheduler=args.scheduler,
                effects=getattr(args, "effects", None))
    write_outputs(out, rows, points, meta)
    imgs = [plots.fig11(points, out / "fig11.png"), plots.fig12(points, out / "fig12.png"),
            plots.fig13(points, out / "fig13.png")]
    table = [{k: p[k] for k in ("variant", "amplitude_deg", "ratio", "omega_b_mean", "omega_b_std", "failure_rate",
                                "phase", "max_center_slip_mm")} for p in points]
    plots.html_report(out / "report.html", "peel sweep", meta, imgs, table)
    if args.json:
        emit_json(dict(meta=meta, points=points))
    else:
        for p in points:
            wb = "n/a" if p["omega_b_mean"] is None else f"{p['omega_b_mean']:7.1f} +- {p['omega_b_std']:5.1f}"
            print(f"{p['variant']:>10} A_p {p['amplitude_deg']:5.1f} ratio {p['ratio']:4.2f}: omega_B {wb} deg/s  "
                  f"{p['phase']:<8} failure {p['failure_rate']:.0%}")
        print(f"{len(rows)} runs in {wall:.1f} s -> {out}/")
    return 0
