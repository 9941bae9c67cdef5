"""``peel gap``: sim-to-real gap diagnosis (``diagnose BAGS... --object YAML --out DIR``) and its blind check
(``validate --cases N --seed S``). See docs/gap.md."""
from __future__ import annotations

import html
from pathlib import Path

from peel_ros.cli import UserError, emit_json
from peel_ros.core.reality import SPLITS


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("gap", help="diagnose the sim-to-real gap of recorded runs (docs/gap.md)")
    sub = p.add_subparsers(dest="gap_command", metavar="ACTION")
    sub.required = True
    d = sub.add_parser("diagnose", help="where the gap lies, which effect explains it, how far it shrinks")
    d.add_argument("bags", nargs="+", help="rosbag2 directories (sqlite3 or mcap)")
    d.add_argument("--object", required=True, help="object YAML (as written by peel estimate) or a variant name")
    d.add_argument("--out", required=True, help="output directory (report.json, report.html, PNGs)")
    _common(d)
    d.add_argument("--no-plots", action="store_true", help="skip the PNGs (report.html without figures)")
    d.set_defaults(func=run_diagnose)
    v = sub.add_parser("validate", help="blind cases from an independent reality (its own simulator and effect "
                                        "forms): identification figures per split (docs/gap_validation.md)")
    v.add_argument("--cases", type=int, default=20)
    v.add_argument("--split", choices=("both",) + SPLITS, default="both",
                   help="which effect forms to draw (both: alternate calibration and heldout; heldout forms never "
                        "set a threshold; fresh, fresh2, ..., fresh19 and fresh20 forms were written "
                        "after the library's latest changes)")
    v.add_argument("--kinds", default=None,
                   help="comma list of case kinds to draw from: single,two,none,outside (default: all)")
    v.add_argument("--sim-duration", type=float, default=None,
                   help="seconds simulated per run (default: the gap config's; shorter only for smoke tests)")
    v.add_argument("--seed", type=int, default=0)
    v.add_argument("--runs", type=int, default=5, help="runs per case")
    v.add_argument("--object", default="cheese", help="nominal object (the diagnosis gets only this)")
    v.add_argument("--workdir", default=None, help="keep the cases' bags and truths here")
    v.add_argument("--ground-truth", action="store_true", help="also record ground-truth topics (simulated bags)")
    _common(v)
    v.set_defaults(func=run_validate)


def _common(p) -> None:
    p.add_argument("--config", default=None, help="gap config YAML (default config/gap.yaml)")
    p.add_argument("--arm", default=None, help="arm YAML (default config/arm.yaml)")
    p.add_argument("--seeds", type=int, default=None, help="seeded simulator starts per run (overrides config)")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: all cores)")
    p.add_argument("--scheduler", default=None, help="dask.distributed scheduler address")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--json", action="store_true", help="print the result as JSON on stdout")


def _setup(args):
    from dataclasses import replace

    from peel_ros.core.gap.config import load_gap_config
    from peel_ros.core.arm.kinematics import load_arm
    from peel_ros.core.physics.params import load_object

    cfg = load_gap_config(args.config)
    if args.seeds is not None:
        if args.seeds < 2:
            raise UserError("--seeds must be >= 2 (the scatter needs several starts)")
        cfg = replace(cfg, seeds=args.seeds)
    return cfg, load_arm(args.arm), load_object(args.object)


def run_diagnose(args) -> int:
    from peel_ros.core.gap.bags import BagError, load_runs
    from peel_ros.core.gap.fit import diagnose
    from peel_ros.core.gap.report import write_report

    cfg, arm, obj = _setup(args)
    try:
        runs = load_runs(args.bags, arm, cfg)
    except BagError as e:
        raise UserError(str(e)) from None
    if len(runs) < 3:
        raise UserError(f"{len(runs)} run(s) in {', '.join(args.bags)}; the diagnosis needs >= 3 (fit on some, "
                        f"hold out others)")
    rep = diagnose(runs, obj, cfg, arm, workers=args.workers, scheduler=args.scheduler,
                   progress=not args.no_progress)
    rep["inputs"] = dict(bags=[str(Path(b)) for b in args.bags], object=args.object)
    out = write_report(rep, args.out, with_plots=not args.no_plots)
    if args.json:
        emit_json(dict(verdict=rep["verdict"], candidates=[{k: c[k] for k in ("effect", "heldout_gap", "reduction",
                                                                             "params")} for c in rep["candidates"]],
                       out=str(out)))
    else:
        v = rep["verdict"]
        print(f"verdict: {v['effect']}  ({v['summary']})")
        from peel_ros.core.gap.report import fmt_params

        for st in ("actuation", "object_dynamics", "sensing"):
            sv = v["stages"][st]
            form = f" [{sv['form']}]" if sv.get("form") and sv["effect"] != "none" else ""
            par = fmt_params(sv.get("parameters") or {}) if sv["effect"] not in ("none",) else ""
            print(f"  {st:16s} {sv['effect']}{form}  RMS z {sv['gap_before']:.2f} -> {sv['gap_after']:.2f}"
                  + (f"  {html.unescape(par)}" if par and par != "—" else ""))
        print(f"held-out omega_B RMS error (end to end): {v['heldout_gap_before']:.1f} -> "
              f"{v['heldout_gap_after']:.1f} deg/s")
        for c in rep["candidates"]:
            print(f"  {c['effect']:17s} held-out gap {c['heldout_gap']:6.2f} +- {c['heldout_gap_sd']:.2f}  "
                  f"removed {c['reduction']:6.0%}  omega_B RMS {c['heldout_omega_rms_deg_s']:6.1f} deg/s")
        print(f"report: {out / 'report.html'}; effects: {out / 'effects.yaml'}")
    return 0


def run_validate(args) -> int:
    from peel_ros.core.gap.validate import format_tables, run_validation
    from peel_ros.core.reality.cases import KINDS

    if args.cases < 1 or args.runs < 3:
        raise UserError("--cases must be >= 1 and --runs >= 3")
    kinds = None
    if args.kinds:
        kinds = tuple(k.strip() for k in args.kinds.split(",") if k.strip())
        bad = [k for k in kinds if k not in KINDS]
        if bad or not kinds:
            raise UserError(f"--kinds: unknown kind {bad[0] if bad else args.kinds!r}; choose from {', '.join(KINDS)}")
    if args.sim_duration is not None and not 0.8 <= args.sim_duration <= 5.0:
        raise UserError(f"--sim-duration must be in [0.8, 5] s, got {args.sim_duration}")
    cfg, arm, obj = _setup(args)
    log = None if args.json else (lambda s: print(s, flush=True))
    res = run_validation(args.cases, args.seed, obj, arm, cfg, workdir=args.workdir, n_runs=args.runs,
                         workers=args.workers, scheduler=args.scheduler, progress=not args.no_progress,
                         keep=args.workdir is not None, ground_truth=args.ground_truth, log=log, split=args.split,
                         kinds=kinds, sim_duration_s=args.sim_duration)
    if args.json:
        emit_json(res)
        return 0
    print(format_tables(res))
    return 0
