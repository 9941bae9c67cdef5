"""Parameter estimation (paper section V): recovery from the PyBullet rigs, rejection of bad data, CLI round trip."""
from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from peel_ros.cli import main as peel_main
from peel_ros.core.estimation import viscoelastic as E
from peel_ros.core.physics.params import load_object
from peel_ros.sim import rigs

BR, CR, NOISE = rigs.load_rig_configs()
M, L, D = BR.mass_g * 1e-3, BR.link_mm * 1e-3, CR.thickness_mm * 1e-3


@pytest.fixture(scope="module")
def bend_clean():
    return rigs.simulate_bending(BR)


@pytest.fixture(scope="module")
def bend_noisy():
    return rigs.simulate_bending(BR, NOISE)


@pytest.fixture(scope="module")
def comp_clean():
    return rigs.simulate_compression(CR)


@pytest.fixture(scope="module")
def comp_noisy():
    return rigs.simulate_compression(CR, NOISE)


def rel(a, b):
    return abs(a / b - 1.0)


def test_eq9_conversion_matches_paper_numbers():
    c_c, k_c = E.convert_compression((7.9e-3, 12.0), 2.5, 10.0)
    assert k_c == pytest.approx(0.75)          # the paper prints 0.79; 12 x (2.5/10)^2 = 0.75
    assert c_c == pytest.approx(4.9e-4, rel=0.01)


def test_rig_static_sag_matches_two_link_statics(bend_clean):
    # at rest: k phi2 = 1/2 m g l cos(phi1 + phi2) (eq. 3 with zero rates), solved by fixed point
    k = BR.k_b_nmm_per_deg * 1e-3 / E.DEG
    phi = 0.0
    for _ in range(50):
        phi = 0.5 * M * 9.81 * L * math.cos(phi) / k
    assert bend_clean.phi2[-40:].mean() == pytest.approx(phi, rel=0.01)


def test_bending_recovery_clean(bend_clean):
    r = E.estimate_bending(bend_clean, M, L)
    assert rel(r.k_b_nmm_per_deg, BR.k_b_nmm_per_deg) < 0.05
    assert rel(r.c_b_nmm_s_per_deg, BR.c_b_nmm_s_per_deg) < 0.05
    lo, hi = r.to_json()["k_b_nmm_per_deg_ci"]
    assert lo < r.k_b_nmm_per_deg < hi


def test_bending_paper_least_squares_clean(bend_clean):
    """The corrected eq. (5) alone (equation error, SG derivatives) recovers clean data within 10%."""
    r = E.estimate_bending(bend_clean, M, L, E.EstimationConfig(bending_method="least_squares"))
    assert rel(r.k_b_nmm_per_deg, BR.k_b_nmm_per_deg) < 0.05
    assert rel(r.c_b_nmm_s_per_deg, BR.c_b_nmm_s_per_deg) < 0.10


def test_bending_recovery_noisy(bend_noisy):
    r = E.estimate_bending(bend_noisy, M, L)
    assert rel(r.k_b_nmm_per_deg, BR.k_b_nmm_per_deg) < 0.15
    assert rel(r.c_b_nmm_s_per_deg, BR.c_b_nmm_s_per_deg) < 0.15
    assert r.residual_rad / E.DEG == pytest.approx(NOISE.angle_deg, rel=0.2)   # residual ~ sensor noise
    lo, hi = r.c_b_ci_si
    assert lo < BR.c_b_nmm_s_per_deg * 1e-3 / E.DEG < hi


def test_compliant_clamp_needs_the_full_eom():
    """phi1 moving (Fig. 6(a) with a compliant clamp): the full EOM recovers; dropping the phi1 terms does not."""
    d = rigs.simulate_bending(replace(BR, compliant_clamp=True, clamp_deg=-5.0, duration_s=0.3))
    assert np.ptp(d.phi1) / E.DEG > 10
    full = E.estimate_bending(d, M, L, E.EstimationConfig(phi1_input="measured"))
    assert rel(full.k_b_nmm_per_deg, BR.k_b_nmm_per_deg) < 0.05
    assert rel(full.c_b_nmm_s_per_deg, BR.c_b_nmm_s_per_deg) < 0.05
    try:
        naive = E.estimate_bending(d, M, L, E.EstimationConfig(phi1_input="fixed"))
        assert rel(naive.c_b_nmm_s_per_deg, BR.c_b_nmm_s_per_deg) > 0.3 or naive.residual_rad > 10 * full.residual_rad
    except E.EstimationError:
        pass  # rejected as unidentifiable: also correct


@pytest.mark.parametrize("plate", [0.0, 1.0])
def test_compression_recovery_clean(comp_clean, plate):
    r = E.estimate_compression(comp_clean, L, D, plate_mass_kg=plate * CR.plate_mass_g * 1e-3)
    assert rel(r.k_s_si * 1e-3, CR.k_s_n_per_mm) < 0.05
    assert rel(r.c_s_si * 1e-3, CR.c_s_n_s_per_mm) < 0.05
    j = r.to_json()
    assert j["k_c_n_per_mm"] == pytest.approx(j["k_s_n_per_mm"] * (2.5 / 10) ** 2)


def test_compression_recovery_noisy(comp_noisy):
    r = E.estimate_compression(comp_noisy, L, D, plate_mass_kg=CR.plate_mass_g * 1e-3)
    assert rel(r.k_s_si * 1e-3, CR.k_s_n_per_mm) < 0.15
    assert rel(r.c_s_si * 1e-3, CR.c_s_n_s_per_mm) < 0.15


