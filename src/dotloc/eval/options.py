"""The option groups of an evaluation, each built once and passed whole down the layers.

- :class:`InferenceOptions`: how a model runs over the images (what
  :func:`~dotloc.inference.predict_points` takes besides the model and the images);
- :class:`ScoringOptions`: how frames are scored (mode, distance thresholds, relative ones);
- :class:`BlobTuning`: the grid the blob baseline is tuned over on the validation split.

Their fields are named like the keys of ``conf/eval.yaml`` (``blob:`` for :class:`BlobTuning`),
so ``from_config`` reads a config node, or any mapping, by field name.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dotloc.errors import ConfigError
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.results import EvaluationResult, score_frames
from dotloc.inference.options import extraction_options


def _plain(value: Any) -> Any:
    """A config list (OmegaConf ListConfig) or tuple as a list; other values as they are."""
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Iterable):
        return value
    return list(value)


def _tiles(tiles: Any) -> int | list[int]:
    if isinstance(tiles, (int, np.integer)) and not isinstance(tiles, bool):
        return int(tiles)
    try:
        return [int(v) for v in tiles]
    except (TypeError, ValueError):
        raise ConfigError(
            f"tiles={tiles!r}: give [columns, rows] or one int n for n x n."
        ) from None


def size_option(value: Any, option: str) -> tuple[int, int] | None:
    """``[width, height]`` of option ``option`` as ints (None stays None), else a ConfigError."""
    if value is None:
        return None
    try:
        width, height = (int(v) for v in value)
    except (TypeError, ValueError):
        raise ConfigError(f"{option}={value!r}: give [width, height] in pixels.") from None
    return width, height


def _fields(cls: type, node: Mapping[str, Any] | Any) -> dict[str, Any]:
    """The values of ``cls``'s fields that ``node`` (a mapping or config node) holds."""
    names = [f.name for f in dataclasses.fields(cls)]
    return {name: _plain(node.get(name)) for name in names if node.get(name, ...) is not ...}


@dataclass
class InferenceOptions:
    """How a model runs over the evaluated images.

    ``strategy`` full or sliding_window (``tiles`` [columns, rows] or n, ``overlap`` pixels or
    a fraction of a tile), ``input_size`` [w, h] to resize each model input to (None: as is),
    ``batch_size`` images per loader batch and model inputs run together, ``half`` fp16 autocast
    (None: on CUDA). ``threshold``, ``kernel``, ``offset``, ``refine``, ``isolated_threshold``,
    ``support_radius``: point extraction; None takes the checkpoint's (:meth:`resolved`), else
    the defaults of :func:`~dotloc.inference.options.extraction_options`.
    """

    strategy: str = "full"
    tiles: int | Sequence[int] = (4, 4)
    overlap: float = 0
    input_size: Sequence[int] | None = None
    batch_size: int = 4
    half: bool | None = None
    threshold: float | None = None
    kernel: int | None = None
    offset: float | str | None = None
    refine: str | None = None
    isolated_threshold: float | str | None = None
    support_radius: float | None = None

    def __post_init__(self) -> None:
        self.tiles = _tiles(self.tiles)
        self.input_size = size_option(self.input_size, "input_size")
        self.batch_size = int(self.batch_size)

    @classmethod
    def from_config(cls, node: Mapping[str, Any] | Any) -> InferenceOptions:
        """The options a config node (``conf/eval.yaml``) or mapping holds; the rest default."""
        return cls(**_fields(cls, node))

    def extraction(
        self, hparams: Mapping[str, Any] | None = None, source: str | None = None
    ) -> dict[str, Any]:
        """The point-extraction options, checked: those set here, else the checkpoint's
        (``hparams``; ``source`` names it in messages), else the defaults."""
        return extraction_options(
            hparams, self.threshold, self.kernel, self.offset, self.refine, source=source,
            isolated_threshold=self.isolated_threshold, support_radius=self.support_radius,
        )

    def resolved(
        self, hparams: Mapping[str, Any] | None = None, source: str | None = None
    ) -> InferenceOptions:
        """A copy whose extraction options are all set (:meth:`extraction`)."""
        return dataclasses.replace(self, **self.extraction(hparams, source))

    def predict_kwargs(self) -> dict[str, Any]:
        """The keyword arguments of :func:`~dotloc.inference.predict_points` these stand for."""
        return {
            "strategy": self.strategy,
            "tiles": self.tiles,
            "overlap": self.overlap,
            "input_size": self.input_size,
            "batch_size": self.batch_size,
            "half": self.half,
            **self.extraction(),
        }

    def run_info(self) -> dict[str, Any]:
        """What ``metrics.json`` records of them (tiles and overlap for sliding_window only)."""
        window = self.strategy == "sliding_window"
        return {
            "strategy": self.strategy,
            "tiles": self.tiles if window else None,
            "overlap": self.overlap if window else None,
            "input_size": list(self.input_size) if self.input_size else None,
            "extraction": self.extraction(),
        }


