"""``peel bag``: rosbag2 maintenance. ``peel bag reindex BAG`` rebuilds a bag whose recorder died (SIGKILL,
power cut) from its storage file: metadata.yaml and, for MCAP, the summary (peel_ros.core.recording.reindex)."""
from __future__ import annotations

import sys

from peel_ros.cli import UserError, emit_json


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("bag", help="rosbag2 maintenance (reindex a bag left by a crashed recorder)")
    sub = p.add_subparsers(dest="bag_command", metavar="ACTION")
    sub.required = True
    r = sub.add_parser("reindex", help="rebuild metadata.yaml (and the MCAP summary) from the storage file",
                       description="Rebuild metadata.yaml (and the MCAP summary) of a bag left by a killed "
                                   "recorder. Recovers every message durably written to a bag's .mcap or .db3 file and "
                                   "writes the bag back complete, readable by rosbags, peel vision and peel gap. "
                                   "An MCAP file torn by a crash keeps every chunk before the torn record; an "
                                   "sqlite3 database keeps every committed message. The original storage file "
                                   "is kept as <file>.orig unless --no-backup.")
    r.add_argument("bag", help="rosbag2 directory (or its .mcap / .db3 file)")
    r.add_argument("--no-backup", action="store_true", help="delete the original storage file once rewritten")
    r.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    r.add_argument("--no-progress", action="store_true", help="no progress line on stderr")
    r.set_defaults(func=run_reindex)


def run_reindex(args) -> int:
    from peel_ros.core.recording.reindex import BagError, reindex

    def progress(n: int) -> None:
        if not args.no_progress and not args.json:
            print(f"\r  {n} messages recovered", end="", file=sys.stderr, flush=True)

    try:
        rep = reindex(args.bag, keep_original=not args.no_backup, progress=progress)
    except BagError as e:
        raise UserError(str(e)) from None
    if not args.no_progress and not args.json and rep.messages >= 1000:
        print(file=sys.stderr)
    if args.json:
        emit_json(rep.as_dict())
        return 0
    span = ""
    if rep.start_ns is not None:
        span = f", {(rep.end_ns - rep.start_ns) * 1e-9:.3f} s of bag time"
    print(f"{rep.bag}: {rep.messages} messages on {len(rep.per_topic)} topics recovered from "
          f"{', '.join(f.name for f in rep.files)} ({rep.storage}){span}")
    for topic, n in sorted(rep.per_topic.items()):
        print(f"  {topic:48s} {n:8d}")
    for note in rep.notes:
        print(f"  note: {note}")
    for topic, why in rep.skipped_topics.items():
        print(f"  skipped {topic}: {why}")
    for b in rep.backup:
        print(f"  original kept as {b} (delete it once the bag reads well)")
    print(f"  wrote {rep.bag / 'metadata.yaml'}")
    return 0
