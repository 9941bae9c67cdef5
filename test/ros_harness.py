"""Test harness for topic-level tests: node processes, an isolated DDS domain, an in-test rclpy node.

Usage (fixtures are registered by test/conftest.py)::

    def test_x(ros):                       # ros: RosHarness, own ROS_DOMAIN_ID, LOCALHOST discovery
        proc = ros.launch("trajectory_generator", params={"use_sim_time": False, "autostart": True})
        msgs = ros.collect(JointTrajectory, "/joint_trajectory_controller/joint_trajectory")
        ros.spin_until(lambda: len(msgs) >= 3, timeout=5.0)
        ok = ros.call(Trigger, "/trajectory_generator/stop", Trigger.Request())
        assert proc.alive()

Domain ids (1..100) are taken with an exclusive file lock in the temp dir, starting at a value derived from
the pid, so parallel pytest sessions on one machine never share a domain. Processes are started from the
venv's console scripts (next to sys.executable), stopped with SIGINT, then SIGKILL after a grace period.
"""
from __future__ import annotations

import fcntl
import itertools
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

BIN_DIR = Path(sys.executable).parent
REPO = Path(__file__).resolve().parent.parent
_counter = itertools.count()
_held_locks: dict[int, object] = {}


def allocate_domain_id() -> int:
    """A ROS_DOMAIN_ID in 1..100 not used by any other live test process (exclusive flock per id)."""
    start = (os.getpid() * 7 + next(_counter) * 13) % 100
    for k in range(100):
        did = (start + k) % 100 + 1
        if did in _held_locks:
            continue
        path = Path(tempfile.gettempdir()) / f"peel_ros_domain_{did}.lock"
        fh = open(path, "a+")
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        _held_locks[did] = fh
        return did
    raise RuntimeError("no free ROS_DOMAIN_ID in 1..100")


def release_domain_id(did: int) -> None:
    fh = _held_locks.pop(did, None)
    if fh is not None:
        fcntl.flock(fh, fcntl.LOCK_UN)
        fh.close()


def ros_env(domain_id: int, extra: dict | None = None) -> dict:
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(domain_id)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env.pop("ROS_LOCALHOST_ONLY", None)
    env["PYTHONUNBUFFERED"] = "1"
    env.setdefault("RCUTILS_LOGGING_BUFFERED_STREAM", "0")
    if extra:
        env.update(extra)
    return env


def _param_arg(name: str, value) -> str:
    if isinstance(value, bool):
        v = "true" if value else "false"
    elif isinstance(value, str):
        v = value if value else "''"
    else:
        v = repr(value)
    return f"{name}:={v}"


class NodeProcess:
    """One node executable as a child process (output captured in a temp file)."""

    def __init__(self, exe: str, args: list[str], env: dict, name: str | None = None):
        path = Path(exe) if os.sep in exe else BIN_DIR / exe
        if not path.exists():
            raise FileNotFoundError(f"{path}: no such executable (is the package pip-installed in the venv?)")
        self.name = name or path.name
        self.log = tempfile.NamedTemporaryFile(prefix=f"{self.name}_", suffix=".log", delete=False)
        self.cmd = [str(path)] + list(args)
        self.proc = subprocess.Popen(self.cmd, env=env, stdout=self.log, stderr=subprocess.STDOUT,
                                     start_new_session=True)

    def alive(self) -> bool:
        return self.proc.poll() is None

    @property
    def returncode(self):
        return self.proc.poll()

    def output(self) -> str:
        self.log.flush()
        try:
            return Path(self.log.name).read_text(errors="replace")
        except OSError:
            return ""

    def stop(self, grace_s: float = 5.0) -> int | None:
        """SIGINT, wait up to grace_s, then SIGKILL. Returns the exit code."""
        if self.alive():
            try:
                os.kill(self.proc.pid, signal.SIGINT)
                self.proc.wait(timeout=grace_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=5.0)
            except ProcessLookupError:
                pass
        return self.proc.returncode

    def cleanup(self) -> None:
        self.stop()
        self.log.close()
        try:
            os.unlink(self.log.name)
        except OSError:
            pass


