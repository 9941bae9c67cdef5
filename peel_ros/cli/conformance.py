"""``peel conformance``: check a running arm driver (real or simulated) against the peel_ros interface.

Reads /joint_states, commands a small safe oscillation (default A_p 2 deg, B_p 1 mm, 2 Hz, ramps in and out,
after a slow move to the nominal pose if the arm is elsewhere) on /joint_trajectory_controller/joint_trajectory,
and reports per joint the tracking amplitude and phase error (a sinusoid at the commanded frequency fitted by
least squares to the commanded and to the measured positions over the full-amplitude window), the
/joint_states rate and jitter (from header stamps), the stamp latency (receipt - stamp on the same clock) and
whether the arm came to rest at the nominal pose. PASS/FAIL against the thresholds below (docs/interface.md).
ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE come from the environment.
"""
from __future__ import annotations

import math
import os
import sys
import time

import numpy as np

from peel_ros.cli import UserError, emit_json

THRESHOLDS = {
    "min_rate_hz": 500.0,           # /joint_states rate (stamps), Hz
    "max_jitter_ms": 1.0,           # std of the stamp intervals
    "max_gap_ms": 20.0,             # longest interval between two stamps
    "max_amplitude_error": 0.10,    # |A_meas - A_cmd| / A_cmd per joint
    "max_phase_error_deg": 10.0,    # |phase_meas - phase_cmd| per joint (at 2 Hz: 14 ms)
    "max_latency_ms": 50.0,         # 95th percentile of receipt - stamp
    "max_final_error_rad": 0.01,    # at rest at the nominal pose after the motion
}


