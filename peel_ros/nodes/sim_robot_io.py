"""sim_robot's output side: the messages it publishes, built from plain snapshots of the simulation.

:class:`SimPublishers` owns every publisher of sim_robot (/clock, /joint_states, the camera, the ground truth,
/diagnostics) and turns a snapshot item into its message. It runs either inside sim_robot, or, by default, in a
child process of its own (:class:`PublisherProcess`, ``python -m peel_ros.nodes.sim_robot_io``): the DDS writes,
the message conversions and the drawing of the camera frames then no longer hold the simulation's GIL, and use
the machine's second core.

Items (tuples, plain Python and numpy only):
    ("clock", t)                              /clock
    ("js", t, positions, velocities, efforts) /joint_states (lists of 4 floats)
    ("gt", t, (x, y, yaw), omega, z)          /peel/ground_truth/object_pose and .../object_velocity
    ("gt_reset",)                             the object was put back: no velocity from the previous pose
    ("frame", t, stamp, snapshot)             a fast-renderer snapshot (BulletWorld.camera_snapshot), drawn here
    ("image", t, stamp, rgb)                  a frame already drawn (H, W, 3) uint8
    ("diag", t, [(name, level, message, values), ...])   /diagnostics
    ("matched",)                              (child only) answer on stdout with a JSON line: the subscriptions
                                              matched by each of its publishers (what discovery has reached)

The pipe to the child carries length-prefixed pickles of item batches (one batch per /clock tick); a
full pipe blocks the simulation (back-pressure, as a bounded queue would), it never drops a message. The
child ends when the pipe closes (sim_robot stopped, or died).
"""
from __future__ import annotations

import array
import json
import math
import os
import pickle
import selectors
import signal
import struct
import subprocess
import sys
import threading
import time

from peel_ros.nodes.common import diag_status, float_to_stamp

_HEADER = struct.Struct("<I")
READY = b"peel_ros.sim_robot_io ready\n"


