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

from peel_ros.core.report.numbers import sig, with_uncertainty


def _plate_beyond(pm: dict) -> str:
    """The measured plate's acceleration beyond its sinusoid, and whether the object stage was driven by it."""
    v = pm.get("harmonic_accel_ratio")
    if v is None or not math.isfinite(v):
        return "—"
    return f"{v:.2f}" + (", simulated" if pm.get("driven_by_residual") else "")


OFF_MODEL = {"harmonics": "shaken beyond its sinusoid", "theta_offset": "tilted about the bar on average",
             "yaw": "yawing", "lateral": "moving across the bar"}


def attributed_note(st: dict) -> str:
    """Why an object stage's gap was put on the actuation (its attributed_because, attributed_runs), in words."""
    ks = [OFF_MODEL.get(k, k) for k in st.get("attributed_because") or ()]
    how = " and ".join([", ".join(ks[:-1]), ks[-1]] if len(ks) > 1 else ks)
    n = len(st.get("attributed_runs") or ())
    if not how:
        return "its gap attributed to the actuation: the measured plate is not a sinusoid"
    return (f"its gap attributed to the actuation: the measured plate moves otherwise than the object stage "
            f"simulates it ({how}) in {n} run(s), and the others carry no significant object gap")


def _plate_off_axes(pm: dict) -> str:
    """The measured plate's mean Theta, the bar's yaw and its motion across the bar (none is simulated), and
    whether any of them lies beyond the tolerance at which a measured plate counts as the modelled one."""
    v = [pm.get(k) for k in ("theta_offset_deg", "yaw_deg", "lateral_mm")]
    if any(x is None or not math.isfinite(x) for x in v):
        return "—"
    off = set(pm.get("off_model") or ()) - {"harmonics"}
    return f"{v[0]:.2f} / {v[1]:.3f} / {v[2]:.2f}" + (" (beyond the model)" if off else "")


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
    allv = [(r[st] or {}).get("gap", 0.0) or 0.0 for r in runs for st in stg]
    if max(allv) > 10 * max(min(v for v in allv if v > 0) if any(v > 0 for v in allv) else 1.0, 0.3):
        ax.set_yscale("log")   # one stage far above the others: keep the small ones readable
        ax.set_ylabel("RMS z (paper's model; log scale)")
    ax.set_xticks(x, labels, fontsize=7)
    ax.set_xlabel("run (omega_p/omega_n, A_p)")
    if ax.get_yscale() != "log":
        ax.set_ylabel("RMS z (paper's model)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))   # beside the bars, never over one
    ax.set_title("Gap per stage per run")
    fig.tight_layout()
    fig.savefig(d / "gap_per_stage.png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    out.append(("gap_per_stage.png", "Gap per stage and run (RMS z against the simulator's scatter + floors)"))
    # 2. omega_B vs ratio: real, sim, sim + effect; one series per A_p
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    ratio = np.array([r["ratio"] for r in runs])
    amps = np.array([round(r["amplitude_deg"], 1) for r in runs])
    real = np.array([r["object_dynamics"]["real_omega_deg_s"] for r in runs])
    sim = np.array([r["omega_cmd_sim_deg_s"] for r in runs])
    sd = np.array([r["object_dynamics"]["sim_omega_sd_deg_s"] for r in runs])
    after = [r["after"].get("omega_best_deg_s", r["after"].get("omega_deg_s")) for r in runs]
    thrown = np.array([bool(r["object_dynamics"].get("real_thrown_off")) for r in runs])
    v = rep["verdict"]
    named = v.get("effects") or []
    lab = (" + ".join(named) + " (held-out)") if named else (
        f"best candidate {v.get('best_candidate')} (held-out; verdict {v['effect']})" if v.get("best_candidate") else None)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, A in enumerate(sorted(set(amps))):
        sel = np.flatnonzero(amps == A)
        sel = sel[np.argsort(ratio[sel])]
        c = colors[k % len(colors)]
        ax.errorbar(ratio[sel], sim[sel], yerr=sd[sel], fmt="s-", color=c, alpha=0.6, capsize=3)
        if lab and all(after[i] is not None for i in sel):
            ax.plot(ratio[sel], np.array([after[i] for i in sel]), "^--", color=c)
        keep = [i for i in sel if not thrown[i]]
        ax.plot(ratio[keep], real[keep], "o", color=c, mec="k", ms=8)
    # a run whose object left the plate in reality has no spin rate: marked at the top, off the axis' scale
    if thrown.any():
        spun = np.concatenate([real[~thrown], sim, [a for a in after if a is not None]])
        spun = spun[np.isfinite(spun)]
        if len(spun):
            lo, hi = float(spun.min()), float(spun.max())
            pad = 0.08 * max(hi - lo, 1.0)
            ax.set_ylim(lo - pad, hi + 2 * pad)
            ax.plot(ratio[thrown], np.full(int(thrown.sum()), hi + 1.5 * pad), "x", color="k", ms=9, mew=2)
    ax.set_xlabel("omega_p / omega_n (1)")
    ax.set_ylabel("omega_B (deg/s)")
    ax.set_title("Object rotation speed: measured vs simulated from the commanded motion")
    # one legend for what a marker is, one for which A_p a colour is (not one entry per series and kind)
    from matplotlib.lines import Line2D
    kinds = [Line2D([], [], marker="o", ls="", color="grey", mec="k", ms=8, label="measured"),
             Line2D([], [], marker="s", ls="-", color="grey", alpha=0.6, label="sim, paper's model (± SD)")]
    if thrown.any():
        kinds.append(Line2D([], [], marker="x", ls="", color="k", ms=9, mew=2, label="measured: thrown off\nthe plate"))
    if lab and any(a is not None for a in after):
        kinds.append(Line2D([], [], marker="^", ls="--", color="grey",
                            label="sim + " + lab.replace(" (", "\n(").replace(" + ", " +\n")))
    leg = ax.legend(handles=kinds, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="marker",
                    title_fontsize=7)
    ax.add_artist(leg)
    ax.legend(handles=[Line2D([], [], marker="o", ls="-", color=colors[k % len(colors)], label=f"A_p {A:g} deg")
                       for k, A in enumerate(sorted(set(amps)))], fontsize=7, loc="lower left",
              bbox_to_anchor=(1.01, 0.0), title="colour", title_fontsize=7)
    fig.tight_layout()
    fig.savefig(d / "omega_vs_ratio.png", dpi=90, bbox_inches="tight")
    plt.close(fig)
    out.append(("omega_vs_ratio.png", "omega_B against omega_p/omega_n, one series per A_p: measured, simulated "
                                      "(paper's model, commanded motion; bars = SD over seeded starts), simulated "
                                      "with the fitted effects end to end (held-out)"))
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
    fig.tight_layout()
    # one legend beside both panels (the same runs in each), never over a curve
    fig.legend(*axs[0].get_legend_handles_labels(), loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7,
               title="omega_p/omega_n", title_fontsize=7)
    fig.savefig(d / "phase_residuals.png", dpi=90, bbox_inches="tight")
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


def fmt_share(r: float) -> str:
    """A share as a percentage; one decimal near 100 % (a residual left after "100 %" would read as a contradiction)."""
    return f"{r * 100:.1f} %" if 0.99 <= r < 1.0 else f"{r * 100:.0f} %"


def parameter_check_note(pc: dict | None, ambiguous: bool) -> str:
    """The parameter check in words: the paper's model with another bending stiffness against the named effect."""
    if not pc:
        return ""
    alt = (f"the paper's model with the sheet's bending stiffness × {pc['k_b_scale']:.2f} "
           f"(omega_n × {math.sqrt(pc['k_b_scale']):.2f})") + \
          (" and a camera fitted on top" if pc["with_camera"] else "")
    fig = f"held-out object RMS z {pc['heldout_gap']:.2f}, against {pc['effect_heldout_gap']:.2f} for {pc['effect']}"
    if ambiguous:
        return (f"not named: {alt} explains the object statistics as well ({fig}); measure the object's parameters "
                f"(peel estimate) before blaming an effect")
    return f"parameter check: {alt} leaves {fig}"


def _pct(r: float) -> str:
    return f"{(r if abs(r) >= 0.005 else 0.0) * 100:.0f}"


PARAM_LABEL = {"delay": "delay", "adhesion": "adhesion", "drag": "air drag", "viscous": "viscous friction",
               "f_n": "f_n", "damping_ratio": "damping ratio", "tracking_index": "tracking index",
               "alpha": "tracker alpha", "beta": "tracker beta", "frame_rate": "frame rate",
               "horizon": "prediction horizon", "transform_lead": "plate transform's lead over the image",
               "transform_rate": "plate transform's sample rate", "image_scale_error": "image scale error",
               "roll_leak": "pose's shift with the plate's roll", "marker_offset": "marker's offset from the centre",
               "marker_angle": "marker's direction on the object"}


def fmt_params(params: dict) -> str:
    """Human-readable fitted parameters (plain text; HTML callers escape it): 'delay 20.4 ± 0.8 ms; joint4: f_n
    9.1 ± 0.2 Hz, damping ratio 0.55 ± 0.02'; parameters the data do not determine said once per reason."""
    if not params:
        return "—"
    joints: dict = {}
    plain = []
    unknown: dict = {}   # note -> {label: [joints]}: parameters the data do not determine, said once per reason
    for k, p in params.items():
        if p.get("value") is None and p.get("identifiable", True) and p.get("note"):
            plain.append(f"{PARAM_LABEL.get(k, k)}: {p['note']}")   # a descriptive entry (which mode), not a number
            continue
        txt = with_uncertainty(p.get("value"), p.get("uncertainty"), p.get("unit", ""))
        if not p.get("identifiable", True) and p.get("note") and p.get("value") is not None:
            # a value the form fixes, or the paper's zero, is not an uncertain fit: its note says which
            txt = f"{txt} ({'' if p.get('fixed') else 'uncertain: '}{p['note']})"
        if "_joint" in k or k.startswith("joint"):
            base, _, j = k.rpartition("_joint") if "_joint" in k else ("", "", k[5:])
            label = {"tau": "tau", "t_z": "T_z", "net_lead": "net lead", "f_n": "f_n", "v_max": "v_max",
                     "damping_ratio": "damping ratio", "ff_miss": "feed-forward miss", "": ""}.get(base, base)
            if p.get("value") is None:
                unknown.setdefault(p.get("note") or "", {}).setdefault(label, []).append(j)
            else:
                joints.setdefault(j, []).append(f"{label} {txt}".strip())
        elif p.get("value") is None:
            unknown.setdefault(p.get("note") or "", {}).setdefault(PARAM_LABEL.get(k, k), [])
        else:
            plain.append(f"{PARAM_LABEL.get(k, k)} {txt}")
    parts = plain + [f"joint{j}: " + ", ".join(v) for j, v in sorted(joints.items())]
    for note, labels in unknown.items():
        groups: dict = {}   # the same joints -> labels together: "f_n and damping ratio of joints 1-4"
        for label, js in labels.items():
            groups.setdefault(tuple(sorted(js)), []).append(label)
        for js, ls in groups.items():
            who = (", ".join(ls[:-1]) + " and " + ls[-1] if len(ls) > 1 else ls[0]) + (
                f" of {_joint_list(js)}" if js else "")
            parts.append(f"{who}: not identifiable" + (f", {note}" if note else ""))
    return "; ".join(parts)


def _joint_list(js: tuple) -> str:
    """('1', '2', '3', '4') -> 'joints 1-4'; ('4',) -> 'joint 4'; ('1', '3') -> 'joints 1, 3'."""
    n = sorted(int(j) for j in js)
    if len(n) == 1:
        return f"joint {n[0]}"
    if n == list(range(n[0], n[-1] + 1)) and len(n) > 2:
        return f"joints {n[0]}-{n[-1]}"
    return "joints " + ", ".join(map(str, n))


def _shrink_html(stage: str, sh: dict) -> str:
    if not sh:
        return "—"
    e = html.escape
    if stage == "actuation":
        def j4(v):
            return "/".join(sig(x, 2) for x in v) if v else "n/a"
        return e(f"amplitude error per joint {j4(sh['amplitude_err_pct']['before'])} → "
                 f"{j4(sh['amplitude_err_pct']['after'])} %; phase error {j4(sh['phase_err_deg']['before'])} → "
                 f"{j4(sh['phase_err_deg']['after'])} deg")
    if stage == "object_dynamics":
        f = lambda k, u: f"{sig(sh[k]['before'], 2)} → {sig(sh[k]['after'], 2)} {u}"   # sig: None -> n/a
        return e(f"omega_B {f('omega_B_deg_s', 'deg/s')}; drift {f('drift_mm', 'mm')}; cycle phase "
                 f"{f('cycle_phase_deg', 'deg')}")
    t, a, c = sh.get("timing_ms") or {}, sh.get("amplitude_pct") or {}, sh.get("across_mm") or {}
    txt = (f"timing {sig(t.get('before'), 2)} → {sig(t.get('after'), 2)} ms; cycle amplitude "
           f"{sig(a.get('before'), 2)} → {sig(a.get('after'), 2)} %")
    if c:   # reports written before the figure existed have none
        txt += f"; across the bar {sig(c.get('before'), 2)} → {sig(c.get('after'), 2)} mm"
    return e(txt)


STAGE_LABEL = {"actuation": "actuation (joint encoders vs command)",
               "object_dynamics": "object dynamics (object vs sim on the measured plate)",
               "sensing": "sensing (vision vs truth / timing)"}


def write_html(rep: dict, d: Path, figs: list) -> None:
    e = html.escape
    v = rep["verdict"]
    st = v.get("stages", {})
    srows = ""
    for name in ("actuation", "object_dynamics", "sensing"):
        s = st.get(name)
        if not s:
            continue
        eff = s["effect"] + (f" (dominant: {s['dominant']})" if s.get("dominant") else "")
        if s["effect"] in ("none", "unexplained") and s.get("best_candidate"):
            eff += f"; best candidate {s['best_candidate']}"
        if s.get("attributed_to"):
            eff += "; " + attributed_note(s)
        if s.get("ambiguous_with"):
            eff += "; " + parameter_check_note(s.get("parameter_check"), True)
        if s.get("tested_on") == "cycle statistics":
            eff += ("; named on the cycle statistics alone (the centre's x, y fundamentals, the only ones a camera "
                    "moves)")
        if s.get("form_residual"):
            eff += (f"; form residual: {fmt_share(s['reduction'])} of the excess removed, the rest lies outside "
                    f"the linear servo family")
        srows += (f"<tr><td>{e(STAGE_LABEL[name])}</td><td><b>{e(eff)}</b></td><td>{e(s.get('form') or '—')}</td>"
                  f"<td>{('best candidate (not named): ' if s['effect'] in ('none', 'unexplained') and s.get('parameters') else '') + e(fmt_params(s.get('parameters') or {}))}</td>"
                  f"<td>{s['gap_before']:.2f} → {s['gap_after']:.2f}</td>"
                  f"<td>{_shrink_html(name, s.get('shrinkage'))}</td></tr>")
    ov = v.get("overall") or {}
    e2e = ov.get("end_to_end") or {}
    crow = "".join(
        f"<tr><td>{e(' + '.join(c['effects']) or 'paper model')}</td><td>{c['omega_B_deg_s']:.1f}</td>"
        f"<td>{c['drift_mm']:.2f}</td><td>{c['cycle_phase_deg']:.1f}</td><td>{c['object_gap']:.2f}</td></tr>"
        for c in ov.get("combinations", []))
    forms = (st.get("actuation") or {}).get("forms") or []
    frow = "".join(
        f"<tr><td>{e(f['form'])}</td><td>{f['n_params']}</td><td>{f['heldout_gap']:.2f}</td><td>{f['aic']:.0f}</td>"
        f"<td>{'yes' if f['form'] == (st['actuation'].get('form')) else ''}</td><td>{e(f['note'])}</td></tr>"
        for f in forms)
    rows = "".join(
        f"<tr><td>{e(c['effect'])}</td><td>{e(c['stage'])}</td><td>{e(c.get('form') or '')}</td>"
        f"<td>{c['heldout_gap']:.2f} ± {c['heldout_gap_sd']:.2f}</td><td>{_pct(c['reduction'])}</td>"
        f"<td>{c['heldout_omega_rms_deg_s']:.1f}</td><td>{e(fmt_params(c.get('parameters') or {}))}</td></tr>"
        for c in rep["candidates"])
    runs = "".join(
        f"<tr><td>{e(r['run'])}</td><td>{r['ratio']:.2f}</td><td>{r['amplitude_deg']:.1f}</td>"
        f"<td>{r['linear_amplitude_mm']:.1f}</td><td>{_plate_beyond(r.get('plate_measured') or {})}</td>"
        f"<td>{_plate_off_axes(r.get('plate_measured') or {})}</td>"
        f"<td>{r['actuation']['gap']:.1f}</td><td>{r['object_dynamics']['gap']:.1f}</td>"
        f"<td>{'—' if r['sensing'] is None else format(r['sensing']['gap'], '.1f')}</td>"
        f"<td>{r['object_dynamics']['real_omega_deg_s']:.1f}</td><td>{r['omega_cmd_sim_deg_s']:.1f} ± "
        f"{r['object_dynamics']['sim_omega_sd_deg_s']:.1f}</td>"
        f"<td>{'—' if r['object_dynamics'].get('sim_alt_omega_deg_s') is None else format(r['object_dynamics']['sim_alt_omega_deg_s'], '.1f')}</td>"
        f"<td>{'—' if r['after'].get('omega_deg_s') is None else format(r['after']['omega_deg_s'], '.1f')}</td>"
        f"<td>{e(str(r['object_dynamics']['sim_locomotion_phase']))}"
        f"{' (thrown off in reality)' if r['object_dynamics'].get('real_thrown_off') else ''}</td></tr>"
        for r in rep["runs"])
    imgs = "".join(f"<h3>{e(t)}</h3><img src='{f}' style='max-width:100%'>" for f, t in figs)
    names = " + ".join(v.get("effects") or []) or v["effect"]
    e2e_txt = ""
    if e2e:
        e2e_txt = (f"<p>End to end (simulator driven by the commanded motion through the fitted actuation, against "
                   f"the measured object; held-out): omega_B RMS error {e2e['omega_B_deg_s']['before']:.1f} → "
                   f"{e2e['omega_B_deg_s']['after']:.1f} deg/s; drift RMS {e2e['drift_mm']['before']:.2f} → "
                   f"{e2e['drift_mm']['after']:.2f} mm; cycle-phase error {e2e['cycle_phase_deg']['before']:.1f} → "
                   f"{e2e['cycle_phase_deg']['after']:.1f} deg. Worst-stage RMS z {v['gap_before']:.2f} → "
                   f"{v['gap_after']:.2f}.</p>")
    doc = f"""<!doctype html><html><head><meta charset="utf-8"><title>peel gap diagnosis</title>
<style>body{{font-family:sans-serif;max-width:1150px;margin:auto;padding:0 1em}}table{{border-collapse:collapse;margin-bottom:1em}}
td,th{{padding:3px 8px;border-bottom:1px solid #ddd;text-align:left;vertical-align:top;font-size:14px}}
th{{background:#f3f3f3}} .v{{font-size:20px}}</style>
</head><body><h1>Sim-to-real gap diagnosis</h1>
<p class="v"><b>Verdict: {e(names)}</b></p><p>{e(v['summary'].replace(' -> ', ' → '))}</p>{e2e_txt}
<h2>Per stage (held-out, leave-one-run-out)</h2>
<table><tr><th>stage</th><th>verdict</th><th>fitted form</th><th>parameters (fit on all runs ± bootstrap SD)</th>
<th>gap, RMS z (before → after)</th><th>shrinkage in the stage's units (RMS over runs, before → after)</th></tr>{srows}</table>
<h2>End-to-end combinations (held-out)</h2><table><tr><th>effects</th><th>omega_B RMS error (deg/s)</th>
<th>drift RMS error (mm)</th><th>cycle-phase error (deg)</th><th>object statistics, RMS z</th></tr>{crow}</table>
<h2>Actuation model order</h2><table><tr><th>form</th><th>parameters (count)</th><th>held-out RMS z</th>
<th>AIC (1)</th><th>chosen</th><th>note</th></tr>{frow}</table>
<h2>Candidates (held-out)</h2><table><tr><th>effect</th><th>stage</th><th>form</th><th>worst-stage gap (RMS z ± SD)</th>
<th>excess removed (%)</th><th>omega_B RMS error (deg/s)</th><th>parameters (all runs)</th></tr>{rows}</table>
<h2>Runs (paper's model)</h2><table><tr><th>run</th><th>omega_p/omega_n (1)</th><th>A_p (deg)</th><th>B_p (mm)</th>
<th>measured plate's acceleration beyond its sinusoid (x the fundamental's)</th>
<th>measured plate, not simulated: mean Theta (deg) / bar's yaw (deg) / across the bar (mm), at omega_p</th>
<th>actuation RMS z</th><th>object RMS z</th><th>sensing RMS z</th><th>omega_B measured (deg/s)</th>
<th>omega_B sim (deg/s, ± SD over seeds)</th><th>omega_B sim, other contact discretisation (deg/s; structural check)</th>
<th>omega_B sim + effects (deg/s, held-out)</th><th>sim locomotion phase</th></tr>{runs}</table>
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
