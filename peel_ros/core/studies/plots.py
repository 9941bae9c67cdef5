"""Figures that reproduce the paper's Fig. 11, 12 and 13 from sweep points, and a small HTML report."""
from __future__ import annotations

import html
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

from peel_ros.core.report.numbers import num  # noqa: E402
from peel_ros.core.studies.sweep import counts_for_peak  # noqa: E402

# Values read off the paper's text (not its plots): Fig. 9/10 at ratio 2.4 and the stated peak ratio.
PAPER_POINTS = {"sim_2.4": 350.0, "exp_2.4": 370.0, "peak_ratio": 2.8}
PHASE_MARKER = {"sliding": "s", "walking": "^", "running": "o", "failure": "x", "diverged": "*", "undetermined": "."}


FAILURE_COLOURS = {"slip": "tab:orange", "turned_over": "tab:purple", "thrown_off": "tab:red",
                   "diverged": "k"}
FAILURE_LABELS = {"slip": "centre slip > 10 mm", "turned_over": "turned over", "thrown_off": "thrown off the plate",
                  "diverged": "diverged"}


def fig11(points: list[dict], path: Path, peaks: list[dict] | None = None) -> Path:
    """Top: the pre-failure omega_B vs omega_p/omega_n (seed mean, band +- sd, bars min..max), phase markers,
    the peak with its 95 % interval and the paper's stated points. Bottom: the share of seeds failed per ratio,
    by the first kind of failure."""
    fig, (ax, axf) = plt.subplots(2, 1, figsize=(7.2, 6.4), sharex=True, gridspec_kw=dict(height_ratios=[3, 1.2]))
    groups = _group(points, ("variant", "amplitude_deg"))
    window = None
    for (variant, a), pts in groups.items():
        pts = sorted(pts, key=lambda p: p["ratio"])
        r = np.array([p["ratio"] for p in pts])
        m = np.array([_nan(p.get("omega_b_pre_mean")) for p in pts])
        sd = np.array([_nan(p.get("omega_b_pre_std")) for p in pts])
        lo = np.array([_nan(p.get("omega_b_pre_min")) for p in pts])
        hi = np.array([_nan(p.get("omega_b_pre_max")) for p in pts])
        major = np.array([_lasts(p) for p in pts])
        mm_major = np.where(major, m, np.nan)
        line, = ax.plot(r, mm_major, "-", label=f"{variant}, A_p = {a:g} deg: seed mean, band +- sd, bar min..max")
        c = line.get_color()
        ax.fill_between(r, mm_major - sd, mm_major + sd, color=c, alpha=0.2)
        ax.vlines(r[major], lo[major], hi[major], color=c, lw=0.8, alpha=0.6)
        ax.vlines(r[~major], lo[~major], hi[~major], color="0.6", lw=0.8)
        minority = False
        for p, mm, ok in zip(pts, m, major):
            if np.isfinite(mm):
                ax.plot(p["ratio"], mm, PHASE_MARKER.get(p.get("phase_before_failure", p["phase"]), "."),
                        color=c if ok else "0.55", ms=6, mfc="none" if (p["failure_rate"] > 0 or not ok) else c)
                minority |= not ok
        if minority:
            ax.plot([], [], "o", color="0.55", mfc="none", ms=6,
                    label="grey: half of the seeds or fewer last 3 cycles (not in the peak search)")
        for p, mm in zip(pts, m):
            if not np.isfinite(mm):
                ax.annotate("no pre-failure window", (p["ratio"], 0.98), xycoords=("data", "axes fraction"),
                            fontsize=6, ha="center", va="top", color="0.4", rotation=90)
        window = window or pts[0].get("window_start_s")
        pk = next((q for q in (peaks or []) if q["variant"] == variant and q["amplitude_deg"] == a), None)
        if pk is not None:
            ax.errorbar([pk["ratio"]], [pk["omega_b_deg_s"]], xerr=[[pk["ratio"] - pk["ci95"][0]],
                        [pk["ci95"][1] - pk["ratio"]]], fmt="*", color=c, ms=12, capsize=4,
                        label=f"peak {pk['ratio']:.2f} (95% {pk['ci95'][0]:.2f}-{pk['ci95'][1]:.2f})")
        # failure share by kind (stacked)
        bottom = np.zeros(len(pts))
        width = 0.8 * (np.min(np.diff(r)) if len(r) > 1 else 0.2) / max(1, len(groups))
        for kind in FAILURE_COLOURS:
            share = np.array([p.get(f"failure_share_{kind}", 0.0) for p in pts])
            if kind == "slip" and "failure_share_slip" not in pts[0]:
                share = np.array([p["failure_rate"] for p in pts])
            if share.any():
                axf.bar(r, share, width, bottom=bottom, color=FAILURE_COLOURS[kind], label=FAILURE_LABELS[kind])
                bottom += share
    ax.plot([2.4], [PAPER_POINTS["sim_2.4"]], "kD", label="paper sim (Fig. 9): 350 deg/s at 2.4")
    ax.plot([2.4], [PAPER_POINTS["exp_2.4"]], "kP", label="paper exp (Fig. 10): 370 deg/s at 2.4")
    ax.axvline(PAPER_POINTS["peak_ratio"], color="k", ls=":", lw=1, label="paper: peak at 2.8 (sim and exp)")
    ax.set_ylabel("pre-failure omega_B [deg/s]")
    ax.set_ylim(0, 1.06 * max(ax.get_ylim()[1], PAPER_POINTS["exp_2.4"]))   # no marker cut at the top
    # every swept ratio on the axis, with a value or not, and the paper's marks (2.4 and its peak at 2.8)
    xs = [p["ratio"] for p in points] + [2.4, PAPER_POINTS["peak_ratio"]]
    pad = 0.04 * (max(xs) - min(xs))
    ax.set_xlim(min(xs) - pad, max(xs) + pad)
    win = f"[{window:g} s, first failure or end]" if window is not None else "before the first failure"
    ax.set_title(f"Fig. 11: omega_B (mean per-cycle rate over {win}) vs plate frequency\n"
                 "markers: phase before failure (square sliding, triangle walking, circle running); "
                 "open: some seeds failed", fontsize=8)
    ax.legend(fontsize=6.5, loc="lower right", framealpha=0.9)
    ax.grid(alpha=0.3)
    axf.set_ylim(0, 1.05)
    dur = max((p.get("duration_s") or 0.0) for p in points) if points else 0.0
    axf.set_ylabel(f"seeds failed\nwithin {dur:g} s" if dur else "seeds failed")
    axf.yaxis.set_major_formatter(matplotlib.ticker.PercentFormatter(1.0))
    axf.set_xlabel("omega_p / omega_n  (omega_n = 10 pi rad/s)")
    axf.grid(alpha=0.3)
    h, lab = axf.get_legend_handles_labels()
    if h:
        axf.legend(fontsize=6.5, loc="upper left", title="first failure", title_fontsize=6.5)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _lasts(p: dict) -> bool:
    """Whether a grid point is drawn as a value: most of its seeds have a pre-failure window (one seed is enough;
    the peak search, which resamples seeds, needs two)."""
    return counts_for_peak(p, min_seeds=1)


