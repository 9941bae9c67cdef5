"""recorder: write the peel_ros topics to a rosbag2 directory (``rosbags`` writer; no rosbag2_py needed).

Subscriptions are raw (``raw=True``): the CDR bytes received are written as they are, so the bag holds
exactly what was on the wire. Timestamps are the receive time on the node's clock (simulation time with
use_sim_time, as ``ros2 bag record --use-sim-time``). SIGINT/SIGTERM close the bag (metadata.yaml written).

Crash safety: every ``flush_period_s`` (default 1 s, wall time) what was received is made durable: with MCAP
(the default) the open chunk is closed, written and fsync'ed; with sqlite3 the transaction is committed
(SQLite fsyncs). A recorder killed by SIGKILL or a power cut therefore loses at most the last period;
``peel bag reindex BAG`` rebuilds metadata.yaml (and the MCAP summary) from the storage file.

Parameters: bag_path (default ./peel_bag_<date-time>), storage (mcap | sqlite3), record_images (bool),
flush_period_s.
"""
from __future__ import annotations

import os
import signal
import threading
import time
from datetime import datetime
from pathlib import Path

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy

from peel_ros.config import ConfigError
from peel_ros.nodes.common import spin_node

# topic -> (ROS type, best effort?) : the contract's topics
TOPICS: dict[str, tuple[str, bool]] = {
    "/joint_trajectory_controller/joint_trajectory": ("trajectory_msgs/msg/JointTrajectory", False),
    "/joint_states": ("sensor_msgs/msg/JointState", False),
    "/peel/object_pose": ("geometry_msgs/msg/PoseStamped", True),
    "/peel/object_velocity": ("geometry_msgs/msg/TwistStamped", True),
    "/peel/ground_truth/object_pose": ("geometry_msgs/msg/PoseStamped", False),
    "/peel/ground_truth/object_velocity": ("geometry_msgs/msg/TwistStamped", False),
    "/camera/camera_info": ("sensor_msgs/msg/CameraInfo", True),
    "/clock": ("rosgraph_msgs/msg/Clock", True),
    "/diagnostics": ("diagnostic_msgs/msg/DiagnosticArray", False),
}
IMAGE_TOPIC = ("/camera/image_raw", "sensor_msgs/msg/Image", True)


def _msg_class(ros_type: str):
    import importlib

    pkg, _, name = ros_type.split("/")
    return getattr(importlib.import_module(f"{pkg}.msg"), name)


