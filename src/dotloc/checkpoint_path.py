"""What ``ckpt=`` names, as one checkpoint file.

Every program that reads a model (``src/eval.py``, ``src/predict.py``, ``src/export.py``,
``src/track.py``) passes its ``ckpt=`` value through :func:`resolve_checkpoint`, which accepts:

- a checkpoint file (``model.ckpt``);
- a training run's directory (``logs/train/runs/<date>_<time>``): its best checkpoint, the one
  ``run.json`` records as ``best_ckpt`` (looked up by name in the run's own ``checkpoints/``
  first, so a copied or moved run folder reads its own files), else the one
  ``checkpoints/best-*.ckpt``, else ``checkpoints/last.ckpt``; its ``checkpoints/`` folder
  works too;
- ``latest``: the newest finished training run under the log folder (``paths.log_dir``,
  ``logs/`` by default), read as a run directory;
- a glob such as ``<run>/checkpoints/best-*.ckpt``: no shell expands a pattern inside
  ``key=value``, so it is expanded here and used when it matches exactly one path.

Anything else is a :class:`~dotloc.errors.CheckpointError` naming what was looked for.
"""

from __future__ import annotations

import glob
import json
import logging
import os
from pathlib import Path
from typing import Any

from omegaconf import OmegaConf

from dotloc.errors import CheckpointError

log = logging.getLogger(__name__)

#: The ``ckpt=`` value that names the newest finished training run.
LATEST = "latest"
#: A training run's record (as :mod:`dotloc.training.records` writes it).
RUN_FILE = "run.json"
CHECKPOINTS = "checkpoints"
BEST_PATTERN = "best-*.ckpt"
LAST_FILE = "last.ckpt"
GLOB_CHARS = frozenset("*?[")


def default_log_dir() -> Path:
    """The log folder when no config names one: ``$DOTLOC_LOGS``, else ``./logs``."""
    return Path(os.environ.get("DOTLOC_LOGS") or "logs")


def resolve_checkpoint(
    value: str | os.PathLike, log_dir: str | os.PathLike | None = None, option: str = "ckpt"
) -> Path:
    """The checkpoint file ``value`` names (see the module docs for what it may be).

    ``log_dir`` is where ``latest`` looks (default :func:`default_log_dir`); ``option`` is the
    option's name in messages.

    Raises:
        CheckpointError: nothing, or more than one file, fits; the message says what was
            looked for and what to pass instead.
    """
    text = str(value).strip()
    if not text:
        raise CheckpointError(f"{option} is empty; pass a checkpoint file, a run directory or {LATEST}.")
    if text == LATEST:
        run = latest_run(Path(log_dir) if log_dir is not None else default_log_dir(), option)
        path = run_checkpoint(run, option)
    else:
        path = Path(text).expanduser()
        if GLOB_CHARS & set(text) and not path.exists():
            path = _one_match(text, option)
        if path.is_dir():
            path = run_checkpoint(path, option)
        elif not path.is_file():
            raise CheckpointError(
                f"{option}={text}: {path} does not exist. Pass a checkpoint file, a training run's "
                f"directory (logs/train/runs/<date>_<time>) or {option}={LATEST} (the newest "
                "finished run under logs/)."
            )
    if str(path) != text:
        log.info("%s=%s: %s", option, text, path)
    return path


def checkpoint_option(cfg: Any, key: str = "ckpt") -> Path | None:
    """:func:`resolve_checkpoint` of the config's ``key`` (None when it is unset), with
    ``latest`` looked up in the config's ``paths.log_dir``."""
    value = cfg.get(key) if not OmegaConf.is_config(cfg) or not OmegaConf.is_missing(cfg, key) else None
    if value in (None, ""):
        return None
    log_dir = None
    if OmegaConf.is_config(cfg):
        try:
            log_dir = OmegaConf.select(cfg, "paths.log_dir", default=None)
        except Exception:  # noqa: BLE001 - an unresolvable interpolation: the default folder
            log_dir = None
    return resolve_checkpoint(value, log_dir, option=key)


def _one_match(pattern: str, option: str) -> Path:
    matches = sorted(glob.glob(os.path.expanduser(pattern)))
    if len(matches) == 1:
        return Path(matches[0])
    hint = (
        f"pass the run directory instead ({option}=<run dir> takes its best checkpoint) or one "
        "file by its full name"
    )
    if not matches:
        raise CheckpointError(
            f"{option}={pattern}: no file matches this pattern (no shell expands a pattern inside "
            f"key=value; dotloc expands it and found nothing); {hint}."
        )
    shown = ", ".join(matches[:5]) + (", ..." if len(matches) > 5 else "")
    raise CheckpointError(
        f"{option}={pattern} matches {len(matches)} paths ({shown}); it must match exactly one: "
        f"{hint}."
    )


def run_checkpoint(run_dir: Path, option: str = "ckpt") -> Path:
    """The best checkpoint of the training run in ``run_dir`` (or of its ``checkpoints/``
    folder): ``run.json``'s ``best_ckpt``, else the one ``best-*.ckpt``, else ``last.ckpt``.

    Raises:
        CheckpointError: the folder holds no checkpoint, or several best ones and no record.
    """
    folder = run_dir / CHECKPOINTS
    if run_dir.name == CHECKPOINTS and not folder.is_dir():
        run_dir, folder = run_dir.parent, run_dir
    recorded = _quiet_record(run_dir / RUN_FILE).get("best_ckpt")
    if recorded:
        for candidate in (folder / Path(recorded).name, Path(recorded)):
            if candidate.is_file():
                return candidate
    best = sorted(folder.glob(BEST_PATTERN))
    if len(best) == 1:
        return best[0]
    if len(best) > 1:
        names = ", ".join(p.name for p in best[:5])
        raise CheckpointError(
            f"{option}={run_dir}: {folder} holds {len(best)} best checkpoints ({names}) and no "
            f"{RUN_FILE} says which is best; pass one of them as {option}=<file>."
        )
    last = folder / LAST_FILE
    if last.is_file():
        log.warning("%s=%s: no best checkpoint in %s; using %s.", option, run_dir, folder, last)
        return last
    raise CheckpointError(
        f"{option}={run_dir}: no checkpoint found (looked for {RUN_FILE}'s best_ckpt, "
        f"{folder / BEST_PATTERN} and {last}). Pass a checkpoint file, or the directory of a "
        "training run that saved one."
    )


def latest_run(log_dir: Path, option: str = "ckpt") -> Path:
    """The newest finished training run under ``log_dir`` (its ``run.json`` says ``finished``;
    newest by its ``finished`` time, then by the record's modification time).

    Raises:
        CheckpointError: ``log_dir`` holds no finished run.
    """
    found: list[tuple[str, float, Path]] = []
    if log_dir.is_dir():
        for record_path in log_dir.rglob(RUN_FILE):
            record = _quiet_record(record_path)
            if record.get("status") == "finished":
                found.append((str(record.get("finished", "")), record_path.stat().st_mtime, record_path.parent))
    if not found:
        raise CheckpointError(
            f"{option}={LATEST}: no finished training run under {log_dir} (looked for {RUN_FILE} "
            "with status finished). Train one first (python src/train.py experiment=quickstart), "
            f"or pass a checkpoint file or a run directory; paths.log_dir=... names another log folder."
        )
    return max(found)[2]


def _quiet_record(path: Path) -> dict[str, Any]:
    """A run record read without moving a broken one aside ({} when unreadable): resolving
    ``ckpt=`` only looks."""
    try:
        record = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return {}
    return record if isinstance(record, dict) else {}
