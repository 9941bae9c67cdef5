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

# Values read off the paper's text (not its plots): Fig. 9/10 at ratio 2.4 and the stated peak ratio.
PAPER_POINTS = {"sim_2.4": 350.0, "exp_2.4": 370.0, "peak_ratio": 2.8}
PHASE_MARKER = {"sliding": "s", "walking": "^", "running": "o", "failure": "x", "diverged": "*", "undetermined": "."}


def fig11(points: list[dict], path: Path) -> Path:
    """omega_B vs omega_p/omega_n (mean +- std over seeds), phase markers, the paper's stated points."""
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for (variant, a), pts in _group(points, ("variant", "amplitude_deg")).items():
        pts = sorted(pts, key=lambda p: p["ratio"])
        r = np.array([p["ratio"] for p in pts])
        m = np.array([np.nan if p["omega_b_mean"] is None else p["omega_b_mean"] for p in pts])
        s = np.array([p["omega_b_std"] for p in pts])
        line, = ax.plot(r, m, "-", label=f"{variant}, A_p={a:g} deg (sim, mean of seeds)")
        ax.fill_between(r, m - s, m + s, color=line.get_color(), alpha=0.2)
        for p, mm in zip(pts, m):
            ax.plot(p["ratio"], mm, PHASE_MARKER.get(p.get("phase_before_failure", p["phase"]), "."),
                    color=line.get_color(), mfc="none" if p["failure_rate"] > 0 else line.get_color())
    ax.plot([2.4], [PAPER_POINTS["sim_2.4"]], "kD", label="paper sim (Fig. 9): 350 deg/s")
    ax.plot([2.4], [PAPER_POINTS["exp_2.4"]], "kP", label="paper exp (Fig. 10): 370 deg/s")
    ax.axvline(PAPER_POINTS["peak_ratio"], color="k", ls=":", lw=1, label="paper peak ratio 2.8")
    ax.set_xlabel("omega_p / omega_n")
    ax.set_ylabel("omega_B [deg/s]")
    ax.set_title("Fig. 11: omega_B vs plate frequency. Markers: phase before any failure\n(square sliding, "
                 "triangle walking, circle running); open: some seeds failed (slip > 10 mm)", fontsize=8)
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig12(points: list[dict], path: Path) -> Path:
    """omega_B over the A_p x omega_p/omega_n grid (surface as a filled contour + per-A_p maxima)."""
    amps = sorted({p["amplitude_deg"] for p in points})
    ratios = sorted({p["ratio"] for p in points})
    Z = np.full((len(amps), len(ratios)), np.nan)
    for p in points:
        if p["omega_b_mean"] is not None:
            Z[amps.index(p["amplitude_deg"]), ratios.index(p["ratio"])] = p["omega_b_mean"]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    if len(amps) > 1 and len(ratios) > 1:
        cs = ax.contourf(ratios, amps, Z, levels=12, cmap="viridis")
        fig.colorbar(cs, ax=ax, label="omega_B [deg/s]")
    else:
        ax.scatter(np.repeat([ratios], len(amps), 0), np.repeat(np.array(amps)[:, None], len(ratios), 1), c=Z)
    for i, a in enumerate(amps):
        if np.isfinite(Z[i]).any():
            j = int(np.nanargmax(Z[i]))
            ax.plot(ratios[j], a, "r*", ms=10)
    fails = [(p["ratio"], p["amplitude_deg"]) for p in points if p["failure_rate"] > 0.5]
    if fails:
        ax.plot(*zip(*fails), "wx", ms=5, label="failure in > 50% of seeds")
        ax.legend(fontsize=7, loc="upper right")
    ax.set_xlabel("omega_p / omega_n")
    ax.set_ylabel("A_p [deg]")
    ax.set_title("Fig. 12: omega_B over A_p and omega_p/omega_n (red star: max per A_p)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def fig13(points: list[dict], path: Path) -> Path:
    """omega_B vs A_p omega_p^2 with phase markers, one panel per omega_n variant."""
    groups = _group(points, ("variant",))
    groups = dict(sorted(groups.items(), key=lambda kv: kv[1][0].get("variant_omega_n_pi") or 0.0))
    n = len(groups)
    fig, axes = plt.subplots(1, n, figsize=(3.3 * n, 3.4), squeeze=False, sharey=True)
    for ax, ((variant,), pts) in zip(axes[0], groups.items()):
        for a, apts in _group(pts, ("amplitude_deg",)).items():
            apts = sorted(apts, key=lambda p: p["angular_acceleration_rad_s2"])
            x = [p["angular_acceleration_rad_s2"] for p in apts]
            y = [np.nan if p["omega_b_mean"] is None else p["omega_b_mean"] for p in apts]
            line, = ax.plot(x, y, "-", lw=0.8, label=f"A_p={a[0]:g}")
            for p, xx, yy in zip(apts, x, y):
                ax.plot(xx, yy, PHASE_MARKER.get(p.get("phase_before_failure", p["phase"]), "."),
                        color=line.get_color(), ms=4, mfc="none" if p["failure_rate"] > 0 else line.get_color())
        ax.set_xscale("log")
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.set_title(variant, fontsize=9)
        ax.set_xlabel("A_p omega_p^2 [rad/s^2]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("omega_B [deg/s]")
    axes[0][0].legend(fontsize=6)
    fig.suptitle("Fig. 13: omega_B vs plate angular acceleration (square sliding, triangle walking, "
                 "circle running; open = some seeds failed)", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def html_report(path: Path, title: str, summary: dict, images: list[Path], table: list[dict] | None = None) -> Path:
    rows = "".join(f"<tr><th>{html.escape(str(k))}</th><td>{html.escape(_fmt(v))}</td></tr>" for k, v in summary.items())
    imgs = "".join(f'<figure><img src="{html.escape(p.name)}" style="max-width:100%"><figcaption>'
                   f"{html.escape(p.stem)}</figcaption></figure>" for p in images)
    tbl = ""
    if table:
        keys = list(table[0].keys())
        head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(r.get(k)))}</td>" for k in keys) + "</tr>"
                       for r in table)
        tbl = f"<h2>Points</h2><table border=1 cellspacing=0 cellpadding=3><tr>{head}</tr>{body}</table>"
    path.write_text(f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title></head>"
                    f"<body style='font-family:sans-serif'><h1>{html.escape(title)}</h1><table>{rows}</table>"
                    f"{imgs}{tbl}</body></html>")
    return path


def _fmt(v) -> str:
    if isinstance(v, float):
        return "nan" if not math.isfinite(v) else f"{v:.4g}"
    return str(v)


def _group(points, keys) -> dict:
    """Group points by the tuple of their values at ``keys`` (insertion order)."""
    out: dict = {}
    for p in points:
        out.setdefault(tuple(p[k] for k in keys), []).append(p)
    return out
