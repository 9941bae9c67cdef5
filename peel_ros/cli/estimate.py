"""``peel estimate``: viscoelastic parameters from bending / compression test CSVs (paper section V).

    peel estimate bending --csv bend.csv --mass-g 0.285 --link-mm 10 --json
    peel estimate compression --csv comp.csv --link-mm 10 --thickness-mm 2.5 --json
    peel estimate all --bending-csv bend.csv --compression-csv comp.csv --mass-g 0.285 --link-mm 10 \
        --thickness-mm 2.5 --out est/          # -> est/object.yaml for ``peel simulate --object est/object.yaml``
    peel estimate rig bending --csv bend.csv    # synthetic test data from the PyBullet rig (known parameters)
"""
from __future__ import annotations

import html
import json
import math
from dataclasses import replace
from pathlib import Path

from peel_ros.cli import UserError, emit_json
from peel_ros.config import ConfigError, dump_yaml, from_dict, load_yaml
from peel_ros.core.report.numbers import num, sig, with_interval


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("estimate", help="estimate k_b, c_b, k_s, c_s (-> k_c, c_c) from test CSVs",
                              description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="test", metavar="TEST")
    sub.required = True

    def common(q, need_mass: bool, need_thickness: bool):
        q.add_argument("--spec", help="YAML with the test's mass_g, link_mm, thickness_mm, plate_mass_g")
        if need_mass:
            q.add_argument("--mass-g", type=float, help="link mass m (g), bending test")
        q.add_argument("--link-mm", type=float, help="link length l (mm)")
        if need_thickness:
            q.add_argument("--thickness-mm", type=float, help="link thickness d (mm), compression test")
            q.add_argument("--plate-mass-g", type=float,
                           help="moving plate mass (g) to subtract its inertia; default 0 = eq. (6) as printed")
        if need_mass:
            q.add_argument("--method", choices=("output_error", "least_squares"), help="bending fit (default from config)")
            q.add_argument("--phi1", choices=("auto", "fixed", "measured"), help="clamp angle input (default auto)")
        q.add_argument("--config", help="estimation YAML (default config/estimation.yaml)")
        q.add_argument("--base", default="cheese", help="object the YAML starts from: cheese|pancake|rigid|file.yaml")
        q.add_argument("--name", help="name of the estimated object (default <base>_estimated)")
        q.add_argument("--out", help="directory for estimate.json, plots (PNG), report.html and object.yaml")
        q.add_argument("--json", action="store_true", help="print the estimates as JSON")
        q.set_defaults(func=run)

    b = sub.add_parser("bending", help="k_b, c_b from a two-link sag test (eqs. 3-5)")
    b.add_argument("--csv", required=True, help="columns t_s, phi1_deg, phi2_deg")
    common(b, True, False)
    c = sub.add_parser("compression", help="k_s, c_s (eqs. 6-8) and k_c, c_c (eq. 9)")
    c.add_argument("--csv", required=True, help="columns t_s, s_mm, f_n")
    common(c, False, True)
    a = sub.add_parser("all", help="both tests, writes the simulator's object YAML")
    a.add_argument("--bending-csv", required=True)
    a.add_argument("--compression-csv", required=True)
    common(a, True, True)
    r = sub.add_parser("rig", help="generate a test CSV with the PyBullet rig (known parameters)")
    r.add_argument("rig", choices=("bending", "compression"))
    r.add_argument("--csv", required=True, help="output CSV")
    r.add_argument("--clean", action="store_true", help="no sensor noise")
    r.add_argument("--seed", type=int, default=None, help="noise seed")
    r.add_argument("--compliant-clamp", action="store_true", help="bending: phi1 is a Kelvin-Voigt joint too")
    r.add_argument("--config", help="estimation YAML with bending_rig / compression_rig / noise sections")
    r.add_argument("--json", action="store_true")
    r.set_defaults(func=run_rig)


def _specimen(args):
    from peel_ros.core.estimation.viscoelastic import Specimen

    spec = load_yaml(Specimen, args.spec) if args.spec else Specimen()
    over = {k: getattr(args, k, None) for k in ("mass_g", "link_mm", "thickness_mm", "plate_mass_g")}
    over = {k: v for k, v in over.items() if v is not None}
    return from_dict(Specimen, {**{k: getattr(spec, k) for k in ("mass_g", "link_mm", "thickness_mm",
                                                                 "plate_mass_g")}, **over}, where="specimen")


