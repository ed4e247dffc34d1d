"""``--record FILE.mcap`` and ``--live`` of the commands that run a search (``finder demo``, ``finder run``)."""

from __future__ import annotations

import argparse
from contextlib import ExitStack
from pathlib import Path
from typing import TYPE_CHECKING

from finder.errors import ConfigError, FinderError

if TYPE_CHECKING:
    from twin.recording.recorder import Recorder


def add_recording_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--record", type=Path, default=None, metavar="FILE.mcap",
                        help="also write an MCAP recording of every decision step (opens in Foxglove)")
    parser.add_argument("--live", action="store_true",
                        help="serve every decision step live to Foxglove while the robot searches (the live extra)")
    parser.add_argument("--live-host", default=None, metavar="HOST",
                        help="address the live server binds (default 127.0.0.1: this machine only)")
    parser.add_argument("--live-port", type=int, default=None, metavar="PORT",
                        help="port of the live server (default 8765; 0 = any free port)")


def open_recording(stack: ExitStack, args: argparse.Namespace) -> Path | Recorder | None:
    """What an episode records to: ``--record``'s path (the episode opens it), or with ``--live`` a live
    recorder closed with ``stack`` that also writes the ``--record`` file."""
    if not args.live:
        if args.live_host is not None or args.live_port is not None:
            raise ConfigError("--live-host and --live-port set up --live: give --live too")
        return args.record
    try:
        from twin.recording.live import DEFAULT_HOST, DEFAULT_PORT, LiveRecorder
        from twin.recording.mcap_writer import McapSink
    except ImportError as error:
        raise FinderError("--live needs the 'live' extra (pip install 'finder-twin[live]')") from error
    host = DEFAULT_HOST if args.live_host is None else args.live_host
    port = DEFAULT_PORT if args.live_port is None else args.live_port
    also = () if args.record is None else (McapSink(args.record),)
    recorder = stack.enter_context(LiveRecorder(host, port, also=also))
    print(f"serving the search live: open {recorder.url} in Foxglove (Open connection, Foxglove WebSocket)",
          flush=True)
    return recorder


def open_recorder(stack: ExitStack, args: argparse.Namespace) -> Recorder | None:
    """As :func:`open_recording`, the MCAP file opened here too (for a loop that is not an episode's)."""
    recording = open_recording(stack, args)
    if recording is None or not isinstance(recording, Path):
        return recording
    try:
        from twin.recording.mcap_writer import McapRecorder
    except ImportError as error:
        raise FinderError("--record needs the 'record' extra (pip install 'finder-twin[record]')") from error
    return stack.enter_context(McapRecorder(recording))
