"""Rebuild a rosbag2 directory whose recorder died (SIGKILL, power cut): ``peel bag reindex``.

A recorder that is killed leaves its storage file without metadata.yaml (and an MCAP file without its
summary and footer), which rosbags cannot open. This module reads what was durably written and writes a
complete bag (storage file + metadata.yaml) in its place, like ``ros2 bag reindex``:

- MCAP: the records are scanned from the start; every complete chunk (and top-level schema, channel and
  message record) is recovered. A record that runs past the end of the file (a torn write) ends the scan;
  a chunk that does not decode (bad CRC, bad compression, bad inner record) is skipped and counted.
- sqlite3: the database is opened read-write so that SQLite rolls back an interrupted transaction (its
  hot journal); every committed message is recovered. A database SQLite cannot open is an error naming
  the file.

The recovered messages are written with the ``rosbags`` writer to a temporary directory next to the bag,
then swapped in: the original storage file is kept as ``<file>.orig`` unless ``keep_original=False``.
Plain Python (rosbags), no ROS.
"""
from __future__ import annotations

import os
import shutil
import sqlite3
import struct
import zlib
from dataclasses import dataclass, field
from io import BytesIO
from pathlib import Path
from typing import Callable, Iterator

MCAP_MAGIC = b"\x89MCAP0\r\n"
OP_HEADER, OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_DATA_END = 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x0F


class BagError(Exception):
    """The bag cannot be reindexed; the text names the file and the reason."""


@dataclass
class Topic:
    """One connection as found in the storage file."""
    topic: str
    msgtype: str
    msgdef: str = ""
    digest: str = ""
    serialization_format: str = "cdr"
    qos: list = field(default_factory=list)


@dataclass
class ReindexReport:
    bag: Path
    storage: str                       # "mcap" or "sqlite3"
    files: list[Path]
    messages: int = 0
    per_topic: dict[str, int] = field(default_factory=dict)
    start_ns: int | None = None
    end_ns: int | None = None
    skipped_chunks: int = 0            # chunks that did not decode
    truncated_at: int | None = None    # byte offset of a torn record that ended the scan (MCAP)
    skipped_topics: dict[str, str] = field(default_factory=dict)  # topic -> reason
    notes: list[str] = field(default_factory=list)
    backup: list[Path] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {"bag": str(self.bag), "storage": self.storage, "files": [str(f) for f in self.files],
                "messages": self.messages, "per_topic": dict(self.per_topic),
                "start_ns": self.start_ns, "end_ns": self.end_ns, "skipped_chunks": self.skipped_chunks,
                "truncated_at_byte": self.truncated_at, "skipped_topics": dict(self.skipped_topics),
                "notes": list(self.notes), "backup": [str(b) for b in self.backup]}


# ---- MCAP -----------------------------------------------------------------------------------------------

class _Truncated(Exception):
    pass


def _u(fmt: str, b: BytesIO):
    n = struct.calcsize(fmt)
    raw = b.read(n)
    if len(raw) != n:
        raise _Truncated
    return struct.unpack(fmt, raw)[0]


def _str(b: BytesIO) -> str:
    n = _u("<I", b)
    raw = b.read(n)
    if len(raw) != n:
        raise _Truncated
    return raw.decode("utf-8")


def _bytes(b: BytesIO) -> bytes:
    n = _u("<I", b)
    raw = b.read(n)
    if len(raw) != n:
        raise _Truncated
    return raw


def _map_str(raw: bytes) -> dict[str, str]:
    b = BytesIO(raw)
    out = {}
    while b.tell() < len(raw):
        k = _str(b)
        out[k] = _str(b)
    return out


def _decompress(data: bytes, compression: str, size: int) -> bytes:
    if compression == "":
        return data
    if compression == "zstd":
        try:
            from compression import zstd  # Python >= 3.14
        except ImportError:
            from backports import zstd  # what rosbags uses
        return zstd.decompress(data)
    if compression == "lz4":
        from lz4.frame import decompress
        return decompress(data)
    raise ValueError(f"unsupported chunk compression {compression!r}")


