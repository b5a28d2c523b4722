"""Point tracks in the MOTChallenge layout, as UP-COUNT-TRACK and the uav-dot-track anchors use it.

Layouts read and written::

    <root>/<seq>/seqinfo.ini     [Sequence] seqLength = <frames> (key names are case-insensitive)
    <root>/<seq>/gt/gt.txt       frame, id, left, top, width, height, conf, -1, -1, -1
    <tracks>/<seq>.txt           the same rows, one file per sequence (TrackEval's tracker files)

Frames are numbered from 1. dotloc's tracks are *points*; a point ``(x, y)`` is written as the
``box_size`` x ``box_size`` box centred on it (``left = x - box_size / 2``), and a box is read
back as its centre. UP-COUNT-TRACK's files hold 20 x 20 boxes whose centre is the head point
(see shared/data/upcount-track-gt-sample/README.md), so ``box_size=20`` is the default.
"""

from __future__ import annotations

import configparser
import io
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from dotloc.errors import DataError

BOX_SIZE = 20.0


@dataclass
class TrackSet:
    """Tracks of one sequence: rows of (frame, id, x, y, confidence), frames 1-based.

    ``length`` is the number of frames of the sequence (``seqLength``); frames without a row
    hold nobody.
    """

    name: str
    length: int
    rows: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))

    def __post_init__(self) -> None:
        self.rows = np.asarray(self.rows, dtype=float).reshape(-1, 5)

    @property
    def ids(self) -> np.ndarray:
        """The distinct track ids, sorted."""
        return np.unique(self.rows[:, 1]).astype(np.int64)

    @property
    def n_ids(self) -> int:
        """Number of distinct track ids (the sequence's count of people for Tr-MAE)."""
        return len(np.unique(self.rows[:, 1]))

    def frame(self, t: int) -> np.ndarray:
        """Rows of frame ``t`` (1-based)."""
        return self.rows[self.rows[:, 0] == t]

    def by_frame(self) -> list[np.ndarray]:
        """Rows of frames 1..length, one array each (empty where nobody is)."""
        order = np.argsort(self.rows[:, 0], kind="stable")
        rows = self.rows[order]
        frames = rows[:, 0].astype(np.int64)
        cuts = np.searchsorted(frames, np.arange(1, self.length + 2))
        return [rows[cuts[t] : cuts[t + 1]] for t in range(self.length)]


def read_seqinfo_fields(seq_dir: str | os.PathLike) -> dict[str, str]:
    """The ``[Sequence]`` keys of ``<seq_dir>/seqinfo.ini``, lower-cased (``seqlength``, ``imdir``,
    ``framerate``, ``altitude``, ``pxpermetre``, ...); empty when the file or the section does
    not exist.

    Raises:
        DataError: the file exists but is not an INI file.
    """
    path = Path(seq_dir) / "seqinfo.ini"
    if not path.is_file():
        return {}
    parser = configparser.ConfigParser()
    try:
        parser.read_string(path.read_text(encoding="utf-8", errors="replace"))
    except configparser.Error as err:
        raise DataError(
            f"{path}: cannot read '[Sequence] seqLength' ({type(err).__name__}: {err})."
        ) from None
    return dict(parser["Sequence"]) if parser.has_section("Sequence") else {}


def seqinfo_number(fields: dict[str, str], key: str, seq_dir: str | os.PathLike) -> float | None:
    """``fields[key]`` of :func:`read_seqinfo_fields` as a number, ``None`` when missing.

    Raises:
        DataError: the value is not a finite number.
    """
    value = fields.get(key.lower())
    if value is None or value.strip() == "":
        return None
    try:
        number = float(value)
    except ValueError:
        number = float("nan")
    if not np.isfinite(number):
        raise DataError(f"{Path(seq_dir) / 'seqinfo.ini'}: {key}={value!r} is not a number.")
    return number


def read_seqinfo(seq_dir: str | os.PathLike) -> int:
    """The ``seqLength`` of ``<seq_dir>/seqinfo.ini``."""
    path = Path(seq_dir) / "seqinfo.ini"
    if not path.is_file():
        raise DataError(
            f"{path}: missing. A MOTChallenge sequence folder needs seqinfo.ini with "
            "'[Sequence]' and 'seqLength = <frames>'."
        )
    fields = read_seqinfo_fields(seq_dir)
    if "seqlength" not in fields:
        raise DataError(f"{path}: cannot read '[Sequence] seqLength' (no such key or section).")
    value = fields["seqlength"]
    try:
        length = int(value)
    except ValueError:
        raise DataError(f"{path}: seqLength must be an integer, got {value!r}.") from None
    if length < 1:
        raise DataError(f"{path}: seqLength must be >= 1, got {length}.")
    return length


