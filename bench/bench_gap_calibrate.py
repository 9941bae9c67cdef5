"""Set the gap diagnosis' decision thresholds on the calibration split only (docs/gap_validation.md).

Re-diagnoses the cached calibration cases of ``bench_gap_validate.py --cache DIR`` (their bags and finished
simulations: no reality is simulated again) under every combination of a small grid of thresholds, scores each
combination with the same figures as the validation (top-1, false alarms, out-of-library not blamed, right
stage, stage shrinkage, both named) and prints them, best first. Held-out cases are never read here.

    nice -n 10 .venv/bin/python bench/bench_gap_calibrate.py --cache out/gapcache --seed 0
    .venv/bin/python bench/bench_gap_calibrate.py --cache out/gapcache --grid floor_structural_factor=0.5,1,2
"""
from __future__ import annotations

import argparse
import itertools
import json
import pickle
import sys
import time
import warnings
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

GRID = {"floor_structural_factor": (0.5, 1.0, 2.0), "significant_gap": (2.0, 2.5), "min_reduction": (0.5, 0.6)}


def objective(s: dict) -> float:
    """Sum over the figures of their share of the target (each capped at 1; a figure without cases is left out)."""
    parts = [s["top1_in_library"] and min(s["top1_in_library"] / 0.9, 1.0),
             None if s["false_alarm_rate"] is None else min((1.0 - s["false_alarm_rate"]) / 0.9, 1.0),
             s["outside_not_blamed"] and min(s["outside_not_blamed"] / 0.8, 1.0),
             s["right_stage"] and min(s["right_stage"] / 0.95, 1.0),
             None if s["median_stage_shrinkage"] is None else min(max(s["median_stage_shrinkage"], 0.0) / 0.7, 1.0),
             s["both_named"] and min(s["both_named"] / 0.8, 1.0)]
    return float(sum(p for p in parts if p is not None))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cache", required=True)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--grid", action="append", default=[],
                    help="name=v1,v2,... (replaces that threshold's default values; repeatable)")
    ap.add_argument("--json", action="store_true", help="print the table as JSON")
    a = ap.parse_args()
    warnings.simplefilter("ignore", RuntimeWarning)

    from peel_ros.core.gap import fit as F
    from peel_ros.core.gap.bags import load_runs
    from peel_ros.core.gap.config import load_gap_config
    from peel_ros.core.gap.validate import case_cache_dir, read_report, score_reality, stage_shrinkage
    from peel_ros.core.arm.kinematics import load_arm
    from peel_ros.core.physics.params import load_object

    grid = dict(GRID)
    for g in a.grid:
        k, v = g.split("=", 1)
        grid[k] = tuple(float(x) for x in v.split(","))
    base = replace(load_gap_config(None), seeds=a.seeds)
    arm, obj = load_arm(None), load_object("cheese")
    root = case_cache_dir(a.cache, "calibration", a.seed, a.runs, 0).parent
    dirs = sorted(d for d in root.glob("case_*") if (d / "sims.pkl").exists())
    if not dirs:
        print(f"no cached calibration cases under {root}", file=sys.stderr)
        return 2
    # the actuation family does not depend on the thresholds searched here: fitted once per case
    fam_memo: dict = {}
    fam = F._actuation_family

    def memo_family(runs, *args):
        if id(runs) not in fam_memo:
            fam_memo[id(runs)] = fam(runs, *args)
        return fam_memo[id(runs)]

    F._actuation_family = memo_family
    combos = [dict(zip(grid, vals)) for vals in itertools.product(*grid.values())]
    results = {i: [] for i in range(len(combos))}
    t0 = time.perf_counter()
    for n, d in enumerate(dirs):
        case = json.loads((d / "case.json").read_text())["case"]
        with open(d / "sims.pkl", "rb") as fh:
            stored = pickle.load(fh)
        cache = stored["done"]
        n0 = len(cache)
        runs = load_runs([d / "bag"], arm, base)
        for i, c in enumerate(combos):
            cfg = replace(base, **c)
            rep = F.diagnose(runs, obj, cfg, arm, workers=1, progress=False, sim_cache=cache)
            rd = read_report(rep)
            sh = None
            if case["kind"] == "single":
                sh = stage_shrinkage(rep, case["effects"][0]["family"], case["effects"][0]["stage"], rd)
            results[i].append(dict(index=int(d.name[5:]), case=case, read=rd, shrink=sh))
        if len(cache) > n0:
            tmp = d / "sims.pkl.tmp"
            with open(tmp, "wb") as fh:
                pickle.dump(dict(sim_key=stored["sim_key"], done=cache), fh)
            tmp.replace(d / "sims.pkl")
        print(f"case {n + 1}/{len(dirs)} ({d.name}) under {len(combos)} threshold sets: "
              f"{time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
    rows = []
    for i, c in enumerate(combos):
        s = score_reality(results[i])["calibration"]
        rows.append(dict(thresholds=c, objective=objective(s), **{k: s[k] for k in (
            "top1_in_library", "false_alarm_rate", "outside_not_blamed", "right_stage", "median_stage_shrinkage",
            "both_named", "cases")}))
    rows.sort(key=lambda r: -r["objective"])
    if a.json:
        print(json.dumps(rows, indent=1))
        return 0
    f = lambda v: "n/a" if v is None else f"{v:.0%}"
    keys = list(grid)
    print(f"calibration split, {len(dirs)} cases, {len(combos)} threshold sets ({time.perf_counter() - t0:.0f} s)\n")
    print("| " + " | ".join(keys) + " | objective (of 6) | top-1 | false alarms | outside not blamed | right stage | "
          "median shrinkage | both named |")
    print("|---" * (len(keys) + 7) + "|")
    for r in rows:
        print("| " + " | ".join(f"{r['thresholds'][k]:g}" for k in keys) + f" | {r['objective']:.2f} | "
              f"{f(r['top1_in_library'])} | {f(r['false_alarm_rate'])} | {f(r['outside_not_blamed'])} | "
              f"{f(r['right_stage'])} | {f(r['median_stage_shrinkage'])} | {f(r['both_named'])} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
