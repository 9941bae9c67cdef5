"""report.json and report.html (matplotlib PNGs), written to a temporary directory renamed at the end so that
nothing partial ever looks complete."""
from __future__ import annotations

import html
import json
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, complex):
        return [o.real, o.imag]
    if isinstance(o, tuple):
        return list(o)
    return str(o)


def _clean(o):
    """NaN/inf -> None (valid JSON)."""
    if isinstance(o, float):
        return o if math.isfinite(o) else None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o


def plots(rep: dict, d: Path) -> list[tuple[str, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []
    runs = rep["runs"]
    labels = [f"{r['ratio']:.2f}\n{r['amplitude_deg']:.0f}°" for r in runs]
    x = np.arange(len(runs))
    # 1. gap per stage per run
    fig, ax = plt.subplots(figsize=(8, 3.5))
    stg = ("actuation", "object_dynamics", "sensing")
    for k, st in enumerate(stg):
        vals = [(r[st] or {}).get("gap", 0.0) or 0.0 for r in runs]
        ax.bar(x + (k - 1) * 0.27, vals, 0.27, label=st)
    ax.axhline(rep["config"]["run_significant_z"], color="k", ls="--", lw=0.8, label="stands clear of scatter")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_xlabel("run (omega_p/omega_n, A_p)")
    ax.set_ylabel("RMS z (paper's model)")
    ax.legend(fontsize=7)
    ax.set_title("Gap per stage per run")
    fig.tight_layout()
    fig.savefig(d / "gap_per_stage.png", dpi=90)
    plt.close(fig)
    out.append(("gap_per_stage.png", "Gap per stage and run (RMS z against the simulator's scatter + floors)"))
    # 2. omega_B vs ratio: real, sim, sim + effect
    fig, ax = plt.subplots(figsize=(6, 4))
    ratio = np.array([r["ratio"] for r in runs])
    o = np.argsort(ratio)
    real = np.array([r["object_dynamics"]["real_omega_deg_s"] for r in runs])
    sim = np.array([r["omega_cmd_sim_deg_s"] for r in runs])
    sd = np.array([r["object_dynamics"]["sim_omega_sd_deg_s"] for r in runs])
    ax.errorbar(ratio[o], sim[o], yerr=sd[o], fmt="s-", label="sim (paper's model)", capsize=3)
    eff = rep["verdict"]["best_candidate"]
    after = [r["after"]["omega_deg_s"] for r in runs]
    if eff and all(a is not None for a in after):
        ax.plot(ratio[o], np.array(after)[o], "^-", label=f"sim + {eff} (held-out)")
    ax.plot(ratio[o], real[o], "o", color="k", label="real")
    ax.set_xlabel("omega_p / omega_n")
    ax.set_ylabel("omega_B (deg/s)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(d / "omega_vs_ratio.png", dpi=90)
    plt.close(fig)
    out.append(("omega_vs_ratio.png", "omega_B against omega_p/omega_n: real, simulated, simulated + best effect"))
    # 3. phase-averaged residuals
    fig, axs = plt.subplots(1, 2, figsize=(9, 3.5))
    bins = np.array(rep["where"]["cycle"]["bins_deg"]) + 180.0 / len(rep["where"]["cycle"]["bins_deg"])
    for r in runs:
        axs[0].plot(bins, r["object_dynamics"]["residual_rate_profile"], alpha=0.5, label=f"{r['ratio']:.2f}")
        axs[1].plot(bins, r["object_dynamics"]["residual_x_profile"], alpha=0.5)
    axs[0].plot(bins, rep["where"]["cycle"]["rate_residual_profile_deg_s"], "k-", lw=2, label="mean (gap runs)")
    axs[1].plot(bins, rep["where"]["cycle"]["x_residual_profile_mm"], "k-", lw=2)
    axs[0].set_ylabel("yaw-rate residual real - sim (deg/s)")
    axs[1].set_ylabel("centre x residual (mm)")
    for a in axs:
        a.set_xlabel("plate phase psi (deg; X = B_p sin psi)")
        a.axhline(0, color="grey", lw=0.5)
    axs[0].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(d / "phase_residuals.png", dpi=90)
    plt.close(fig)
    out.append(("phase_residuals.png", "Phase-averaged residuals over the plate cycle"))
    # 4. candidates
    cands = rep["candidates"]
    if cands:
        fig, ax = plt.subplots(figsize=(7, 3.2))
        names = [c["effect"] for c in cands]
        ax.barh(names, [c["heldout_gap"] for c in cands], xerr=[c["heldout_gap_sd"] for c in cands], capsize=3)
        ax.axvline(rep["verdict"]["gap_before"], color="r", ls="--", label="paper's model")
        ax.axvline(rep["config"]["significant_gap"], color="k", ls=":", label="significance")
        ax.set_xlabel("held-out gap (RMS z)")
        ax.invert_yaxis()
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(d / "candidates.png", dpi=90)
        plt.close(fig)
        out.append(("candidates.png", "Candidates ranked by held-out gap (bootstrap SD)"))
    return out


def write_html(rep: dict, d: Path, figs: list) -> None:
    v = rep["verdict"]
    rows = "".join(
        f"<tr><td>{html.escape(c['effect'])}</td><td>{c['stage']}</td><td>{c['heldout_gap']:.2f} ± {c['heldout_gap_sd']:.2f}</td>"
        f"<td>{c['reduction']:.0%}</td><td>{c['heldout_omega_rms_deg_s']:.1f}</td>"
        f"<td>{html.escape(json.dumps(c['params'], default=_json_default))}</td></tr>" for c in rep["candidates"])
        
    runs = "".join(
        f"<tr><td>{html.escape(r['run'])}</td><td>{r['ratio']:.2f}</td><td>{r['amplitude_deg']:.1f}</td>"
        f"<td>{r['actuation']['gap']:.2f}</td><td>{r['object_dynamics']['gap']:.2f}</td>"
        f"<td>{'' if r['sensing'] is None else format(r['sensing']['gap'], '.2f')}</td>"
        f"<td>{r['object_dynamics']['real_omega_deg_s']:.1f}</td><td>{r['omega_cmd_sim_deg_s']:.1f} ± "
        f"{r['object_dynamics']['sim_omega_sd_deg_s']:.1f}</td><td>{r['object_dynamics']['sim_locomotion_phase']}</td></tr>"
        for r in rep["runs"])
    imgs = "".join(f"<h3>{html.escape(t)}</h3><img src='{f}'>" for f, t in figs)
    doc = f"""<!doctype html><html><head><meta charset="utf-8"><title>peel gap diagnosis</title>
<style>body{{font-family:sans-serif;max-width:1000px;margin:auto}}td,th{{padding:2px 8px;border-bottom:1px solid #ddd}}</style>
</head><body><h1>Sim-to-real gap diagnosis</h1>
<p><b>Verdict: {html.escape(v['effect'])}</b> — {html.escape(v['summary'])}</p>
<p>Held-out omega_B RMS error: {v['heldout_gap_before']:.1f} → {v['heldout_gap_after']:.1f} deg/s;
drift RMS {v['heldout_drift_before_mm']:.2f} → {v['heldout_drift_after_mm']:.2f} mm;
cycle-phase error {v['heldout_cycle_phase_err_before_deg']:.1f} → {v['heldout_cycle_phase_err_after_deg']:.1f} deg.</p>
<h2>Candidates (held-out, leave-one-run-out)</h2><table><tr><th>effect</th><th>stage</th><th>gap (RMS z)</th>
<th>removed</th><th>omega_B RMS (deg/s)</th><th>parameters (all runs)</th></tr>{rows}</table>
<h2>Runs (paper's model)</h2><table><tr><th>run</th><th>ratio</th><th>A_p</th><th>actuation</th><th>object</th>
<th>sensing</th><th>omega_B real</th><th>omega_B sim</th><th>sim phase</th></tr>{runs}</table>
{imgs}</body></html>"""
    (d / "report.html").write_text(doc, encoding="utf-8")


def write_report(rep: dict, out_dir: str | Path, with_plots: bool = True) -> Path:
    """Write DIR/report.json, DIR/report.html and the PNGs atomically (temp dir + rename)."""
    out = Path(out_dir)
    parent = out.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp", dir=parent))
    try:
        with open(tmp / "report.json", "w", encoding="utf-8") as fh:
            json.dump(_clean(json.loads(json.dumps(rep, default=_json_default))), fh, indent=1)
        if rep.get("effects") is not None:
            from peel_ros.core.gap.effects_file import dump_effects, parse_effects

            dump_effects(parse_effects(rep["effects"], where="effects"), tmp / "effects.yaml")
        figs = plots(rep, tmp) if with_plots else []
        write_html(rep, tmp, figs)
        if out.exists():
            old = parent / f".{out.name}.old"
            if old.exists():
                shutil.rmtree(old)
            os.replace(out, old)
            os.replace(tmp, out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out