def parse_mot_rows(text: str, source: str, box_size: float | None = None) -> np.ndarray:
    """Rows (frame, id, x, y, conf) of MOTChallenge text (comma- or space-separated).

    A box is read as its centre. ``box_size`` given: every box must have that size (a check
    that points were written as the anchors write them). Empty text gives no rows.
    """
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines()) if ln.strip()]
    if not lines:
        return np.zeros((0, 5))
    out = np.empty((len(lines), 5))
    for k, (number, line) in enumerate(lines):
        parts = line.replace(",", " ").split()
        if len(parts) < 6:
            raise DataError(
                f"{source}, line {number}: expected 'frame, id, left, top, width, height[, conf, "
                f"...]', got {line.strip()!r}."
            )
        try:
            values = [float(v) for v in parts[:7]]
        except ValueError:
            raise DataError(
                f"{source}, line {number}: non-numeric value in {line.strip()!r}."
            ) from None
        frame, pid, left, top, width, height = values[:6]
        conf = values[6] if len(values) > 6 else 1.0
        if not np.isfinite(values).all():
            raise DataError(f"{source}, line {number}: NaN or infinite value in {line.strip()!r}.")
        if frame < 1 or frame != int(frame):
            raise DataError(
                f"{source}, line {number}: frame must be an integer >= 1 (MOTChallenge frames "
                f"start at 1), got {parts[0]!r}."
            )
        if pid != int(pid) or pid < 0:
            raise DataError(
                f"{source}, line {number}: id must be an integer >= 0, got {parts[1]!r}."
            )
        if width <= 0 or height <= 0:
            raise DataError(f"{source}, line {number}: box width and height must be > 0.")
        if box_size is not None and (abs(width - box_size) > 1e-6 or abs(height - box_size) > 1e-6):
            raise DataError(
                f"{source}, line {number}: box {width:g} x {height:g}, expected {box_size:g} x "
                f"{box_size:g} (points are written as boxes of that size)."
            )
        out[k] = (frame, pid, left + width / 2.0, top + height / 2.0, conf)
    _check_unique(out, source)
    return out


def _check_unique(rows: np.ndarray, source: str) -> None:
    if len(rows) < 2:
        return
    keys = rows[:, 0].astype(np.int64) * (1 << 32) + rows[:, 1].astype(np.int64)
    values, counts = np.unique(keys, return_counts=True)
    if (counts > 1).any():
        key = int(values[np.argmax(counts > 1)])
        raise DataError(
            f"{source}: id {key & 0xFFFFFFFF} appears more than once in frame {key >> 32}; "
            "an id may hold one point per frame."
        )


def read_gt_sequence(seq_dir: str | os.PathLike, box_size: float | None = None) -> TrackSet:
    """One sequence ``<seq_dir>/gt/gt.txt`` + ``seqinfo.ini`` (UP-COUNT-TRACK's layout)."""
    seq_dir = Path(seq_dir)
    gt = seq_dir / "gt" / "gt.txt"
    if not gt.is_file():
        raise DataError(f"{gt}: missing. A MOTChallenge sequence folder holds gt/gt.txt.")
    length = read_seqinfo(seq_dir)
    rows = parse_mot_rows(gt.read_text(encoding="utf-8", errors="replace"), str(gt), box_size)
    _check_frames(rows, length, str(gt))
    return TrackSet(seq_dir.name, length, rows)


def _check_frames(rows: np.ndarray, length: int, source: str) -> None:
    if len(rows) and rows[:, 0].max() > length:
        raise DataError(
            f"{source}: frame {int(rows[:, 0].max())} is beyond the sequence's seqLength {length}."
        )


def list_sequences(root: str | os.PathLike) -> list[str]:
    """Sequence folders of a MOTChallenge root (those holding gt/gt.txt), sorted."""
    root = Path(root)
    if not root.is_dir():
        raise DataError(f"{root}: not a folder (expected <root>/<seq>/gt/gt.txt).")
    names = sorted(p.name for p in root.iterdir() if (p / "gt" / "gt.txt").is_file())
    if not names:
        raise DataError(
            f"{root}: no sequence folder with gt/gt.txt found. The MOTChallenge layout is "
            "<root>/<seq>/gt/gt.txt + <root>/<seq>/seqinfo.ini."
        )
    return names


