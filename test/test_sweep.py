"""Sweeps (local processes and a Dask cluster), the optimum plate motion, and their outputs (issue #2)."""
import json
import math
import subprocess
import sys
from dataclasses import replace

import pytest

from peel_ros.config import ConfigError
from peel_ros.core.kinematics import load_arm
from peel_ros.core.optimize import RobotSpec, feasible, optimize
from peel_ros.core.params import ObjectConfig, SimConfig
from peel_ros.core.sweep import aggregate, build_tasks, object_variants, parse_range, run_task, run_tasks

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
    assert "fig11.png" in (out / "report.html").read_text()
    assert (out / "sweep.csv").read_text().count("\n") == 5
