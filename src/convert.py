"""Convert one of the authors' published checkpoints into a dotloc checkpoint.

    python src/convert.py official=PATH out=PATH [dataset=upcount|dronecrowd]

The published files are PyTorch Lightning checkpoints that pickle Python objects, so they are
read with full unpickling here (only do this with files you trust). The written file holds the
same weights in dotloc's layout and loads with ``weights_only=True``; ``src/eval.py`` and
``src/predict.py`` accept it as ``ckpt=``.
"""

from __future__ import annotations

import logging

import hydra
from omegaconf import DictConfig

from dotloc.cli import run_task

log = logging.getLogger(__name__)


@hydra.main(version_base="1.3", config_path="../conf", config_name="convert")
def main(cfg: DictConfig) -> None:
    """Entry point."""
    from dotloc.models.official import convert_official_checkpoint

    def convert() -> None:
        info = convert_official_checkpoint(cfg.official, cfg.out, cfg.dataset)
        model = info["model"]
        log.info(
            "Wrote %s: encoder %s, stem %s, factor %d, readout %s, normalisation of %s.",
            cfg.out, model["encoder"], model["stem"], model["factor"], model["readout"], info["dataset"],
        )

    run_task(convert)


if __name__ == "__main__":
    main()
