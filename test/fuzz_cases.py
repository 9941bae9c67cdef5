"""Property-based fuzzing of every subscriber of the nodes: generated malformed / hostile messages interleaved
with good ones, sent to the installed executables over DDS (test/ros_harness.py), with the checks
``test/test_fuzz_property.py`` asserts and ``bench/bench_fuzz.py`` prints.

Generation: a seeded numpy generator draws, per message, a good base message and (with probability
``p_bad``) one to three mutation operators from a wide list (non-finite values, wrong / duplicated / missing /
extra joint names, huge arrays, size mismatches, stamps far in the past / future / negative / not normalised,
non-increasing times, encodings and layouts that disagree, intrinsics that cannot be a camera). Whether a
message is good or bad is decided by construction (a mutation always breaks a rule the node documents), not
by asking the node; shrinking is not attempted, the failing message's kind is reported instead.

Delivery (so that "refused == bad sent" is meaningful): publishers and the nodes' subscriptions are RELIABLE
KEEP_LAST; messages go out in batches smaller than the subscription's depth (and the node's internal queue),
and before the next batch the sender waits until the node's /diagnostics counters account for every message
sent so far (lockstep per batch). So no sample can be overwritten in a history, and a missing count would
show as a timeout naming the subscriber.

Subscribers covered: sim_robot's /joint_trajectory_controller/joint_trajectory, trajectory_generator's
/joint_states, vision's /camera/image_raw and /camera/camera_info, and the /clock subscription rclpy's
TimeSource makes in nodes with use_sim_time (BEST_EFFORT depth 1, fixed by rclpy: checked for survival and
for the refused-by-exception count, which rclpy cannot report otherwise).
"""
from __future__ import annotations

import math
import time
from collections import Counter

import numpy as np

from peel_ros.core.arm.kinematics import JOINT_NAMES, load_arm, nominal_q

ARM = load_arm()
Q0 = nominal_q(ARM)
LOWER, UPPER = np.asarray(ARM.lower, float), np.asarray(ARM.upper, float)
VMAX = np.asarray(ARM.velocity_limits, float)
NONFINITE = (float("nan"), float("inf"), float("-inf"))
TRAJ_TOPIC = "/joint_trajectory_controller/joint_trajectory"


def _time(ns: int):
    from builtin_interfaces.msg import Time

    ns = int(ns)
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _dur(s: float):
    from builtin_interfaces.msg import Duration

    ns = int(round(s * 1e9))
    return Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _rand_name(rng) -> str:
    pool = ["joint0", "joint5", "Joint1", "joint1 ", "", "j1", "joint_1", "ä", "x" * 300, "joint11"]
    return pool[int(rng.integers(len(pool)))]


def _all_finite(values) -> bool:
    a = np.asarray(list(values), float)
    return bool(np.all(np.isfinite(a)))


class Diag:
    """Latest value of every key of every /diagnostics status, by status name (and every non-finite seen)."""

    def __init__(self, h):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.qos import QoSProfile

        self.latest: dict[str, dict[str, str]] = {}
        self.nonfinite: list[tuple[str, str, str]] = []
        h.node.create_subscription(DiagnosticArray, "/diagnostics", self._cb, QoSProfile(depth=200))

    def _cb(self, arr) -> None:
        for st in arr.status:
            d = {kv.key: kv.value for kv in st.values}
            for k, v in d.items():
                if v.strip().lower() in ("nan", "inf", "-inf", "+inf"):
                    self.nonfinite.append((st.name, k, v))
            self.latest[st.name] = d

    def value(self, status: str, key: str, default=0):
        v = self.latest.get(status, {}).get(key)
        return default if v is None else v

    def count(self, status: str, key: str) -> int:
        return int(float(self.value(status, key, 0)))


def _wait(h, pred, timeout, what, procs) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return
        h.executor.spin_once(timeout_sec=0.01)
    if pred():
        return
    logs = "\n".join(f"--- {p.name} (alive={p.alive()}):\n{p.output()[-3000:]}" for p in procs)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}\n{logs}")


# ==== sim_robot: trajectory input =============================================================================

def _good_trajectory(rng, now_s: float, q_from: np.ndarray):
    """A trajectory the JTC accepts: names in any order, increasing times, within limits, ends in the future."""
    m = int(rng.choice([1, 2, 5, 20, 60])) if rng.random() > 0.03 else 3000  # sometimes huge but valid
    target = Q0.copy()
    target[[0, 1, 3]] += rng.uniform(-0.15, 0.15, 3)
    target[2] = -(target[0] + target[1])
    t_end = rng.uniform(0.5, 1.2)
    tfs = np.linspace(t_end / m, t_end, m)
    u = (tfs / t_end)[:, None]
    s = u * u * (3 - 2 * u)
    q = q_from[None, :] + s * (target - q_from)[None, :]
    with_vel = rng.random() < 0.5
    v = (6 * u * (1 - u)) * (target - q_from)[None, :] / t_end if with_vel else None
    with_acc = with_vel and rng.random() < 0.5
    a = ((6 - 12 * u) * (target - q_from)[None, :] / t_end ** 2) if with_acc else None
    # stamped: a little ahead of now_s (the sender's view of the sim time lags the simulation, never leads it;
    # a lag below 0.5 s keeps this within the JTC's +-1 s and the end in the future)
    stamp_ns = 0 if rng.random() < 0.5 else int(round((now_s + rng.uniform(0.0, 0.3)) * 1e9))
    perm = rng.permutation(4)  # any joint order is valid (the JTC maps by name)
    col = lambda x: None if x is None else x[:, perm]
    return {"names": [JOINT_NAMES[i] for i in perm], "tfs": tfs, "q": q[:, perm], "v": col(v), "a": col(a),
            "stamp_ns": stamp_ns, "tfs_raw": None, "stamp_raw": None}, target


