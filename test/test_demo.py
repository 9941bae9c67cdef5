"""The demo end to end (its default window, 1.0-1.35 s after the start of the motion): three node processes, the result line, clean exit."""
import os
import re
import subprocess
import sys

import pytest

pytestmark = pytest.mark.ros

from ros_harness import REPO, allocate_domain_id, release_domain_id  # noqa: E402

LINE = re.compile(r"^omega_B: vision (?P<v>-?\d+\.\d deg/s|n/a.*), ground truth (?P<g>-?\d+\.\d) deg/s$")
LOST = re.compile(r"^omega_B: not measured: sim_robot lost the object \(object lost \((off_plate|out_of_view|"
                  r"turned_over|diverged)\): .+ at sim time \d+\.\d+ s.*\)$")


def test_demo_short_run(tmp_path):
    did = allocate_domain_id()
    try:
        env = dict(os.environ, ROS_DOMAIN_ID=str(did), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
        r = subprocess.run([sys.executable, "-m", "peel_ros.demo",
                            "--log-dir", str(tmp_path)], cwd=REPO, env=env, capture_output=True, text=True,
                           timeout=240)
    finally:
        release_domain_id(did)
    lines = r.stdout.strip().splitlines()
    assert lines, r.stderr[-3000:]
    if LOST.match(lines[-1]):  # the object left (a reason, not a number): a valid outcome, exit code 1
        assert r.returncode == 1
        return
    m = LINE.match(lines[-1])
    assert m, (lines[-1], r.stderr[-3000:])
    # the ground truth sees the object turning (the paper's motion, after a 0.5 s ramp)
    assert abs(float(m["g"])) > 30.0, r.stderr[-3000:]
    if m["v"].startswith("n/a"):
        assert r.returncode == 1
    else:
        assert r.returncode == 0, r.stderr[-3000:]
    # each node wrote its log and none of them crashed
    for name in ("sim_robot", "trajectory_generator", "vision"):
        log = (tmp_path / f"{name}.log").read_text()
        assert "Traceback" not in log, log[-2000:]
