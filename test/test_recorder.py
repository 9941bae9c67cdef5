"""recorder: a short run of sim_robot recorded to rosbag2 and read back with rosbags (sqlite3 and mcap),
and a recording interrupted with SIGINT mid-run that must still be readable."""
import os
import signal
import time

import numpy as np
import pytest

pytestmark = pytest.mark.ros

from rosbags.rosbag2 import Reader  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402

TS = get_typestore(Stores.ROS2_JAZZY)


def read_bag(path):
    """{topic: [(t_ns, msg)]} of a bag, deserialised with the Jazzy typestore."""
    out = {}
    with Reader(path) as r:
        for conn, t, raw in r.messages():
            out.setdefault(conn.topic, []).append((t, TS.deserialize_cdr(raw, conn.msgtype)))
    return out


def wait_exit(proc, timeout=20.0):
    end = time.monotonic() + timeout
    while proc.alive() and time.monotonic() < end:
        time.sleep(0.05)
    return proc.returncode


def _record(ros, tmp_path, storage, sim_seconds, interrupt_with=None):
    bag = tmp_path / f"bag_{storage}"
    js = ros.collect(JointState, "/joint_states", 200)
    ros.launch("sim_robot", params={"object": "none", "camera_enable": True, "camera_rate_hz": 10.0,
                                    "real_time_factor": 1.0})
    ros.spin_until(lambda: len(js) > 10, 90.0, "sim_robot running")  # first start compiles numba kernels
    rec = ros.launch("recorder", params={"bag_path": str(bag), "storage": storage, "use_sim_time": True,
                                         "record_images": True, "flush_period_s": 0.2})
    # the recorder is up once it has received (and logged) its first joint state
    ros.spin_until(lambda: "first message on /joint_states" in rec.output(), 30.0, "recorder receiving")
    t_end = js[-1][1].header.stamp.sec + js[-1][1].header.stamp.nanosec * 1e-9 + sim_seconds
    ros.spin_until(lambda: js[-1][1].header.stamp.sec + js[-1][1].header.stamp.nanosec * 1e-9 >= t_end, 60.0,
                   "sim time")
    if interrupt_with is not None:
        os.kill(rec.proc.pid, interrupt_with)
    else:
        rec.stop()
    code = wait_exit(rec)
    return bag, code, rec


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_records_and_reads_back(ros, tmp_path, storage):
    bag, code, rec = _record(ros, tmp_path, storage, 1.5)
    assert code == 0, rec.output()
    data = read_bag(bag)
    assert "/joint_states" in data, (sorted(data), rec.output())
    js = data["/joint_states"]
    assert len(js) > 300  # 500 Hz of sim time over ~1 s
    m = js[-1][1]
    assert list(m.name) == ["joint1", "joint2", "joint3", "joint4"] and np.all(np.isfinite(m.position))
    # bag time = receive time on the sim clock (not wall time): near the header stamps (the recorder's
    # /clock is best effort and it is busy writing, so allow a lag), and monotonic
    t = np.array([x[0] for x in js]) * 1e-9
    st = np.array([x[1].header.stamp.sec + x[1].header.stamp.nanosec * 1e-9 for x in js])
    assert np.all(np.diff(t) >= 0) and np.abs(t - st)[50:].max() < 0.5
    clk = data["/clock"]
    assert len(clk) > 50 and clk[-1][1].clock.sec * 1e9 + clk[-1][1].clock.nanosec > 0
    assert "/diagnostics" in data and any(s.name.startswith("sim_robot") for _, a in data["/diagnostics"]
                                          for s in a.status)
    img = data["/camera/image_raw"][-1][1]
    assert img.encoding == "rgb8" and len(img.data) == img.width * img.height * 3
    assert data["/camera/camera_info"][-1][1].width == img.width
    with Reader(bag) as r:  # every contract topic has a connection with the right type, even if silent
        types = {c.topic: c.msgtype for c in r.connections}
    assert types["/peel/object_velocity"] == "geometry_msgs/msg/TwistStamped"
    assert types["/joint_trajectory_controller/joint_trajectory"] == "trajectory_msgs/msg/JointTrajectory"


def test_sigint_mid_run_leaves_a_readable_bag(ros, tmp_path):
    bag, code, rec = _record(ros, tmp_path, "sqlite3", 0.7, interrupt_with=signal.SIGINT)
    assert code == 0, rec.output()
    assert (bag / "metadata.yaml").is_file()
    data = read_bag(bag)
    assert "/joint_states" in data, (sorted(data), rec.output())
    assert len(data["/joint_states"]) > 100
    with Reader(bag) as r:
        assert r.message_count == sum(len(v) for v in data.values())


def test_refuses_to_overwrite(ros, tmp_path):
    bag = tmp_path / "exists"
    bag.mkdir()
    rec = ros.launch("recorder", params={"bag_path": str(bag)})
    assert wait_exit(rec) not in (None, 0)
    assert "exists" in rec.output()
