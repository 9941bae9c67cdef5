"""``make demo`` N times in a row while two busy processes load the machine: how often does it keep its contract?

    .venv/bin/python bench/bench_demo_runs.py [--runs 20] [--busy 2] [-- <demo options>]

Each run is ``python -m peel_ros.demo`` on a ROS_DOMAIN_ID of its own (test/ros_harness.allocate_domain_id,
held for the run), LOCALHOST discovery. ``--busy`` children ``python -c 'while True: pass'`` run for the whole
bench and are killed at its end. A run passes when its last line is
``omega_B: vision <v> deg/s, ground truth <t> deg/s`` with |v - t| <= 5 % of |t|. Prints every run's last line,
the pass count and the v/t pairs.
"""
from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(REPO / "test"))

from ros_harness import allocate_domain_id, release_domain_id  # noqa: E402

LINE = re.compile(r"^omega_B: vision (?P<v>-?\d+\.\d) deg/s, ground truth (?P<t>-?\d+\.\d) deg/s$")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--busy", type=int, default=2, help="busy-loop processes loading the machine (2)")
    ap.add_argument("--tolerance", type=float, default=0.05, help="relative |v - t| / |t| to pass (0.05)")
    ap.add_argument("demo_args", nargs="*", help="options passed to peel_ros.demo (after --)")
    a = ap.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))  # clean up on TERM
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(a.busy)]
    print(f"{a.busy} busy processes started (pids {[p.pid for p in busy]}); load average "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)", flush=True)
    pairs, passed, lines = [], 0, []
    t_bench = time.monotonic()
    try:
        for k in range(a.runs):
            did = allocate_domain_id()
            t0 = time.monotonic()
            try:
                env = dict(os.environ, ROS_DOMAIN_ID=str(did), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
                env.pop("ROS_LOCALHOST_ONLY", None)
                r = subprocess.run([sys.executable, "-m", "peel_ros.demo", *a.demo_args], cwd=REPO, env=env,
                                   capture_output=True, text=True, timeout=600)
                out = r.stdout.strip().splitlines()
                last = out[-1] if out else f"(no output; exit {r.returncode}; stderr: {r.stderr[-300:]!r})"
            except subprocess.TimeoutExpired:
                last, r = "(timed out after 600 s)", None
            finally:
                release_domain_id(did)
            m = LINE.match(last)
            ok = False
            if m:
                v, t = float(m["v"]), float(m["t"])
                pairs.append((v, t))
                ok = abs(v - t) <= a.tolerance * abs(t)
            passed += ok
            lines.append(last)
            print(f"run {k + 1:2d} (domain {did:3d}, {time.monotonic() - t0:4.0f} s wall, exit "
                  f"{r.returncode if r else '-'}): {'PASS' if ok else 'FAIL'}  {last}", flush=True)
    finally:
        for p in busy:
            p.kill()
            p.wait()
    print(f"passed {passed} of {a.runs} (|v - t| <= {100 * a.tolerance:g} % of |t|), with {a.busy} busy processes; "
          f"{time.monotonic() - t_bench:.0f} s wall in all")
    print("v/t pairs (deg/s): " + ", ".join(f"{v:.1f}/{t:.1f} ({100 * (v - t) / t:+.1f} %)" for v, t in pairs))
    return 0 if passed == a.runs else 1


if __name__ == "__main__":
    raise SystemExit(main())