TRAJ_MUTATIONS = ("nan_position", "nan_velocity", "nan_acceleration", "wrong_name", "duplicate_name",
                  "missing_joint", "extra_joint", "empty_names", "no_points", "short_point", "huge_point",
                  "non_increasing_time", "negative_time", "bad_nanosec_time", "bad_nanosec_stamp",
                  "stamp_far_past", "stamp_far_future", "stamp_negative", "beyond_position_limit",
                  "beyond_velocity_limit", "velocities_on_some_points", "accelerations_without_velocities",
                  "ends_in_the_past", "ragged_velocities")


def _mutate_trajectory(rng, t: dict, kind: str, now_s: float) -> None:
    m, n = t["q"].shape
    point_kinds = ("nan_position", "nan_velocity", "nan_acceleration", "short_point", "huge_point",
                   "non_increasing_time", "negative_time", "bad_nanosec_time", "beyond_position_limit",
                   "beyond_velocity_limit", "velocities_on_some_points", "accelerations_without_velocities",
                   "ragged_velocities", "missing_joint", "extra_joint", "ends_in_the_past")
    if (m == 0 or n == 0) and kind in point_kinds:
        return  # already bad (no points / no joints)
    if not t["names"] and kind in ("wrong_name", "duplicate_name"):
        return
    k = int(rng.integers(max(m, 1)))
    j = int(rng.integers(max(n, 1)))
    nm = t["names"][j] if j < len(t["names"]) else ""
    jl = JOINT_NAMES.index(nm) if nm in JOINT_NAMES else 0  # the limits of the joint in column j
    if kind == "nan_position":
        t["q"] = t["q"].copy()
        t["q"][k, j] = rng.choice(NONFINITE)
    elif kind == "nan_velocity":
        t["v"] = np.zeros_like(t["q"]) if t["v"] is None else t["v"].copy()
        t["v"][k, j] = rng.choice(NONFINITE)
    elif kind == "nan_acceleration":
        t["v"] = np.zeros_like(t["q"]) if t["v"] is None else t["v"]
        t["a"] = np.zeros_like(t["q"]) if t["a"] is None else t["a"].copy()
        t["a"][k, j] = rng.choice(NONFINITE)
    elif kind == "wrong_name":
        t["names"] = list(t["names"])
        present = [i for i, nm in enumerate(t["names"]) if nm in JOINT_NAMES] or [0]
        t["names"][int(rng.choice(present))] = _rand_name(rng)
    elif kind == "duplicate_name":
        t["names"] = list(t["names"])
        j = j % len(t["names"])
        if len(t["names"]) == 1:
            t["names"].append(t["names"][0])
        else:
            t["names"][j] = t["names"][(j + 1) % len(t["names"])]
    elif kind == "missing_joint":
        present = [i for i, nm in enumerate(t["names"]) if nm in JOINT_NAMES]
        if len(present) < 4:
            return  # already lacks one
        j = int(rng.choice(present))
        keep = [i for i in range(n) if i != j]
        t["names"] = [t["names"][i] for i in keep]
        t["q"] = t["q"][:, keep]
        t["v"] = None if t["v"] is None else t["v"][:, keep]
        t["a"] = None if t["a"] is None else t["a"][:, keep]
    elif kind == "extra_joint":
        t["names"] = list(t["names"]) + ["joint5"]
        pad = lambda x: None if x is None else np.hstack([x, np.zeros((m, 1))])
        t["q"], t["v"], t["a"] = pad(t["q"]), pad(t["v"]), pad(t["a"])
    elif kind == "empty_names":
        t["names"] = []
    elif kind == "no_points":
        t["q"] = t["q"][:0]
        t["tfs"] = t["tfs"][:0]
        t["v"] = None if t["v"] is None else t["v"][:0]
        t["a"] = None if t["a"] is None else t["a"][:0]
    elif kind == "short_point":
        t["ragged"] = (k, int(rng.choice([0, 1, 3, 5, 8])))
    elif kind == "huge_point":
        t["ragged"] = (k, int(rng.integers(10_000, 50_000)))
    elif kind == "non_increasing_time":
        tfs = t["tfs"].copy()
        if m == 1:
            t["tfs"] = np.array([tfs[0], tfs[0]])
            t["q"] = np.vstack([t["q"], t["q"]])
            t["v"] = None if t["v"] is None else np.vstack([t["v"], t["v"]])
            t["a"] = None if t["a"] is None else np.vstack([t["a"], t["a"]])
        else:
            i = int(rng.integers(m - 1))
            tfs[i + 1] = tfs[i] - rng.choice([0.0, 1e-3, 0.1])
            t["tfs"] = tfs
    elif kind == "negative_time":
        t["tfs_raw"] = (k, int(rng.integers(-1000, 0)), int(rng.integers(0, 10**9)))
    elif kind == "bad_nanosec_time":
        t["tfs_raw"] = (k, 0, int(rng.integers(10**9, 2**32)))
    elif kind == "bad_nanosec_stamp":
        t["stamp_raw"] = (int(now_s), int(rng.integers(10**9, 2**32)))
    elif kind == "stamp_far_past":
        t["stamp_ns"] = int(max(now_s - rng.uniform(3.0, 1e6), 1e-3) * 1e9) if now_s > 3.001 else None
        if t["stamp_ns"] is None:  # sim time too small for a positive far-past stamp: go negative instead
            t["stamp_raw"] = (-int(rng.integers(1, 2**31 - 1)), 0)
    elif kind == "stamp_far_future":
        t["stamp_ns"] = int((now_s + rng.uniform(3.0, 1e8)) * 1e9)
    elif kind == "stamp_negative":
        t["stamp_raw"] = (-int(rng.integers(1, 2**31 - 1)), int(rng.integers(0, 10**9)))
    elif kind == "beyond_position_limit":
        t["q"] = t["q"].copy()
        if rng.random() < 0.5:
            t["q"][k, j] = UPPER[jl] + rng.uniform(0.01, 100.0)
        else:
            t["q"][k, j] = LOWER[jl] - rng.uniform(0.01, 100.0)
    elif kind == "beyond_velocity_limit":
        t["v"] = np.zeros_like(t["q"]) if t["v"] is None else t["v"].copy()
        t["v"][k, j] = float(rng.choice([-1, 1])) * VMAX[jl] * rng.uniform(1.01, 1e6)
    elif kind == "velocities_on_some_points":
        if m == 1:
            t["tfs"] = np.array([t["tfs"][0], t["tfs"][0] + 0.1])
            t["q"] = np.vstack([t["q"], t["q"]])
            t["a"] = None
            m = 2
        t["v"] = np.zeros((m, t["q"].shape[1]))
        t["v_missing"] = int(rng.integers(m))
        t["a"] = None
    elif kind == "accelerations_without_velocities":
        t["a"] = np.zeros_like(t["q"])
        t["v"] = None
    elif kind == "ends_in_the_past":
        t["stamp_ns"] = int(round((now_s - 0.9) * 1e9)) if now_s > 1.0 else None
        if t["stamp_ns"] is None:
            t["stamp_raw"] = (-5, 0)
        t["tfs"] = np.linspace(0.01, 0.1, m) if m > 1 else np.array([0.1])
    elif kind == "ragged_velocities":
        t["v"] = np.zeros_like(t["q"]) if t["v"] is None else t["v"].copy()
        t["v_ragged"] = (k, int(rng.choice([1, 3, 5, 7])))
    else:
        raise ValueError(kind)


