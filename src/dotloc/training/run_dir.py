"""A training run's directory: one training at a time, new runs into unused directories only,
and a resumed run written only inside the directory it was given.

- :func:`lock_run_dir` holds an exclusive ``flock`` on ``<run dir>/.lock`` for the whole
  training; a second training into the same directory is refused while the first runs (the
  kernel drops the lock when a process dies, so a killed run leaves no stale lock).
- :func:`check_new_run_dir` refuses a directory that already holds a run's files unless the
  training is a ``resume=``; Hydra's own ``.hydra/`` and ``<job>.log`` do not count.
- :func:`relocate` and :class:`RelocatedCheckpoints` move every path a copied or moved run
  saved (config.yaml's checkpoint folder, logger folders, ``default_root_dir``; the checkpoint
  callback's best, last and top-k files) into the directory being resumed, and
  :func:`check_outputs_inside` refuses any output folder still outside it.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import lightning as L
from lightning.pytorch.callbacks import Callback
from omegaconf import DictConfig, OmegaConf

from dotloc.errors import ConfigError, RunDirError
from dotloc.run_ownership import busy_error, is_first_process

__all__ = [
    "RelocatedCheckpoints",
    "check_new_run_dir",
    "check_outputs_inside",
    "is_first_process",
    "lock_run_dir",
    "relocate",
    "remap_paths",
]

try:
    import fcntl
except ImportError:  # Windows: no advisory locks; the directory checks still apply
    fcntl = None

LOCK_FILE = ".lock"
#: Written into the run directory by Hydra before the task starts, or by this module.
OWN_ENTRIES = frozenset({".hydra", LOCK_FILE})
#: Config keys naming folders a training writes into.
OUTPUT_KEYS = frozenset({"dirpath", "save_dir", "default_root_dir", "run_dir", "output_dir"})


@contextmanager
def lock_run_dir(run_dir: str | os.PathLike) -> Iterator[Path]:
    """Hold an exclusive lock on ``run_dir`` (created if needed) for the block; raise
    :class:`RunDirError` at once when another process holds it."""
    run_dir = Path(run_dir)
    run_dir.mkdir(parents=True, exist_ok=True)
    path = run_dir / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        if fcntl is not None:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                raise busy_error(run_dir, fd) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        yield run_dir
    finally:
        os.close(fd)  # closing the descriptor releases the lock


def _is_own(entry: Path) -> bool:
    return entry.name in OWN_ENTRIES or (entry.suffix == ".log" and entry.is_file())


def check_new_run_dir(run_dir: str | os.PathLike) -> None:
    """Refuse ``run_dir`` for a new training when it holds anything but Hydra's files."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        return
    found = sorted(e.name + ("/" if e.is_dir() else "") for e in run_dir.iterdir() if not _is_own(e))
    if found:
        shown = ", ".join(found[:6]) + (", ..." if len(found) > 6 else "")
        raise RunDirError(
            f"{run_dir} is not empty (it holds {shown}): a new training needs a directory of "
            f"its own. Continue the run that is there with resume={run_dir}, or train into "
            f"another directory (leave hydra.run.dir unset for a new "
            f"logs/train/runs/<date>_<time>)."
        )


def remap_paths(value: Any, old: str, new: str) -> Any:
    """``value`` with every string that is ``old`` or lies below it moved below ``new``
    (dict keys, values and list items, at any depth)."""
    old = old.rstrip("/") or "/"
    if isinstance(value, str):
        if value == old:
            return new
        if value.startswith(old + "/"):
            return new.rstrip("/") + value[len(old) :]
        return value
    if isinstance(value, dict):
        return {remap_paths(k, old, new): remap_paths(v, old, new) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(remap_paths(v, old, new) for v in value)
    return value


def relocate(cfg: DictConfig, old: str, new: str) -> DictConfig:
    """A copy of the saved config ``cfg`` with every path below ``old`` (the directory the run
    was created in) moved below ``new`` (the directory being resumed)."""
    return OmegaConf.create(remap_paths(OmegaConf.to_container(cfg, resolve=False), old, new))


def check_outputs_inside(cfg: DictConfig, run_dir: str | os.PathLike) -> None:
    """Refuse a config whose output folders (``dirpath``, ``save_dir``, ``default_root_dir``,
    ``run_dir``, ``output_dir`` at any depth) lie outside ``run_dir``."""
    root = Path(run_dir).resolve()

    def walk(node: Any, where: str) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                at = f"{where}.{key}" if where else str(key)
                if key in OUTPUT_KEYS and isinstance(value, str) and "://" not in value:
                    path = Path(value).expanduser().resolve()
                    if path != root and root not in path.parents:
                        raise ConfigError(
                            f"resume={run_dir}: {at}={value} lies outside the run directory, and "
                            f"a resumed run writes only inside it. Add {at}={root / Path(value).name} "
                            f"(or another folder inside {root}) to the command line."
                        )
                walk(value, at)
        elif isinstance(node, list):
            for i, value in enumerate(node):
                walk(value, f"{where}[{i}]")

    walk(OmegaConf.to_container(cfg, resolve=True), "")


class RelocatedCheckpoints(Callback):
    """Moves the checkpoint callbacks' saved state into their current folder before Lightning
    restores it: a run resumed from a copy (or after a move) keeps tracking its best, last and
    top-k checkpoints in its own folder, and never deletes or overwrites the original's files."""

    def on_load_checkpoint(
        self, trainer: L.Trainer, pl_module: L.LightningModule, checkpoint: dict[str, Any]
    ) -> None:
        states = checkpoint.get("callbacks") or {}
        for callback in trainer.checkpoint_callbacks:
            state = states.get(callback.state_key)
            old = state.get("dirpath") if isinstance(state, dict) else None
            if old and callback.dirpath and old != callback.dirpath:
                states[callback.state_key] = remap_paths(state, old, callback.dirpath)