class SimPublishers:
    """Every publisher of sim_robot on ``node``; :meth:`publish` turns one item into its message(s)."""

    def __init__(self, node, camera=None, obj=None, joint_names=("joint1", "joint2", "joint3", "joint4")):
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import PoseStamped, TwistStamped
        from rclpy.qos import QoSProfile
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import CameraInfo, Image, JointState

        self._types = dict(Clock=Clock, JointState=JointState, PoseStamped=PoseStamped, TwistStamped=TwistStamped,
                           Image=Image, DiagnosticArray=DiagnosticArray)
        self.node = node
        self.camera, self.obj = camera, obj
        self.joint_names = list(joint_names)
        self.pub_js = node.create_publisher(JointState, "/joint_states", QoSProfile(depth=500))  # 1 s: bursts are not dropped
        self.pub_clock = node.create_publisher(Clock, "/clock", QoSProfile(depth=10))
        self.pub_pose = node.create_publisher(PoseStamped, "/peel/ground_truth/object_pose", 10)
        self.pub_vel = node.create_publisher(TwistStamped, "/peel/ground_truth/object_velocity", 10)
        self.pub_diag = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self.pub_img = self.pub_info = None
        if camera is not None:
            self.pub_img = node.create_publisher(Image, "/camera/image_raw", QoSProfile(depth=5))
            self.pub_info = node.create_publisher(CameraInfo, "/camera/camera_info", QoSProfile(depth=5))
            self._info = self._camera_info_msg(camera)
        self._prev_gt = None
        self._renderer = None

    @staticmethod
    def _camera_info_msg(camera):
        from sensor_msgs.msg import CameraInfo

        d = camera.camera_info()
        m = CameraInfo()
        m.header.frame_id = d["frame_id"]
        m.width, m.height = int(d["width"]), int(d["height"])
        m.distortion_model = d["distortion_model"]
        m.d, m.k, m.r, m.p = list(d["d"]), list(d["k"]), list(d["r"]), list(d["p"])
        return m

    def matched(self) -> dict:
        """Subscriptions matched by each publisher (DDS matching of these writers, not the graph's view)."""
        pubs = {"joint_states": self.pub_js, "clock": self.pub_clock, "object_pose": self.pub_pose,
                "object_velocity": self.pub_vel, "image": self.pub_img, "camera_info": self.pub_info}
        return {k: (p.get_subscription_count() if p is not None else 0) for k, p in pubs.items()}

    def render(self, snapshot):
        """The frame of a BulletWorld.camera_snapshot, drawn by the fast renderer (no PyBullet call)."""
        if self._renderer is None:
            from peel_ros.core.physics.params import ObjectConfig
            from peel_ros.sim.scene import FastPlateRenderer

            self._renderer = FastPlateRenderer(self.camera, self.obj or ObjectConfig())
        return self._renderer.render(*snapshot)

    def publish(self, item) -> None:
        kind = item[0]
        T = self._types
        if kind == "clock":
            self.pub_clock.publish(T["Clock"](clock=float_to_stamp(item[1])))
        elif kind == "js":
            js = T["JointState"]()
            js.header.stamp = float_to_stamp(item[1])
            js.name = self.joint_names
            js.position, js.velocity, js.effort = item[2], item[3], item[4]
            self.pub_js.publish(js)
        elif kind == "gt":
            self._publish_ground_truth(*item[1:])
        elif kind == "gt_reset":
            self._prev_gt = None
        elif kind in ("frame", "image"):
            img = self.render(item[3]) if kind == "frame" else item[3]
            msg = T["Image"]()
            msg.header.stamp = float_to_stamp(item[2])
            msg.header.frame_id = self.camera.frame_id
            msg.height, msg.width = img.shape[0], img.shape[1]
            msg.encoding = "rgb8"
            msg.is_bigendian = 0
            msg.step = img.shape[1] * 3
            # an array.array('B') is taken as it is; bytes would be checked element by element in Python
            # by the message's setter (~14 ms a 320x240 frame)
            msg.data = array.array("B", img.tobytes())
            self._info.header.stamp = msg.header.stamp
            self.pub_info.publish(self._info)  # the intrinsics first: a listener can check the image against them
            self.pub_img.publish(msg)
        elif kind == "diag":
            arr = T["DiagnosticArray"]()
            arr.header.stamp = float_to_stamp(item[1])
            arr.status = [diag_status(*s) for s in item[2]]
            self.pub_diag.publish(arr)
        else:
            raise ValueError(f"unknown item kind {kind!r}")

    def _publish_ground_truth(self, t: float, pose, omega: float, z: float) -> None:
        x, y, yaw = pose
        ps = self._types["PoseStamped"]()
        ps.header.stamp = float_to_stamp(t)
        ps.header.frame_id = "plate"
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = float(x), float(y), float(z)
        ps.pose.orientation.z, ps.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        self.pub_pose.publish(ps)
        tw = self._types["TwistStamped"]()
        tw.header = ps.header
        prev = self._prev_gt
        if prev is not None and t > prev[0]:
            dt = t - prev[0]
            tw.twist.linear.x = (x - prev[1]) / dt
            tw.twist.linear.y = (y - prev[2]) / dt
        tw.twist.angular.z = float(omega)
        self._prev_gt = (t, x, y)
        self.pub_vel.publish(tw)


def ros_remaps(argv: list[str]) -> list[str]:
    """The topic remapping rules (``-r from:=to``) of a ROS command line, without the node's own name/namespace
    rules: the child publishes the same topics under its own node name."""
    out, it = [], iter(argv[argv.index("--ros-args") + 1:] if "--ros-args" in argv else [])
    for a in it:
        if a in ("-r", "--remap"):
            rule = next(it, "")
            if not rule.split(":=", 1)[0].split(":")[-1].startswith("__"):
                out += ["-r", rule]
    return out