def _need(spec, field: str, flag: str, test: str):
    v = getattr(spec, field)
    if v is None:
        raise UserError(f"the {test} test needs {flag} (or {field} in --spec)")
    return v


def run(args) -> int:
    from peel_ros.core.estimation import viscoelastic as E
    from peel_ros.core.physics.params import load_object

    cfg = E.load_estimation_config(args.config)
    over = {}
    if getattr(args, "method", None):
        over["bending_method"] = args.method
    if getattr(args, "phi1", None):
        over["phi1_input"] = args.phi1
    cfg = replace(cfg, **over) if over else cfg
    spec = _specimen(args)
    base = load_object(args.base)
    bend = comp = None
    try:
        if args.test in ("bending", "all"):
            path = args.csv if args.test == "bending" else args.bending_csv
            m = _need(spec, "mass_g", "--mass-g", "bending")
            l = _need(spec, "link_mm", "--link-mm", "bending")
            bend = E.estimate_bending(E.read_bending_csv(path), m * 1e-3, l * 1e-3, cfg)
        if args.test in ("compression", "all"):
            path = args.csv if args.test == "compression" else args.compression_csv
            l = _need(spec, "link_mm", "--link-mm", "compression")
            d = _need(spec, "thickness_mm", "--thickness-mm", "compression")
            comp = E.estimate_compression(E.read_compression_csv(path), l * 1e-3, d * 1e-3, cfg,
                                          spec.plate_mass_g * 1e-3)
    except E.EstimationError as e:
        raise UserError(str(e)) from None
    obj = E.to_object_config(base, bend, comp, args.name)
    out: dict = {}
    if bend is not None:
        out["bending"] = bend.to_json()
    if comp is not None:
        out["compression"] = comp.to_json()
    if args.out:
        out["files"] = write_outputs(Path(args.out), bend, comp, obj, out)
    result = out if args.test == "all" else {**out[args.test], **({"files": out["files"]} if args.out else {})}
    if args.json:
        emit_json(result)
    else:
        _print_human(bend, comp, out.get("files"))
    return 0


METHODS = {"output_error": "output-error fit", "least_squares": "least squares"}
# an estimate's quantity for people: (label, unit, display units per stored unit); the stored key says its unit
ROW_LABELS = {
    "k_b_nmm_per_deg": ("k_b, bending stiffness", "N mm/deg", 1.0),
    "c_b_nmm_s_per_deg": ("c_b, bending damping", "N mm s/deg", 1.0),
    "natural_frequency_hz": ("natural frequency of the bending oscillation", "Hz", 1.0),
    "damping_ratio": ("damping ratio", "", 1.0),
    "residual_deg": ("fit residual (RMS)", "deg", 1.0),
    "least_squares_k_b_nmm_per_deg": ("k_b by plain least squares (for comparison)", "N mm/deg", 1.0),
    "least_squares_c_b_nmm_s_per_deg": ("c_b by plain least squares (for comparison)", "N mm s/deg", 1.0),
    "k_s_n_per_mm": ("k_s, compression stiffness", "N/mm", 1.0),
    "c_s_n_s_per_mm": ("c_s, compression damping", "N s/mm", 1.0),
    "k_c_n_per_mm": ("k_c, contact stiffness (eq. 9)", "N/mm", 1.0),
    "c_c_n_s_per_mm": ("c_c, contact damping (eq. 9)", "N s/mm", 1.0),
    "conversion_d_over_l_squared": ("(d/l)^2, compression to contact (eq. 9)", "", 1.0),
    "residual_n": ("fit residual (RMS)", "mN", 1e3),
    "time_constant_ms": ("time constant c_s / k_s", "ms", 1.0),
    "n_samples": ("samples", "", 1.0),
    "n_eff": ("effective independent samples", "", 1.0),
    "mass_g": ("specimen mass", "g", 1.0),
    "link_mm": ("link length", "mm", 1.0),
    "thickness_mm": ("thickness", "mm", 1.0),
    "plate_mass_g": ("plate mass", "g", 1.0),
}