def _trajectory_msg(t: dict):
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = JointTrajectory()
    if t.get("stamp_raw") is not None:
        msg.header.stamp.sec, msg.header.stamp.nanosec = t["stamp_raw"]
    else:
        msg.header.stamp = _time(t["stamp_ns"])
    msg.joint_names = list(t["names"])
    pts = []
    for k in range(len(t["q"])):
        p = JointTrajectoryPoint()
        p.positions = [float(x) for x in t["q"][k]]
        if t["v"] is not None and t.get("v_missing") != k:
            p.velocities = [float(x) for x in t["v"][k]]
        if t["a"] is not None:
            p.accelerations = [float(x) for x in t["a"][k]]
        if k < len(t["tfs"]):
            p.time_from_start = _dur(float(t["tfs"][k]))
        pts.append(p)
    n_names = len(t["names"])
    if t.get("ragged") and pts:
        k, size = t["ragged"]
        k %= len(pts)
        pts[k].positions = [0.1] * (size if size != n_names else size + 1)
    if t.get("v_ragged") and pts:
        k, size = t["v_ragged"]
        k %= len(pts)
        pts[k].velocities = [0.0] * (size if size != n_names else size + 1)
    if t.get("tfs_raw") and pts:
        k, sec, ns = t["tfs_raw"]
        k %= len(pts)
        pts[k].time_from_start.sec, pts[k].time_from_start.nanosec = sec, ns
    msg.points = pts
    return msg


def trajectory_case(rng, now_s: float, q_from: np.ndarray, p_bad: float):
    """(kind, good, msg, target if good)."""
    t, target = _good_trajectory(rng, now_s, q_from)
    if rng.random() >= p_bad:
        return "good", True, _trajectory_msg(t), target
    kinds = list(rng.choice(TRAJ_MUTATIONS, size=int(rng.choice([1, 1, 1, 2, 3])), replace=False))
    for kind in kinds:
        _mutate_trajectory(rng, t, kind, now_s)
    return "+".join(kinds), False, _trajectory_msg(t), None