def add_parser(sub) -> None:
    p = sub.add_parser("conformance", help="check a running arm driver against the peel_ros topic interface",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("--duration-s", type=float, default=4.0, help="motion time incl. ramps (default 4)")
    p.add_argument("--amplitude-deg", type=float, default=2.0, help="A_p (default 2 deg)")
    p.add_argument("--linear-amplitude-mm", type=float, default=1.0, help="B_p (default 1 mm)")
    p.add_argument("--frequency-hz", type=float, default=2.0, help="plate frequency (default 2 Hz)")
    p.add_argument("--ramp-s", type=float, default=0.5, help="amplitude ramp in/out (default 0.5 s)")
    p.add_argument("--max-move-rad", type=float, default=0.5,
                   help="refuse if the arm is farther than this from the nominal pose (default 0.5 rad)")
    p.add_argument("--timeout-s", type=float, default=10.0, help="wait this long (wall) for /joint_states")
    p.add_argument("--sim-time", choices=("auto", "on", "off"), default="auto",
                   help="use /clock (auto: if a /clock publisher exists)")
    p.add_argument("--arm-config", default=None, help="arm YAML (default config/arm.yaml)")
    for k, v in THRESHOLDS.items():
        p.add_argument(f"--{k.replace('_', '-')}", type=float, default=v, help=f"threshold (default {v:g})")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.set_defaults(func=run)


def fit_sinusoid(t, y, omega):
    """Least-squares y ~ c + a sin(w t) + b cos(w t): (amplitude, phase rad, rms residual) with y = A sin(w t + phase)."""
    M = np.column_stack([np.ones_like(t), np.sin(omega * t), np.cos(omega * t)])
    coef, *_ = np.linalg.lstsq(M, y, rcond=None)
    _, a, b = coef
    res = y - M @ coef
    return float(math.hypot(a, b)), float(math.atan2(b, a)), float(np.sqrt(np.mean(res ** 2)))


def arrivals_on_clock(recv_ns, clock) -> np.ndarray:
    """Arrival system times (ns) -> simulated times (ns), interpolated between the /clock arrivals
    ``clock`` = [(arrival system ns, clock ns), ...]; NaN for an arrival before the first or after the last
    /clock arrival (np.interp would clamp it to the end value and make up a latency)."""
    ck = np.asarray(clock, float).reshape(-1, 2)
    if len(ck) < 2:
        raise UserError("too few /clock messages received")
    recv = np.asarray(recv_ns, float)
    inside = (recv >= ck[0, 0]) & (recv <= ck[-1, 0])
    return np.where(inside, np.interp(recv, ck[:, 0], ck[:, 1]), np.nan)


def analyse(t_cmd0: float, osc, plan, stamps, recv, pos, vel, t_window, q_nominal, th: dict) -> dict:
    """The report from recorded /joint_states (stamps, receipt times in s on the clock; pos (n, 4))."""
    from peel_ros.core.arm.kinematics import JOINT_NAMES

    stamps = np.asarray(stamps, float)
    recv = np.asarray(recv, float)
    pos = np.asarray(pos, float)
    out: dict = {"thresholds": dict(th), "checks": {}}
    checks = out["checks"]
    n = len(stamps)
    if n < 10:
        raise UserError(f"only {n} /joint_states received during the motion")
    dts = np.diff(stamps)
    span = stamps[-1] - stamps[0]
    rate = (n - 1) / span if span > 0 else 0.0
    out["joint_states"] = {
        "count": n, "rate_hz": rate, "jitter_ms": float(np.std(dts) * 1e3), "max_gap_ms": float(dts.max() * 1e3),
        "non_increasing_stamps": int(np.sum(dts <= 0)),
    }
    lat = (recv - stamps)[np.isfinite(recv)] * 1e3
    if len(lat) < 10:
        raise UserError(f"only {len(lat)} /joint_states arrivals could be put on the clock (too few /clock "
                        f"messages around them)")
    out["latency_ms"] = {"median": float(np.median(lat)), "p95": float(np.percentile(lat, 95)),
                         "min": float(lat.min()), "samples": int(len(lat))}
    checks["rate"] = rate >= 0.995 * th["min_rate_hz"]   # 0.5 % for the finite window
    checks["jitter"] = out["joint_states"]["jitter_ms"] <= th["max_jitter_ms"]
    checks["gaps"] = out["joint_states"]["max_gap_ms"] <= th["max_gap_ms"]
    checks["stamps_increasing"] = out["joint_states"]["non_increasing_stamps"] == 0
    checks["latency"] = out["latency_ms"]["p95"] <= th["max_latency_ms"]

    tp = stamps - t_cmd0                     # plan time of each sample
    m = (tp >= t_window[0]) & (tp <= t_window[1])
    if m.sum() < 20:
        raise UserError(f"only {int(m.sum())} /joint_states in the full-amplitude window {t_window}")
    q_cmd, _, _ = plan.sample(tp[m])
    joints = {}
    ok_amp, ok_ph = True, True
    osc_t0 = [s for s in plan.segments if hasattr(s, "osc")][0].t0
    for j, name in enumerate(JOINT_NAMES):
        a_c, p_c, _ = fit_sinusoid(tp[m] - osc_t0, q_cmd[:, j], osc.omega_rad_s)
        a_m, p_m, r_m = fit_sinusoid(tp[m] - osc_t0, pos[m, j], osc.omega_rad_s)
        d = {"commanded_amplitude_rad": a_c, "measured_amplitude_rad": a_m,
             "rms_tracking_error_rad": float(np.sqrt(np.mean((pos[m, j] - q_cmd[:, j]) ** 2))),
             "fit_residual_rad": r_m}
        if a_c > 1e-5:
            amp_err = abs(a_m - a_c) / a_c
            ph = (p_m - p_c + math.pi) % (2 * math.pi) - math.pi
            d.update(amplitude_error=amp_err, phase_error_deg=math.degrees(ph),
                     delay_ms=-ph / osc.omega_rad_s * 1e3)
            ok_amp &= amp_err <= th["max_amplitude_error"]
            ok_ph &= abs(math.degrees(ph)) <= th["max_phase_error_deg"]
        else:
            d.update(amplitude_error=None, phase_error_deg=None, delay_ms=None)
        joints[name] = d
    out["joints"] = joints
    checks["amplitude"] = ok_amp
    checks["phase"] = ok_ph
    final_err = float(np.max(np.abs(pos[-1] - q_nominal)))
    out["final_error_rad"] = final_err
    checks["at_rest_at_nominal"] = final_err <= th["max_final_error_rad"]
    out["pass"] = all(checks.values())
    return out


def run(args) -> int:
    from peel_ros.config import ConfigError
    from peel_ros.core.arm.kinematics import load_arm, nominal_q
    from peel_ros.core.arm.trajectory import LimitError, MotionPlan, Oscillation, make_chunk

    th = {k: getattr(args, k) for k in THRESHOLDS}
    arm = load_arm(args.arm_config)
    if args.duration_s < 2 * args.ramp_s + 1.0 / args.frequency_hz + 0.5:
        raise UserError(f"--duration-s {args.duration_s} too short for two ramps of {args.ramp_s} s and one period")
    try:
        osc = Oscillation.from_params(args.amplitude_deg, args.linear_amplitude_mm, args.frequency_hz, args.ramp_s,
                                      args.duration_s)
    except ConfigError as e:
        raise UserError(str(e)) from None

    import rclpy
    from rclpy.parameter import Parameter
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectory

    from peel_ros.nodes import common as c
    from peel_ros.nodes.trajectory_generator import TRAJ_TOPIC

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("peel_conformance", context=ctx)
    ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    rec = {"stamps": [], "recv": [], "pos": [], "vel": [], "bad": 0, "bad_reason": "", "clock": []}

    def on_clock(msg, info):
        rec["clock"].append((info["received_timestamp"], c.stamp_to_ns(msg.clock)))

    def on_js(msg, info):
        try:
            q, v, _ = c.joint_state_arrays(msg)
        except c.InvalidMessage as e:
            rec["bad"] += 1
            rec["bad_reason"] = str(e)
            return
        rec["stamps"].append(c.stamp_to_ns(msg.header.stamp) * 1e-9)
        rec["recv"].append(info["received_timestamp"])   # system time of arrival (RMW), ns
        rec["pos"].append(q)
        rec["vel"].append(v if v is not None else np.full(4, np.nan))

    def spin_wall(seconds, until=None):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if until is not None and until():
                return True
            ex.spin_once(timeout_sec=0.005)
        return until() if until is not None else True

    try:
        # 2 s of history at 500 Hz: a moment of lag in this process must not look like a gap in the driver's stream
        node.create_subscription(JointState, "/joint_states", on_js, 1000)
        pub = node.create_publisher(JointTrajectory, TRAJ_TOPIC, 10)
        ok = spin_wall(args.timeout_s, lambda: len(rec["pos"]) >= 5 and pub.get_subscription_count() > 0)
        if not ok:
            what = "/joint_states" if len(rec["pos"]) < 5 else f"a subscriber on {TRAJ_TOPIC}"
            raise UserError(f"no {what} within {args.timeout_s} s (is the driver running with ROS_DOMAIN_ID="
                            f"{os.environ.get('ROS_DOMAIN_ID', '0')}?)"
                            + (f"; {rec['bad']} invalid /joint_states: {rec['bad_reason']}" if rec["bad"] else ""))
        # the driver's publishers are discovered by now: a /clock among them means simulated time
        use_sim = args.sim_time == "on" or (args.sim_time == "auto" and node.count_publishers("/clock") > 0)
        if use_sim:
            node.set_parameters([Parameter("use_sim_time", value=True)])
            from rosgraph_msgs.msg import Clock
            node.create_subscription(Clock, "/clock", on_clock, 50)
            n0 = len(rec["pos"])
            if not spin_wall(args.timeout_s, lambda: node.get_clock().now().nanoseconds > 0
                             and len(rec["pos"]) > n0 + 5):
                raise UserError(f"no /clock within {args.timeout_s} s")
        q0 = np.asarray(rec["pos"][-1])
        dist = float(np.max(np.abs(q0 - nominal_q(arm))))
        if dist > args.max_move_rad:
            raise UserError(f"the arm is {dist:.3f} rad from the nominal pose (> --max-move-rad "
                            f"{args.max_move_rad}); bring it closer first")
        plan = MotionPlan(arm, q_rest=q0)
        try:
            osc_t0 = plan.start(0.0, osc, q_current=q0)
        except LimitError as e:
            raise UserError(str(e)) from None
        origin_ns = node.get_clock().now().nanoseconds
        t_end = plan.t_end
        for k in ("stamps", "recv", "pos", "vel", "clock"):
            rec[k].clear()
        n_bad0 = rec["bad"]
        chunks = 0
        next_chunk = 0.0
        progress = None
        try:
            from tqdm import tqdm
            progress = tqdm(total=round(t_end + 0.5, 1), unit="s", desc="conformance", file=sys.stderr,
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} s of motion "
                                       "[{elapsed}<{remaining}]",
                            disable=args.json and not sys.stderr.isatty())
        except ImportError:  # pragma: no cover
            pass
        last_p = 0.0
        wall_limit = time.monotonic() + 20 * (t_end + 1.0) + 30
        while True:
            t = (node.get_clock().now().nanoseconds - origin_ns) * 1e-9
            if t >= next_chunk and t < t_end:
                ch = make_chunk(plan, t, 0.3)
                if ch is not None:
                    pub.publish(c.chunk_to_msg(ch, origin_ns + int(round(ch.start_s * 1e9))))
                    chunks += 1
                next_chunk = t + 0.1
            if progress is not None and t - last_p >= 0.1:
                progress.update(round(min(t, t_end + 0.5) - last_p, 3))
                last_p = t
            if t >= t_end + 0.5:
                break
            if time.monotonic() > wall_limit:
                raise UserError("the clock advanced too slowly (is /clock still published?)")
            ex.spin_once(timeout_sec=0.002)
        if progress is not None:
            progress.close()
        window = (osc_t0 + osc.ramp_s + 0.25, osc_t0 + osc.duration_s - osc.ramp_s - 0.25)
        recv = np.asarray(rec["recv"], float)
        if use_sim:  # arrival system time -> simulated time through the /clock arrivals
            recv = arrivals_on_clock(recv, rec["clock"])
        report = analyse(origin_ns * 1e-9, osc, plan, rec["stamps"], recv * 1e-9, rec["pos"], rec["vel"], window,
                         nominal_q(arm), th)
        report["invalid_joint_states"] = rec["bad"] - n_bad0
        report["checks"]["no_invalid_messages"] = report["invalid_joint_states"] == 0
        report["pass"] = all(report["checks"].values())
        report["motion"] = {"amplitude_deg": args.amplitude_deg, "linear_amplitude_mm": args.linear_amplitude_mm,
                            "frequency_hz": args.frequency_hz, "ramp_s": args.ramp_s, "duration_s": args.duration_s,
                            "sim_time": use_sim, "chunks_sent": chunks, "initial_distance_rad": dist}
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)

    if args.json:
        emit_json(report)
    else:
        print_report(report)
    return 0 if report["pass"] else 1


