"""``finder view``: what an MCAP recording holds (channels, counts, the episode metrics), or recover one.

Open the file itself in Foxglove for pictures; this is the quick look from a terminal or CI log.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from finder.errors import FinderError


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    parser = subparsers.add_parser("view", help="summarise an MCAP recording (channels, counts, metrics)")
    parser.add_argument("recording", type=Path, help="a .mcap file written by `finder demo --record`")
    parser.add_argument("--recover", type=Path, default=None, metavar="OUT.mcap",
                        help="first rebuild a file whose writer was killed into OUT.mcap")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        from twin.recording.mcap_reader import channel_summaries, read_messages, recover_recording
    except ImportError as error:
        raise FinderError("viewing recordings needs the 'record' extra (pip install 'finder-twin[record]')") from error
    if not args.recording.is_file():
        raise FinderError(f"no recording at {args.recording}")
    path = args.recording
    if args.recover is not None:
        recover_recording(path, args.recover)
        path = args.recover
        print(f"recovered into {path}")
    for topic, summary in sorted(channel_summaries(path).items()):
        print(f"{topic:32s} {summary.schema_name:30s} {summary.message_count:6d}")
    for message in read_messages(path, ["/metrics"]):
        print(json.dumps(message.value, indent=1, sort_keys=True))
    return 0