class RosHarness:
    """An isolated domain, node processes and an in-test rclpy node (own Context) with waiting helpers."""

    def __init__(self, domain_id: int | None = None, node_name: str = "peel_test"):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.domain_id = domain_id or allocate_domain_id()
        self._own_domain = domain_id is None
        self.env = ros_env(self.domain_id)
        self._saved_env = {k: os.environ.get(k) for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")}
        os.environ["ROS_DOMAIN_ID"] = str(self.domain_id)
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id)
        self.node = rclpy.create_node(f"{node_name}_{os.getpid()}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.procs: list[NodeProcess] = []

    # -- processes
    def launch(self, exe: str, params: dict | None = None, args: list[str] | None = None,
               env: dict | None = None, name: str | None = None) -> NodeProcess:
        """Start a console script with ``--ros-args -p k:=v ...`` in this harness's domain."""
        ros_args = ["--ros-args"]
        for k, v in (params or {}).items():
            ros_args += ["-p", _param_arg(k, v)]
        p = NodeProcess(exe, list(args or []) + ros_args, ros_env(self.domain_id, env), name)
        self.procs.append(p)
        return p

    # -- waiting
    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.02, max(0.0, end - time.monotonic())))

    def spin_until(self, pred, timeout: float = 5.0, what: str = "condition") -> bool:
        """Spin until pred() is true; AssertionError naming ``what`` after timeout (wall) seconds."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if pred():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        if pred():
            return True
        logs = "\n".join(f"--- {p.name} (alive={p.alive()}):\n{p.output()[-3000:]}" for p in self.procs)
        raise AssertionError(f"timed out after {timeout} s waiting for {what}\n{logs}")

    # -- topics / services
    def collect(self, msg_type, topic: str, qos=50, keep: list | None = None) -> list:
        """Subscribe and append every message (with receipt time: list of (t_monotonic, msg)) to a list."""
        out = keep if keep is not None else []
        self.node.create_subscription(msg_type, topic, lambda m: out.append((time.monotonic(), m)), qos)
        return out

    def publisher(self, msg_type, topic: str, qos=10):
        return self.node.create_publisher(msg_type, topic, qos)

    def wait_for_subscriber(self, pub, timeout: float = 5.0) -> None:
        self.spin_until(lambda: pub.get_subscription_count() > 0, timeout, f"a subscriber on {pub.topic_name}")

    def wait_for_publisher(self, topic: str, timeout: float = 5.0) -> None:
        """Spin until a publisher on ``topic`` is discovered (then a little more for the match): a collector
        created after the node started must not miss output published right after."""
        self.spin_until(lambda: self.node.count_publishers(topic) > 0, timeout, f"a publisher on {topic}")
        self.spin_for(0.2)

    def call(self, srv_type, name: str, request, timeout: float = 5.0, settle: float = 0.5):
        """Call a service once and return its response. ``service_is_ready`` says this side has matched the
        server; DDS matches each endpoint on its own, so the server may not yet have matched this client's
        response reader and would drop its response ("failed to send response (timeout)"): the call waits
        ``settle`` s more before sending, as wait_for_publisher does. Not retried: a request may change state."""
        cli = self.node.create_client(srv_type, name)
        self.spin_until(lambda: cli.service_is_ready(), timeout, f"service {name}")
        self.spin_for(settle)
        fut = cli.call_async(request)
        self.spin_until(fut.done, timeout, f"response of {name}")
        self.node.destroy_client(cli)
        return fut.result()

    def set_parameters(self, node_name: str, values: dict, timeout: float = 5.0):
        """SetParameters on a remote node; returns the list of SetParametersResult."""
        from rcl_interfaces.srv import SetParameters
        from rclpy.parameter import Parameter

        req = SetParameters.Request()
        req.parameters = [Parameter(k, value=v).to_parameter_msg() for k, v in values.items()]
        return self.call(SetParameters, f"{node_name}/set_parameters", req, timeout).results

    def get_parameters(self, node_name: str, names: list[str], timeout: float = 5.0) -> dict:
        from rcl_interfaces.srv import GetParameters
        from rclpy.parameter import parameter_value_to_python

        req = GetParameters.Request()
        req.names = list(names)
        res = self.call(GetParameters, f"{node_name}/get_parameters", req, timeout)
        return {n: parameter_value_to_python(v) for n, v in zip(names, res.values)}

    def now_ns(self) -> int:
        return int(self.node.get_clock().now().nanoseconds)

    # -- teardown
    def close(self) -> None:
        import rclpy

        for p in self.procs:
            p.cleanup()
        self.procs.clear()
        try:
            self.executor.shutdown(timeout_sec=1.0)
            self.node.destroy_node()
        finally:
            rclpy.try_shutdown(context=self.context)
            for k, v in self._saved_env.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
            if self._own_domain:
                release_domain_id(self.domain_id)


@pytest.fixture
def ros():
    """A RosHarness for one test (own domain id); processes and rclpy are cleaned up afterwards."""
    h = RosHarness()
    try:
        yield h
    finally:
        h.close()


__all__ = ["RosHarness", "NodeProcess", "allocate_domain_id", "release_domain_id", "ros_env", "ros", "BIN_DIR",
           "REPO"]