def report_rows(j: dict) -> list[tuple[str, str, str]]:
    """(quantity, value with unit, interval) of one test's estimate: the value rounded to its interval (two
    significant figures of the interval's half-width), integers as integers."""
    rows = []
    for k, v in j.items():
        if k.endswith("_ci") or k == "confidence" or isinstance(v, bool) or not isinstance(v, (int, float)):
            continue
        label, unit, sc = ROW_LABELS.get(k, (k, "", 1.0))
        u = f" {unit}" if unit else ""
        ci = j.get(f"{k}_ci")
        x = float(v) * sc
        if ci is not None:
            rows.append((label, *with_interval(x, float(ci[0]) * sc, float(ci[1]) * sc, unit)))
        elif isinstance(v, int) or (k.startswith("n_") and float(v).is_integer()):
            rows.append((label, f"{int(v)}{u}", ""))
        else:
            rows.append((label, f"{num(x)}{u}", ""))
    return rows


def _fmt(v, ci, unit):
    val, interval = with_interval(v, ci[0], ci[1], unit)
    return f"{val}  ({interval})"


def _print_human(bend, comp, files) -> None:
    if bend is not None:
        j = bend.to_json()
        print(f"bending ({j['source']}, {j['method']}, {j['confidence']:.0%} intervals):")
        print("  k_b = " + _fmt(j["k_b_nmm_per_deg"], j["k_b_nmm_per_deg_ci"], "N mm/deg"))
        print("  c_b = " + _fmt(j["c_b_nmm_s_per_deg"], j["c_b_nmm_s_per_deg_ci"], "N mm/(deg/s)"))
        print(f"  residual {sig(j['residual_deg'])} deg rms; f_n {sig(j['natural_frequency_hz'])} Hz, "
              f"zeta {sig(j['damping_ratio'])}")
    if comp is not None:
        j = comp.to_json()
        print(f"compression ({j['source']}, {j['confidence']:.0%} intervals):")
        print("  k_s = " + _fmt(j["k_s_n_per_mm"], j["k_s_n_per_mm_ci"], "N/mm"))
        print("  c_s = " + _fmt(j["c_s_n_s_per_mm"], j["c_s_n_s_per_mm_ci"], "N/(mm/s)"))
        print(f"  k_c = {num(j['k_c_n_per_mm'])} N/mm, c_c = {num(j['c_c_n_s_per_mm'])} N/(mm/s)  "
              f"(x (d/l)^2 = {num(j['conversion_d_over_l_squared'])}, eq. 9)")
        print(f"  residual {sig(j['residual_n'] * 1e3)} mN rms")
    for k, v in (files or {}).items():
        print(f"wrote {k}: {v}")


