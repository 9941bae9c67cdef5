"""peel sweep: a grid over A_p and omega_p/omega_n (or over omega_n variants), in parallel, with the paper's plots."""
from __future__ import annotations

import math
import time
from pathlib import Path

from peel_ros.cli import UserError, emit_json
from peel_ros.cli.simulate import add_common_sim_args, add_window_args, build_common, window_args

# the points table of report.html: (key, heading with its unit, format)
REPORT_COLUMNS = [
    ("variant", "object", None), ("amplitude_deg", "A_p [deg]", "g"), ("ratio", "omega_p / omega_n [-]", ".2f"),
    ("frequency_hz", "plate freq. [Hz]", ".1f"),
    ("omega_b_pre_mean", "omega_B, pre-failure mean [deg/s]", ".1f"), ("omega_b_pre_std", "sd [deg/s]", ".1f"),
    ("omega_b_range", "min to max [deg/s]", None),
    ("seeds_text", "seeds with a window / run [n]", None),
    ("failure_pct", "failed [%]", ".0f"), ("failure_kinds", "first failure [seeds]", None),
    ("failure_time_median_s", "median failure time [s]", ".2f"),
    ("phase_before_failure", "phase before failure", None), ("flight_height_mm", "flight height [mm]", ".1f"),
    ("clearance_max_mm", "max lift of the whole object [mm]", ".1f"),
]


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
    add_window_args(p)
    p.add_argument("--json", action="store_true", help="print the aggregated points as JSON")
    p.set_defaults(func=run)


def run(args) -> int:
    from peel_ros.core.studies import plots
    from peel_ros.core.physics.simulation import MIN_WINDOW_CYCLES
    from peel_ros.core.studies.sweep import aggregate, build_tasks, locate_peaks, object_variants, parse_range, run_tasks, \
        run_task, write_outputs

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
    w0, w1 = window_args(args)
    if sim.duration_s < w0 + 0.3:
        import sys

        print(f"peel sweep: warning: runs of {sim.duration_s:g} s leave little or no pre-failure window after "
              f"{w0:g} s (--window-start-s); omega_B needs 3 complete plate cycles in it", file=sys.stderr)
    variants = object_variants(args.object, wn_variants)
    tasks = build_tasks(variants, amps, ratios, args.seeds, args.linear_amplitude_mm, sim, window_start_s=w0,
                        window_stop_s=w1)
    out = Path(args.out)
    t0 = time.perf_counter()
    if getattr(args, "effects", None):
        from dataclasses import replace

        from peel_ros.core.gap.effects_file import effects_to_dict, load_effects

        efd = effects_to_dict(load_effects(args.effects))
        tasks = [replace(t, effects=efd) for t in tasks]
    rows = run_tasks(run_task, tasks, workers=args.workers, scheduler=args.scheduler, desc="sweep")
    wall = time.perf_counter() - t0
    points = aggregate(rows)
    peaks = locate_peaks(points)
    window = dict(start_s=w0, stop_s=w1, rule="omega_B = mean of the per-plate-cycle rates over the complete cycles "
                  f"in [{w0:g} s, min({'end' if w1 is None else f'{w1:g} s'}, first failure of any kind)]; "
                  f"fewer than {MIN_WINDOW_CYCLES} cycles: no value for that seed")
    meta = dict(object=args.object, variants=[(n, w) for n, _, w in variants], amplitudes_deg=amps, ratios=ratios,
                seeds=args.seeds, linear_amplitude_mm=args.linear_amplitude_mm, dt_s=sim.dt_s,
                duration_s=sim.duration_s, settle_s=sim.settle_s, runs=len(rows), wall_s=wall,
                sim_seconds=sum(r["duration_s"] for r in rows), scheduler=args.scheduler,
                window=window, peaks=peaks, stop_on_failure=sim.stop_on_failure,
                effects=getattr(args, "effects", None))
    write_outputs(out, rows, points, meta)
    f12 = plots.fig12(points, out / "fig12.png")
    imgs = [plots.fig11(points, out / "fig11.png", peaks), f12, plots.fig13(points, out / "fig13.png")]
    notes = []
    if f12 is None:
        notes.append(f"Fig. 12 (omega_B over A_p and omega_p/omega_n) needs two or more amplitudes and two or more "
                     f"ratios; this sweep has {len(amps)} amplitude(s) and {len(ratios)} ratio(s). "
                     "Run with e.g. --amplitude-deg 8:20:4 to draw it.")
    plots.html_report(out / "report.html", "peel sweep: omega_B against the plate motion",
                      report_summary(meta, sim), imgs, report_table(points), columns=REPORT_COLUMNS, notes=notes,
                      captions=FIG_CAPTIONS, table_note=TABLE_NOTE)
    if args.json:
        emit_json(dict(meta=meta, points=points))
    else:
        for p in points:
            wb = "n/a" if p["omega_b_pre_mean"] is None else \
                f"{p['omega_b_pre_mean']:7.1f} +- {p['omega_b_pre_std']:5.1f}"
            print(f"{p['variant']:>10} A_p {p['amplitude_deg']:5.1f} ratio {p['ratio']:4.2f}: pre-failure omega_B "
                  f"{wb} deg/s ({p['omega_b_pre_n']}/{p['n']} seeds)  {p['phase_before_failure']:<8} "
                  f"failure {p['failure_rate']:.0%}")
        for pk in peaks:
            print(f"peak: {_peak_text(pk)}")
        print(f"{len(rows)} runs in {wall:.1f} s -> {out}/")
    return 0


