"""trajectory_msgs/JointTrajectory in its wire form (CDR, little endian, as rmw_fastrtps writes it), with numpy.

The trajectory stream is the heaviest message of the graph: 10 messages a second of several hundred points
each. rclpy converts every point to and from a Python object (JointTrajectoryPoint, Duration, four arrays),
which costs the generator and sim_robot a good part of a core between them. :func:`chunk_to_cdr` writes the
bytes a ``Publisher.publish`` of :func:`peel_ros.nodes.common.chunk_to_msg`'s message would send, and
:func:`parse_joint_trajectory` reads them back into what sim_robot's follower takes, without those objects.
Both are checked byte for byte against rclpy's own ``serialize_message`` / ``deserialize_message`` (tests).

Layout (XCDR1): a 4-byte encapsulation header (0x00 0x01 0x00 0x00), then the fields, each aligned to its own
size relative to the end of that header; a sequence is a uint32 count followed by its elements; a string is
a uint32 length including its terminating NUL, the bytes, the NUL.
"""
from __future__ import annotations

import struct

import numpy as np

from peel_ros.core.arm.jtc import PointArrays

ENCAPSULATION_LE = b"\x00\x01\x00\x00"
_U32 = struct.Struct("<I")
_TIME = struct.Struct("<iI")


class CdrError(ValueError):
    """Bytes that are not a JointTrajectory in little-endian CDR (truncated, counts that do not fit, ...)."""


def _pad(o: int, a: int) -> int:
    return (-o) % a


def _point_format(parity: int, sizes: tuple[int, ...]) -> tuple[struct.Struct, int]:
    """The struct of one JointTrajectoryPoint starting at an offset with ``offset % 8 == parity`` (0 or 4),
    with ``sizes`` doubles in positions, velocities, accelerations, effort; and the parity after it."""
    fmt, o = "<", parity
    for n in sizes:
        fmt += "I"
        o += 4
        if n:
            p = _pad(o, 8)
            fmt += "x" * p + f"{n}d"
            o += p + 8 * n
    p = _pad(o, 4)
    fmt += "x" * p + "iI"
    o += p + 8
    return struct.Struct(fmt), o % 8


def _string(s: str) -> bytes:
    b = s.encode("utf-8") + b"\x00"
    return _U32.pack(len(b)) + b


