"""A recording survives a crash: the recorder is SIGKILLed mid-run, ``peel bag reindex`` rebuilds the bag,
and every message the recorder received more than one flush period before the kill (by its receive stamps) is
read back with its stamp, with rosbags and with the reader of ``peel gap diagnose``. Also: a torn MCAP tail, a
damaged sqlite3 file and bad paths give clear errors, never a traceback."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from peel_ros.core.recording.reindex import BagError, reindex

TS = get_typestore(Stores.ROS2_JAZZY)
PEEL = Path(sys.executable).parent / "peel"
FLUSH_S = 1.0            # the recorder's default flush_period_s
SLACK_S = 0.15           # the flush itself (a commit or an fsync) and the executor's turn to run it


def _stamp_ns(h):
    return h.stamp.sec * 1_000_000_000 + h.stamp.nanosec


def _read(bag):
    out = {}
    with Reader(bag) as r:
        for conn, t, raw in r.messages():
            out.setdefault(conn.topic, []).append(TS.deserialize_cdr(raw, conn.msgtype))
    return out


@pytest.mark.ros
@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_sigkill_mid_run_then_reindex_recovers_up_to_the_last_flush(ros, tmp_path, storage):
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from rclpy.qos import QoSProfile
    from sensor_msgs.msg import JointState
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    from peel_ros.core.gap.bags import read_bag
    from peel_ros.nodes.common import ns_to_stamp

    bag = tmp_path / f"crash_{storage}"
    params = {"bag_path": str(bag), "use_sim_time": False}
    if storage != "mcap":
        params["storage"] = storage  # mcap is the default
    rec = ros.launch("recorder", params=params)
    q = QoSProfile(depth=200)
    pubs = {"/joint_states": ros.publisher(JointState, "/joint_states", q),
            "/joint_trajectory_controller/joint_trajectory":
                ros.publisher(JointTrajectory, "/joint_trajectory_controller/joint_trajectory", q),
            "/peel/object_pose": ros.publisher(PoseStamped, "/peel/object_pose", q),
            "/peel/object_velocity": ros.publisher(TwistStamped, "/peel/object_velocity", q)}
    for p in pubs.values():
        ros.wait_for_subscriber(p, 20.0)
    sent = {k: [] for k in pubs}  # (monotonic send time, stamp ns)

    def publish(k: int) -> None:
        now = ros.now_ns()
        st = ns_to_stamp(now)
        js = JointState(name=["joint1", "joint2", "joint3", "joint4"], position=[0.01 * k, 0.0, 0.0, 0.0])
        js.header.stamp = st
        msgs = [("/joint_states", js)]
        if k % 4 == 0:
            pose = PoseStamped()
            pose.header.stamp, pose.header.frame_id = st, "plate"
            pose.pose.orientation.w = 1.0
            tw = TwistStamped()
            tw.header.stamp, tw.header.frame_id = st, "plate"
            tw.twist.angular.z = 1.0
            msgs += [("/peel/object_pose", pose), ("/peel/object_velocity", tw)]
        if k % 20 == 0:
            tr = JointTrajectory(joint_names=["joint1", "joint2", "joint3", "joint4"])
            tr.header.stamp = st
            pt = JointTrajectoryPoint(positions=[0.0] * 4)
            pt.time_from_start.nanosec = 100_000_000
            tr.points = [pt]
            msgs.append(("/joint_trajectory_controller/joint_trajectory", tr))
        t = time.monotonic()
        for topic, m in msgs:
            pubs[topic].publish(m)
            sent[topic].append((t, now))

    k = 0
    ros.spin_until(lambda: rec.alive() and "recording" in rec.output(), 20.0, "recorder up")
    ros.spin_for(0.5)  # both ends of every (also best-effort) connection matched before the first message
    t_end = time.monotonic() + 2.6
    while time.monotonic() < t_end:
        publish(k)
        k += 1
        ros.spin_for(0.005)
    os.kill(rec.proc.pid, signal.SIGKILL)
    kill_ns = ros.now_ns()   # on the clock the recorder stamps each message with (its receive time)
    rec.proc.wait(timeout=10)
    assert not (bag / "metadata.yaml").exists()  # what a crash leaves
    with pytest.raises(Exception):
        Reader(bag).open()

    r = subprocess.run([str(PEEL), "bag", "reindex", str(bag), "--json"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    assert rep["storage"] == storage and rep["messages"] > 0
    data = _read(bag)
    with Reader(bag) as r:
        last_received_ns = max(t for _, t, _ in r.messages())
    # the recorder's promise is on what it has received (its receive stamps), not on what was published: a
    # recorder that falls behind its publishers on a loaded machine receives late, and that delay is no loss.
    # (1) what is recovered is everything published up to the newest message recovered (no hole), and
    # (2) the newest message recovered was received less than one flush period before the kill
    for topic, lst in sent.items():
        got = {_stamp_ns(m.header) for m in data.get(topic, [])}
        newest = max(s for _, s in lst if s in got)
        due = [s for _, s in lst if s <= newest]
        assert len(due) > 5
        missing = [s for s in due if s not in got]
        if topic in ("/peel/object_pose", "/peel/object_velocity"):
            # the recorder subscribes to the estimates BEST_EFFORT (as vision publishes sensor data): DDS does
            # not promise delivery, so allow a rare loss there
            assert len(missing) <= 0.02 * len(due), (topic, len(missing), len(due))
        else:
            assert not missing, (topic, len(missing), len(due), rep)
        print(f"{storage} {topic}: {len(got)} recovered of {len(lst)} sent; the newest recovered was published "
              f"{(kill_ns - newest) / 1e9:.3f} s before the kill")
    lost_s = (kill_ns - last_received_ns) / 1e9
    print(f"{storage}: the newest message recovered was received {lost_s:.3f} s before the kill")
    assert 0.0 < lost_s < FLUSH_S + SLACK_S, lost_s
    js = [m for m in data["/joint_states"]]
    assert all(list(m.name) == ["joint1", "joint2", "joint3", "joint4"] for m in js)
    # the reader of peel gap diagnose opens it too
    bd = read_bag(bag)
    assert len(bd.js_t) == len(js) and len(bd.cmd) == len(data["/joint_trajectory_controller/joint_trajectory"])


def _write_crashed_mcap(path: Path, n_chunks: int = 5, per_chunk: int = 100) -> list[int]:
    """An MCAP bag as a SIGKILLed recorder leaves it: chunks closed and flushed, no summary, no metadata."""
    import shutil

    w = Writer(path.with_name(path.name + "_src"), version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    c = w.add_connection("/clock", "rosgraph_msgs/msg/Clock", typestore=TS)
    Clock, Time = TS.types["rosgraph_msgs/msg/Clock"], TS.types["builtin_interfaces/msg/Time"]
    stamps = []
    for i in range(n_chunks * per_chunk + 30):
        w.write(c, i * 1000, TS.serialize_cdr(Clock(clock=Time(sec=i, nanosec=7)), c.msgtype))
        stamps.append(i)
        if i % per_chunk == per_chunk - 1:
            w.storage.close_chunk()
            w.storage.bio.flush()
    w.storage.bio.flush()
    shutil.copytree(w.path, path)
    (path / f"{w.path.name}.mcap").rename(path / f"{path.name}.mcap")
    w.close()
    return stamps


def test_torn_mcap_tail_keeps_every_complete_chunk(tmp_path):
    bag = tmp_path / "torn"
    _write_crashed_mcap(bag)
    f = bag / "torn.mcap"
    data = f.read_bytes()
    chunks, k = [], 8
    while k < len(data):  # record offsets: opcode (1 byte) + length (8 bytes) + body
        if data[k] == 0x06:
            chunks.append(k)
        k += 9 + int.from_bytes(data[k + 1:k + 9], "little")
    assert len(chunks) == 5
    cut = chunks[-1] + 500  # tear the last chunk record in its middle
    f.write_bytes(data[:cut])
    rep = reindex(bag)
    assert rep.truncated_at == chunks[-1] and rep.messages == 400  # 4 complete chunks of 5
    assert any("torn record" in n for n in rep.notes)
    secs = [m.clock.sec for m in _read(bag)["/clock"]]
    assert secs == list(range(400))
    assert (bag / "torn.mcap.orig").stat().st_size == cut  # original kept


def test_corrupt_chunk_is_skipped_and_named(tmp_path):
    bag = tmp_path / "corrupt"
    _write_crashed_mcap(bag, n_chunks=3)
    f = bag / "corrupt.mcap"
    raw = bytearray(f.read_bytes())
    chunks, k = [], 8
    while k < len(raw):
        if raw[k] == 0x06:
            chunks.append(k)
        k += 9 + int.from_bytes(raw[k + 1:k + 9], "little")
    for k in range(chunks[1] + 60, chunks[1] + 200):  # the inner records of the 2nd chunk
        raw[k] = 0xFF
    f.write_bytes(bytes(raw))
    rep = reindex(bag)
    assert rep.skipped_chunks >= 1 and any("does not decode" in n for n in rep.notes)
    assert rep.messages == 200 and rep.truncated_at is None
    assert _read(bag)["/clock"][0].clock.sec == 0


def test_cli_errors_are_clear(tmp_path):
    r = subprocess.run([str(PEEL), "bag", "reindex", str(tmp_path / "nope")], capture_output=True, text=True)
    assert r.returncode == 2 and "no such file or directory" in r.stderr and "Traceback" not in r.stderr
    (tmp_path / "empty").mkdir()
    r = subprocess.run([str(PEEL), "bag", "reindex", str(tmp_path / "empty")], capture_output=True, text=True)
    assert r.returncode == 2 and "no .mcap or .db3" in r.stderr
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "bad.db3").write_bytes(b"not a database" * 100)
    r = subprocess.run([str(PEEL), "bag", "reindex", str(tmp_path / "bad")], capture_output=True, text=True)
    assert r.returncode == 2 and "bad.db3" in r.stderr and "SQLite" in r.stderr and "Traceback" not in r.stderr
    (tmp_path / "bad2").mkdir()
    (tmp_path / "bad2" / "bad2.mcap").write_bytes(b"\x00" * 64)
    r = subprocess.run([str(PEEL), "bag", "reindex", str(tmp_path / "bad2")], capture_output=True, text=True)
    assert r.returncode == 2 and "bad2.mcap" in r.stderr and "not an MCAP file" in r.stderr
    r = subprocess.run([str(PEEL), "bag", "reindex", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "metadata.yaml" in r.stdout


def test_reindex_of_a_complete_bag_keeps_every_message(tmp_path):
    bag = tmp_path / "ok"
    w = Writer(bag, version=9, storage_plugin=StoragePlugin.SQLITE3)
    w.open()
    c = w.add_connection("/clock", "rosgraph_msgs/msg/Clock", typestore=TS)
    Clock, Time = TS.types["rosgraph_msgs/msg/Clock"], TS.types["builtin_interfaces/msg/Time"]
    for i in range(50):
        w.write(c, i, TS.serialize_cdr(Clock(clock=Time(sec=i, nanosec=0)), c.msgtype))
    w.close()
    with pytest.raises(BagError):
        reindex(tmp_path / "ok" / "metadata.yaml")
    rep = reindex(bag, keep_original=False)
    assert rep.messages == 50 and not rep.backup
    assert [m.clock.sec for m in _read(bag)["/clock"]] == list(range(50))
