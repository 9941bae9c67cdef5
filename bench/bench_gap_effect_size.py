"""How strong is each blind case's object-stage effect, in the diagnosis' own units? (docs/gap_validation.md)

For every finished case in the validation cache (``bench_gap_validate.py --cache DIR``) whose reality has an
object-stage effect (``--stage sensing``: a camera effect), the reality is simulated again with that effect removed and everything else kept (the
same perturbed object, run seeds, camera noise, and any effect of another stage): a paired pair of realities
that differ by the effect only. Per run, the six object statistics of both are put on the diagnosis' scale (the
nominal model's seed scatter, the floors and the structural term of the same run, from the cached simulations:
``peel_ros.core.gap.fit.object_z``) and the case reports three RMS z over its runs:

- ``effect``: with-effect reality against without-effect reality: the signal the effect alone puts into the
  data. Below the stage's significance threshold (``significant_gap``), no diagnosis on this scale can
  see it (also given without the structural term, to show how much of it that term hides);
- ``baseline``: without-effect reality against the nominal model: the structural difference between the two
  simulators on this case;
- ``diagnosed``: with-effect reality against the nominal model: what the diagnosis saw (its stage gap).

and the mean relative change of omega_B the effect causes. No threshold is set from these figures. A run whose
object the effect throws off the plate counts as agreeing when the effect-free reality's object was thrown off
too or slipped more than the paper's 10 mm (the diagnosis' throw rule, ``object_z``).

    nice -n 10 .venv/bin/python bench/bench_gap_effect_size.py --cache out/gapcache --split fresh --seed 1 \\
        --out bench/results/gap_effect_size_fresh.jsonl
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from peel_ros.core.reality import SPLITS  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cache", required=True)
    ap.add_argument("--split", required=True, choices=SPLITS)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--cases", type=int, default=30)
    ap.add_argument("--out", default=None, help="append one JSON line per case (cases already there are skipped)")
    ap.add_argument("--stage", default="object_dynamics", choices=("object_dynamics", "sensing"),
                    help="whose effect to remove: the object stage's, or the camera's (sensing: without ground "
                         "truth it shows only through the object statistics, on the same scale)")
    ap.add_argument("--records", default=None,
                    help="the validation's records of the same cases (bench_gap_validate.py --out): the object "
                         "stage's verdict tabulated against the effect's strength")
    a = ap.parse_args()
    warnings.simplefilter("ignore", RuntimeWarning)

    import pickle

    from peel_ros.core.gap import fit as F
    from peel_ros.core.gap import stages as S
    from peel_ros.core.gap.bags import BagWriter, load_runs
    from peel_ros.core.gap.config import load_gap_config
    from peel_ros.core.gap.validate import case_cache_dir, family_of
    from peel_ros.core.arm.kinematics import load_arm
    from peel_ros.core.physics.params import SimConfig, load_object
    from peel_ros.core.reality import cases as RC
    from peel_ros.core.studies.sweep import run_tasks

    cfg = replace(load_gap_config(None), seeds=a.seeds)
    slip_mm = SimConfig().failure_slip_mm  # the paper's failure criterion (section VI)
    arm, obj = load_arm(None), load_object("cheese")
    done = set()
    if a.out and Path(a.out).exists():
        done = {r["index"] for r in map(json.loads, filter(str.strip, open(a.out)))
                if r.get("stage", "object_dynamics") == a.stage}
    rows = []
    for ci in range(a.cases):
        cdir = case_cache_dir(Path(a.cache), a.split, a.seed, a.runs, ci)
        if ci in done or not (cdir / "sims.pkl").exists():
            continue
        stamp = json.loads((cdir / "case.json").read_text())
        case = stamp["case"]
        obj_eff = [e for e in case["effects"] if e["stage"] == a.stage]
        if not obj_eff:
            continue
        t0 = time.perf_counter()
        with open(cdir / "sims.pkl", "rb") as fh:
            sims = pickle.load(fh)["done"]
        runs = load_runs([cdir / "bag"], arm, cfg)
        bank = F.SimBank(obj, runs, cfg, workers=1, progress=False)
        bank.done = sims
        plates = F.object_plates(runs, cfg)
        k_nom = [bank.request(i, plates[i]) for i in range(len(runs))]
        k_alt = [bank.request(i, plates[i], contact=cfg.structural_contact) for i in range(len(runs))]
        if bank.pending:
            print(f"case {ci}: {len(bank.pending)} nominal simulations not in the cache (other settings?): skipped")
            continue
        nom = [bank.summary(k) for k in k_nom]
        alt = [bank.summary(k) for k in k_alt]
        # the same reality without its object-stage (or sensing) effect
        case0 = dict(case, effects=[e for e in case["effects"] if e["stage"] != a.stage])
        real_obj0 = RC.real_object(obj, case0)
        tasks = [(real_obj0, case0, k, arm, cfg.omega_n_rad_s, cfg.sim_duration_s + 0.25, None)
                 for k in range(len(runs))]
        sim0 = run_tasks(RC.simulate_run, tasks, workers=1, progress=False)
        with tempfile.TemporaryDirectory() as td:
            RC.write_bag(Path(td) / "bag", case0, sim0, arm, writer_cls=BagWriter)
            runs0 = load_runs([Path(td) / "bag"], arm, cfg)
        if len(runs0) != len(runs):
            print(f"case {ci}: the effect-free reality split into {len(runs0)} runs, not {len(runs)}: skipped")
            continue
        z_eff, z_eff0, z_base, z_diag, d_omega = [], [], [], [], []
        for i in range(len(runs)):
            real = S.real_object_stats(runs[i], cfg)
            real0 = S.real_object_stats(runs0[i], cfg)
            st = F.structural_sd(nom[i], alt[i], cfg.floor_structural_factor)
            real["struct"] = real0["struct"] = st
            ref = dict(nom[i])
            for s in S.OBJ_STATS:
                ref[s] = real0[s]
            # the diagnosis' throw rule with the effect-free reality as the model: a thrown-off object agrees
            # with one that was thrown off too or failed the paper's criterion (centre slip > 10 mm)
            ref["thrown"] = float(real0["drift_mm"] > cfg.thrown_off_mm)
            ref["failed"] = float(real0["drift_mm"] > slip_mm)
            z_eff.append(F.object_z(real, ref, cfg, cfg.seeds))
            z_eff0.append(F.object_z(dict(real, struct={}), ref, cfg, cfg.seeds))
            z_base.append(F.object_z(real0, nom[i], cfg, cfg.seeds))
            z_diag.append(F.object_z(real, nom[i], cfg, cfg.seeds))
            d_omega.append((real["omega_deg_s"] - real0["omega_deg_s"]) / max(abs(real0["omega_deg_s"]), 1e-9))
        effect = F._rms(z_eff)
        row = dict(index=ci, split=a.split, seed=a.seed, kind=case["kind"],
                   forms=[e["form"] for e in case["effects"]], stage=a.stage, object_form=obj_eff[0]["form"],
                   family=obj_eff[0]["family"], params=obj_eff[0]["params"],
                   effect_rms_z=effect, effect_rms_z_without_structural=F._rms(z_eff0),
                   baseline_rms_z=F._rms(z_base), diagnosed_rms_z=F._rms(z_diag),
                   omega_change=float(np.mean(d_omega)), omega_change_abs=float(np.mean(np.abs(d_omega))),
                   visible=bool(effect > cfg.significant_gap), wall_s=time.perf_counter() - t0)
        rows.append(row)
        print(f"case {ci:2d} {row['object_form']:20s} effect RMS z {row['effect_rms_z']:6.2f} "
              f"({row['effect_rms_z_without_structural']:6.2f} without the structural term)  baseline "
              f"{row['baseline_rms_z']:5.2f}  diagnosed {row['diagnosed_rms_z']:6.2f}  omega_B "
              f"{100 * row['omega_change']:+6.1f} % (mean |.| {100 * row['omega_change_abs']:.1f} %)  "
              f"[{row['wall_s']:.0f} s]", flush=True)
        if a.out:
            Path(a.out).parent.mkdir(parents=True, exist_ok=True)
            with open(a.out, "a") as fh:
                fh.write(json.dumps(row, default=float) + "\n")
    if a.out and Path(a.out).exists():
        rows = [json.loads(line) for line in open(a.out) if line.strip()]
    if rows:
        vis = [r for r in rows if r["visible"]]
        print(f"\n{a.split}: {len(vis)} of {len(rows)} {a.stage} effects stand above significant_gap "
              f"{cfg.significant_gap:g} on their own (effect RMS z); median effect RMS z "
              f"{np.median([r['effect_rms_z'] for r in rows]):.2f}, median baseline RMS z "
              f"{np.median([r['baseline_rms_z'] for r in rows]):.2f}")
    if rows and a.records:
        said = {}
        for line in open(a.records):
            rec = json.loads(line)
            if "case" in rec and rec.get("seed") == a.seed and rec["case"]["split"] == a.split:
                said[rec["index"]] = rec["read"]["per_stage"].get(a.stage, "none")
        print(f"\n| {a.stage} form | cases | effect RMS z (median, range) | without the structural term "
              f"(median) | omega_B change (median) | "
              f"{a.stage} verdict when visible (> {cfg.significant_gap:g}) | when not visible |")
        print("|---|---|---|---|---|---|---|")
        rows = [r for r in rows if r.get("stage", "object_dynamics") == a.stage]
        for form in sorted({r["object_form"] for r in rows}):
            rs = [r for r in rows if r["object_form"] == form and r["index"] in said]
            if not rs:
                continue
            z = [r["effect_rms_z"] for r in rs]

            def verdicts(sel):
                if not sel:
                    return "-"
                if sel[0]["family"] == "outside":  # out of the library: right is to name no library effect
                    ok = [family_of(said[r["index"]]) is None for r in sel]
                    what = "not blamed"
                else:
                    ok = [family_of(said[r["index"]]) == r["family"] for r in sel]
                    what = "right family"
                other = sorted({said[r["index"]] for r, k in zip(sel, ok) if not k})
                return f"{what} {sum(ok)} of {len(sel)}" + (f" (else: {', '.join(other)})" if other else "")
            z0 = [r.get("effect_rms_z_without_structural", math.nan) for r in rs]
            print(f"| {form} | {len(rs)} | {np.median(z):.2f} ({min(z):.2f}-{max(z):.2f}) | {np.median(z0):.2f} | "
                  f"{100 * np.median([r['omega_change'] for r in rs]):+.1f} % | "
                  f"{verdicts([r for r in rs if r['visible']])} | {verdicts([r for r in rs if not r['visible']])} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