def read_gt_root(
    root: str | os.PathLike, sequences: list[str] | None = None, box_size: float | None = None
) -> list[TrackSet]:
    """Every sequence of a MOTChallenge GT root (or the named ``sequences``)."""
    root = Path(root)
    names = list_sequences(root) if sequences is None else list(sequences)
    for name in names:
        if not (root / name).is_dir():
            raise DataError(f"{root / name}: sequence folder missing.")
    return [read_gt_sequence(root / name, box_size) for name in names]


def read_tracker_file(path: str | os.PathLike, name: str, length: int) -> TrackSet:
    """A TrackEval tracker file ``<seq>.txt`` of sequence ``name`` with ``length`` frames."""
    path = Path(path)
    if not path.is_file():
        raise DataError(
            f"{path}: tracks of sequence {name!r} missing. tracks= holds one <seq>.txt per "
            "ground-truth sequence (an empty file for a sequence without tracks)."
        )
    rows = parse_mot_rows(path.read_text(encoding="utf-8", errors="replace"), str(path))
    _check_frames(rows, length, str(path))
    return TrackSet(name, length, rows)


def read_tracker_root(
    root: str | os.PathLike, gt: list[TrackSet], missing: str = "error"
) -> list[TrackSet]:
    """Tracker files ``<root>/<seq>.txt`` for every GT sequence.

    ``missing``: ``"error"`` (default) or ``"empty"`` (a missing file holds no tracks).
    """
    root = Path(root)
    if not root.is_dir():
        raise DataError(f"{root}: tracks folder not found (expected <tracks>/<seq>.txt).")
    if missing not in ("error", "empty"):
        raise DataError(f"missing must be 'error' or 'empty', got {missing!r}.")
    out = []
    for seq in gt:
        path = root / f"{seq.name}.txt"
        if not path.is_file() and missing == "empty":
            out.append(TrackSet(seq.name, seq.length))
            continue
        out.append(read_tracker_file(path, seq.name, seq.length))
    return out


def format_mot_rows(rows: np.ndarray, box_size: float = BOX_SIZE, decimals: int = 2) -> str:
    """MOTChallenge text of rows (frame, id, x, y, conf): boxes centred on the points."""
    rows = np.asarray(rows, dtype=float).reshape(-1, 5)
    order = np.lexsort((rows[:, 1], rows[:, 0]))
    buf = io.StringIO()
    half = box_size / 2.0
    for frame, pid, x, y, conf in rows[order]:
        buf.write(
            f"{int(frame)},{int(pid)},{x - half:.{decimals}f},{y - half:.{decimals}f},"
            f"{box_size:g},{box_size:g},{conf:.4g},-1,-1,-1\n"
        )
    return buf.getvalue()


def write_seqinfo(seq_dir: str | os.PathLike, length: int, **extra: object) -> Path:
    """``<seq_dir>/seqinfo.ini`` with ``name``, ``seqLength`` and any extra keys."""
    seq_dir = Path(seq_dir)
    seq_dir.mkdir(parents=True, exist_ok=True)
    lines = ["[Sequence]", f"name={seq_dir.name}", f"seqLength={int(length)}"]
    lines += [f"{k}={v}" for k, v in extra.items()]
    path = seq_dir / "seqinfo.ini"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def write_gt_sequence(
    root: str | os.PathLike, tracks: TrackSet, box_size: float = BOX_SIZE, **seqinfo: object
) -> Path:
    """Write ``<root>/<name>/gt/gt.txt`` and ``seqinfo.ini``; returns the sequence folder."""
    seq_dir = Path(root) / tracks.name
    (seq_dir / "gt").mkdir(parents=True, exist_ok=True)
    (seq_dir / "gt" / "gt.txt").write_text(format_mot_rows(tracks.rows, box_size), encoding="utf-8")
    write_seqinfo(seq_dir, tracks.length, **seqinfo)
    return seq_dir


def write_tracker_file(
    path: str | os.PathLike, tracks: TrackSet, box_size: float = BOX_SIZE
) -> Path:
    """Write one TrackEval tracker file (``<seq>.txt``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(format_mot_rows(tracks.rows, box_size), encoding="utf-8")
    return path
