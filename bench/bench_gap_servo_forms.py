"""The actuation stage's form choice on every cached blind bag, with and without some servo forms
(docs/gap_validation.md, sixth round).

The actuation family is fitted on the runs' joint ratios only, so this needs no simulation: for each case under
``--cache`` (the directory of ``bench_gap_validate.py --cache``) the bag is read as the diagnosis reads it, the
family is fitted once with every form of ``servo.FORMS`` and once without ``--without``, and the chosen form and
its held-out actuation RMS z (leave-one-run-out) are printed for both.

    nice -n 5 .venv/bin/python bench/bench_gap_servo_forms.py --cache out/gapcache --without lead_lag,lead_lag+delay
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from peel_ros.core.arm.kinematics import load_arm  # noqa: E402
from peel_ros.core.gap import servo as SV  # noqa: E402
from peel_ros.core.gap import stages as S  # noqa: E402
from peel_ros.core.gap.bags import BagError, load_runs  # noqa: E402
from peel_ros.core.gap.config import load_gap_config  # noqa: E402
from peel_ros.core.gap.fit import _actuation_family  # noqa: E402


def fit_choices(runs, cfg, form_sets) -> list[tuple[str, float]]:
    """(chosen form, its held-out actuation RMS z) of the family restricted to each set of forms, from one
    reading of the runs' joint ratios."""
    R = len(runs)
    om = np.array([r.omega_p_rad_s for r in runs])
    H = np.array([S.actuation_ratios(r) for r in runs])
    Hs = np.array([S.actuation_sigma(r, cfg) for r in runs])
    rng = np.random.default_rng(0)
    boots = [rng.integers(0, R, R) for _ in range(cfg.bootstrap)]

    def act_z(i, Hp):
        e = (H[i] - Hp) / Hs[i]
        return np.concatenate([e.real, e.imag])

    out = []
    for forms in form_sets:
        fam = _actuation_family(runs, om, H, Hs, boots, cfg, act_z, servo_forms=forms)
        c = fam["chosen"]
        out.append((c, math.sqrt(fam["forms"][c]["ms"])))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cache", required=True, help="bench_gap_validate.py's --cache directory")
    ap.add_argument("--without", required=True, help="comma list of servo forms to leave out")
    a = ap.parse_args()
    try:
        reduced = SV.reduced_forms(a.without.split(","))
    except ValueError as e:
        ap.error(f"--without: {e}")
    cfg, arm = load_gap_config(), load_arm()
    cases = sorted(Path(a.cache).glob("*/case_*/case.json"))
    if not cases:
        ap.error(f"--cache: no cached case under {a.cache}")
    print("| split, case | true form(s) | chosen (all forms) | held-out RMS z | chosen (without) | held-out RMS z |")
    print("|---|---|---|---|---|---|")
    n = changed = lower = 0
    none_forms: Counter = Counter()
    for k, cj in enumerate(cases):
        d = cj.parent
        truth = "+".join(e["form"] for e in json.loads(cj.read_text())["case"]["effects"]) or "none"
        try:
            runs = load_runs([d / "bag"], arm, cfg)
        except (BagError, FileNotFoundError, ValueError) as e:
            print(f"[{k + 1}/{len(cases)}] {d}: skipped ({e})", file=sys.stderr)
            continue
        (cw, zw), (co, zo) = fit_choices(runs, cfg, (SV.FORMS, reduced))
        n += 1
        changed += cw != co
        lower += cw != co and zw < zo
        if truth == "none":
            none_forms[cw] += 1
        print(f"| {d.parent.name} {d.name[5:]} | {truth} | {cw} | {zw:.2f} | {co} | {zo:.2f} |", flush=True)
        print(f"[{k + 1}/{len(cases)}]", file=sys.stderr, flush=True)
    print(f"\n{n} cases: the choice changes in {changed}, with a lower held-out RMS z in {lower}; "
          f"no-effect cases choose {dict(none_forms)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
