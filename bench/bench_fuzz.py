"""Property-based fuzz of every subscriber of the nodes, >= 1,000 generated messages each (test/fuzz_cases.py).

    .venv/bin/python bench/bench_fuzz.py [--n 1000] [--seed 0] [--only sim_robot,trajectory_generator,vision,clock] [--json]

Each node runs as its installed executable on its own ROS_DOMAIN_ID (test/ros_harness.py's flock scheme,
LOCALHOST discovery). Per subscriber it prints: messages sent, bad ones sent, refused (the node's own
/diagnostics counter), good ones sent and accepted, non-finite values published on any output topic,
whether the node is alive, whether good input is still served (sim_robot: a final trajectory followed to
its end; trajectory_generator: ~/start succeeds from the last good /joint_states; vision: every good frame
processed, estimates published), and how many distinct mutation operators were drawn. Delivery: RELIABLE
QoS, batches smaller than every queue on the way, lockstep on the counters between batches (see
test/fuzz_cases.py). Exit status 1 if any check fails.
"""
import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "test"))

import fuzz_cases as F  # noqa: E402
from ros_harness import RosHarness  # noqa: E402


def _run(name, fn):
    h = RosHarness()
    t0 = time.monotonic()
    try:
        r = fn(h)
    finally:
        h.close()
    r["wall_s"] = time.monotonic() - t0
    r.pop("proc", None)
    r.pop("procs", None)
    return r


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1000, help="messages per subscriber (>= 1000 for the figures)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--only", default="sim_robot,trajectory_generator,vision,clock")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    only = a.only.split(",")
    out = []
    frames = F.render_frames() if "vision" in only else None
    runs = {"sim_robot": lambda h: F.fuzz_sim_robot(h, a.n, a.seed),
            "trajectory_generator": lambda h: F.fuzz_trajectory_generator(h, a.n, a.seed + 1),
            "vision": lambda h: F.fuzz_vision(h, a.n, a.n, a.seed + 2, frames=frames),
            "clock": lambda h: F.fuzz_clock(h, a.n, a.seed + 3)}
    for name in only:
        print(f"== {name}: {a.n} messages per subscriber ...", file=sys.stderr, flush=True)
        out.append(_run(name, runs[name]))
    ok = True
    for r in out:
        checks = {"alive": r["alive"], "no_nonfinite": r["nonfinite_outputs"] == 0}
        if "refused" in r:
            checks["refused_equals_bad"] = r["refused"] == r["bad_sent"]
            checks["accepted_equals_good"] = r["accepted"] == r["good_sent"]
        if "images_refused" in r:
            checks["vision_counts"] = (r["images_refused"] == r["images_bad_sent"]
                                       and r["infos_refused"] == r["infos_bad_sent"]
                                       and r["frames_processed"] == r["images_good_sent"]
                                       and r["dropped_queue"] == 0 and r["processing_errors"] == 0)
            r["good_served"] = checks["vision_counts"] and r["poses_published"] >= 0.5 * r["images_good_sent"]
        if r.get("good_served") is not None:
            checks["good_served"] = bool(r["good_served"])
        if "refused_by_rclpy" in r:
            checks["clock_refusals_counted"] = 0 < r["refused_by_rclpy"] <= 2 * r["negative_sent"]
        r["checks"] = checks
        ok &= all(checks.values())
    if a.json:
        json.dump(out, sys.stdout, indent=2, default=str)
        print()
        return 0 if ok else 1
    print(f"{'subscriber':52s} {'sent':>6s} {'bad':>6s} {'refused':>7s} {'good':>6s} {'accepted':>8s} "
          f"{'non-finite':>10s} {'alive':>5s} {'served':>6s} {'operators':>9s} {'wall (s)':>8s}")
    for r in out:
        refused = r.get("refused", r.get("refused_by_rclpy", ""))
        good = r.get("good_sent", r["sent"] - r["bad_sent"])
        acc = r.get("accepted", "-")
        served = {True: "yes", False: "NO", None: "-"}[r.get("good_served")]
        print(f"{r['subscriber']:52s} {r['sent']:6d} {r['bad_sent']:6d} {refused!s:>7s} {good:6d} {acc!s:>8s} "
              f"{r['nonfinite_outputs']:10d} {'yes' if r['alive'] else 'NO':>5s} {served:>6s} "
              f"{len(r['kinds']):9d} {r['wall_s']:8.1f}")
        if "images_refused" in r:
            print(f"    images: {r['images_bad_sent']} bad sent, {r['images_refused']} refused; {r['images_good_sent']} "
                  f"good sent, {r['frames_processed']} processed, {r['poses_published']} poses published, "
                  f"{r['dropped_queue']} dropped from the queue; camera_info: {r['infos_bad_sent']} bad sent, "
                  f"{r['infos_refused']} refused")
        if "refused_by_rclpy" in r:
            print(f"    /clock: {r['negative_sent']} negative times sent to 2 nodes; {r['refused_by_rclpy']} "
                  f"refused by rclpy's TimeSource (raised, counted, node alive); the other hostile clocks "
                  f"(not normalised, backwards, far future) are rclpy-valid times")
        if "final_target_error_rad" in r:
            print(f"    final good trajectory reached to {r['final_target_error_rad']:.2e} rad")
        bad = [k for k, v in r["checks"].items() if not v]
        for mm in r.get("mismatches", []):
            print(f"    mismatch: {mm}")
        if bad:
            print(f"    FAILED: {', '.join(bad)}  {r.get('nonfinite_detail') or ''} "
                  f"{('last refusal: ' + r['last_rejection']) if r.get('last_rejection') else ''}")
    print("all checks passed" if ok else "SOME CHECKS FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
