"""Sweeps (local processes and a Dask cluster), the optimum plate motion, and their outputs."""
import json
import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from peel_ros.config import ConfigError
from peel_ros.core.arm.kinematics import load_arm
from peel_ros.core.studies.optimize import RobotSpec, feasible, optimize
from peel_ros.core.physics.params import ObjectConfig, SimConfig
from peel_ros.core.studies.sweep import aggregate, build_tasks, object_variants, parse_range, run_task, run_tasks

CFG = replace(SimConfig(), duration_s=0.4, settle_s=0.15)
CHEESE = [("cheese", ObjectConfig(), 10 * math.pi)]


def _key(rows):
    return [(r["ratio"], r["seed"], round(r["omega_b_deg_s"], 9)) for r in rows]


def test_parse_range():
    assert parse_range("1.0:2.0:0.5", "--x") == [1.0, 1.5, 2.0]
    assert parse_range("1,2.4", "--x") == [1.0, 2.4]
    with pytest.raises(ConfigError, match="--x"):
        parse_range("1:2", "--x")


def test_processes_and_dask_reproduce_the_serial_sweep():
    tasks = build_tasks(CHEESE, [12.0], [1.2, 2.0], 2, 3.0, CFG)
    serial = run_tasks(run_task, tasks, workers=1, progress=False)
    par = run_tasks(run_task, tasks, workers=2, progress=False)
    assert _key(serial) == _key(par)  # deterministic per seed, order kept
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dsk = run_tasks(run_task, tasks, scheduler=cluster.scheduler_address, progress=False)
    assert _key(serial) == _key(dsk)
    pts = aggregate(serial)
    assert [p["ratio"] for p in pts] == [1.2, 2.0] and all(p["n"] == 2 for p in pts)
    assert pts[1]["omega_b_mean"] > pts[0]["omega_b_mean"] > 0  # faster at the higher ratio
    assert pts[0]["omega_b_std"] > 0  # the seeds do perturb the start


_ORPHAN_PARENT = """
import os, sys, time
from pathlib import Path
from peel_ros.core.studies.sweep import run_tasks

def hold(k):
    Path(sys.argv[1], f"{os.getpid()}.pid").write_text("")
    time.sleep(60)
    return k

if __name__ == "__main__":
    run_tasks(hold, range(8), workers=2, progress=False)
"""