def _mcap_records(buf: BytesIO, end: int):
    """(op, body) of the records in buf up to end; _Truncated if a record runs past end."""
    while buf.tell() < end:
        start = buf.tell()
        head = buf.read(9)
        if len(head) < 9:
            raise _Truncated(start)
        op, n = head[0], struct.unpack("<Q", head[1:])[0]
        if n > end - buf.tell():
            raise _Truncated(start)
        yield start, op, buf.read(n)


def _parse_record(op: int, body: bytes, schemas: dict, channels: dict, msgs: list) -> None:
    b = BytesIO(body)
    if op == OP_SCHEMA:
        sid = _u("<H", b)
        name, enc = _str(b), _str(b)
        schemas[sid] = (name, enc, _bytes(b).decode("utf-8", errors="replace"))
    elif op == OP_CHANNEL:
        cid, sid = _u("<H", b), _u("<H", b)
        topic, menc = _str(b), _str(b)
        meta = _map_str(_bytes(b))
        channels[cid] = (sid, topic, menc, meta)
    elif op == OP_MESSAGE:
        cid = _u("<H", b)
        _seq = _u("<I", b)
        log_time = _u("<Q", b)
        _pub = _u("<Q", b)
        msgs.append((cid, log_time, body[22:]))


def _scan_mcap(path: Path, report: ReindexReport) -> Iterator[tuple[dict, dict, list]]:
    """Yield (schemas, channels, messages) after each complete unit (a chunk or a top-level record)."""
    data = path.read_bytes()
    if len(data) < 8 or data[:8] != MCAP_MAGIC:
        raise BagError(f"{path}: not an MCAP file (bad magic; {len(data)} bytes)")
    buf = BytesIO(data)
    buf.seek(8)
    schemas: dict = {}
    channels: dict = {}
    try:
        for start, op, body in _mcap_records(buf, len(data)):
            if op in (OP_DATA_END, OP_FOOTER):  # the data section is over
                break
            if op == OP_CHUNK:
                msgs: list = []
                s2, c2 = dict(schemas), dict(channels)
                try:
                    b = BytesIO(body)
                    _t0, _t1, usize = _u("<Q", b), _u("<Q", b), _u("<Q", b)
                    crc = _u("<I", b)
                    comp = _str(b)
                    csize = _u("<Q", b)
                    payload = b.read(csize)
                    if len(payload) != csize:
                        raise ValueError("chunk payload shorter than its size field")
                    raw = _decompress(payload, comp, usize)
                    if len(raw) != usize:
                        raise ValueError(f"chunk is {len(raw)} bytes, expected {usize}")
                    if crc and zlib.crc32(raw) != crc:
                        raise ValueError("chunk CRC mismatch")
                    inner = BytesIO(raw)
                    for _s, iop, ibody in _mcap_records(inner, len(raw)):
                        _parse_record(iop, ibody, s2, c2, msgs)
                except (ValueError, _Truncated, UnicodeDecodeError, struct.error, OSError) as e:
                    report.skipped_chunks += 1
                    report.notes.append(f"{path.name}: chunk at byte {start} does not decode "
                                        f"({type(e).__name__}: {e}); skipped")
                    continue
                schemas, channels = s2, c2
                yield schemas, channels, msgs
            elif op in (OP_SCHEMA, OP_CHANNEL, OP_MESSAGE):
                msgs = []
                try:
                    _parse_record(op, body, schemas, channels, msgs)
                except (_Truncated, UnicodeDecodeError, struct.error):
                    report.notes.append(f"{path.name}: record at byte {start} is malformed; skipped")
                    continue
                yield schemas, channels, msgs
            # other records (header, attachments, metadata, message indexes) carry no messages
    except _Truncated as e:
        at = e.args[0] if e.args else None
        report.truncated_at = at
        report.notes.append(f"{path.name}: torn record at byte {at} of {len(data)} (the recorder stopped while "
                            f"writing it): everything before it recovered")