@dataclass
class ScoringOptions:
    """How frames are scored: ``mode`` toolkit or strict, distance ``thresholds`` in pixels
    (None: 1..25; L-mAP is their mean), ``relative`` adds the toolkit's frame-relative ones."""

    mode: str = "toolkit"
    thresholds: Sequence[float] | None = None
    relative: bool = False

    def __post_init__(self) -> None:
        self.thresholds = None if self.thresholds is None else list(self.thresholds)
        self.relative = bool(self.relative)

    @classmethod
    def from_config(cls, node: Mapping[str, Any] | Any) -> ScoringOptions:
        """The options a config node (``conf/eval.yaml``) or mapping holds; the rest default."""
        return cls(**_fields(cls, node))

    def score(self, frames: Iterable[Frame], info: Mapping[str, Any]) -> EvaluationResult:
        """:func:`~dotloc.evaluation.results.score_frames` of ``frames`` with these options."""
        return score_frames(frames, self.thresholds, self.mode, self.relative, dict(info))


@dataclass
class BlobTuning:
    """The grid :func:`~dotloc.baselines.tune_blob_detector` searches (``sigmas``, DoG response
    ``thresholds``, ``polarities``, ``channel``, ``select_by``) and ``max_val_images``: tune on
    that many images spread over the tuning split (None: all)."""

    sigmas: Sequence[float] = (1.0, 1.5, 2.0, 3.0, 4.0)
    thresholds: Sequence[float] = (0.005, 0.01, 0.02, 0.04, 0.08)
    polarities: Sequence[str] = ("dark",)
    channel: str = "green"
    select_by: str = "lmap"
    max_val_images: int | None = None

    def __post_init__(self) -> None:
        too_high = [t for t in self.thresholds if isinstance(t, (int, float)) and t >= 1]
        if too_high:
            raise ConfigError(
                f"blob.thresholds holds {too_high[0]!r}: the DoG response of an image (grey "
                f"levels / 255) stays below 1, so nothing would be found; use values such as "
                f"[0.01, 0.02]."
            )
        if self.max_val_images is not None and self.max_val_images < 1:
            raise ConfigError(
                f"blob.max_val_images={self.max_val_images}: use a positive number, or null "
                f"for all."
            )

    @classmethod
    def from_mapping(cls, blob: Mapping[str, Any] | None) -> BlobTuning:
        """The grid of a ``blob:`` node (or mapping); unknown keys are refused."""
        options = {k: _plain(v) for k, v in dict(blob or {}).items()}
        known = sorted(f.name for f in dataclasses.fields(cls))
        unknown = sorted(set(options) - set(known))
        if unknown:
            raise ConfigError(f"blob: unknown option(s) {unknown}; known: {known}.")
        return cls(**options)

    def tuner_kwargs(self) -> dict[str, Any]:
        """The grid as :func:`~dotloc.baselines.tune_blob_detector`'s keyword arguments."""
        return {
            "sigmas": [float(s) for s in self.sigmas],
            "thresholds": [float(t) for t in self.thresholds],
            "polarities": list(self.polarities),
            "channel": self.channel,
            "select_by": self.select_by,
        }


__all__ = ["BlobTuning", "InferenceOptions", "ScoringOptions", "size_option"]