def test_quasi_static_compression_cannot_identify_c():
    slow = rigs.simulate_compression(replace(CR, load_hz=0.5, duration_s=1.0, dt_s=1e-4), NOISE)
    with pytest.raises(E.EstimationError, match="cannot identify c_s"):
        E.estimate_compression(slow, L, D)


def _bend(t, p1, p2, src="bad.csv"):
    return E.BendingData(np.asarray(t, float), np.asarray(p1, float), np.asarray(p2, float), src)


@pytest.mark.parametrize("case,match", [
    ("short", "too short"), ("nan", "NaN"), ("unsorted", "not strictly increasing"),
    ("still", "no motion"), ("jitter", "non-uniform"),
])
def test_bad_bending_data_rejected(bend_clean, case, match):
    t, p1, p2 = bend_clean.t.copy(), bend_clean.phi1.copy(), bend_clean.phi2.copy()
    if case == "short":
        t, p1, p2 = t[:20], p1[:20], p2[:20]
    elif case == "nan":
        p2[100] = np.nan
    elif case == "unsorted":
        t[50], t[51] = t[51], t[50]
    elif case == "still":
        p2[:] = 0.09
    elif case == "jitter":
        t = t + np.where(np.arange(len(t)) % 2, 3e-4, 0.0)
    with pytest.raises(E.EstimationError, match=match) as ei:
        E.estimate_bending(_bend(t, p1, p2), M, L)
    assert str(ei.value).startswith("bad.csv:")


def test_missing_column_and_bad_number(tmp_path):
    p = tmp_path / "b.csv"
    p.write_text("t_s,phi1_deg\n0,1\n")
    with pytest.raises(E.EstimationError, match=r"b\.csv: missing column\(s\) phi2_deg"):
        E.read_bending_csv(p)
    p.write_text("t_s,s_mm,f_n\n0,0.1,abc\n")
    with pytest.raises(E.EstimationError, match="line 2: column f_n is not a number"):
        E.read_compression_csv(p)


def test_cli_estimate_then_simulator_object(tmp_path, bend_noisy, comp_noisy, capsys):
    b, c = tmp_path / "b.csv", tmp_path / "c.csv"
    rigs.write_bending_csv(bend_noisy, b, "rig")
    rigs.write_compression_csv(comp_noisy, c)
    assert peel_main(["estimate", "bending", "--csv", str(b), "--mass-g", "0.285", "--link-mm", "10", "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    assert rel(j["k_b_nmm_per_deg"], BR.k_b_nmm_per_deg) < 0.15
    assert j["k_b_nmm_per_deg_ci"][0] < j["k_b_nmm_per_deg"] < j["k_b_nmm_per_deg_ci"][1]
    out = tmp_path / "est"
    assert peel_main(["estimate", "all", "--bending-csv", str(b), "--compression-csv", str(c), "--mass-g", "0.285",
                      "--link-mm", "10", "--thickness-mm", "2.5", "--base", "pancake", "--out", str(out),
                      "--json"]) == 0
    j = json.loads(capsys.readouterr().out)
    obj = load_object(str(out / "object.yaml"))
    assert obj.k_b_nmm_per_deg == pytest.approx(j["bending"]["k_b_nmm_per_deg"])
    assert obj.c_c_n_s_per_mm == pytest.approx(j["compression"]["c_c_n_s_per_mm"])
    assert obj.radius_mm == load_object("pancake").radius_mm          # untouched fields from the base
    for f in ("bending.png", "compression.png", "report.html", "estimate.json"):
        assert (out / f).stat().st_size > 500
    assert (out / "bending.png").read_bytes()[:4] == b"\x89PNG"
    page = (out / "report.html").read_text()
    # for people: named quantities with units, no Python reprs (no e-notation, no bracketed lists)
    assert "k_b, bending stiffness" in page and "N mm/deg" in page and "intervals at 95%" in page
    assert "e-0" not in page and "[" not in page


def test_estimate_report_rows_round_to_the_interval_and_write_powers_of_ten():
    from peel_ros.cli.estimate import report_rows
    j = dict(k_b_nmm_per_deg=0.0027199373, k_b_nmm_per_deg_ci=[0.0027104883, 0.0027293863], confidence=0.95,
             c_b_nmm_s_per_deg=4.19776e-06, c_b_nmm_s_per_deg_ci=[4.03864e-06, 4.35687e-06], n_samples=401,
             residual_n=0.0259826, thickness_mm=2.5, method="least_squares")
    rows = {q: (v, i) for q, v, i in report_rows(j)}
    # half-width 9.4e-6: two significant figures of it -> 7 decimals
    assert rows["k_b, bending stiffness"] == ("0.0027199 N mm/deg", "0.0027105 to 0.0027294 N mm/deg")
    assert rows["c_b, bending damping"] == ("4.20 × 10⁻⁶ N mm s/deg", "4.04 × 10⁻⁶ to 4.36 × 10⁻⁶ N mm s/deg")
    assert rows["samples"] == ("401", "") and rows["thickness"] == ("2.5 mm", "")
    assert rows["fit residual (RMS)"] == ("25.98 mN", "")        # stored in N, shown in mN
    assert "confidence" not in rows and "least_squares" not in " ".join(rows)


def test_cli_errors_are_one_line(tmp_path, capsys):
    p = tmp_path / "x.csv"
    p.write_text("t_s,s_mm\n0,1\n")
    assert peel_main(["estimate", "compression", "--csv", str(p), "--link-mm", "10", "--thickness-mm", "2.5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing column(s) f_n" in err[0] and "x.csv" in err[0]
    assert peel_main(["estimate", "bending", "--csv", str(p), "--link-mm", "10"]) == 2
    assert "--mass-g" in capsys.readouterr().err
