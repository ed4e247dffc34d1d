"""The results file: one JSON object per line, one line per (episode, method), appended and fsync'd per row.

A crash can only damage the LAST line, and only as a partial write: bytes without the final newline
(a row and its newline go out in one write). Readers skip such a tail and the writer trims it before
appending, so every complete earlier row survives. Any other damage, a complete line that is not a
row included, is a ``ResultsFileError`` naming the line, rather than silently dropped data.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import IO

from finder.errors import read_bounded
from twin.evaluation.row import EpisodeRow
from twin.trials.errors import ResultsFileError

MAX_RESULTS_BYTES = 1 << 30  # 1 GiB: about a million rows


def _parse(line: bytes, number: int, path: Path | str) -> EpisodeRow:
    try:
        return EpisodeRow.from_json_dict(json.loads(line, parse_constant=_no_constant))
    except (ValueError, TypeError, RecursionError) as exc:
        raise ResultsFileError(f"{path}: line {number} is not a valid results row ({str(exc)[:300]})") from exc


def _no_constant(name: str) -> float:
    raise ValueError(f"{name} is not a number a results file holds (the writer stores null)")


def read_results(path: Path | str) -> list[EpisodeRow]:
    """Every complete row in file order; a missing file is empty; a half-written last line is ignored."""
    path = Path(path)
    if not path.exists():
        return []
    return parse_results(read_bounded(path, MAX_RESULTS_BYTES, ResultsFileError, "results file"), path)


def parse_results(data: bytes, source: Path | str = "<results>") -> list[EpisodeRow]:
    """The rows of a results file's bytes (see ``read_results``); damage before the last line is a
    ``ResultsFileError`` naming the line."""
    lines = data.split(b"\n")
    rows: list[EpisodeRow] = []
    torn = len(lines) - 1 if lines[-1].strip() else -1  # bytes after the last newline: a write cut short
    for i, raw in enumerate(lines):
        if not raw.strip():
            continue
        try:
            rows.append(_parse(raw, i + 1, source))
        except ResultsFileError:
            if i == torn:
                break  # torn write of the final row: it is rerun on resume
            raise
    return rows


def latest_rows(rows: Iterable[EpisodeRow]) -> list[EpisodeRow]:
    """One row per (episode, method): the last one written (a retried episode supersedes its failure)."""
    by_key: dict[tuple[str, str], EpisodeRow] = {}
    for row in rows:
        by_key.pop(row.key, None)
        by_key[row.key] = row
    return list(by_key.values())


def _trim_torn_tail(path: Path) -> bytes:
    """Cut bytes after the last newline that are not a row (a write cut short) so appends start on a clean
    line; a complete row that only lacks its newline gets one. Returns what was cut (empty when nothing was)."""
    if not path.exists():
        return b""
    data = read_bounded(path, MAX_RESULTS_BYTES, ResultsFileError, "results file")
    cut = data.rfind(b"\n") + 1  # start of the bytes after the last newline
    tail = data[cut:]
    if not tail.strip():
        return b""
    try:
        _parse(tail, 0, path)
        ok = True
    except ResultsFileError:
        ok = False
    with path.open("r+b") as fh:
        if ok:
            fh.seek(len(data))
            fh.write(b"\n")
        else:
            fh.truncate(cut)
        fh.flush()
        os.fsync(fh.fileno())
    return b"" if ok else tail


class ResultsWriter:
    """Append-only writer; each ``write`` is one line, flushed and fsync'd before it returns."""

    def __init__(self, path: Path | str, *, fsync: bool = True) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.torn_tail = _trim_torn_tail(self.path)  # a half-written last row cut off (a run killed mid-write)
        self._fsync = fsync
        self._fh: IO[bytes] | None = self.path.open("ab")

    def write(self, row: EpisodeRow) -> None:
        if self._fh is None:
            raise ValueError("ResultsWriter is closed")
        line = json.dumps(row.to_json_dict(), allow_nan=False, sort_keys=True) + "\n"
        self._fh.write(line.encode("utf-8"))
        self._fh.flush()
        if self._fsync:
            os.fsync(self._fh.fileno())

    def close(self) -> None:
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def __enter__(self) -> ResultsWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# Left out of the digest: provenance (it differs by machine and commit) and the contact fields, so that
# digests of results files written without them still reproduce; wall time is blanked.
_NOT_DIGESTED = ("config_hash", "code_version", "contacts", "contact_s")


def results_digest(rows: Iterable[EpisodeRow]) -> str:
    """16 hex digits of SHA-256 over the rows (order-free), every outcome field: two runs whose episodes
    came out the same have the same digest, on any machine and at any commit."""
    payload = sorted(json.dumps({**{k: v for k, v in r.to_json_dict().items() if k not in _NOT_DIGESTED},
                                 "wall_time_s": None}, sort_keys=True) for r in rows)
    return hashlib.sha256("\n".join(payload).encode("utf-8")).hexdigest()[:16]


def code_versions_line(rows: Sequence[EpisodeRow]) -> str:
    """Which code wrote the counted rows. A resume keeps rows whose configuration hash matches, whatever
    commit wrote them, so a table can mix code versions; that is sound only where they behave alike."""
    versions = Counter(r.code_version or "unrecorded" for r in rows)
    line = "code versions of the counted rows: " + ", ".join(f"{v} ({n})" for v, n in versions.most_common())
    if len(versions) > 1:
        line += ("\nWARNING: the rows come from more than one code version; check that no commit between them"
                 " changes behaviour (benchmarks/check_pinned.py) before reading them as one run")
    return line