def _mcap_source(path: Path, report: ReindexReport):
    """(Topic key, Topic, t_ns, data) for every recovered message."""
    from rosbags.rosbag2.metadata import parse_qos

    topics: dict[int, Topic] = {}
    for schemas, channels, msgs in _scan_mcap(path, report):
        for cid, t, raw in msgs:
            if cid not in channels:
                report.notes.append(f"{path.name}: message on unknown channel {cid} dropped")
                continue
            if cid not in topics:
                sid, topic, menc, meta = channels[cid]
                name, enc, text = schemas.get(sid, ("", "", ""))
                try:
                    qos = parse_qos(meta["offered_qos_profiles"]) if meta.get("offered_qos_profiles") else []
                except Exception:
                    qos = []
                topics[cid] = Topic(topic, name, text, "", menc or "cdr", qos)
            yield ("mcap", cid), topics[cid], t, raw


# ---- sqlite3 ----------------------------------------------------------------------------------------------

def _sqlite_source(path: Path, report: ReindexReport):
    from rosbags.rosbag2.metadata import parse_qos

    try:
        conn = sqlite3.connect(str(path))  # read-write: a hot journal (uncommitted transaction) is rolled back
        cols = {r[1] for r in conn.execute("PRAGMA table_info(topics)")}
        if not cols:
            raise BagError(f"{path}: no 'topics' table (not a rosbag2 sqlite3 database)")
        defs = {}
        if conn.execute("SELECT count(*) FROM sqlite_master WHERE type='table' AND name='message_definitions'"
                        ).fetchone()[0]:
            for ttype, enc, text, digest in conn.execute(
                    "SELECT topic_type, encoding, encoded_message_definition, type_description_hash "
                    "FROM message_definitions"):
                defs[ttype] = (text, digest)
        sel = ["id", "name", "type", "serialization_format"]
        sel.append("offered_qos_profiles" if "offered_qos_profiles" in cols else "''")
        sel.append("type_description_hash" if "type_description_hash" in cols else "''")
        topics = {}
        for tid, name, ttype, sfmt, qos, digest in conn.execute(f"SELECT {', '.join(sel)} FROM topics"):
            try:
                q = parse_qos(qos) if qos else []
            except Exception:
                q = []
            text, d2 = defs.get(ttype, ("", ""))
            topics[tid] = Topic(name, ttype, text, digest or d2, sfmt or "cdr", q)
    except sqlite3.DatabaseError as e:
        raise BagError(f"{path}: SQLite cannot read it ({e})") from None
    try:
        last = 0
        while True:  # in id order, in batches, so a damaged page late in the file keeps what came before
            rows = conn.execute("SELECT id, topic_id, timestamp, data FROM messages WHERE id > ? ORDER BY id "
                                "LIMIT 2000", (last,)).fetchall()
            if not rows:
                break
            for mid, tid, t, data in rows:
                last = mid
                if tid not in topics:
                    report.notes.append(f"{path.name}: message {mid} on unknown topic id {tid} dropped")
                    continue
                yield ("sqlite3", tid), topics[tid], int(t), bytes(data)
    except sqlite3.DatabaseError as e:
        report.notes.append(f"{path.name}: SQLite error after message id {last} ({e}); messages up to it recovered")
    finally:
        conn.close()


# ---- driver -----------------------------------------------------------------------------------------------

def find_storage(path: str | Path) -> tuple[Path, str, list[Path]]:
    """(bag directory, storage id, storage files) of a bag directory or one of its storage files."""
    p = Path(path)
    if not p.exists():
        raise BagError(f"{p}: no such file or directory")
    if p.is_file():
        if p.suffix not in (".mcap", ".db3"):
            raise BagError(f"{p}: not a rosbag2 storage file (.mcap or .db3) or bag directory")
        bag, files = p.parent, [p]
    else:
        bag = p
        files = sorted(p.glob("*.mcap")) + sorted(p.glob("*.db3"))
        if not files:
            raise BagError(f"{p}: no .mcap or .db3 storage file in this directory")
    kinds = {f.suffix for f in files}
    if len(kinds) > 1:
        raise BagError(f"{bag}: holds both .mcap and .db3 files; reindex one of them ({', '.join(f.name for f in files)})")
    return bag, ("mcap" if ".mcap" in kinds else "sqlite3"), files