def chunk_to_cdr(chunk, stamp_ns: int, frame_id: str = "") -> bytes:
    """The serialized JointTrajectory of a core.arm.trajectory.Chunk with header.stamp = ``stamp_ns`` (the message
    :func:`peel_ros.nodes.common.chunk_to_msg` builds), ready for ``Publisher.publish(bytes)``."""
    out = bytearray(ENCAPSULATION_LE)
    o = 0

    def put(b: bytes, align: int = 4) -> None:
        nonlocal o
        p = _pad(o, align)
        out.extend(b"\x00" * p + b)
        o += p + len(b)

    put(_TIME.pack(stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000))
    put(_string(frame_id))
    names = list(chunk.joint_names)
    put(_U32.pack(len(names)))
    for n in names:
        put(_string(n))
    tfs_ns = np.round(np.asarray(chunk.time_from_start) * 1e9).astype(np.int64)
    m = len(tfs_ns)
    put(_U32.pack(m))
    pos, vel, acc = (np.asarray(a, float).reshape(m, -1) for a in (chunk.positions, chunk.velocities,
                                                                  chunk.accelerations))
    sizes = (pos.shape[1], vel.shape[1], acc.shape[1], 0)
    fmts = {0: _point_format(0, sizes), 4: _point_format(4, sizes)}
    par = o % 8
    vals = np.concatenate([pos, vel, acc], axis=1).tolist()
    a, b = sizes[0], sizes[0] + sizes[1]
    parts = [out]
    for k in range(m):
        st, par = fmts[par]
        ns = int(tfs_ns[k])
        v = vals[k]
        parts.append(st.pack(sizes[0], *v[:a], sizes[1], *v[a:b], sizes[2], *v[b:], 0,
                             ns // 1_000_000_000, ns % 1_000_000_000))
    return b"".join(parts)


def _point_layout(parity: int, sizes: tuple[int, ...]):
    """Offsets within one point that starts at ``offset % 8 == parity``: (size, parity after, the four count
    offsets, the four data offsets, the time_from_start offset)."""
    o = parity
    counts, data = [], []
    for n in sizes:
        o += _pad(o, 4)
        counts.append(o - parity)
        o += 4
        if n:
            o += _pad(o, 8)
        data.append(o - parity)
        o += 8 * n
    o += _pad(o, 4)
    t = o - parity
    o += 8
    return o - parity, o % 8, counts, data, t


def parse_joint_trajectory(buf: bytes):
    """Serialized JointTrajectory -> (joint_names, points, stamp_s) as sim_robot's follower takes them:
    ``points`` a :class:`PointArrays`. A stamp or a time_from_start whose nanosec is not below 1e9 gives NaN
    (refused by the follower). CdrError if the bytes are not a well-formed little-endian JointTrajectory.

    Points that all have the first point's array sizes (any stream a JTC accepts) are read at once with numpy;
    others point by point."""
    n_buf = len(buf)
    if n_buf < 4 or buf[:2] != b"\x00\x01":
        raise CdrError("not a little-endian CDR message (encapsulation header)")
    base = 4
    end = n_buf - base
    o = 0

    def u32() -> int:
        nonlocal o
        o += _pad(o, 4)
        if o + 4 > end:
            raise CdrError("truncated")
        v = _U32.unpack_from(buf, base + o)[0]
        o += 4
        return v

    def string() -> str:
        nonlocal o
        n = u32()
        if n == 0 or o + n > end:
            raise CdrError("string length out of range")
        b = bytes(buf[base + o:base + o + n])
        o += n
        if b[-1:] != b"\x00":
            raise CdrError("string without its terminating NUL")
        try:
            return b[:-1].decode("utf-8")
        except UnicodeDecodeError:
            raise CdrError("string is not UTF-8") from None

    def time_s() -> float:
        nonlocal o
        o += _pad(o, 4)
        if o + 8 > end:
            raise CdrError("truncated")
        sec, nsec = _TIME.unpack_from(buf, base + o)
        o += 8
        return sec + nsec * 1e-9 if nsec < 1_000_000_000 else float("nan")

    stamp = time_s()
    string()  # header.frame_id
    n_names = u32()
    if n_names * 5 > end - o:
        raise CdrError("joint_names count out of range")
    names = [string() for _ in range(n_names)]
    m = u32()
    if m * 24 > end - o:  # the smallest point: four counts and a Duration
        raise CdrError("points count out of range")
    if m == 0:
        z = np.empty((0, 0))
        return names, PointArrays(np.empty(0), z, z, z), stamp
    fast = _points_uniform(buf, base, o, m, end)
    if fast is not None:
        return names, fast, stamp
    tfs, arrays = [], ([], [], [])
    frombuffer = np.frombuffer
    for _ in range(m):
        for j in range(4):
            n = u32()
            if n:
                o += _pad(o, 8)
                if o + 8 * n > end:
                    raise CdrError("truncated")
                if j < 3:
                    arrays[j].append(frombuffer(buf, "<f8", n, base + o).astype(float))
                o += 8 * n
            elif j < 3:
                arrays[j].append(np.empty(0))
        tfs.append(time_s())
    # ragged: a list of points, which the follower's checks refuse with the point named
    return names, list(zip(tfs, *arrays)), stamp


def _points_uniform(buf, base: int, o: int, m: int, end: int) -> PointArrays | None:
    """The points at relative offset ``o`` read with numpy, if every point has the first one's array sizes;
    None otherwise (or if anything does not fit: the point-by-point reader then names the problem)."""
    sizes = []
    q = o
    for _ in range(4):  # the first point's sizes
        q += _pad(q, 4)
        if q + 4 > end:
            return None
        n = _U32.unpack_from(buf, base + q)[0]
        sizes.append(n)
        q += 4 + (_pad(q + 4, 8) if n else 0) + 8 * n
        if q > end:
            return None
    sizes = tuple(sizes)
    lay = {0: _point_layout(0, sizes), 4: _point_layout(4, sizes)}
    starts = np.empty(m, np.int64)
    pars = np.empty(m, np.int64)
    p, s = o % 8, o
    for k in range(m):
        starts[k], pars[k] = s, p
        size, p, *_ = lay[p]
        s += size
    if s > end:
        return None
    u4 = np.frombuffer(buf, "<u4", (base + end) // 4)
    i4 = u4.view("<i4")
    sel = pars == 0

    def field(index: int, j: int | None = None) -> np.ndarray:
        a, b = lay[0][index], lay[4][index]
        if j is not None:
            a, b = a[j], b[j]
        return starts + np.where(sel, a, b)

    for j in range(4):
        if np.any(u4[(base + field(2, j)) // 4] != sizes[j]):
            return None
    f8 = np.frombuffer(buf, "<f8", end // 8, base)
    arrays = []
    for j in range(3):
        n = sizes[j]
        if n:
            idx = field(3, j)[:, None] // 8 + np.arange(n)
            arrays.append(f8[idx].astype(float))
        else:
            arrays.append(np.empty((m, 0)))
    t = (base + field(4)) // 4
    nsec = u4[t + 1].astype(np.int64)
    tfs = i4[t].astype(float) + nsec * 1e-9
    tfs[nsec >= 1_000_000_000] = np.nan
    return PointArrays(tfs, *arrays)
