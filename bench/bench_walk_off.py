"""How soon can the model's object leave the plate at the demo's motion? (chooses the demo's window)

    nice -n 10 .venv/bin/python bench/bench_walk_off.py [--seeds 40] [--duration 3] [--object cheese] [--world]

The sheet alone (peel_ros.core.physics.sheet.SheetSim, the plate moved by eqs. 10-11: A_p 12 deg, B_p 3 mm, 12 Hz =
omega_p/omega_n 2.4, 0.5 s ramp, i.e. ``make demo``'s motion), one run per seed (the object's seeded initial
perturbation). Per run it records, from the start of the motion: the first time the centre slipped more than
failure_slip_mm (the paper's failure criterion, section VI), the first time a tile centre lies outside the
plate's top face, and the first times >= 10 %, 25 % and 50 % of the tiles do (sim_robot's "off_plate" is
``world.off_plate_fraction`` of config/sim_robot.yaml). Prints the table and the earliest times over all seeds.
With ``--world`` the runs are sim_robot's own simulation instead (``peel_ros.sim.world.BulletWorld``: the
PyBullet arm following the same motion through the JTC, with the sheet's reaction on the plate).
"""
from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from peel_ros.core.physics.params import PlateMotion, load_object, load_sim
from peel_ros.core.physics.sheet import DivergenceError, SheetSim


class _WorldSheet:
    """BulletWorld stepped like SheetSim.step_sinusoid (1 ms), exposing the sheet's observations."""

    def __init__(self, obj, seed: int, duration: float):
        sys.path.insert(0, __file__.rsplit("/", 1)[0])
        from bench_sim_robot import points

        from peel_ros.core.arm.kinematics import JOINT_NAMES
        from peel_ros.sim.world import BulletWorld

        self.w = BulletWorld(obj=obj, seed=seed)
        self.w.submit_trajectory(list(JOINT_NAMES), points(self.w.arm, duration + 0.2, ramp=0.5), 0.0)

    def __getattr__(self, name):
        return getattr(self.w.sheet, name)

    def step_sinusoid(self, motion, n):
        self.w.step()
        if self.w.failure == "diverged":
            raise DivergenceError("diverged")

    @property
    def time_s(self):
        return self.w.time_s


def run_seed(obj, sim, motion, seed: int, duration: float, frac: float, world: bool = False) -> dict:
    s = _WorldSheet(obj, seed, duration) if world else SheetSim(obj, sim, seed=seed)
    half = sim.plate_size_mm * 1e-3 / 2
    out = {"seed": seed, "slip_s": None, "first_tile_off_s": None, "off10_s": None, "off25_s": None,
           "off50_s": None, "diverged": False, "omega_b_deg_s": None}
    ref = s.object_pose_in_plate()
    n = int(round(duration / 1e-3))
    yaws, ts = [], []
    for k in range(n):
        try:
            s.step_sinusoid(motion, 1)
        except DivergenceError:
            out["diverged"] = True
            break
        t = s.time_s
        loc = s.tiles_in_plate()
        off = np.mean((np.abs(loc[:, 0]) > half) | (np.abs(loc[:, 1]) > half))
        if off > 0 and out["first_tile_off_s"] is None:
            out["first_tile_off_s"] = t
        for f, key in ((0.1, "off10_s"), (0.25, "off25_s"), (0.5, "off50_s")):
            if off >= f and out[key] is None:
                out[key] = t
        x, y, yaw = s.object_pose_in_plate()
        ts.append(t)
        yaws.append(yaw)
        if out["slip_s"] is None and math.hypot(x - ref[0], y - ref[1]) > sim.failure_slip_mm * 1e-3:
            out["slip_s"] = t
        if out["off50_s"] is not None:
            break
    ts, yaws = np.array(ts), np.array(yaws)
    sel = (ts >= 1.0) & (ts <= (out["off10_s"] or math.inf))
    if sel.sum() > 100:
        out["omega_b_deg_s"] = float(np.degrees(np.polyfit(ts[sel], yaws[sel], 1)[0]))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--duration", type=float, default=6.0, help="simulated seconds per run (6)")
    ap.add_argument("--object", default="cheese")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON too")
    ap.add_argument("--world", action="store_true", help="sim_robot's BulletWorld instead of the sheet alone")
    a = ap.parse_args()
    obj, sim = load_object(a.object), load_sim()
    motion = PlateMotion(amplitude_deg=12.0, linear_amplitude_mm=3.0, omega_p_rad_s=24 * math.pi, ramp_s=0.5)
    rows = []
    fmt = lambda v: "-" if v is None else f"{v:.2f}"
    print(f"{'BulletWorld (arm + sheet)' if a.world else 'SheetSim (sheet alone)'}: {a.object}, A_p 12 deg, B_p 3 mm, 12 Hz, ramp 0.5 s, {a.duration:g} s per seed; times from the start "
          f"of the motion (s; '-' = not within the run)", flush=True)
    print("| seed | slip > 10 mm (s) | first tile off (s) | >= 10 % off (s) | >= 25 % off (s) | >= 50 % off (s) "
          "| omega_B from 1 s (deg/s) |")
    print("|---|---|---|---|---|---|---|")
    for seed in range(a.first_seed, a.first_seed + a.seeds):
        r = run_seed(obj, sim, motion, seed, a.duration, 0.1, a.world)
        rows.append(r)
        print(f"| {seed} | {fmt(r['slip_s'])} | {fmt(r['first_tile_off_s'])} | {fmt(r['off10_s'])} | "
              f"{fmt(r['off25_s'])} | {fmt(r['off50_s'])} | {fmt(r['omega_b_deg_s'])} |", flush=True)
    for key, name in (("slip_s", "slip > 10 mm"), ("first_tile_off_s", "first tile off the plate"),
                      ("off10_s", ">= 10 % of the tiles off the plate"), ("off25_s", ">= 25 % off"),
                      ("off50_s", ">= 50 % off")):
        v = [r[key] for r in rows if r[key] is not None]
        print(f"{name}: {len(v)} of {len(rows)} seeds within {a.duration:g} s; earliest "
              f"{min(v):.2f} s, median {np.median(v):.2f} s" if v else f"{name}: 0 of {len(rows)} seeds")
    if a.json:
        print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
