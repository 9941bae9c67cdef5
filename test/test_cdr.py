"""The trajectory's wire form (peel_ros.nodes.cdr) against rclpy's own serializer and deserializer: what the
generator publishes reads back as chunk_to_msg's message, and what sim_robot reads from any JointTrajectory's
bytes is what the typed message gives."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

rclpy_ser = pytest.importorskip("rclpy.serialization")


def _chunk(rng, m, n=4):
    return SimpleNamespace(joint_names=[f"joint{i + 1}" for i in range(n)],
                           time_from_start=np.cumsum(rng.uniform(1e-4, 2e-3, m)),
                           positions=rng.normal(size=(m, n)), velocities=rng.normal(size=(m, n)),
                           accelerations=rng.normal(size=(m, n)) * 100)


def _typed_points(msg):
    """What sim_robot's typed path builds from a message (SimRobot._on_trajectory)."""
    out = []
    for p in msg.points:
        d = p.time_from_start
        tfs = d.sec + d.nanosec * 1e-9 if d.nanosec < 1_000_000_000 else float("nan")
        out.append((tfs, np.asarray(p.positions, float), np.asarray(p.velocities, float),
                    np.asarray(p.accelerations, float)))
    return out


def _as_rows(points):
    from peel_ros.core.arm.jtc import PointArrays

    if isinstance(points, PointArrays):
        return [(t, *(a[k] for a in points[1:])) for k, t in enumerate(points.time_from_start)]
    return [tuple(p) for p in points]


def _same(a, b):
    assert len(a) == len(b)
    for pa, pb in zip(a, b):
        assert (np.isnan(pa[0]) and np.isnan(pb[0])) or pa[0] == pb[0]
        for x, y in zip(pa[1:], pb[1:]):
            np.testing.assert_array_equal(np.asarray(x).reshape(-1), np.asarray(y).reshape(-1))


@pytest.mark.parametrize("m", [1, 2, 3, 7, 800])
def test_generator_bytes_are_rclpys_message(m):
    from trajectory_msgs.msg import JointTrajectory

    from peel_ros.nodes.cdr import chunk_to_cdr
    from peel_ros.nodes.common import chunk_to_msg

    rng = np.random.default_rng(m)
    ch = _chunk(rng, m)
    stamp_ns = int(rng.integers(0, 2**40))
    assert rclpy_ser.deserialize_message(chunk_to_cdr(ch, stamp_ns), JointTrajectory) == chunk_to_msg(ch, stamp_ns)


def _random_message(rng):
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    msg = JointTrajectory()
    msg.header.stamp.sec = int(rng.integers(-2**31, 2**31))
    msg.header.stamp.nanosec = int(rng.choice([0, 5, 999_999_999, 1_000_000_000, 2**32 - 1]))
    msg.header.frame_id = rng.choice(["", "base_link", "ü→ß"])
    msg.joint_names = [rng.choice(["joint1", "joint2", "é", "", "joint4" * 20]) for _ in range(int(rng.integers(0, 6)))]
    ragged = rng.uniform() < 0.3
    sizes = [int(rng.integers(0, 6)) for _ in range(4)]
    pts = []
    for _ in range(int(rng.integers(0, 40))):
        if ragged:
            sizes = [int(rng.integers(0, 6)) for _ in range(4)]
        p = JointTrajectoryPoint()
        p.positions, p.velocities, p.accelerations, p.effort = (
            rng.normal(size=s).tolist() if rng.uniform() < 0.9 else [float(v) for v in rng.choice(
                [np.nan, np.inf, -np.inf, 1e308], s)] for s in sizes)
        p.time_from_start = Duration(sec=int(rng.integers(-5, 5)),
                                     nanosec=int(rng.choice([0, 1, 999_999_999, 1_000_000_000, 2**32 - 1])))
        pts.append(p)
    msg.points = pts
    return msg


def test_sim_robot_reads_any_trajectory_as_the_typed_message_gives_it():
    from peel_ros.nodes.cdr import parse_joint_trajectory

    rng = np.random.default_rng(0)
    for _ in range(400):
        msg = _random_message(rng)
        names, points, stamp = parse_joint_trajectory(rclpy_ser.serialize_message(msg))
        assert names == list(msg.joint_names)
        s = msg.header.stamp
        want = s.sec + s.nanosec * 1e-9 if s.nanosec < 1_000_000_000 else float("nan")
        assert (np.isnan(stamp) and np.isnan(want)) or stamp == want
        _same(_as_rows(points), _typed_points(msg))


def test_the_follower_decides_the_same_on_arrays_as_on_points():
    """validate_trajectory on the PointArrays of the fast path and on the typed points: same trajectory, or the
    same reason, for streams a JTC accepts and for ones it refuses."""
    from peel_ros.core.arm.jtc import JointLimits, validate_trajectory
    from peel_ros.core.arm.kinematics import load_arm, nominal_q
    from peel_ros.nodes.cdr import chunk_to_cdr, parse_joint_trajectory
    from trajectory_msgs.msg import JointTrajectory

    lim = JointLimits.from_arm(load_arm())
    q0 = np.asarray(nominal_q(load_arm()))
    rng = np.random.default_rng(1)
    for k in range(60):
        m = int(rng.integers(1, 300))
        ch = _chunk(rng, m)
        ch.positions = q0 + 0.01 * rng.normal(size=(m, 4)) * (5 if k % 4 == 0 else 1)
        ch.velocities *= 0.1 * (100 if k % 5 == 0 else 1)
        if k % 7 == 0:
            ch.positions[m // 2, 1] = np.nan
        if k % 11 == 0:
            ch.time_from_start[m // 2:] -= 1.0  # not increasing
        if k % 3 == 0:
            ch.joint_names = ch.joint_names[::-1]  # any order
        data = chunk_to_cdr(ch, 0)
        names, arrays, stamp = parse_joint_trajectory(data)
        typed = _typed_points(rclpy_ser.deserialize_message(data, JointTrajectory))
        a = validate_trajectory(names, arrays, stamp, 10.0, lim)
        b = validate_trajectory(names, typed, stamp, 10.0, lim)
        assert a[1] == b[1]
        if a[0] is not None:
            for f in ("start_time_s", "end_time_s"):
                assert getattr(a[0], f) == getattr(b[0], f)
            for f in ("t", "q", "qd", "qdd"):
                x, y = getattr(a[0], f), getattr(b[0], f)
                assert (x is None) == (y is None)
                if x is not None:
                    np.testing.assert_array_equal(x, y)


def test_broken_bytes_give_a_named_error_never_a_crash():
    from peel_ros.nodes.cdr import CdrError, chunk_to_cdr, parse_joint_trajectory

    rng = np.random.default_rng(2)
    data = chunk_to_cdr(_chunk(rng, 20), 123)
    for cut in range(0, len(data)):  # every truncation
        with pytest.raises(CdrError):
            parse_joint_trajectory(data[:cut])
    with pytest.raises(CdrError, match="encapsulation"):
        parse_joint_trajectory(b"\x00\x00\x00\x00" + data[4:])  # big endian
    refused = 0
    for _ in range(2000):  # random corruption: parsed into something, or refused by name (nothing else raised)
        b = bytearray(data)
        for i in rng.integers(4, len(b), int(rng.integers(1, 6))):
            b[i] = int(rng.integers(0, 256))
        try:
            parse_joint_trajectory(bytes(b))
        except CdrError:
            refused += 1
    assert 0 < refused < 2000  # corrupt counts are caught; a corrupt double is only a number