class Recorder(Node):
    def __init__(self, **kwargs) -> None:
        super().__init__("recorder", **kwargs)
        self.declare_parameter("bag_path", "", ParameterDescriptor(
            description="output directory (must not exist); default ./peel_bag_<date-time>", read_only=True))
        self.declare_parameter("storage", "mcap", ParameterDescriptor(
            description="rosbag2 storage plugin: mcap (default) or sqlite3", read_only=True))
        self.declare_parameter("record_images", False, ParameterDescriptor(
            description="also record /camera/image_raw (large)", read_only=True))
        self.declare_parameter("flush_period_s", 1.0, ParameterDescriptor(
            description="make what was received durable this often (wall time, s): MCAP chunk closed and "
                        "fsync'ed, sqlite3 transaction committed",
            floating_point_range=[FloatingPointRange(from_value=0.05, to_value=60.0)]))
        self.add_on_set_parameters_callback(self._on_set)
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore

        storage = self.get_parameter("storage").value
        if storage not in ("sqlite3", "mcap"):
            raise ConfigError(f"storage: must be sqlite3 or mcap, got {storage!r}")
        path = self.get_parameter("bag_path").value or f"peel_bag_{datetime.now():%Y_%m_%d-%H_%M_%S}"
        self.path = Path(path)
        if self.path.exists():
            raise ConfigError(f"bag_path: {self.path} exists already (rosbag2 never overwrites)")
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        plugin = StoragePlugin.SQLITE3 if storage == "sqlite3" else StoragePlugin.MCAP
        self.writer = Writer(self.path, version=9, storage_plugin=plugin)
        self.writer.open()
        self.storage = storage
        self.flushes = 0
        st = getattr(self.writer, "storage", None)
        if storage == "mcap" and not (hasattr(st, "close_chunk") and hasattr(st, "chunk") and hasattr(st, "bio")):
            self.get_logger().warning("this rosbags version's MCAP writer has no close_chunk/bio: chunks are "
                                      "written only when 1 MiB is reached; a crash may lose more than one period")
        self.counts: dict[str, int] = {}
        self._last_flush = time.monotonic()
        self._last_t = 0
        topics = dict(TOPICS)
        if self.get_parameter("record_images").value:
            topics[IMAGE_TOPIC[0]] = IMAGE_TOPIC[1:]
        self._conns = {}
        for topic, (ros_type, best_effort) in topics.items():
            conn = self.writer.add_connection(topic, ros_type, typestore=self.typestore)
            self._conns[topic] = conn
            self.counts[topic] = 0
            qos = QoSProfile(depth=200 if not best_effort else 50)
            if best_effort:
                qos.reliability = ReliabilityPolicy.BEST_EFFORT
            self.create_subscription(_msg_class(ros_type), topic, self._make_cb(topic, conn), qos, raw=True)
        self.create_timer(self.get_parameter("flush_period_s").value, self._flush,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"recording {len(topics)} topics to {self.path} ({storage})")
        self._closed = False
        # Ctrl-C only asks the spin to end (spin_node checks ``stop_requested`` between callbacks): a
        # KeyboardInterrupt raised wherever the signal lands could cut a write (a message in the bag that
        # metadata.yaml does not count) or land inside rclpy's own argument conversion, where it turns into a
        # RuntimeError that a callback guard drops, and the recorder would never stop
        self.stop_requested = False
        if threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, self._on_sigint)

    def _on_sigint(self, signum, frame) -> None:
        self.stop_requested = True

    def _on_set(self, params) -> SetParametersResult:
        for p in params:
            if p.name == "flush_period_s" and not (0.05 <= float(p.value) <= 60.0):
                return SetParametersResult(successful=False, reason="flush_period_s must be in [0.05, 60]")
        return SetParametersResult(successful=True)

    def _make_cb(self, topic, conn):
        def cb(data: bytes) -> None:
            if self._closed or self.stop_requested:
                return
            t = int(self.get_clock().now().nanoseconds)
            t = max(t, self._last_t)  # monotonic (the sim clock starts at 0 before the first /clock)
            self._last_t = t
            self.writer.write(conn, t, data)
            self.counts[topic] += 1
            if self.counts[topic] == 1:
                self.get_logger().info(f"first message on {topic}")
            if time.monotonic() - self._last_flush > self.get_parameter("flush_period_s").value:
                self._flush()
        return cb

    def _flush(self) -> None:
        """Make what has been written so far durable (the writers otherwise buffer until close / 1 MiB)."""
        self._last_flush = time.monotonic()
        if self._closed:
            return
        st = getattr(self.writer, "storage", None)
        try:
            if self.storage == "sqlite3":
                conn = getattr(st, "conn", None)
                if conn is not None:
                    conn.commit()
            elif hasattr(st, "close_chunk") and hasattr(st, "bio"):
                chunk = getattr(st, "chunk", None)
                if chunk is not None and chunk.msgs:
                    st.close_chunk()
                st.bio.flush()
                os.fsync(st.bio.fileno())
            self.flushes += 1
        except Exception as e:  # never lose the recording over a flush
            self.get_logger().warning(f"flush failed: {e}")

    def on_shutdown(self) -> None:
        if not self._closed:
            self._closed = True
            self.writer.close()
            total = sum(self.counts.values())
            print(f"recorder: wrote {total} messages to {self.path}", flush=True)


def main(args=None) -> int:
    return spin_node(Recorder, args=args)


if __name__ == "__main__":
    raise SystemExit(main())
