"""The synthetic dataset's configuration: resolution preset, split sizes, seed, scene statistics.

Presets (frame width x height):

- ``small``  512 x 288: the quickstart and test preset. A 16:9 field of view of 1/7.5 of a 4K
  frame in each direction, with people at their 4K pixel size: a crop of a 4K frame, not a
  downscaled one, so pixel distance thresholds mean what they mean on UP-COUNT. 288 = 9 * 32, so
  the network needs no padding, and a CPU training step stays cheap (147k pixels).
- ``fullhd`` 1920 x 1080, a crop of the same 4K pixel scale.
- ``4k``     3840 x 2160, UP-COUNT's frame size.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from dotloc.data.synthetic.families import DEFAULT_HELD_OUT, family_pools
from dotloc.errors import ConfigError

PRESETS: dict[str, tuple[int, int]] = {
    "small": (512, 288),
    "fullhd": (1920, 1080),
    "4k": (3840, 2160),
}


@dataclass(frozen=True)
class SyntheticConfig:
    """Everything that decides the generated set; two equal configs give identical files.

    The quickstart default (24 train x 8 frames, 6 val x 6, 6 test x 6 at ``small``) trains a
    small model on CPU in a few minutes. Per-frame counts follow a log-normal law with median
    ``count_median`` and log-sd ``count_sigma`` per sequence (long-tailed, mean ~33), capped by
    ``max_count`` and by how many people physically fit into the view (2.5 people / m^2);
    a fraction ``empty_sequence_fraction`` of the sequences holds no or almost no people, and a
    fraction ``dense_sequence_fraction`` is a dense crowd (15..70 % of the view's capacity; of the
    sequences that are not empty, when the two fractions add up to more than 1).

    Style (see :mod:`dotloc.data.synthetic.families`): every sequence draws one family per
    factor; ``held_out`` (``"factor:family"`` names) are never used for train/val/test, only for
    the extra split ``test_held_out`` (``n_test_sequences`` sequences, mirroring the test split's
    altitudes, crowd sizes and labelled heads per sequence, see :mod:`.mirror`) written when
    ``held_out_test`` is true. ``families`` narrows the
    in-style families (empty: all). ``distractor_density`` scales the non-people objects.
    """

    preset: str = "small"
    n_train_sequences: int = 24
    n_val_sequences: int = 6
    n_test_sequences: int = 12
    frames_per_sequence: int = 8
    eval_frames_per_sequence: int = 6
    seed: int = 0
    jpeg_quality: int = 92
    image_size: tuple[int, int] | None = None
    altitude_range: tuple[float, float] = (26.0, 101.0)
    count_median: float = 18.0
    count_sigma: float = 1.1
    max_count: int = 1000
    empty_sequence_fraction: float = 0.05
    head_diameter_m: float = 0.15
    noise: bool = True
    blur: bool = True
    photometric: bool = True
    held_out: tuple[str, ...] = DEFAULT_HELD_OUT
    families: tuple[str, ...] = ()
    held_out_test: bool = True
    distractor_density: float = 1.0
    dense_sequence_fraction: float = 0.1

    def __post_init__(self) -> None:
        if self.image_size is not None:
            object.__setattr__(self, "image_size", tuple(int(v) for v in self.image_size))
        object.__setattr__(self, "altitude_range", tuple(float(v) for v in self.altitude_range))
        for name in ("held_out", "families"):
            value = getattr(self, name)
            if isinstance(value, str):
                value = value.split(",") if value else ()
            object.__setattr__(self, name, tuple(sorted(str(v) for v in value)))
        _validate(self)

    @property
    def size(self) -> tuple[int, int]:
        """Frame size (width, height): ``image_size`` when given, else the preset's."""
        return self.image_size if self.image_size is not None else PRESETS[self.preset]

    @property
    def n_sequences(self) -> int:
        """Number of in-style sequences (train, val and test)."""
        return self.n_train_sequences + self.n_val_sequences + self.n_test_sequences

    @property
    def n_held_out_sequences(self) -> int:
        """Number of held-out-style test sequences (``test_held_out``)."""
        return self.n_test_sequences if self.held_out_test else 0

    def pools(self) -> tuple[dict[str, tuple[str, ...]], dict[str, tuple[str, ...]]]:
        """(in-style, held-out) style families per factor."""
        return family_pools(self.held_out, self.families)

    def params(self) -> dict[str, Any]:
        """The parameters as plain JSON-able values (what the manifest stores and hashes)."""
        out = {}
        for f in dataclasses.fields(self):
            if f.name.startswith("_"):
                continue
            value = getattr(self, f.name)
            out[f.name] = list(value) if isinstance(value, tuple) else value
        return out

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any] | None) -> SyntheticConfig:
        """Build a config from a dict (e.g. a Hydra/OmegaConf node); unknown keys are an error."""
        values = dict(values or {})
        known = {f.name for f in dataclasses.fields(cls) if not f.name.startswith("_")}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ConfigError(
                f"synthetic dataset: unknown option(s) {unknown}; known options: {sorted(known)}"
            )
        return cls(**values)


