"""Weights & Biases through Lightning's WandbLogger, offline by itself when it must be.

``mode="auto"`` (the default) goes online only when an API key is available (``WANDB_API_KEY``
or a ``wandb login`` entry in ~/.netrc) *and* the W&B server accepts a connection within a few
seconds; otherwise the run is written offline under the run directory (``wandb sync <dir>``
uploads it later). So there is never a login prompt and never a hang.
"""

from __future__ import annotations

import logging
import netrc
import os
import socket
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

from dotloc.errors import ConfigError
from dotloc.training.loggers import run_tags

log = logging.getLogger(__name__)
MODES = ("auto", "online", "offline", "disabled")


def api_key_available() -> bool:
    """Whether W&B has credentials without asking the user."""
    if os.environ.get("WANDB_API_KEY"):
        return True
    host = urlparse(os.environ.get("WANDB_BASE_URL", "https://api.wandb.ai")).hostname
    try:
        return netrc.netrc().authenticators(host) is not None
    except (FileNotFoundError, netrc.NetrcParseError, OSError):
        return False


def server_reachable(timeout: float = 3.0) -> bool:
    """Whether the W&B server accepts a TCP connection."""
    url = urlparse(os.environ.get("WANDB_BASE_URL", "https://api.wandb.ai"))
    try:
        with socket.create_connection((url.hostname, url.port or 443), timeout=timeout):
            return True
    except OSError:
        return False


def resolve_mode(mode: str = "auto") -> str:
    """The W&B mode to use: ``auto`` becomes online or offline as described above."""
    if mode not in MODES:
        raise ConfigError(f"logger.wandb.mode must be one of {', '.join(MODES)}; got {mode!r}.")
    if os.environ.get("WANDB_MODE") in ("offline", "disabled", "dryrun"):
        return "offline" if os.environ["WANDB_MODE"] == "dryrun" else os.environ["WANDB_MODE"]
    if mode != "auto":
        return mode
    if api_key_available() and server_reachable():
        return "online"
    return "offline"


def make_wandb_logger(
    save_dir: str,
    project: str = "dotloc",
    mode: str = "auto",
    name: str | None = None,
    group: str | None = None,
    tags: Sequence[str] = (),
    entity: str | None = None,
    job_type: str = "train",
    log_model: bool = False,
    run: Mapping[str, Any] | None = None,
    **kwargs: Any,
):
    """A WandbLogger whose files live in ``save_dir``, in the mode :func:`resolve_mode` picks.

    ``run`` (from training, :func:`dotloc.training.loggers.run_identity`) names the run after its
    directory (unless ``name`` is given), groups it by its sweep (unless ``group`` is) and adds
    the tags ``encoder:...``, ``loss:...``, ``pd:...``, ``data:...``, ``seed:...``."""
    from lightning.pytorch.loggers import WandbLogger

    resolved = resolve_mode(mode)
    os.environ.setdefault("WANDB_SILENT", "true")
    Path(save_dir).mkdir(parents=True, exist_ok=True)
    if resolved == "offline":
        log.info("W&B runs offline (no API key or no connection); upload later with `wandb sync %s/wandb`.", save_dir)
    run = run or {}
    identity = [f"{k}:{v}" for k, v in run_tags(run).items() if k != "sweep"]  # the sweep: group
    return WandbLogger(
        save_dir=save_dir,
        project=project,
        name=name or run.get("name"),
        group=group or run.get("sweep"),
        tags=[str(t) for t in tags or () if t] + identity,
        entity=entity,
        job_type=job_type,
        mode=resolved,
        log_model=log_model,
        **kwargs,
    )
