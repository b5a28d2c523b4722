"""Write a synthetic set in the UP-COUNT layout, cache it, regenerate it when its config changes.

Layout (the same reader reads UP-COUNT and this)::

    <root>/train.txt, val.txt, test.txt                 one sequence folder name per line
    <root>/test_held_out.txt                            the held-out-style test sequences
    <root>/images/<seq>/<seq>__<frame>__<altitude>.jpg
    <root>/labels/<seq>/<seq>__<frame>__<altitude>.txt  one "x y" row ("%.2f %.2f") per head
    <root>/synthetic.json                               manifest, written last

``test.txt`` holds in-style sequences (the families train and val use), ``test_held_out.txt`` as
many sequences with the same altitudes, crowd sizes and labelled heads (each matches its in-style
twin's) in the held-out families only; the
manifest's ``families`` maps every sequence to its family per factor, ``style_pools`` lists the
in-style and held-out families.

Sequences are independent (one random stream each), so a process pool renders them in any
order with byte-identical results.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import shutil
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from tqdm import tqdm

from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.data.synthetic.manifest import (
    GENERATOR,
    GENERATOR_VERSION,
    MANIFEST,
    MARKER,
    config_hash,
    differences,
    is_current,
    write_manifest,
)
from dotloc.data.synthetic.sequence import (
    ALL_SPLITS,
    HELD_OUT_SPLIT,
    SequencePlan,
    SequenceRenderer,
    plan_sequences,
)
from dotloc.errors import ConfigError, DataError

LOCK = ".synthetic.lock"
#: ``test_styles`` value -> the split (file ``<root>/<split>.txt``) that holds that test set
TEST_SPLITS = {"in_style": "test", "held_out": HELD_OUT_SPLIT}
_OURS = (
    "images",
    "labels",
    "train.txt",
    "val.txt",
    "test.txt",
    f"{HELD_OUT_SPLIT}.txt",
    MANIFEST,
    MANIFEST + ".tmp",
    MARKER,
)


def split_for_test_styles(test_styles: str) -> str:
    """The split name for ``test_styles`` (``in_style`` -> ``test``, ``held_out`` ->
    ``test_held_out``); ConfigError for anything else."""
    if test_styles not in TEST_SPLITS:
        raise ConfigError(
            f"test_styles={test_styles!r}: choose one of {sorted(TEST_SPLITS)} (in_style: "
            "test.txt, the families training uses; held_out: test_held_out.txt, families "
            "training never sees)"
        )
    return TEST_SPLITS[test_styles]


def format_points(points: np.ndarray) -> str:
    """Label file text: one ``"%.2f %.2f"`` row per point; empty for no points."""
    return "".join(f"{x:.2f} {y:.2f}\n" for x, y in np.asarray(points, np.float64).reshape(-1, 2))


def encode_jpeg(image_rgb: np.ndarray, quality: int) -> bytes:
    """JPEG bytes of an RGB uint8 image."""
    ok, buf = cv2.imencode(
        ".jpg", cv2.cvtColor(image_rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, int(quality)]
    )
    if not ok:
        raise DataError("OpenCV could not encode a JPEG frame; check the OpenCV installation")
    return buf.tobytes()


def _write_sequence(params: dict[str, Any], plan: SequencePlan, root: str) -> dict[str, Any]:
    """Render and write one sequence; return its counts and RGB sums for the stats."""
    cv2.setNumThreads(1)
    config = SyntheticConfig.from_mapping(params)
    renderer = SequenceRenderer(config, plan)
    image_dir = Path(root) / "images" / plan.name
    label_dir = Path(root) / "labels" / plan.name
    image_dir.mkdir(parents=True, exist_ok=True)
    label_dir.mkdir(parents=True, exist_ok=True)
    total = np.zeros(3, np.float64)
    total_sq = np.zeros(3, np.float64)
    counts = []
    for frame in renderer:
        data = encode_jpeg(frame.image, config.jpeg_quality)
        (image_dir / f"{frame.stem}.jpg").write_bytes(data)
        (label_dir / f"{frame.stem}.txt").write_text(format_points(frame.points), encoding="ascii")
        counts.append(len(frame.points))
        decoded = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR)[..., ::-1].reshape(
            -1, 3
        )
        x = decoded.astype(np.float64) / 255.0
        total += x.sum(axis=0)
        total_sq += (x * x).sum(axis=0)
    n_pixels = len(counts) * config.size[0] * config.size[1]
    return {
        "name": plan.name,
        "split": plan.split,
        "counts": counts,
        "sum": total,
        "sum_sq": total_sq,
        "pixels": n_pixels,
    }


def _resolve_workers(workers: int | None, n_tasks: int) -> int:
    if workers is None or workers == 0:
        workers = min(os.cpu_count() or 1, 8)
    if not isinstance(workers, int) or workers < 0:
        raise ConfigError(
            "synthetic dataset option 'workers': must be an integer >= 0 (0 = auto), "
            f"got {workers!r}"
        )
    return max(1, min(workers, n_tasks))


def _run(
    params: dict[str, Any], plans: list[SequencePlan], root: Path, workers: int, progress: bool
) -> Iterator[dict]:
    total_frames = sum(p.n_frames for p in plans)
    bar = tqdm(
        total=total_frames, desc="synthetic frames", unit="frame", disable=not progress, leave=False
    )
    try:
        if workers == 1:
            for plan in plans:
                yield _write_sequence(params, plan, str(root))
                bar.update(plan.n_frames)
            return
        method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
        with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context(method)) as pool:
            futures = {
                pool.submit(_write_sequence, params, plan, str(root)): plan for plan in plans
            }
            for future in as_completed(futures):
                yield future.result()
                bar.update(futures[future].n_frames)
    finally:
        bar.close()


def _clear(root: Path) -> None:
    for name in _OURS:
        path = root / name
        if path.is_dir():
            shutil.rmtree(path)
        elif path.exists():
            path.unlink()


def _check_ours(root: Path) -> None:
    """Refuse to overwrite a folder that holds anything but a synthetic set."""
    if not root.exists():
        return
    if not root.is_dir():
        raise DataError(
            f"{root}: exists and is not a folder; choose another synthetic dataset root"
        )
    entries = {p.name for p in root.iterdir()} - {LOCK}
    if entries and not ({MANIFEST, MARKER, MANIFEST + ".tmp"} & entries):
        raise DataError(
            f"{root}: not empty and holds no synthetic.json, so it is not a synthetic set "
            "(maybe a real dataset); refusing to overwrite it. Choose an empty or new folder."
        )


@contextlib.contextmanager
def _locked(root: Path, wait: bool = True):
    """Hold an exclusive lock on ``root`` (POSIX; a no-op elsewhere). With ``wait`` false, a
    lock held by another process (one reading the complete set there) is a DataError at once."""
    root.mkdir(parents=True, exist_ok=True)
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        yield
        return
    with open(root / LOCK, "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
        except BlockingIOError:
            raise DataError(
                f"{root}: another process is reading this synthetic set (a training or an "
                f"evaluation), so it is not replaced now. Wait for it to end, or generate the "
                f"new set into another folder (paths.data_dir=...)."
            ) from None
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def generate_synthetic(
    root: str | os.PathLike,
    config: SyntheticConfig | None = None,
    *,
    workers: int | None = 0,
    progress: bool = True,
) -> Path:
    """Generate the set into ``root`` (replacing an earlier synthetic set) and return ``root``.

    ``workers``: processes to render with (0 or None = one per CPU, at most 8); results do not
    depend on it. The manifest, with the train split's RGB mean/std, is written last.
    """
    config = config or SyntheticConfig()
    root = Path(root)
    _check_ours(root)
    _release_reading(root)
    with _locked(root, wait=False):
        return _generate_locked(root, config, workers, progress)


def _generate_locked(
    root: Path, config: SyntheticConfig, workers: int | None, progress: bool
) -> Path:
    start = time.perf_counter()
    _clear(root)
    params = config.params()
    (root / MARKER).write_text(config_hash(config) + "\n", encoding="ascii")
    plans = plan_sequences(config)
    splits = ALL_SPLITS if config.held_out_test else ALL_SPLITS[:3]
    for split in splits:
        names = sorted(p.name for p in plans if p.split == split)
        (root / f"{split}.txt").write_text("".join(n + "\n" for n in names), encoding="ascii")
    (root / "images").mkdir(exist_ok=True)
    (root / "labels").mkdir(exist_ok=True)
    results = list(_run(params, plans, root, _resolve_workers(workers, len(plans)), progress))
    results.sort(key=lambda r: r["name"])
    train = [r for r in results if r["split"] == "train"] or results
    pixels = sum(r["pixels"] for r in train)
    mean = sum(r["sum"] for r in train) / pixels
    std = np.sqrt(np.maximum(sum(r["sum_sq"] for r in train) / pixels - mean**2, 0.0))
    counts = [c for r in results for c in r["counts"]] or [0]
    in_style, held_out = config.pools()
    manifest = {
        "generator": GENERATOR,
        "version": GENERATOR_VERSION,
        "hash": config_hash(config),
        "params": params,
        "image_size": list(config.size),
        "splits": {s: sorted(p.name for p in plans if p.split == s) for s in splits},
        "frames": {s: sum(len(r["counts"]) for r in results if r["split"] == s) for s in splits},
        "points": {s: sum(sum(r["counts"]) for r in results if r["split"] == s) for s in splits},
        "altitudes": {p.name: p.altitude for p in plans},
        "families": {p.name: dict(p.families) for p in plans},
        "style_pools": {
            "in_style": {f: list(v) for f, v in in_style.items()},
            "held_out": {f: list(v) for f, v in held_out.items()},
        },
        "test_splits": dict(TEST_SPLITS) if config.held_out_test else {"in_style": "test"},
        "count_per_frame": {
            "min": int(min(counts)),
            "max": int(max(counts)),
            "mean": float(np.mean(counts)),
            "empty_frames": int(sum(c == 0 for c in counts)),
        },
        "stats": {
            "split": "train" if train is not results else "all",
            "mean": [float(v) for v in mean],
            "std": [float(v) for v in std],
        },
        "seconds": round(time.perf_counter() - start, 2),
    }
    write_manifest(root, manifest)
    (root / MARKER).unlink()
    return root


def ensure_synthetic(
    root: str | os.PathLike,
    config: SyntheticConfig | dict | None = None,
    *,
    workers: int | None = 0,
    progress: bool = True,
    force: bool = False,
    regenerate: bool = False,
) -> Path:
    """Return ``root`` holding the set of ``config``, generating it first when missing.

    A set is reused when its manifest's hash matches ``config`` and all its files are there; an
    interrupted generation (no manifest yet, or the marker left) is redone. A complete set made
    with other options (or by another generator version) is never replaced behind the user's
    back: it is refused with the differences named, unless ``regenerate`` (or ``force``; a
    mapping ``config`` may hold ``regenerate: true``, as ``+data.synthetic.regenerate=true``
    gives), and even then not while another process reads it. ``config`` may be a
    :class:`SyntheticConfig` or a mapping of its fields (e.g. a Hydra node). Every process that
    uses the set holds a shared lock on it until it exits; generation takes it exclusively.

    Raises:
        DataError: a set of other options is there, or another process reads the set.
    """
    if config is None:
        config = SyntheticConfig()
    elif not isinstance(config, SyntheticConfig):
        values = dict(config)
        regenerate = bool(values.pop("regenerate", False)) or regenerate
        config = SyntheticConfig.from_mapping(values)
    root = Path(root)
    replace = force or regenerate
    if not force and is_current(root, config):
        return _reading(root)
    found = differences(root, config)
    if found and not replace:
        raise DataError(
            f"{root} holds a synthetic set made with other options ({'; '.join(found[:6])}"
            f"{'; ...' if len(found) > 6 else ''}). It is kept as it is (a training or evaluation "
            f"reading it would break if it were replaced): point paths.data_dir (or data.root) at "
            f"another folder for this set, or add +data.synthetic.regenerate=true "
            f"(make_synthetic.py --force) to replace it."
        )
    _check_ours(root)
    _release_reading(root)  # this process's own shared lock must not block its regeneration
    with _locked(root, wait=not (root / MANIFEST).is_file() or (root / MARKER).exists()):
        if not force and is_current(root, config):  # another process made it while we waited
            return _reading(root)
        _generate_locked(root, config, workers, progress)
    return _reading(root)


#: root -> the open lock file through which this process holds a shared lock on the set.
_READERS: dict[Path, Any] = {}


def _reading(root: Path) -> Path:
    """Hold a shared lock on ``root`` for the rest of the process (once per root): a process
    regenerating the set then waits for no one and is refused instead."""
    key = root.resolve()
    if key in _READERS:
        return root
    try:
        import fcntl
    except ImportError:  # pragma: no cover - Windows
        return root
    handle = open(root / LOCK, "a")  # noqa: SIM115 - held open until the process ends
    try:
        fcntl.flock(handle, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:  # being regenerated right now: do not wait, the caller reads it
        handle.close()
        return root
    _READERS[key] = handle
    return root


def _release_reading(root: Path) -> None:
    handle = _READERS.pop(root.resolve(), None)
    if handle is not None:
        handle.close()