def _plot_bending(res, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.6), dpi=110)
    ax.plot(res.t, [math.degrees(v) for v in res.phi2], ".", ms=2.5, color="0.45", label="measured $\\phi_2$")
    ax.plot(res.t, [math.degrees(v) for v in res.phi2_rec], "-", color="C3", lw=1.4, label="reconstructed $\\phi_2$")
    ax.plot(res.t, [math.degrees(v) for v in res.phi1], "-", color="C0", lw=0.8, alpha=0.6, label="$\\phi_1$")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("angle [deg]")
    ax.set_title(f"bending: k_b = {num(res.k_b_nmm_per_deg)} N mm/deg, c_b = {num(res.c_b_nmm_s_per_deg)} "
                 "N mm s/deg", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _plot_compression(res, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.4, 4.8), dpi=110, sharex=True)
    a1.plot(res.t, res.s * 1e3, "-", color="C0", lw=1)
    a1.set_ylabel("s [mm]")
    a1.grid(alpha=0.3)
    a2.plot(res.t, res.f, ".", ms=2.5, color="0.45", label="measured $f_s$")
    a2.plot(res.t, res.f_rec, "-", color="C3", lw=1.2, label="reconstructed $f_s$")
    a2.set_xlabel("time [s]")
    a2.set_ylabel("force [N]")
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    a1.set_title(f"compression: k_s = {num(res.k_s_si * 1e-3)} N/mm, c_s = {num(res.c_s_si * 1e-3)} N s/mm",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def write_outputs(out: Path, bend, comp, obj, summary: dict) -> dict:
    """estimate.json, <test>.png, report.html, object.yaml (verified to load back with load_object)."""
    from peel_ros.core.physics.params import load_object

    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise UserError(f"--out {out}: cannot create directory: {e}") from None
    files = {}
    if bend is not None:
        _plot_bending(bend, out / "bending.png")
        files["bending_plot"] = str(out / "bending.png")
    if comp is not None:
        _plot_compression(comp, out / "compression.png")
        files["compression_plot"] = str(out / "compression.png")
    ypath = out / "object.yaml"
    dump_yaml(obj, ypath)
    back = load_object(str(ypath))
    if back != obj:
        raise ConfigError(f"{ypath}: written object does not load back identically")
    files["object_yaml"] = str(ypath)
    files["report"] = str(out / "report.html")
    files["json"] = str(out / "estimate.json")
    tables = []
    for test in ("bending", "compression"):
        j = summary.get(test)
        if j:
            tables.append(f"<h2>{test}</h2><p>{html.escape(str(j.get('source', '')))} ({html.escape(METHODS.get(j.get('method'), str(j.get('method', ''))))}); "
                          f"intervals at {j.get('confidence', 0.95):.0%}</p>"
                          "<table><tr><th>quantity</th><th>value</th><th>interval</th></tr>"
                          + "".join(f"<tr><td>{html.escape(q)}</td><td>{html.escape(v)}</td><td>{html.escape(i)}</td></tr>"
                                    for q, v, i in report_rows(j)) + "</table>"
                          f'<img src="{test}.png" alt="{test}: measured vs reconstructed">')
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>peel estimate: {html.escape(obj.name)}</title>"
            "<style>body{font-family:sans-serif;max-width:50em;margin:auto}td,th{padding:2px 8px;text-align:left;"
            "border-bottom:1px solid #ddd}th{background:#f3f3f3}table{border-collapse:collapse}</style></head><body>"
            f"<h1>Estimated parameters: {html.escape(obj.name)}</h1>"
            f"<p>Simulator object: <code>object.yaml</code> (<code>peel simulate --object {html.escape(str(ypath))}"
            f"</code>).</p>" + "".join(tables) + "</body></html>")
    (out / "report.html").write_text(page, encoding="utf-8")
    (out / "estimate.json").write_text(json.dumps({k: v for k, v in summary.items() if k != "files"}, indent=2,
                                                  default=float), encoding="utf-8")
    return files


def run_rig(args) -> int:
    import contextlib
    import os

    from peel_ros.sim import rigs

    b, c, noise = rigs.load_rig_configs(args.config)
    if args.seed is not None:
        noise = replace(noise, seed=args.seed)
    if args.compliant_clamp:
        b = replace(b, compliant_clamp=True)
    nz = None if args.clean else noise
    with open(os.devnull, "w") as dn, contextlib.redirect_stdout(dn):
        if args.rig == "bending":
            data = rigs.simulate_bending(b, nz)
        else:
            data = rigs.simulate_compression(c, nz)
    truth = ({"k_b_nmm_per_deg": b.k_b_nmm_per_deg, "c_b_nmm_s_per_deg": b.c_b_nmm_s_per_deg, "mass_g": b.mass_g,
              "link_mm": b.link_mm} if args.rig == "bending" else
             {"k_s_n_per_mm": c.k_s_n_per_mm, "c_s_n_s_per_mm": c.c_s_n_s_per_mm, "link_mm": c.link_mm,
              "thickness_mm": c.thickness_mm, "plate_mass_g": c.plate_mass_g})
    note = (f"peel_ros.sim.rigs {args.rig} rig; true parameters {json.dumps(truth)}; noise "
            f"{'none' if nz is None else json.dumps(vars(nz) if hasattr(nz, '__dict__') else str(nz))}")
    try:
        (rigs.write_bending_csv if args.rig == "bending" else rigs.write_compression_csv)(data, args.csv, note)
    except OSError as e:
        raise UserError(f"--csv {args.csv}: cannot write: {e}") from None
    if args.json:
        emit_json({"csv": args.csv, "rig": args.rig, "samples": len(data.t), "truth": truth, "noise": nz is not None})
    else:
        print(f"wrote {args.csv} ({len(data.t)} samples; {note})")
    return 0