def print_report(r: dict) -> None:
    js, lat, th = r["joint_states"], r["latency_ms"], r["thresholds"]
    print(f"/joint_states: {js['count']} msgs, {js['rate_hz']:.1f} Hz (>= {th['min_rate_hz']:g}), jitter "
          f"{js['jitter_ms']:.3f} ms (<= {th['max_jitter_ms']:g}), max gap {js['max_gap_ms']:.2f} ms "
          f"(<= {th['max_gap_ms']:g}), invalid {r['invalid_joint_states']}")
    print(f"stamp latency: median {lat['median']:.2f} ms, p95 {lat['p95']:.2f} ms (<= {th['max_latency_ms']:g})")
    print(f"{'joint':8s} {'cmd amp':>10s} {'meas amp':>10s} {'amp err':>8s} {'phase':>8s} {'delay':>8s} {'rms err':>10s}")
    for name, d in r["joints"].items():
        if d["amplitude_error"] is None:
            print(f"{name:8s} {d['commanded_amplitude_rad']:10.2e} {d['measured_amplitude_rad']:10.2e}   (not moved)")
            continue
        print(f"{name:8s} {d['commanded_amplitude_rad']:10.2e} {d['measured_amplitude_rad']:10.2e} "
              f"{d['amplitude_error'] * 100:7.2f}% {d['phase_error_deg']:7.2f}° {d['delay_ms']:6.2f}ms "
              f"{d['rms_tracking_error_rad']:10.2e}")
    print(f"final distance to the nominal pose: {r['final_error_rad']:.2e} rad (<= {th['max_final_error_rad']:g})")
    failed = [k for k, v in r["checks"].items() if not v]
    print("PASS" if r["pass"] else f"FAIL: {', '.join(failed)}")