def fuzz_sim_robot(h, n: int, seed: int, p_bad: float = 0.7, batch: int = 6, timeout_s: float = 60.0) -> dict:
    """Fuzz sim_robot's trajectory input with n messages; returns the figures (see module doc)."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectory

    rng = np.random.default_rng(seed)
    # Stamps are absolute: a message delayed on the way (a starved executor on a loaded machine: > 1 s seen at
    # a load of 20 on 2 cores) is stale on arrival and rightly refused. At real_time_factor 0.25 a wall-time
    # delay costs a quarter of it in sim time, so "good when sent" stays good on arrival; /joint_states at
    # 100 Hz keep the sender's view of the sim time fresh.
    proc = h.launch("sim_robot", params={"object": "none", "camera_enable": False, "real_time_factor": 0.25,
                                         "diagnostics_period_s": 0.05, "joint_state_rate_hz": 100.0})
    js = []
    nonfinite = Counter()

    def on_js(m):
        js.append(m)
        if not (_all_finite(m.position) and _all_finite(m.velocity) and _all_finite(m.effort)):
            nonfinite["/joint_states"] += 1

    h.node.create_subscription(JointState, "/joint_states", on_js, QoSProfile(depth=500))
    diag = Diag(h)
    pub = h.publisher(JointTrajectory, TRAJ_TOPIC, QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE))
    _wait(h, lambda: len(js) > 10 and pub.get_subscription_count() > 0, 120.0, "sim_robot up", [proc])
    status = "sim_robot: trajectory input"
    _wait(h, lambda: status in diag.latest, 20.0, "sim_robot diagnostics", [proc])
    acc0, rej0 = diag.count(status, "accepted"), diag.count(status, "rejected")
    now = lambda: js[-1].header.stamp.sec + js[-1].header.stamp.nanosec * 1e-9
    sent = Counter()
    kinds = Counter()
    q_cmd = np.array(js[-1].position)
    mismatches = []  # batches where the node's accepted count moved differently from the good ones sent
    t0 = time.monotonic()
    i = 0
    while i < n:
        batch_msgs = []
        for _ in range(min(batch, n - i)):
            kind, good, msg, target = trajectory_case(rng, now(), q_cmd, p_bad)
            pub.publish(msg)
            sent["good" if good else "bad"] += 1
            for k in kind.split("+"):
                kinds[k] += 1
            st = msg.header.stamp
            batch_msgs.append((kind, good, st.sec + st.nanosec * 1e-9 - now() if st.sec or st.nanosec else 0.0))
            i += 1
        want = (acc0 + sent["good"], rej0 + sent["bad"])
        _wait(h, lambda: diag.count(status, "accepted") + diag.count(status, "rejected") >= sum(want), timeout_s,
              f"sim_robot to account for {i} trajectories", [proc])
        if diag.count(status, "accepted") != want[0] and len(mismatches) < 5:
            mismatches.append({"batch": batch_msgs, "last_rejection": diag.value(status, "last_rejection", ""),
                               "accepted": diag.count(status, "accepted") - acc0, "good_sent": sent["good"]})
        q_cmd = np.array(js[-1].position)
    t_send = time.monotonic() - t0
    # a final good trajectory must be followed to its end
    t, target = _good_trajectory(np.random.default_rng(seed + 1), now(), np.array(js[-1].position))
    t["stamp_ns"], t["v"], t["a"] = 0, None, None
    pub.publish(_trajectory_msg(t))
    sent["good"] += 1
    t_goal = now() + float(t["tfs"][-1]) + 0.3
    _wait(h, lambda: now() >= t_goal, 30.0, "final trajectory to end", [proc])
    q_end = np.array(js[-1].position)
    followed_err = float(np.max(np.abs(q_end[[0, 1, 3]] - target[[0, 1, 3]])))
    _wait(h, lambda: diag.count(status, "accepted") + diag.count(status, "rejected") >= acc0 + rej0 + sum(sent.values()),
          10.0, "final count", [proc])
    return {"subscriber": "sim_robot " + TRAJ_TOPIC, "sent": sum(sent.values()), "bad_sent": sent["bad"],
            "good_sent": sent["good"], "refused": diag.count(status, "rejected") - rej0,
            "accepted": diag.count(status, "accepted") - acc0, "alive": proc.alive(),
            "nonfinite_outputs": sum(nonfinite.values()) + len(diag.nonfinite),
            "nonfinite_detail": dict(nonfinite) | {f"diag {a}/{b}": c for a, b, c in diag.nonfinite},
            "good_served": followed_err < 2e-3, "final_target_error_rad": followed_err,
            "last_rejection": diag.value(status, "last_rejection", ""), "mismatches": mismatches,
            "callback_errors": 0, "send_s": t_send, "kinds": dict(kinds), "proc": proc}


# ==== trajectory_generator: /joint_states =====================================================================

JS_MUTATIONS = ("nan_position", "nan_velocity", "nan_effort", "duplicate_name", "missing_joint", "wrong_name",
                "position_size", "velocity_size", "effort_size", "huge_mismatch", "empty", "bad_nanosec",
                "stamp_far_past", "stamp_far_future", "stamp_negative", "stamp_not_after_previous")


class JointStateGen:
    """Good and mutated sensor_msgs/JointState; keeps the last good stamp (the node's ordering rule)."""

    def __init__(self, rng):
        self.rng = rng
        self.last_good_ns = 0

    def good(self, now_ns: int) -> dict:
        rng = self.rng
        names = list(JOINT_NAMES)
        if rng.random() < 0.3:
            extra = int(rng.choice([1, 2, 3, 2000])) if rng.random() > 0.02 else 20000
            names += [f"other_joint_{k}" for k in range(extra)]  # a driver may publish more joints
        order = rng.permutation(len(names)) if len(names) < 50 else np.arange(len(names))
        names = [names[i] for i in order]
        m = len(names)
        pos = rng.uniform(-3, 3, m)
        vel = rng.uniform(-3, 3, m) if rng.random() < 0.7 else None
        eff = rng.uniform(-50, 50, m) if rng.random() < 0.5 else None
        stamp = 0 if rng.random() < 0.1 else max(now_ns, self.last_good_ns + 1)
        return {"names": names, "pos": pos, "vel": vel, "eff": eff, "stamp_ns": stamp, "stamp_raw": None,
                "q": np.array([pos[names.index(j)] for j in JOINT_NAMES])}

    def mutate(self, d: dict, kind: str, now_ns: int) -> None:
        rng = self.rng
        m = len(d["names"])
        idx = [i for i, nm in enumerate(d["names"]) if nm in JOINT_NAMES]
        if not idx and kind in ("nan_position", "nan_velocity", "nan_effort", "duplicate_name", "missing_joint",
                                "wrong_name"):
            return  # already bad: no joint of ours left
        j = int(rng.choice(idx)) if idx else 0
        if kind in ("nan_position", "nan_velocity", "nan_effort"):
            key = {"nan_position": "pos", "nan_velocity": "vel", "nan_effort": "eff"}[kind]
            a = np.zeros(m) if d[key] is None else np.asarray(d[key], float).copy()
            if len(a) == 0:
                a = np.zeros(1)
            a[j % len(a)] = rng.choice(NONFINITE)  # every value is checked, extra joints' too
            d[key] = a
        elif kind == "duplicate_name":
            d["names"] = list(d["names"])
            d["names"][int(rng.integers(m))] = JOINT_NAMES[int(rng.integers(4))]
            if len(set(d["names"])) == m:  # hit itself: force a duplicate
                d["names"][idx[0]] = JOINT_NAMES[1] if d["names"][idx[0]] != JOINT_NAMES[1] else JOINT_NAMES[2]
        elif kind == "missing_joint":
            keep = [i for i in range(m) if i != j]
            d["names"] = [d["names"][i] for i in keep]
            d["pos"] = d["pos"][keep] if len(d["pos"]) == m else d["pos"]
            d["vel"] = None if d["vel"] is None or len(d["vel"]) != m else d["vel"][keep]
            d["eff"] = None if d["eff"] is None or len(d["eff"]) != m else d["eff"][keep]
        elif kind == "wrong_name":
            d["names"] = list(d["names"])
            new = _rand_name(rng)
            d["names"][j] = new if new not in d["names"] else "joint9"
        elif kind in ("position_size", "velocity_size", "effort_size"):
            key = {"position_size": "pos", "velocity_size": "vel", "effort_size": "eff"}[kind]
            base = d[key] if d[key] is not None else np.zeros(m)
            d[key] = base[:-1] if rng.random() < 0.5 else np.append(base, 0.0)
        elif kind == "huge_mismatch":
            key = str(rng.choice(["pos", "vel", "eff"]))
            d[key] = np.zeros(int(rng.integers(20_000, 100_000)))
        elif kind == "empty":
            d["names"], d["pos"], d["vel"], d["eff"] = [], np.zeros(0), None, None
        elif kind == "bad_nanosec":
            d["stamp_raw"] = (now_ns // 10**9, int(rng.integers(10**9, 2**32)))
        elif kind == "stamp_far_past":
            d["stamp_ns"] = now_ns - int(rng.uniform(2.0, 1e6) * 1e9)
        elif kind == "stamp_far_future":
            d["stamp_ns"] = now_ns + int(rng.uniform(2.0, 1e8) * 1e9)
        elif kind == "stamp_negative":
            d["stamp_raw"] = (-int(rng.integers(1, 2**31 - 1)), int(rng.integers(0, 10**9)))
        elif kind == "stamp_not_after_previous":
            if self.last_good_ns:
                d["stamp_ns"] = self.last_good_ns - int(rng.choice([0, 1, 10**6, 2 * 10**8]))
            else:  # nothing accepted yet: a far-past stamp instead
                d["stamp_ns"] = now_ns - int(5e9)
        else:
            raise ValueError(kind)

    @staticmethod
    def msg(d: dict):
        from sensor_msgs.msg import JointState

        m = JointState()
        if d["stamp_raw"] is not None:
            m.header.stamp.sec, m.header.stamp.nanosec = d["stamp_raw"]
        else:
            m.header.stamp = _time(d["stamp_ns"]) if d["stamp_ns"] >= 0 else _neg_time(d["stamp_ns"])
        m.name = list(d["names"])
        m.position = d["pos"].tolist()
        if d["vel"] is not None:
            m.velocity = d["vel"].tolist()
        if d["eff"] is not None:
            m.effort = d["eff"].tolist()
        return m

    def case(self, now_ns: int, p_bad: float):
        d = self.good(now_ns)
        if self.rng.random() >= p_bad:
            if d["stamp_ns"]:
                self.last_good_ns = d["stamp_ns"]
            return "good", True, self.msg(d), d["q"]
        kinds = list(self.rng.choice(JS_MUTATIONS, size=int(self.rng.choice([1, 1, 1, 2])), replace=False))
        for kind in kinds:
            self.mutate(d, kind, now_ns)
        return "+".join(kinds), False, self.msg(d), None


def _neg_time(ns: int):
    from builtin_interfaces.msg import Time

    sec = math.floor(ns / 1e9)
    return Time(sec=max(int(sec), -2**31), nanosec=int(ns - sec * 10**9) % 10**9)


def fuzz_trajectory_generator(h, n: int, seed: int, p_bad: float = 0.7, batch: int = 20,
                              timeout_s: float = 60.0) -> dict:
    """Fuzz trajectory_generator's /joint_states; then ~/start must succeed from the last good position."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import JointState
    from std_srvs.srv import Trigger
    from trajectory_msgs.msg import JointTrajectory

    rng = np.random.default_rng(seed)
    gen = JointStateGen(rng)
    proc = h.launch("trajectory_generator", params={"use_sim_time": False, "require_joint_states": True,
                                                    "diagnostics_period_s": 0.05, "joint_states_timeout_s": 5.0})
    trajs = []
    nonfinite = Counter()

    def on_traj(m):
        trajs.append(m)
        for p in m.points:
            if not (_all_finite(p.positions) and _all_finite(p.velocities) and _all_finite(p.accelerations)):
                nonfinite[TRAJ_TOPIC] += 1

    h.node.create_subscription(JointTrajectory, TRAJ_TOPIC, on_traj, QoSProfile(depth=100))
    diag = Diag(h)
    pub = h.publisher(JointState, "/joint_states", QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE))
    status = "peel_ros: trajectory_generator"
    _wait(h, lambda: pub.get_subscription_count() > 0 and status in diag.latest, 60.0, "trajectory_generator up",
          [proc])
    acc0, rej0 = diag.count(status, "joint_states_accepted"), diag.count(status, "bad_joint_states")
    sent, kinds = Counter(), Counter()
    t0 = time.monotonic()
    i = 0
    while i < n:
        for _ in range(min(batch, n - i)):
            kind, good, msg, q = gen.case(h.now_ns(), p_bad)
            pub.publish(msg)
            sent["good" if good else "bad"] += 1
            for k in kind.split("+"):
                kinds[k] += 1
            i += 1
        want = sent["good"] + sent["bad"] + acc0 + rej0
        _wait(h, lambda: diag.count(status, "joint_states_accepted") + diag.count(status, "bad_joint_states") >= want,
              timeout_s, f"trajectory_generator to account for {i} joint states", [proc])
    t_send = time.monotonic() - t0
    # the last message good and recent, at a pose from which the paper's motion fits in the limits
    d = gen.good(h.now_ns())
    d["pos"] = np.array([Q0[JOINT_NAMES.index(nm)] if nm in JOINT_NAMES else 0.0 for nm in d["names"]])
    d["vel"] = None
    d["eff"] = None
    pub.publish(gen.msg(d))
    gen.last_good_ns = d["stamp_ns"] or gen.last_good_ns
    sent["good"] += 1
    want = sent["good"] + sent["bad"] + acc0 + rej0
    _wait(h, lambda: diag.count(status, "joint_states_accepted") + diag.count(status, "bad_joint_states") >= want,
          timeout_s, "the final joint state", [proc])
    r = h.call(Trigger, "/trajectory_generator/start", Trigger.Request(), timeout=15.0)
    _wait(h, lambda: len(trajs) >= 3, 10.0, "trajectories after ~/start", [proc])
    first = np.array(trajs[0].points[0].positions)
    names = list(trajs[0].joint_names)
    first = first[[names.index(j) for j in JOINT_NAMES]]
    h.call(Trigger, "/trajectory_generator/stop", Trigger.Request(), timeout=15.0)
    return {"subscriber": "trajectory_generator /joint_states", "sent": sum(sent.values()),
            "bad_sent": sent["bad"], "good_sent": sent["good"],
            "refused": diag.count(status, "bad_joint_states") - rej0,
            "accepted": diag.count(status, "joint_states_accepted") - acc0, "alive": proc.alive(),
            "nonfinite_outputs": sum(nonfinite.values()) + len(diag.nonfinite),
            "nonfinite_detail": dict(nonfinite) | {f"diag {a}/{b}": c for a, b, c in diag.nonfinite},
            "good_served": bool(r.success) and float(np.max(np.abs(first - Q0))) < 0.05,
            "start_message": r.message, "callback_errors": diag.count(status, "callback_errors"),
            "send_s": t_send, "kinds": dict(kinds), "proc": proc}


# ==== vision: /camera/image_raw and /camera/camera_info =======================================================

IMG_MUTATIONS = ("encoding", "zero_size", "step_too_small", "data_short", "data_long", "swapped_size",
                 "other_size", "huge_declared", "bad_nanosec", "channels_mismatch")
INFO_MUTATIONS = ("nan_k", "focal_nonpositive", "k22", "principal_outside", "nan_d", "d_size", "d_model",
                  "zero_size", "huge_size", "skew_lower", "bad_nanosec", "k_size")


def render_frames(n: int = 8):
    """n rendered 320x240 frames of the synthetic motion (sim.scene) and the camera they were rendered with."""
    from peel_ros.core.vision import load_camera
    from peel_ros.core.vision.synthetic import SyntheticMotion
    from peel_ros.sim.scene import render_run

    cam = load_camera()
    motion = SyntheticMotion(amplitude_deg=16, omega_b_deg_s=300, yaw0_deg=30)
    sharp, _ = render_run(motion, cam, np.arange(n) / 60.0)
    return cam, [np.ascontiguousarray(f) for f in sharp]


def info_msg(cam, width=None, height=None, scale: float = 1.0):
    from sensor_msgs.msg import CameraInfo

    ci = cam.camera_info()
    m = CameraInfo()
    m.width, m.height = int(width or ci["width"]), int(height or ci["height"])
    k = np.asarray(ci["k"], float).copy()
    k[[0, 2, 4, 5]] *= scale
    m.k = k.tolist()
    m.d, m.r, m.p = list(ci["d"]), list(ci["r"]), list(ci["p"])
    m.distortion_model = ci["distortion_model"] or "plumb_bob"
    m.header.frame_id = ci["frame_id"]
    return m


def image_msg(arr, stamp_ns: int, encoding="rgb8", pad: int = 0):
    from sensor_msgs.msg import Image

    m = Image()
    m.header.stamp = _time(stamp_ns)
    m.header.frame_id = "camera_optical"
    m.height, m.width = arr.shape[:2]
    c = arr.shape[2] if arr.ndim == 3 else 1
    m.encoding = encoding
    m.step = arr.shape[1] * c + pad
    rows = arr.reshape(arr.shape[0], -1)
    if pad:
        rows = np.hstack([rows, np.zeros((rows.shape[0], pad), np.uint8)])
    m.data = np.ascontiguousarray(rows).tobytes()
    return m


class VisionGen:
    def __init__(self, rng, cam, frames):
        self.rng, self.cam, self.frames = rng, cam, frames
        self.t_ns = 100 * 10**9
        self.k = 0

    def good_image(self):
        """(kind, msg): a rendered frame (rgb8, bgr8 or mono8, with or without row padding); the stamp
        advances by a frame, or (hostile but accepted: the estimator resets its track) jumps around."""
        rng = self.rng
        f = self.frames[self.k % len(self.frames)]
        self.k += 1
        r = rng.random()
        kind = "good"
        if r < 0.1:
            stamp = self.t_ns - int(rng.uniform(0, 1e3) * 1e9)           # back in time (non-monotonic)
            kind = "good_stamp_backwards"
        elif r < 0.15:
            stamp = self.t_ns + int(rng.uniform(10, 1e6) * 1e9)           # far future
            kind = "good_stamp_jump"
        else:
            self.t_ns += int(1e9 / 60)
            stamp = self.t_ns
        stamp = max(stamp, 0)
        enc = str(rng.choice(["rgb8", "rgb8", "bgr8", "mono8"]))
        arr = f if enc == "rgb8" else (f[:, :, ::-1].copy() if enc == "bgr8" else f.mean(axis=2).astype(np.uint8))
        pad = int(rng.choice([0, 0, 0, 1, 7, 64]))
        return kind, image_msg(arr, stamp, enc, pad)

    def bad_image(self):
        rng = self.rng
        kind = str(rng.choice(IMG_MUTATIONS))
        _, m = self.good_image()
        h, w = m.height, m.width
        c = {"rgb8": 3, "bgr8": 3, "mono8": 1}[m.encoding]
        if kind == "encoding":
            m.encoding = str(rng.choice(["rgba8", "16UC1", "", "yuv422", "RGB8", "bayer_rggb8", "jpeg", "x" * 100]))
        elif kind == "zero_size":
            if rng.random() < 0.5:
                m.height = 0
            else:
                m.width = 0
        elif kind == "step_too_small":
            m.step = int(rng.integers(0, w * c))
        elif kind == "data_short":
            m.data = bytes(m.data)[: int(rng.integers(0, len(m.data)))]
        elif kind == "data_long":
            m.data = bytes(m.data) + bytes(int(rng.integers(1, 5000)))
        elif kind == "swapped_size":  # layout consistent, size not the camera's
            m.height, m.width = w, h
            m.step = h * c
            m.data = bytes(m.data)[: w * h * c] if len(m.data) >= w * h * c else bytes(w * h * c)
        elif kind == "other_size":
            f = self.frames[0][: int(rng.integers(16, 200)), : int(rng.integers(16, 300))]
            m2 = image_msg(np.ascontiguousarray(f), self.t_ns, "rgb8")
            m2.header.stamp = m.header.stamp
            m = m2
        elif kind == "huge_declared":
            m.height, m.width = int(rng.integers(10**4, 2**31 - 1)), int(rng.integers(10**4, 10**8))
            m.step = m.width * c
        elif kind == "bad_nanosec":
            m.header.stamp.nanosec = int(rng.integers(10**9, 2**32))
        elif kind == "channels_mismatch":  # one channel of data declared three (rows too short)
            m.encoding = "rgb8"
            m.step = w * 3
            m.data = bytes(w * h)
        return kind, m

    def good_info(self):
        return "good_info", info_msg(self.cam)

    def bad_info(self):
        rng = self.rng
        kind = str(rng.choice(INFO_MUTATIONS))
        m = info_msg(self.cam)
        k = list(m.k)
        if kind == "nan_k":
            k[int(rng.choice([0, 2, 4, 5]))] = float(rng.choice(NONFINITE))
        elif kind == "focal_nonpositive":
            k[int(rng.choice([0, 4]))] = -float(rng.uniform(0, 1000))
        elif kind == "k22":
            k[8] = float(rng.choice([0.0, 2.0, -1.0]))
        elif kind == "principal_outside":
            if rng.random() < 0.5:
                k[2] = float(rng.choice([-1.0, m.width + rng.uniform(0, 1e4)]))
            else:
                k[5] = float(rng.choice([-5.0, m.height + rng.uniform(0, 1e4)]))
        elif kind == "nan_d":
            m.d = [0.0, 0.0, float(rng.choice(NONFINITE)), 0.0, 0.0]
        elif kind == "d_size":
            m.distortion_model = "plumb_bob"
            m.d = [0.01] * int(rng.choice([1, 2, 3, 4, 6, 8, 14, 1000]))
        elif kind == "d_model":
            m.distortion_model = str(rng.choice(["fisheye_x", "", "equidistant"]))
            m.d = [0.01, 0.0, 0.0, 0.0]
        elif kind == "zero_size":
            m.width = 0
        elif kind == "huge_size":
            m.width, m.height = int(rng.integers(20000, 2**31 - 1)), int(rng.integers(20000, 2**31 - 1))
        elif kind == "skew_lower":
            k[3] = float(rng.uniform(1, 100))
        elif kind == "bad_nanosec":
            m.header.stamp.nanosec = int(rng.integers(10**9, 2**32))
        if kind == "k_size":
            # k is a fixed 9-array in the IDL: rclpy refuses anything else before it is sent, so the hostile
            # shape reaches the node as a degenerate matrix instead
            k = [0.0] * 9
        m.k = k
        return kind, m


def fuzz_vision(h, n_images: int, n_infos: int, seed: int, p_bad: float = 0.6, batch: int = 10,
                timeout_s: float = 60.0, frames=None) -> dict:
    """Fuzz vision's image and camera_info subscriptions (n_images + n_infos messages, interleaved)."""
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from sensor_msgs.msg import CameraInfo, Image

    rng = np.random.default_rng(seed)
    cam, fr = frames if frames is not None else render_frames()
    gen = VisionGen(rng, cam, fr)
    proc = h.launch("vision", params={"queue_size": 100, "diagnostics_period_s": 0.05})
    nonfinite = Counter()
    poses, vels = [], []

    def on_pose(m):
        poses.append(m)
        p, o = m.pose.position, m.pose.orientation
        if not _all_finite([p.x, p.y, p.z, o.x, o.y, o.z, o.w]):
            nonfinite["/peel/object_pose"] += 1

    def on_vel(m):
        vels.append(m)
        t = m.twist
        if not _all_finite([t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z]):
            nonfinite["/peel/object_velocity"] += 1

    h.node.create_subscription(PoseStamped, "/peel/object_pose", on_pose, QoSProfile(depth=500))
    h.node.create_subscription(TwistStamped, "/peel/object_velocity", on_vel, QoSProfile(depth=500))
    diag = Diag(h)
    q = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
    pub_img = h.publisher(Image, "/camera/image_raw", q)
    pub_info = h.publisher(CameraInfo, "/camera/camera_info", q)
    status = "vision: object pose"
    _wait(h, lambda: pub_img.get_subscription_count() > 0 and pub_info.get_subscription_count() > 0
          and status in diag.latest, 60.0, "vision up", [proc])
    c = lambda k: diag.count(status, k)
    base = {k: c(k) for k in ("rejected_image", "rejected_camera_info", "frames_processed", "camera_info_accepted",
                              "rejected_processing", "poses_published", "dropped_queue")}
    sent = Counter()
    kinds = Counter()

    def images_done():
        return (c("rejected_image") + c("frames_processed") + c("rejected_processing")
                - base["rejected_image"] - base["frames_processed"] - base["rejected_processing"])

    def infos_done():
        return c("rejected_camera_info") + c("camera_info_accepted") - base["rejected_camera_info"] - base["camera_info_accepted"]

    def sync(what):
        _wait(h, lambda: images_done() >= sent["img_good"] + sent["img_bad"]
              and infos_done() >= sent["info_good"] + sent["info_bad"], timeout_s, what, [proc])

    t0 = time.monotonic()
    ni = nf = 0
    while ni < n_images or nf < n_infos:
        for _ in range(batch):
            if ni >= n_images and nf >= n_infos:
                break
            r = rng.random()
            pick_info = nf < n_infos and (ni >= n_images or r < n_infos / (n_images + n_infos))
            if pick_info:
                if rng.random() < 0.04 and ni < n_images:
                    # camera_info inconsistent with the images: a valid 640x480 camera (accepted), then a
                    # 320x240 frame (refused: disagrees with it), then the right camera back (accepted)
                    sync("vision to settle before a camera change")
                    pub_info.publish(info_msg(cam, cam.width * 2, cam.height * 2, 2.0))
                    sent["info_good"] += 1
                    kinds["info_other_camera"] += 1
                    nf += 1
                    sync("vision to take the other camera")
                    _, m = gen.good_image()
                    pub_img.publish(m)
                    sent["img_bad"] += 1
                    kinds["image_vs_camera_info"] += 1
                    ni += 1
                    sync("vision to refuse the frame")
                    pub_info.publish(info_msg(cam))
                    sent["info_good"] += 1
                    nf += 1
                    sync("vision to take the camera back")
                    continue
                kind, m = gen.bad_info() if rng.random() < p_bad else gen.good_info()
                pub_info.publish(m)
                sent["info_good" if kind == "good_info" else "info_bad"] += 1
                kinds["info_" + kind] += 1
                nf += 1
            else:
                kind, m = gen.bad_image() if rng.random() < p_bad else gen.good_image()
                pub_img.publish(m)
                sent["img_good" if kind.startswith("good") else "img_bad"] += 1
                kinds["image_" + kind] += 1
                ni += 1
        sync(f"vision to account for {ni} images and {nf} camera_infos")
    t_send = time.monotonic() - t0
    sync("vision to finish")
    h.spin_for(0.2)
    return {"subscriber": "vision /camera/image_raw + /camera/camera_info",
            "sent": sum(sent.values()), "bad_sent": sent["img_bad"] + sent["info_bad"],
            "good_sent": sent["img_good"] + sent["info_good"],
            "refused": c("rejected_image") - base["rejected_image"] + c("rejected_camera_info") - base["rejected_camera_info"],
            "accepted": c("frames_processed") - base["frames_processed"] + c("camera_info_accepted") - base["camera_info_accepted"],
            "images_bad_sent": sent["img_bad"], "images_refused": c("rejected_image") - base["rejected_image"],
            "infos_bad_sent": sent["info_bad"], "infos_refused": c("rejected_camera_info") - base["rejected_camera_info"],
            "images_good_sent": sent["img_good"], "frames_processed": c("frames_processed") - base["frames_processed"],
            "processing_errors": c("rejected_processing") - base["rejected_processing"],
            "poses_published": c("poses_published") - base["poses_published"],
            "dropped_queue": c("dropped_queue") - base["dropped_queue"],
            "alive": proc.alive(), "nonfinite_outputs": sum(nonfinite.values()) + len(diag.nonfinite),
            "nonfinite_detail": dict(nonfinite) | {f"diag {a}/{b}": v for a, b, v in diag.nonfinite},
            "good_served": None, "callback_errors": c("callback_errors"), "send_s": t_send, "kinds": dict(kinds),
            "proc": proc}


# ==== /clock (rclpy's TimeSource in nodes with use_sim_time) ==================================================

def fuzz_clock(h, n: int, seed: int, pace_s: float = 0.01) -> dict:
    """Hostile /clock to trajectory_generator and vision with use_sim_time: negative seconds (rclpy raises),
    nanosec >= 1e9, jumps back, far future, interleaved with a good advancing clock. Survival, no non-finite
    output, and the count of messages rclpy refused by raising (seen as callback_errors)."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    rng = np.random.default_rng(seed)
    procs = [h.launch("trajectory_generator", params={"use_sim_time": True, "diagnostics_period_s": 0.05}),
             h.launch("vision", params={"use_sim_time": True, "diagnostics_period_s": 0.05})]
    diag = Diag(h)
    pub = h.publisher(Clock, "/clock", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    _wait(h, lambda: pub.get_subscription_count() >= 2, 60.0, "nodes subscribed to /clock", procs)
    t_ns = 10**9
    kinds = Counter()
    for _ in range(50):  # a good clock first: the diagnostics timers run
        t_ns += 10**7
        pub.publish(Clock(clock=_time(t_ns)))
        h.spin_for(0.01)
    _wait(h, lambda: "peel_ros: trajectory_generator" in diag.latest and "vision: object pose" in diag.latest,
          30.0, "diagnostics on sim time", procs)
    t0 = time.monotonic()
    for _ in range(n):
        r = rng.random()
        m = Clock()
        if r < 0.4:
            t_ns += 10**7
            m.clock = _time(t_ns)
            kind = "good"
        elif r < 0.55:
            m.clock.sec, m.clock.nanosec = -int(rng.integers(1, 2**31 - 1)), int(rng.integers(0, 10**9))
            kind = "negative"
        elif r < 0.7:
            m.clock.sec, m.clock.nanosec = t_ns // 10**9, int(rng.integers(10**9, 2**32))
            kind = "nanosec_not_normalised"
        elif r < 0.85:
            m.clock = _time(max(0, t_ns - int(rng.uniform(0, 1e3) * 1e9)))
            kind = "backwards"
        else:
            m.clock = _time(t_ns + int(rng.uniform(1, 2e9) * 1e9))
            kind = "far_future"
        kinds[kind] += 1
        pub.publish(m)
        h.spin_for(pace_s)
    t_send = time.monotonic() - t0
    t_ns += 10**7
    for _ in range(30):  # a good clock again: the nodes must still run on it
        t_ns += 10**7
        pub.publish(Clock(clock=_time(t_ns)))
        h.spin_for(0.02)
    h.spin_for(0.5)
    errs = diag.count("peel_ros: trajectory_generator", "callback_errors") + diag.count("vision: object pose",
                                                                                      "callback_errors")
    return {"subscriber": "/clock (trajectory_generator + vision, use_sim_time)", "sent": n,
            "bad_sent": n - kinds["good"], "negative_sent": kinds["negative"], "refused_by_rclpy": errs,
            "alive": all(p.alive() for p in procs), "nonfinite_outputs": len(diag.nonfinite),
            "nonfinite_detail": {f"diag {a}/{b}": v for a, b, v in diag.nonfinite}, "send_s": t_send,
            "kinds": dict(kinds), "procs": procs}