class PublisherProcess:
    """sim_robot's side of the child process that publishes (a pipe of item batches)."""

    def __init__(self, node_name: str, namespace: str, camera, obj, joint_names, remaps: list[str],
                 timeout_s: float = 60.0):
        env = dict(os.environ)
        self.proc = subprocess.Popen([sys.executable, "-m", "peel_ros.nodes.sim_robot_io"], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, bufsize=0, env=env, close_fds=True,
                                     start_new_session=False)
        self._fd = self.proc.stdin.fileno()
        self._lock = threading.Lock()
        self.closed = False
        self.send({"node_name": node_name, "namespace": namespace, "camera": camera, "obj": obj,
                   "joint_names": list(joint_names), "remaps": list(remaps)})
        # the child says when its publishers exist; until then nothing could be published
        deadline = time.monotonic() + timeout_s
        line = b""
        sel = selectors.DefaultSelector()
        sel.register(self.proc.stdout, selectors.EVENT_READ)
        while not line.endswith(b"\n") and time.monotonic() < deadline:
            if sel.select(timeout=0.2):
                ch = self.proc.stdout.read(1)
                if not ch:
                    break
                line += ch
            if self.proc.poll() is not None:
                break
        sel.close()
        if line != READY:
            self.close(timeout_s=0.5)
            raise RuntimeError(f"the publisher process did not start (exit code {self.proc.poll()}, said {line!r})")

    def send(self, obj) -> None:
        """Send one pickled object (a batch of items); blocks while the pipe is full. BrokenPipeError if the
        child is gone."""
        data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        buf = memoryview(_HEADER.pack(len(data)) + data)
        with self._lock:
            while buf:
                n = os.write(self._fd, buf)
                buf = buf[n:]

    def matched(self, timeout_s: float = 2.0) -> dict | None:
        """The child's :meth:`SimPublishers.matched` (None if it does not answer within ``timeout_s``)."""
        self.send([("matched",)])
        line = b""
        deadline = time.monotonic() + timeout_s
        with selectors.DefaultSelector() as sel:
            sel.register(self.proc.stdout, selectors.EVENT_READ)
            while not line.endswith(b"\n") and time.monotonic() < deadline:
                if sel.select(timeout=0.1):
                    ch = self.proc.stdout.read(1)
                    if not ch:
                        return None
                    line += ch
        try:
            return json.loads(line)
        except ValueError:
            return None

    def alive(self) -> bool:
        return self.proc.poll() is None

    def close(self, timeout_s: float = 3.0) -> None:
        if self.closed:
            return
        self.closed = True
        for f in (self.proc.stdin, self.proc.stdout):  # EOF: the child publishes what it has and ends
            try:
                f.close()
            except OSError:
                pass
        try:
            self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(timeout=2.0)


def _read_exactly(f, n: int) -> bytes | None:
    chunks, got = [], 0
    while got < n:
        b = f.read(n - got)
        if not b:
            return None
        chunks.append(b)
        got += len(b)
    return b"".join(chunks)


def _read_obj(f):
    h = _read_exactly(f, _HEADER.size)
    if h is None:
        return None
    data = _read_exactly(f, _HEADER.unpack(h)[0])
    return None if data is None else pickle.loads(data)


def child_main() -> int:
    """The child: publishers on a node of its own, fed by the pipe on stdin until it closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group: sim_robot closes the pipe
    inp = sys.stdin.buffer
    out = sys.stdout.buffer
    sys.stdout = sys.stderr  # stdout is the ready line only
    init = _read_obj(inp)
    if init is None:
        return 1
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    args = ["sim_robot_io", "--ros-args", *init["remaps"]] if init["remaps"] else None
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(f"{init['node_name']}_publisher", namespace=init["namespace"],
                             start_parameter_services=False)
    pubs = SimPublishers(node, init["camera"], init["obj"], init["joint_names"])
    out.write(READY)
    out.flush()
    errors = 0
    last_log = -math.inf
    try:
        while True:
            batch = _read_obj(inp)
            if batch is None:
                break
            for item in batch:
                try:
                    if item[0] == "matched":
                        out.write(json.dumps(pubs.matched()).encode() + b"\n")
                        out.flush()
                        continue
                    pubs.publish(item)
                except Exception as e:  # never let one message stop the publishing
                    errors += 1
                    if time.monotonic() - last_log > 2.0:
                        last_log = time.monotonic()
                        node.get_logger().error(f"publishing {item[0]} failed ({errors} so far): "
                                                f"{type(e).__name__}: {e}")
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(child_main())