def _nan(v):
    return np.nan if v is None else float(v)


def fig12(points: list[dict], path: Path) -> Path | None:
    """omega_B over the A_p x omega_p/omega_n grid (filled contour + the max per A_p). Needs two or more A_p and
    two or more ratios: otherwise nothing is drawn and None is returned (the report says why)."""
    amps = sorted({p["amplitude_deg"] for p in points})
    ratios = sorted({p["ratio"] for p in points})
    if len(amps) < 2 or len(ratios) < 2:
        if Path(path).exists():
            Path(path).unlink()
        return None
    Z = np.full((len(amps), len(ratios)), np.nan)
    for p in points:
        v = p.get("omega_b_pre_mean", p["omega_b_mean"])
        if v is not None and ("omega_b_pre_seeds" not in p or _lasts(p)):
            Z[amps.index(p["amplitude_deg"]), ratios.index(p["ratio"])] = v
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    if np.isfinite(Z).sum() >= 4:
        cs = ax.contourf(ratios, amps, np.ma.masked_invalid(Z), levels=12, cmap="viridis")
        fig.colorbar(cs, ax=ax, label="pre-failure omega_B [deg/s]")
    else:
        ax.text(0.5, 0.5, "too few grid points with a pre-failure omega_B to draw a surface",
                transform=ax.transAxes, ha="center", va="center", fontsize=8, color="0.4")
        ax.set_xlim(min(ratios), max(ratios))
        ax.set_ylim(min(amps), max(amps))
    for i, a in enumerate(amps):
        if np.isfinite(Z[i]).any():
            j = int(np.nanargmax(Z[i]))
            ax.plot(ratios[j], a, "r*", ms=10, clip_on=False)   # drawn whole on the grid's edge
    fails = [(p["ratio"], p["amplitude_deg"]) for p in points if p["failure_rate"] > 0.5]
    if fails:   # said in the title: a legend box would cover the grid's top row
        ax.plot(*zip(*fails), "x", color="w", mec="k", mew=0.4, ms=6, clip_on=False)
    ax.set_xlabel("omega_p / omega_n")
    ax.set_ylabel("A_p [deg]")
    ax.set_title("Fig. 12: pre-failure omega_B over A_p and omega_p/omega_n\nred star: max per A_p; "
                 + ("x: failure in > 50 % of seeds; " if fails else "")
                 + "blank: half of the seeds or fewer last 3 cycles", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig13(points: list[dict], path: Path) -> Path:
    """omega_B vs A_p omega_p^2 with phase markers, one panel per omega_n variant."""
    groups = _group(points, ("variant",))
    groups = dict(sorted(groups.items(), key=lambda kv: kv[1][0].get("variant_omega_n_pi") or 0.0))
    n = len(groups)
    fig, axes = plt.subplots(1, n, figsize=(max(6.4, 3.3 * n), 4.2), squeeze=False, sharey=True)
    for ax, ((variant,), pts) in zip(axes[0], groups.items()):
        for a, apts in _group(pts, ("amplitude_deg",)).items():
            apts = sorted(apts, key=lambda p: p["angular_acceleration_rad_s2"])
            x = [p["angular_acceleration_rad_s2"] for p in apts]
            y = [_nan(p.get("omega_b_pre_mean", p["omega_b_mean"])) for p in apts]
            major = [_lasts(p) if "omega_b_pre_seeds" in p else True for p in apts]
            line, = ax.plot(x, [yy if ok else np.nan for yy, ok in zip(y, major)], "-", lw=0.8, label=f"{a[0]:g}")
            for p, xx, yy, ok in zip(apts, x, y, major):
                c = line.get_color() if ok else "0.55"
                ax.plot(xx, yy, PHASE_MARKER.get(p.get("phase_before_failure", p["phase"]), "."),
                        color=c, ms=4, mfc="none" if (p["failure_rate"] > 0 or not ok) else c)
        ax.set_xscale("log")
        xs = [p["angular_acceleration_rad_s2"] for p in pts if p["angular_acceleration_rad_s2"] > 0]
        span = math.log10(max(xs) / min(xs)) if xs else 1.0
        subs = (1.0, 1.5, 2.0, 3.0, 5.0, 7.0) if span < 0.8 else (1.0, 2.0, 5.0) if span < 2 else (1.0,)
        ax.xaxis.set_major_locator(matplotlib.ticker.LogLocator(subs=subs))
        ax.xaxis.set_major_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        wpi = pts[0].get("variant_omega_n_pi")
        ax.set_title(variant if wpi is None else f"{variant} (omega_n {wpi:g} pi rad/s)", fontsize=8)
        ax.set_xlabel("A_p omega_p^2 [rad/s^2]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("pre-failure omega_B [deg/s]")
    axes[0][0].legend(fontsize=6, title="A_p [deg]", title_fontsize=6)
    fig.suptitle("Fig. 13: omega_B vs plate angular acceleration\nmarkers: square sliding, triangle walking, "
                 "circle running\nopen: some seeds failed; grey: half of the seeds or fewer last 3 cycles",
                 fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto; max-width: 1100px;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0 1em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; }
th { background: #f1f3f5; text-align: left; font-weight: 600; }
table.points td { text-align: right; font-variant-numeric: tabular-nums; }
table.points td.text { text-align: left; }
div.scroll { overflow-x: auto; }
table.points tr:nth-child(even) td { background: #fafafa; }
table.meta th { width: 18em; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #555; }
p.note { background: #fff8e1; border-left: 4px solid #f0b400; padding: 0.5em 0.8em; font-size: 0.9em; }
"""


def html_report(path: Path, title: str, summary: dict, images: list, table: list[dict] | None = None,
                columns: list[tuple] | None = None, notes: list[str] | None = None,
                captions: dict | None = None, table_note: str | None = None) -> Path:
    """A small self-contained HTML page: a summary table (labels carry their units), the figures (an image may
    be None: the figure was not drawn, and ``notes`` say why), and a table of points.

    columns: (key, heading with unit, format spec or None) for the points table; default: every key."""
    rows = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(fmt_value(v))}</td></tr>"
                   for k, v in summary.items())
    captions = captions or {}
    imgs = "".join(f'<figure><img src="{html.escape(p.name)}" alt="{html.escape(p.stem)}"><figcaption>'
                   f"{html.escape(captions.get(p.name, p.stem))}</figcaption></figure>" for p in images if p)
    note = "".join(f"<p class='note'>{html.escape(n)}</p>" for n in (notes or []))
    tbl = ""
    if table:
        cols = columns or [(k, k, None) for k in table[0]]
        head = "".join(f"<th>{html.escape(h)}</th>" for _, h, _ in cols)
        body = "".join("<tr>" + "".join(
            f"<td class='{'text' if isinstance(r.get(k), str) else 'num'}'>{html.escape(fmt_value(r.get(k), f))}</td>"
            for k, _, f in cols) + "</tr>" for r in table)
        note_html = f"<p>{html.escape(table_note)}</p>" if table_note else ""
        tbl = (f"<h2>Points</h2>{note_html}<div class='scroll'>"
               f"<table class='points'><tr>{head}</tr>{body}</table></div>")
    path.write_text(f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
                    f"<style>{CSS}</style></head><body><h1>{html.escape(title)}</h1>"
                    f"<table class='meta'>{rows}</table>{note}{imgs}{tbl}</body></html>")
    return path


def fmt_value(v, spec: str | None = None) -> str:
    """A value as people read it: no Python reprs (None -> an en dash, lists comma-joined, pairs 'a: b')."""
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return format(int(v), spec) if spec else str(int(v))
    if isinstance(v, (float, np.floating)):
        v = float(v)
        if not math.isfinite(v):
            return "n/a"
        txt = format(v, spec) if spec else num(v)
        if txt.startswith("-") and not txt.strip("-0."):
            txt = txt[1:]  # no "-0.0"
        return txt
    if isinstance(v, dict):
        return "; ".join(f"{k}: {fmt_value(x)}" for k, x in v.items()) or "–"
    if isinstance(v, (list, tuple)):
        if len(v) == 2 and isinstance(v[0], str):
            return f"{v[0]}: {fmt_value(v[1], spec)}"
        return ", ".join(fmt_value(x, spec) for x in v) or "–"
    return str(v)


_fmt = fmt_value


def _group(points, keys) -> dict:
    """Group points by the tuple of their values at ``keys`` (insertion order)."""
    out: dict = {}
    for p in points:
        out.setdefault(tuple(p[k] for k in keys), []).append(p)
    return out