def reindex(path: str | Path, keep_original: bool = True,
            progress: Callable[[int], None] | None = None) -> ReindexReport:
    """Recover every durably written message of a bag and write it back as a complete rosbag2 (see module doc).

    Raises BagError naming the file when nothing can be recovered.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    bag, storage, files = find_storage(path)
    report = ReindexReport(bag=bag, storage=storage, files=files)
    for f in files:
        if f.stat().st_size == 0:
            raise BagError(f"{f}: empty file (the recorder wrote nothing to it)")
    ts = get_typestore(Stores.ROS2_JAZZY)
    tmp = bag.parent / f".{bag.name}.reindex-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    tmp.mkdir()
    out_dir = tmp / files[0].stem
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    writer = Writer(out_dir, version=9, storage_plugin=plugin)
    conns: dict = {}
    ok = False
    try:
        writer.open()
        for f in files:
            src = _mcap_source(f, report) if storage == "mcap" else _sqlite_source(f, report)
            for key, top, t, raw in src:
                key = (f,) + key
                conn = conns.get(key)
                if conn is None and top.topic in report.skipped_topics:
                    continue
                if conn is None:
                    same = [c for k, c in conns.items() if c.topic == top.topic and c.msgtype == top.msgtype]
                    if same:
                        conn = same[0]  # the same topic in another file of a split bag
                    else:
                        try:
                            if top.msgdef and top.digest:
                                conn = writer.add_connection(top.topic, top.msgtype, msgdef=top.msgdef,
                                                             rihs01=top.digest,
                                                             serialization_format=top.serialization_format,
                                                             offered_qos_profiles=top.qos)
                            else:
                                conn = writer.add_connection(top.topic, top.msgtype, typestore=ts,
                                                             serialization_format=top.serialization_format,
                                                             offered_qos_profiles=top.qos)
                        except Exception as e:
                            report.skipped_topics[top.topic] = (f"type {top.msgtype!r} has no usable definition "
                                                                f"({type(e).__name__}: {e})")
                            continue
                    conns[key] = conn
                writer.write(conn, t, raw)
                report.messages += 1
                report.per_topic[top.topic] = report.per_topic.get(top.topic, 0) + 1
                report.start_ns = t if report.start_ns is None else min(report.start_ns, t)
                report.end_ns = t if report.end_ns is None else max(report.end_ns, t)
                if progress is not None and report.messages % 1000 == 0:
                    progress(report.messages)
        if report.messages == 0:
            report.notes.append("no complete message in the storage file(s): the bag is empty")
        writer.close()
        ok = True
    finally:
        if not ok:
            try:
                writer.abort()
            except Exception:
                pass
            shutil.rmtree(tmp, ignore_errors=True)
    # swap in: keep the originals, move the new storage file and metadata.yaml into the bag
    new_files = [p for p in out_dir.iterdir() if p.name != "metadata.yaml"]
    for f in files:
        b = f.with_name(f.name + ".orig")
        k = 1
        while b.exists():
            b = f.with_name(f"{f.name}.orig{k}")
            k += 1
        f.rename(b)
        report.backup.append(b)
        for side in (f.with_name(f.name + "-journal"), f.with_name(f.name + "-wal"), f.with_name(f.name + "-shm")):
            if side.exists():
                side.unlink()  # consumed by the recovery above
    for nf in new_files:
        shutil.move(str(nf), str(bag / nf.name))
    os.replace(out_dir / "metadata.yaml", bag / "metadata.yaml")
    shutil.rmtree(tmp, ignore_errors=True)
    if not keep_original:
        for b in report.backup:
            b.unlink()
        report.backup = []
    return report


__all__ = ["BagError", "ReindexReport", "find_storage", "reindex"]
