"""Blind validation of ``peel gap diagnose`` against the independent reality (docs/gap_validation.md).

Two parts:

1. ``--baseline``: the reality's no-effect sheet against the nominal simulator at omega_p/omega_n 1.6, 2.0, 2.4
   (A_p 12 deg, B_p 3 mm, omega_B = slope of yaw over [0.5, 1.4] s, seed means), and the reality at dt/2.
2. ``--cases N``: N blind cases (case i drawn from the seed (seed, i)), diagnosed one by one; each finished case
   is appended to ``--out`` (JSON lines), so an interrupted bench keeps what it did and a rerun resumes. The
   tables per split (calibration forms vs held-out forms) are scored over every case in the file with the same
   seed and split.

    nice -n 10 .venv/bin/python bench/bench_gap_validate.py --baseline --seeds-baseline 3
    nice -n 10 .venv/bin/python bench/bench_gap_validate.py --cases 30 --split heldout --seed 0 --out out/val.jsonl
    .venv/bin/python bench/bench_gap_validate.py --score out/val.jsonl          # tables only
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from peel_ros.core.reality import SPLITS  # noqa: E402


def baseline(seeds: int, dt_check: bool) -> None:
    from peel_ros.core.physics.params import DEG, ObjectConfig, PlateMotion, SimConfig
    from peel_ros.core.reality.cases import envelope
    from peel_ros.core.reality.effects import plate_trajectory
    from peel_ros.core.reality.sheet import RealityNumerics, simulate_reality
    from peel_ros.core.physics.simulation import simulate

    obj = ObjectConfig()

    def reality(ratio, seed, dt=2.5e-5):
        w = ratio * 10 * math.pi
        t = -0.2 + np.arange(int(round(1.6 / dt)) + 1) * dt
        e = envelope(t, 0.2, 10.0)
        tr = plate_trajectory(t, 3e-3 * e * np.sin(w * t), -12 * DEG * e * np.sin(w * t))
        t0 = time.perf_counter()
        r = simulate_reality(obj, tr, RealityNumerics(dt_s=dt), seed=seed)
        wall = time.perf_counter() - t0
        tt = r["t"] + t[0]
        sel = tt >= 0.5
        return float(np.polyfit(tt[sel], r["yaw"][sel], 1)[0] / DEG), wall

    print("| omega_p/omega_n | reality omega_B (deg/s) | nominal omega_B (deg/s) | reality / nominal | "
          "reality wall (s) | nominal wall (s) |")
    print("|---|---|---|---|---|---|")
    for ratio in (1.6, 2.0, 2.4):
        rr, nn, wr, wn = [], [], 0.0, 0.0
        for s in range(seeds):
            om, wall = reality(ratio, 100 + s)
            rr.append(om)
            wr += wall
            sim = SimConfig(duration_s=1.4, settle_s=0.5, stop_on_failure=False, seed=100 + s)
            t0 = time.perf_counter()
            res = simulate(obj, PlateMotion(amplitude_deg=12, linear_amplitude_mm=3, omega_p_rad_s=ratio * 10 * math.pi,
                                            ramp_s=0.2), sim, seed=100 + s)
            wn += time.perf_counter() - t0
            nn.append(res.omega_b_deg_s)
        print(f"| {ratio:.1f} | {np.mean(rr):.1f} +- {np.std(rr):.1f} | {np.mean(nn):.1f} +- {np.std(nn):.1f} | "
              f"{np.mean(rr) / np.mean(nn):.3f} | {wr:.1f} | {wn:.1f} |", flush=True)
    if dt_check:
        print("\n| omega_p/omega_n | reality dt 25 us | reality dt 12.5 us | change |")
        print("|---|---|---|---|")
        for ratio in (1.6, 2.0, 2.4):
            a = [reality(ratio, 100 + s)[0] for s in range(seeds)]
            b = [reality(ratio, 100 + s, dt=1.25e-5)[0] for s in range(seeds)]
            print(f"| {ratio:.1f} | {np.mean(a):.1f} | {np.mean(b):.1f} | {np.mean(b) / np.mean(a) - 1:+.1%} |", flush=True)


def load_records(path: Path, seed: int | None = None, split: str | None = None) -> list[dict]:
    recs = []
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                if (seed is None or r["seed"] == seed) and (split is None or r["split_arg"] == split):
                    recs.append(r)
    return recs


def stands_clear(rec: dict, sizes: dict, threshold: float) -> bool | None:
    """Whether every effect of a recorded case stands clear on its own (None where one has no measured size).

    An object or camera effect: its effect RMS z (``bench_gap_effect_size.py``: the reality with against without
    it, on the diagnosis' scale) above ``threshold``. A servo: the actuation stage's gap, which is its effect alone
    (the effect-free arm follows its command to the encoders' noise: RMS z 0.1-0.25 in every no-effect case)."""
    ok = []
    for e in rec["case"]["effects"]:
        if e["stage"] == "actuation":
            ok.append(rec["verdict"]["stages"]["actuation"]["gap_before"] > threshold)
        else:
            z = sizes.get((rec["case"]["split"], rec["seed"], rec["index"], e["stage"]))
            if z is None:
                return None
            ok.append(z > threshold)
    return all(ok)


def load_sizes(paths: list[str]) -> dict:
    """Effect sizes by (split, seed, case, stage) from ``bench_gap_effect_size.py --out`` files."""
    sizes = {}
    for p in paths:
        for line in Path(p).read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                sizes[(r["split"], r["seed"], r["index"], r.get("stage", "object_dynamics"))] = r["effect_rms_z"]
    return sizes


def score(recs: list[dict], sizes: dict | None = None, pool: tuple[str, ...] = ()) -> None:
    from peel_ros.core.gap.config import load_gap_config
    from peel_ros.core.gap.validate import format_tables, from_compact, score_reality

    cases = [from_compact(r) for r in recs]
    if sizes is not None:
        thr = load_gap_config(None).significant_gap
        for c, r in zip(cases, recs):
            c["stands_clear"] = stands_clear(r, sizes, thr)
    res = score_reality(cases, {"+".join(pool): pool} if pool else None)
    print(format_tables(res))
    print("\n| case | split | kind | true form(s) | verdict | names | flagged stages | gap before -> after (RMS z) | "
          "best candidate | stage shrinkage | wall (s) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in sorted(recs, key=lambda r: (r["split_arg"], r["index"])):
        c, v = r["case"], r["verdict"]
        sh = "" if r["shrink"] is None else f"{r['shrink']:.0%}"
        print(f"| {r['index']} | {c['split']} | {c['kind']} | {' + '.join(e['form'] for e in c['effects']) or 'none'} | "
              f"{v['effect']} | {', '.join(r['read']['names']) or '-'} | {', '.join(r['read']['flagged']) or '-'} | "
              f"{v['gap_before']:.2f} -> {v['gap_after']:.2f} | {v['best_candidate']} | {sh} | {r['wall_s']:.0f} |")
    # records of an earlier format carry only the number of runs, not the per-run figures
    nones = [r for r in recs if r["case"]["kind"] == "none" and isinstance(r.get("runs"), list)]
    if nones:
        print("\nno-effect cases: the reality's omega_B against the nominal model's (driven by the measured plate)")
        print("| case | omega_p/omega_n | real omega_B (deg/s) | nominal omega_B (deg/s) | real / nominal |")
        print("|---|---|---|---|---|")
        for r in nones:
            for u in r["runs"]:
                if u["real_omega_deg_s"] is not None and u["sim_omega_deg_s"]:
                    print(f"| {r['index']} | {u['ratio']:.2f} | {u['real_omega_deg_s']:.1f} | {u['sim_omega_deg_s']:.1f} | "
                          f"{u['real_omega_deg_s'] / u['sim_omega_deg_s']:.3f} |")
    walls = [r["wall_s"] for r in recs if r.get("wall_s")]
    if walls:
        print(f"\n{len(recs)} cases, median {np.median(walls):.0f} s per case (shared 2-core machine)")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--baseline", action="store_true", help="reality vs nominal at ratios 1.6, 2.0, 2.4")
    ap.add_argument("--seeds-baseline", type=int, default=3)
    ap.add_argument("--no-dt-check", action="store_true")
    ap.add_argument("--cases", type=int, default=0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--split", choices=("both",) + SPLITS, default="heldout")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seeds", type=int, default=2, help="simulator starts per run in the diagnosis")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--out", default="out/gap_validate.jsonl")
    ap.add_argument("--score", default=None, help="only print the tables of these JSON-lines files (comma list)")
    ap.add_argument("--effect-sizes", default=None,
                    help="comma list of bench_gap_effect_size.py records of the same cases: the figures are also "
                         "given over the cases whose effects stand clear on their own")
    ap.add_argument("--cache", default=None,
                    help="keep each case's bag and simulations in this directory; a rerun with a new --out "
                         "re-diagnoses the same bags from the cached simulations")
    ap.add_argument("--stride", type=int, default=1, help="run only the cases i with i %% stride == offset "
                                                         "(several processes on one split)")
    ap.add_argument("--offset", type=int, default=0)
    ap.add_argument("--only", default=None,
                    help="comma list of case indices: run only these (with --stride/--offset, their intersection)")
    ap.add_argument("--gap-config", default=None, help="GapConfig YAML (default config/gap.yaml)")
    ap.add_argument("--kinds", default=None,
                    help="comma list of case kinds to draw from (repeats weight a kind): single,two,none,outside")
    ap.add_argument("--pool", default=None,
                    help="with --score: comma list of splits diagnosed by the same code, also scored as one set")
    ap.add_argument("--reports", default=None,
                    help="also write each diagnosed case's full report (report.json, report.html, plots) to "
                         "DIR/case_NNN, to look at")
    ap.add_argument("--cached-only", action="store_true",
                    help="with --cache: only the cases whose simulations are already cached (a re-score)")
    ap.add_argument("--without-servo-forms", default=None,
                    help="comma list of servo forms the diagnosis may not choose (a counterfactual re-score, e.g. "
                         "lead_lag,lead_lag+delay); the records say which")
    a = ap.parse_args()
    without = tuple(a.without_servo_forms.split(",")) if a.without_servo_forms else ()
    try:
        only = {int(i) for i in a.only.split(",")} if a.only else None
    except ValueError:
        ap.error(f"--only: a comma list of case indices, not {a.only!r}")
    if without:
        from peel_ros.core.gap import servo as SV

        try:
            # the diagnosis reads servo.FORMS at each call; this process diagnoses only these cases
            SV.FORMS = SV.reduced_forms(without)
        except ValueError as e:
            ap.error(f"--without-servo-forms: {e}")
    if a.score:
        recs = [r for f in a.score.split(",") for r in load_records(Path(f))]
        try:
            score(recs, load_sizes(a.effect_sizes.split(",")) if a.effect_sizes else None,
                  tuple(a.pool.split(",")) if a.pool else ())
        except ValueError as e:   # score_reality refuses a pool of unknown splits
            ap.error(f"--pool: {e}")
        return 0
    if a.baseline:
        baseline(a.seeds_baseline, not a.no_dt_check)
    if a.cases:
        from dataclasses import replace

        from peel_ros.core.gap.config import load_gap_config
        from peel_ros.core.gap.validate import case_cache_dir, compact, run_validation
        from peel_ros.core.arm.kinematics import load_arm
        from peel_ros.core.physics.params import load_object

        cfg = replace(load_gap_config(a.gap_config), seeds=a.seeds)
        arm, obj = load_arm(None), load_object("cheese")
        out = Path(a.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        done = {r["index"] for r in load_records(out, a.seed, a.split)}
        t0 = time.perf_counter()
        for ci in range(a.cases):
            if ci in done or ci % a.stride != a.offset or (only is not None and ci not in only):
                continue
            if a.cached_only and not (case_cache_dir(a.cache, a.split, a.seed, a.runs, ci) / "sims.pkl").exists():
                continue

            def keep(res_c):
                rec = compact(res_c)
                rec.update(seed=a.seed, split_arg=a.split, n_runs=a.runs, seeds=a.seeds)
                if without:
                    rec.update(without_servo_forms=list(without))
                with open(out, "a") as fh:
                    fh.write(json.dumps(rec, default=float) + "\n")
                if a.reports:
                    from peel_ros.core.gap.report import write_report
                    write_report(res_c["report"], Path(a.reports) / f"case_{res_c['index']:03d}")

            run_validation(1, a.seed, obj, arm, cfg, n_runs=a.runs, workers=a.workers, progress=False,
                           log=lambda s: print(s, flush=True), split=a.split, first_case=ci, on_case=keep,
                           cache_dir=Path(a.cache) if a.cache else None,
                           kinds=tuple(a.kinds.split(",")) if a.kinds else None)
        print(f"\ncases run now: {a.cases - len(done)} in {time.perf_counter() - t0:.0f} s")
        score(load_records(out, a.seed, a.split), load_sizes(a.effect_sizes.split(",")) if a.effect_sizes else None)
    return 0


if __name__ == "__main__":
    sys.exit(main())