def _validate(cfg: SyntheticConfig) -> None:
    def fail(option: str, message: str) -> None:
        raise ConfigError(f"synthetic dataset option '{option}': {message}")

    if cfg.preset not in PRESETS:
        fail("preset", f"got {cfg.preset!r}; choose one of {sorted(PRESETS)}")
    for name in ("n_train_sequences", "n_val_sequences", "n_test_sequences"):
        value = getattr(cfg, name)
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            fail(name, f"must be an integer >= 0, got {value!r}")
    if cfg.n_sequences < 1:
        fail("n_train_sequences", "the three splits hold no sequence; ask for at least one")
    if cfg.n_sequences + cfg.n_held_out_sequences > 9999:
        fail(
            "n_train_sequences",
            "at most 9999 sequences in all, held-out test included (4-digit names), got "
            f"{cfg.n_sequences + cfg.n_held_out_sequences}",
        )
    for name in ("frames_per_sequence", "eval_frames_per_sequence"):
        value = getattr(cfg, name)
        if not isinstance(value, int) or isinstance(value, bool) or not 1 <= value <= 9999:
            fail(name, f"must be an integer in 1..9999, got {value!r}")
    if not isinstance(cfg.seed, int) or isinstance(cfg.seed, bool) or cfg.seed < 0:
        fail("seed", f"must be an integer >= 0, got {cfg.seed!r}")
    if not isinstance(cfg.jpeg_quality, int) or not 1 <= cfg.jpeg_quality <= 100:
        fail("jpeg_quality", f"must be an integer in 1..100, got {cfg.jpeg_quality!r}")
    size = cfg.image_size
    if size is not None and (len(size) != 2 or min(size) < 32 or max(size) > 8192):
        fail("image_size", f"must be (width, height) with sides in 32..8192, got {size!r}")
    if len(cfg.altitude_range) != 2:
        fail("altitude_range", f"must be (low, high) in metres, got {cfg.altitude_range!r}")
    low, high = cfg.altitude_range
    if not 5.0 <= low <= high <= 500.0:
        fail(
            "altitude_range",
            f"must satisfy 5 <= low <= high <= 500 (metres), got {cfg.altitude_range!r}",
        )
    if not cfg.count_median > 0:
        fail("count_median", f"must be > 0, got {cfg.count_median!r}")
    if not 0 <= cfg.count_sigma <= 3:
        fail("count_sigma", f"must be in 0..3, got {cfg.count_sigma!r}")
    if not isinstance(cfg.max_count, int) or cfg.max_count < 0:
        fail("max_count", f"must be an integer >= 0, got {cfg.max_count!r}")
    if not 0 <= cfg.empty_sequence_fraction <= 1:
        fail("empty_sequence_fraction", f"must be in 0..1, got {cfg.empty_sequence_fraction!r}")
    if not 0.05 <= cfg.head_diameter_m <= 0.5:
        fail("head_diameter_m", f"must be in 0.05..0.5 (metres), got {cfg.head_diameter_m!r}")
    if not 0 <= cfg.dense_sequence_fraction <= 1:
        fail("dense_sequence_fraction", f"must be in 0..1, got {cfg.dense_sequence_fraction!r}")
    if not 0 <= cfg.distractor_density <= 10:
        fail(
            "distractor_density", f"must be in 0..10 (1 = default), got {cfg.distractor_density!r}"
        )
    for name in ("noise", "blur", "photometric", "held_out_test"):
        if not isinstance(getattr(cfg, name), bool):
            fail(name, f"must be true or false, got {getattr(cfg, name)!r}")
    cfg.pools()  # raises for unknown, clashing or exhausted family names