def _running(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has exited
    except FileNotFoundError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads process states from /proc")
def test_pool_workers_exit_when_their_parent_is_killed(tmp_path):
    """A sweep killed with no time to shut its pool down (SIGKILL, or SIGTERM's default) leaves no worker
    holding a core: each exits within seconds of its parent."""
    import os
    import signal
    import time

    script = tmp_path / "parent.py"
    script.write_text(_ORPHAN_PARENT)
    pids = tmp_path / "pids"
    pids.mkdir()
    parent = subprocess.Popen([sys.executable, str(script), str(pids)])
    try:
        t0 = time.monotonic()
        while len(list(pids.iterdir())) < 2 and time.monotonic() - t0 < 120:
            time.sleep(0.2)
        workers = [int(f.stem) for f in pids.iterdir()]
        assert len(workers) == 2 and all(_running(w) for w in workers)
    finally:
        parent.send_signal(signal.SIGKILL)
        parent.wait()
    t0 = time.monotonic()
    while any(_running(w) for w in workers) and time.monotonic() - t0 < 15:
        time.sleep(0.2)
    left = [w for w in workers if _running(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    assert not left, f"workers {left} outlived their parent by 15 s"


def test_omega_n_variants_scale_the_bending_stiffness():
    v = object_variants("cheese", [3.5, 33.0])
    assert [w for _, _, w in v] == pytest.approx([10 * math.pi, 10 * math.pi])  # same plate motions (Fig. 13)
    assert v[1][1].k_b_si / v[0][1].k_b_si == pytest.approx((33 / 3.5) ** 2)
    assert v[0][1].mass_g == ObjectConfig().mass_g  # "for the same mass"


def test_optimize_respects_the_robot_specification():
    arm = load_arm()
    spec = RobotSpec(max_frequency_hz=9.5, max_angular_acceleration_rad_s2=1500.0)
    assert not feasible(spec, arm, 12.0, 3.0, 2.4 * 10 * math.pi)[0]  # 12 Hz > 9.5 Hz
    assert not feasible(RobotSpec(30.0, 500.0), arm, 12.0, 3.0, 2.0 * 10 * math.pi)[0]
    res = optimize(CHEESE[0], spec, arm, [8.0, 12.0], [1.2, 1.6, 2.4], 2, 3.0, CFG, workers=1, refine=False)
    o = res["optimum"]
    assert o is not None and o["frequency_hz"] <= 9.5 and o["angular_acceleration_rad_s2"] <= 1500.0
    assert any(p["ratio"] == 2.4 for p in res["infeasible"])
    ok = [p for p in res["points"] if p["failure_rate"] == 0]
    assert abs(o["omega_b_deg_s"]) == max(abs(p["omega_b_mean"]) for p in ok)


def test_sweep_cli_writes_csv_json_plots_and_report(tmp_path):
    out = tmp_path / "sw"
    r = subprocess.run([sys.executable, "-m", "peel_ros.cli", "sweep", "--ratios", "1.2,1.6", "--amplitude-deg", "8,12",
                        "--seeds", "1", "--duration-s", "0.3", "--workers", "2", "--out", str(out), "--json"],
                       capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert len(data["points"]) == 4 and data["meta"]["runs"] == 4
    for f in ("sweep.csv", "sweep.json", "fig11.png", "fig12.png", "fig13.png", "report.html"):
        assert (out / f).stat().st_size > 0, f
    page = (out / "report.html").read_text()
    assert "fig11.png" in page and "fig12.png" in page  # two amplitudes: Fig. 12 is drawn
    assert (out / "sweep.csv").read_text().count("\n") == 5
    _assert_readable(page)
    assert data["meta"]["window"]["start_s"] == 0.3 and "first failure" in data["meta"]["window"]["rule"]
    assert all("omega_b_pre_mean" in p and "failure_share_thrown_off" in p for p in data["points"])
    header = (out / "sweep.csv").read_text().splitlines()[0].split(",")
    assert {"omega_b_window_deg_s", "t_slip_s", "t_thrown_off_s", "window_start_s", "flight_height_max_mm"} <= set(header)
    assert not any(k in header for k in ("omega_b_cycles_deg_s", "failure_times_s"))  # no lists in the CSV


def _assert_readable(page: str) -> None:
    """No Python reprs on the page; every numeric column head carries a unit."""
    import re

    body = re.sub(r"<style>.*?</style>", "", page, flags=re.S)
    for bad in ("None", "[(", "('", "',", "{'", "nan", "True", "False"):
        assert bad not in body, bad
    heads = re.findall(r"<th>([^<]*)</th>", body.split("<h2>Points</h2>")[1])
    text_cols = {"object", "first failure [seeds]", "phase before failure"}
    assert heads and all("[" in h for h in heads if h not in text_cols), heads


def test_report_formats_values_for_people_and_skips_fig12_for_one_amplitude(tmp_path):
    from peel_ros.cli.sweep import REPORT_COLUMNS, report_summary, report_table
    from peel_ros.core.studies import plots

    assert plots.fmt_value(None) == "\u2013" and plots.fmt_value([("cheese", 31.41592653589793)]) == "cheese: 31.42"
    assert plots.fmt_value(0.1234567) == "0.1235" and plots.fmt_value(True) == "yes"
    rows = [dict(variant="cheese", variant_omega_n_pi=10.0, amplitude_deg=12.0, ratio=r, seed=k, failed=k == 0 and r > 2,
                 failure="slip" if (k == 0 and r > 2) else None, omega_b_deg_s=100.0 * r, phase="running",
                 phase_before_failure="running", omega_p_rad_s=r * 10 * math.pi, omega_n_rad_s=10 * math.pi,
                 angular_acceleration_rad_s2=1.0, frac_running=1.0, frac_walking=0.0, frac_sliding=0.0,
                 max_center_slip_mm=1.0, realtime_factor=2.0, omega_b_window_deg_s=100.0 * r + k,
                 flight_height_window_mm=5.0, failure_time_s=0.6 if (k == 0 and r > 2) else None,
                 window_start_s=0.3, window_stop_s=3.0, clearance_max_mm=None)
            for r in (1.6, 2.0, 2.4) for k in range(2)]
    pts = aggregate(rows)
    assert pts[2]["failure_share_slip"] == 0.5 and pts[2]["omega_b_pre_mean"] == pytest.approx(240.5)
    assert plots.fig12(pts, tmp_path / "fig12.png") is None and not (tmp_path / "fig12.png").exists()
    meta = dict(variants=[("cheese", 10 * math.pi)], amplitudes_deg=[12.0], ratios=[1.6, 2.0, 2.4], seeds=2,
                linear_amplitude_mm=3.0, duration_s=3.0, stop_on_failure=True, dt_s=2e-5, runs=6, sim_seconds=18.0,
                wall_s=9.0, scheduler=None, window=dict(start_s=0.3, stop_s=None, rule="the rule"), peaks=[])
    img = plots.fig11(pts, tmp_path / "fig11.png")
    page = plots.html_report(tmp_path / "r.html", "t", report_summary(meta, None), [img, None],
                             report_table(pts), columns=REPORT_COLUMNS, notes=["Fig. 12 needs two or more amplitudes"]
                             ).read_text()
    _assert_readable(page)
    assert "cheese (omega_n 10 pi rad/s)" in page and "1.6, 2, 2.4" in page and "slip 1" in page


def test_peak_is_located_with_an_interval_that_covers_it():
    from peel_ros.core.studies.sweep import locate_peak

    rng = np.random.default_rng(3)
    ratios = np.round(np.arange(1.6, 3.61, 0.2), 2)
    pts = [dict(ratio=float(r), omega_b_pre_seeds=list(300 - 200 * (r - 2.7) ** 2 + rng.normal(0, 10, 8)))
           for r in ratios]
    pk = locate_peak(pts)
    assert pk["ci95"][0] < 2.7 < pk["ci95"][1] and pk["ci95"][1] - pk["ci95"][0] < 0.4
    assert abs(pk["ratio"] - 2.7) < 0.1 and not pk["on_edge"]
    # a rising curve peaks on the grid's edge, and says so; a single-seed point is left out
    rising = [dict(ratio=float(r), omega_b_pre_seeds=[100.0 * r, 100.0 * r + 5]) for r in ratios]
    rising.append(dict(ratio=3.8, omega_b_pre_seeds=[1000.0]))
    pk = locate_peak(rising)
    assert pk["on_edge"] and pk["ratio"] == pytest.approx(3.6) and pk["ratios_left_out"] == [3.8]