TABLE_NOTE = ("One row per grid point, over its seeds. Flight height: the per-cycle maximum height of the highest "
              "tile above the plate, averaged over the window; max lift of the whole object: the largest per-cycle "
              "height of the lowest tile while the object is on the plate (> 0: all of it airborne), mean over seeds.")

FIG_CAPTIONS = {
    "fig11.png": "Fig. 11: pre-failure omega_B against omega_p/omega_n (top) and the share of seeds that failed, by "
                 "the first kind of failure (bottom); the paper's stated values in black.",
    "fig12.png": "Fig. 12: pre-failure omega_B over A_p and omega_p/omega_n.",
    "fig13.png": "Fig. 13: pre-failure omega_B against the plate's angular acceleration A_p omega_p^2.",
}


def report_summary(meta: dict, sim) -> dict:
    """The meta block as people read it: labels with units, no Python reprs."""
    import math as _m

    variants = ", ".join(f"{n} (omega_n {w / _m.pi:.3g} pi rad/s)" for n, w in meta["variants"])
    peaks = "; ".join(_peak_text(pk) for pk in meta["peaks"]) or (
        "not located: one seed per point has no spread to resample (--seeds 2 or more)" if meta["seeds"] < 2 else
        "not located (fewer than 3 ratios where most seeds, and at least 2, have a value)")
    return {
        "object (omega_n used for the ratio)": variants,
        "A_p [deg]": ", ".join(f"{a:g}" for a in meta["amplitudes_deg"]),
        "omega_p/omega_n [-]": _range_text(meta["ratios"]),
        "B_p [mm]": f"{meta['linear_amplitude_mm']:g}",
        "seeds per point": str(meta["seeds"]),
        "simulated time per run [s]": f"{meta['duration_s']:g}"
                                      + (" (a run stops at its first failure)" if meta["stop_on_failure"] else ""),
        "integration step [µs]": f"{meta['dt_s'] * 1e6:g}",
        "pre-failure window": meta["window"]["rule"],
        "peak (bootstrap over seeds)": peaks,
        "runs": f"{meta['runs']} ({meta['sim_seconds']:.0f} s simulated in {meta['wall_s']:.0f} s wall)",
        "executed on": meta["scheduler"] or "local processes",
    }


def _peak_text(pk: dict) -> str:
    def one(q):
        return (f"omega_p/omega_n = {q['ratio']:.2f}, 95% interval {q['ci95'][0]:.2f} to {q['ci95'][1]:.2f}"
                f"{' (on the edge of the grid)' if q['on_edge'] else ''}, {q['omega_b_deg_s']:.0f} deg/s")

    txt = f"{pk['variant']} at A_p {pk['amplitude_deg']:g} deg: {one(pk)}"
    if pk["ratios_left_out"]:
        txt += (f"; left out (half of the seeds or fewer have a window): "
                f"{', '.join(f'{r:g}' for r in pk['ratios_left_out'])}")
        q = pk.get("every_point")
        if q is not None and abs(q["ratio"] - pk["ratio"]) > 1e-9:
            txt += f"; with every point that has 2 or more seeds: {one(q)}"
    return txt


def report_table(points: list[dict]) -> list[dict]:
    from peel_ros.core.physics.simulation import FAILURE_KINDS

    out = []
    for p in points:
        kinds = {k: int(round(p.get(f"failure_share_{k}", 0.0) * p["n"])) for k in FAILURE_KINDS}
        row = dict(p)
        row["frequency_hz"] = p["omega_p_rad_s"] / (2 * math.pi)
        row["failure_pct"] = 100.0 * p["failure_rate"]
        row["failure_kinds"] = ", ".join(f"{k.replace('_', ' ')} {v}" for k, v in kinds.items() if v) or "none"
        row["seeds_text"] = f"{p['omega_b_pre_n']} / {p['n']}"
        row["omega_b_range"] = ("\u2013" if p["omega_b_pre_min"] is None else
                                f"{p['omega_b_pre_min']:.0f}\u2013{p['omega_b_pre_max']:.0f}")
        out.append(row)
    return out


def _range_text(vals: list[float]) -> str:
    if len(vals) > 3:
        d = [round(b - a, 9) for a, b in zip(vals, vals[1:])]
        if max(d) - min(d) < 1e-9:
            return f"{vals[0]:g} to {vals[-1]:g} in steps of {d[0]:g} ({len(vals)} values)"
    return ", ".join(f"{v:g}" for v in vals)
