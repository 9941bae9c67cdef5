"""Gap diagnosis benchmark.

1. Timing: a 10-run blind case (withheld effect, default adhesion) written as one bag, then ``diagnose`` with the
   default config (config/gap.yaml: 3 seeds, 1.4 s windows) on all cores; prints the wall time, the number of
   simulations, the simulated-seconds-per-wall-second and the verdict. Goal: < 15 min on the 2-core machine.
2. ``--validate N``: the blind-case figures (``peel gap validate --cases N``), printed as the CLI does.

    .venv/bin/python bench/bench_gap.py [--effect adhesion] [--strength 0.003] [--runs 10] [--workers 2]
    .venv/bin/python bench/bench_gap.py --skip-timing --validate 20 --seed 0 --seeds 2
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--effect", default="adhesion")
    ap.add_argument("--strength", type=float, default=0.003)
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--seeds", type=int, default=None, help="simulator seeds (default: config)")
    ap.add_argument("--validate", type=int, default=0, help="also run N blind cases")
    ap.add_argument("--skip-timing", action="store_true")
    a = ap.parse_args()

    from peel_ros.core.gap.bags import load_runs
    from peel_ros.core.gap.config import load_gap_config
    from peel_ros.core.gap.fit import diagnose
    from peel_ros.core.gap.validate import draw_case, write_case_bag
    from peel_ros.core.arm.kinematics import load_arm
    from peel_ros.core.physics.params import load_object

    cfg = load_gap_config()
    if a.seeds:
        cfg = replace(cfg, seeds=a.seeds)
    arm, obj = load_arm(), load_object("cheese")
    if not a.skip_timing:
        tmp = Path(tempfile.mkdtemp(prefix="bench_gap_"))
        try:
            case = draw_case(np.random.default_rng(a.seed), a.runs)
            case.update(effect=a.effect, strength=(None if a.effect == "none" else
                                                   ([a.strength] * 4 if a.effect == "actuator_lag" else a.strength)))
            t0 = time.perf_counter()
            write_case_bag(tmp / "bag", case, obj, arm, cfg, workers=a.workers)
            t_gen = time.perf_counter() - t0
            t0 = time.perf_counter()
            runs = load_runs([tmp / "bag"], arm, cfg)
            t_read = time.perf_counter() - t0
            t0 = time.perf_counter()
            rep = diagnose(runs, obj, cfg, arm, workers=a.workers)
            t_diag = time.perf_counter() - t0
            c = rep["compute"]
            v = rep["verdict"]
            sim_s = c["simulations"] * cfg.sim_duration_s
            print(f"runs {len(runs)}, seeds {cfg.seeds}, window {cfg.sim_duration_s} s; withheld {a.effect} ({a.strength})")
            print(f"generate {t_gen:.1f} s, read+split {t_read:.2f} s, diagnose {t_diag:.1f} s "
                  f"({t_diag / 60:.1f} min; goal < 15 min)")
            print(f"simulations {c['simulations']} = {sim_s:.0f} simulated s; {sim_s / t_diag:.2f} simulated s per wall s "
                  f"(per-process sim wall {c['sim_wall_s']:.0f} s, parallel speed-up {c['sim_wall_s'] / t_diag:.2f}x)")
            print(f"verdict: {v['effect']} -- {v['summary']}")
            for st, sv in v["stages"].items():
                print(f"  {st:16s} {sv['effect']:12s} form {sv.get('form')}  RMS z {sv['gap_before']:.2f} -> "
                      f"{sv['gap_after']:.2f}")
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    if a.validate:
        from peel_ros.cli import main as peel

        args = ["gap", "validate", "--cases", str(a.validate), "--seed", str(a.seed), "--no-progress"]
        if a.seeds:
            args += ["--seeds", str(a.seeds)]
        if a.workers:
            args += ["--workers", str(a.workers)]
        t0 = time.perf_counter()
        rc = peel(args)
        print(f"validate: {time.perf_counter() - t0:.0f} s for {a.validate} cases")
        return rc
    return 0


if __name__ == "__main__":
    sys.exit(main())
