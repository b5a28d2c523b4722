"""``dotloc-convert`` / ``src/convert.py``'s task: a published checkpoint to a dotloc one.

:func:`run_convert` checks the options of conf/convert.yaml before anything is read, then
:func:`~dotloc.models.official.convert_official_checkpoint` reads the published file through
its allow-list (or, with ``trust=true``, unrestricted) and writes the dotloc checkpoint.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from dotloc.errors import ConfigError
from dotloc.models.official import NORMALIZATION, convert_official_checkpoint

log = logging.getLogger("dotloc.convert")


def run_convert(cfg: DictConfig) -> dict[str, Any]:
    """Check the options, convert ``cfg.official`` into ``cfg.out``; returns what was written."""
    usage = "python src/convert.py official=PATH out=PATH"
    for key in ("official", "out"):
        if OmegaConf.is_missing(cfg, key) or cfg.get(key) in (None, ""):
            raise ConfigError(f"{key}= is required: {usage}")
    trust, dataset = cfg.get("trust", False), cfg.get("dataset")
    if not isinstance(trust, bool):
        raise ConfigError(f"trust must be true or false; got {trust!r}.")
    if dataset is not None and dataset not in NORMALIZATION:
        raise ConfigError(
            f"dataset={dataset}: choose one of {', '.join(sorted(NORMALIZATION))}, or null to "
            "follow the checkpoint's image size."
        )
    official, out = Path(str(cfg.official)).expanduser(), Path(str(cfg.out)).expanduser()
    if out.resolve() == official.resolve():
        raise ConfigError(
            f"out={out} would overwrite the published file official={official}; write the "
            "converted checkpoint to another file."
        )
    if out.is_dir():
        raise ConfigError(f"out={out} is a folder; give the file to write, e.g. {out / 'model.ckpt'}.")
    info = convert_official_checkpoint(official, out, dataset, trust=trust)
    model = info["model"]
    log.info(
        "Wrote %s: encoder %s, stem %s, factor %d, readout %s, normalisation of %s.",
        out, model["encoder"], model["stem"], model["factor"], model["readout"], info["dataset"],
    )
    return info
