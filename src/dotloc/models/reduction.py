"""The stem and the reduction factor f: which values are valid, and what sizes they fit.

The one place that checks them: training configs (:mod:`dotloc.training.config`), the test data
of a training run, the network and its stems, and the authors' checkpoints all call these.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from dotloc.errors import ConfigError

#: ``pd`` (Pixel Distill), ``interpolate`` (bilinear 1/f, the paper's "Dot") or ``none``.
STEMS = ("pd", "interpolate", "none")


def check_stem(stem: object, option: str = "stem") -> str:
    """Return ``stem`` if it is one of :data:`STEMS`, else raise a ConfigError naming ``option``."""
    if stem not in STEMS:
        raise ConfigError(f"Unknown {option} {stem!r}; choose one of {', '.join(STEMS)}.")
    return str(stem)


def check_factor(factor: object, stem: str = "pd") -> int:
    """Return ``factor`` if it is a power of two, >= 2 unless ``stem`` is ``none``."""
    smallest = 1 if stem == "none" else 2
    if (
        not isinstance(factor, int)
        or isinstance(factor, bool)
        or factor < smallest
        or factor & (factor - 1)
    ):
        raise ConfigError(
            f"The reduction factor must be a power of two >= {smallest} with stem {stem!r} "
            f"({'1, ' if smallest == 1 else ''}2, 4, 8, ...); got factor={factor!r}. Set "
            f"model.factor or data.image_size / data.mask_size accordingly."
        )
    return factor


def factor_from_sizes(
    image_size: Sequence[int],
    mask_size: Sequence[int],
    image_option: str = "data.image_size",
    mask_option: str = "data.mask_size",
    hint: str = "set sizes with one factor for both sides, or set model.factor",
) -> int:
    """The factor f with ``image_size == f * mask_size`` on both sides (width, height); else a
    ConfigError naming both options and ``hint`` (what to do)."""
    width, height = (int(v) for v in image_size)
    mask_w, mask_h = (int(v) for v in mask_size)
    if not mask_w or not mask_h or width % mask_w or height % mask_h or width // mask_w != height // mask_h:
        raise ConfigError(
            f"{image_option} {width}x{height} is not one integer multiple of {mask_option} "
            f"{mask_w}x{mask_h}; {hint}."
        )
    return width // mask_w


def mask_size_for(
    image_size: Sequence[int],
    factor: int,
    option: str = "data.image_size",
    min_cells: int = 1,
    hint: str = "",
) -> list[int]:
    """The mask size ``image_size / factor`` (width, height), refused when the factor does not
    divide both sides or leaves fewer than ``min_cells`` cells on a side; ``hint`` is added to
    the message's advice (``" or a smaller model.factor"``)."""
    width, height = (int(v) for v in image_size)
    if width % factor or height % factor or width // factor < min_cells or height // factor < min_cells:
        fit = [max(min_cells, math.ceil(v / factor)) * factor for v in (width, height)]
        cells = f" and give a mask of at least {min_cells}x{min_cells} cells" if min_cells > 1 else ""
        raise ConfigError(
            f"Factor {factor} does not fit {option} {width}x{height}: both sides must be a "
            f"multiple of the model's factor {factor}{cells}; set {option}=[{fit[0]},{fit[1]}]"
            f"{hint}."
        )
    return [width // factor, height // factor]
