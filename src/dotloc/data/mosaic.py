"""Mosaic (Bochkovskiy et al., 2020) as the authors use it: four frames, one per quadrant.

A split point is drawn at 30..70 % of the output's width and height; each of the four quadrants
is a random crop, of the quadrant's size, from one of the four frames (black where a frame is
smaller than its quadrant); the points inside each crop are kept and shifted with it. As in the
authors' code the mosaic is built from the decoded frames, before augmentation, at the size of
the sample it replaces, so one mosaic costs four decodes but a single augmentation.

Where the partners come from (``partners``): ``dataset`` draws three other frames of the whole
set and decodes them (four decodes a mosaic); ``batch`` draws them among the other frames of
the same training batch, which the loader worker decodes anyway, so a sample costs one decode
(a 4K JPEG is about 60 ms on one core, most of a 4K sample's time). Each mosaic's partners are still
three distinct other frames, each uniformly distributed over the set (a batch is a uniform
random subset of it); what changes is that they are frames of the same gradient step, so one
frame can appear in up to four samples of a batch (its own, and as a partner), and a batch of
fewer than four samples falls back to ``dataset``. That costs accuracy: the quickstart trained
with ``batch`` lost 7.0 in-style and 9.4 held-out L-mAP against ``dataset`` (3 seeds, both
intervals exclude 0; docs/results.md).

``recent`` draws them among the last ``recent_frames`` frames the same loader worker loaded
(its earlier samples, each a uniform random frame of its epoch's order), as detector libraries
that keep a buffer of recent images do: a sample costs one decode, and a batch's mosaics draw
on several batches' frames, not only their own. Every frame is in the buffer for the next
``recent_frames`` samples of its worker, the buffer carrying over from one epoch to the next,
so each frame is a partner 3 p times on average and never in its own mosaic, as with
``dataset``; what changes is when. Until the buffer is full (a worker's first
``recent_frames`` samples, and again after a resume) the partners are drawn from the whole set:
drawing from a buffer still filling would make its first frames everybody's partners (the
k-th frame loaded is drawn with probability 3 / k). The buffer holds ``recent_frames`` decoded
frames per worker (25 MB each at 4K). It costs accuracy too, less than ``batch``: the
quickstart with the last 32 frames lost 4.0 in-style and 4.2 held-out L-mAP against
``dataset`` (3 seeds, both intervals exclude 0). So ``dataset`` is every recipe's default, and
``recent`` and ``batch`` are options for decode-bound 4K training.

A mosaic is a function of the seed, the epoch and the sample; with ``batch`` also of the batch's
samples, with ``recent`` also of the worker's earlier samples, which are set by the seed and
``data.num_workers`` (batch ``b`` goes to worker ``b mod num_workers``) in a run that is not
resumed.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from torch.utils.data import Dataset

from dotloc.data.issues import IssueLog, warn
from dotloc.data.seeding import SampleRandom
from dotloc.errors import ConfigError, DataError
from dotloc.option_types import dataclass_from_mapping

#: ``dataset``: partners drawn from the whole set (decoded for the mosaic); ``batch``: from the
#: other frames of the same training batch; ``recent``: from the frames the loader worker loaded
#: last (neither decodes a partner).
PARTNERS = ("dataset", "batch", "recent")


@dataclass(frozen=True)
class MosaicConfig:
    """Probability of replacing a training sample by a mosaic, and the split point's range."""

    p: float = 0.8
    split_range: tuple[float, float] = (0.3, 0.7)
    partners: str = "dataset"
    recent_frames: int = 32

    def __post_init__(self) -> None:
        if self.partners not in PARTNERS:
            raise ConfigError(
                f"data.mosaic.partners: got {self.partners!r}; choose one of {list(PARTNERS)}"
            )
        frames = self.recent_frames
        if isinstance(frames, bool) or not isinstance(frames, int) or frames < 3:
            raise ConfigError(
                f"data.mosaic.recent_frames: a whole number of frames, at least 3, got "
                f"{self.recent_frames!r}"
            )
        if not 0.0 <= float(self.p) <= 1.0:
            raise ConfigError(f"data.mosaic.p: a probability in 0..1, got {self.p!r}")
        low, high = (float(v) for v in self.split_range)
        if not 0.0 < low <= high < 1.0:
            raise ConfigError(
                f"data.mosaic.split_range: need 0 < low <= high < 1, got {self.split_range!r}"
            )
        object.__setattr__(self, "p", float(self.p))
        object.__setattr__(self, "split_range", (low, high))

    @classmethod
    def from_mapping(cls, values: Any) -> MosaicConfig:
        """Build from a dict (e.g. a Hydra node); unknown keys are a ConfigError."""
        return dataclass_from_mapping(cls, values, "data.mosaic")


def mosaic(
    frames: Sequence[tuple[np.ndarray, np.ndarray]],
    size: tuple[int, int],
    rng: np.random.Generator,
    split_range: tuple[float, float] = (0.3, 0.7),
) -> tuple[np.ndarray, np.ndarray]:
    """Combine four (image, points) pairs into one ``size`` = (w, h) image and its points.

    Quadrants top-left, top-right, bottom-left, bottom-right take ``frames[0..3]`` in turn. A
    point is kept when its pixel lies in the crop (``x0 <= x <= x0 + crop_w - 1``, same in y).
    Points may carry extra columns after x, y (e.g. the altitude of their frame); they are kept.
    """
    if len(frames) != 4:
        raise ValueError(f"a mosaic needs 4 frames, got {len(frames)}")
    width, height = size
    low, high = split_range
    split_x = int(rng.integers(int(width * low), max(int(width * high), int(width * low) + 1)))
    split_y = int(rng.integers(int(height * low), max(int(height * high), int(height * low) + 1)))
    quadrants = (
        (0, 0, split_x, split_y),
        (split_x, 0, width - split_x, split_y),
        (0, split_y, split_x, height - split_y),
        (split_x, split_y, width - split_x, height - split_y),
    )
    out = np.zeros((height, width, 3), dtype=np.uint8)
    kept = []
    for (image, points), (qx, qy, qw, qh) in zip(frames, quadrants):
        image_h, image_w = image.shape[:2]
        crop_w, crop_h = min(qw, image_w), min(qh, image_h)
        x0 = int(rng.integers(0, image_w - crop_w + 1))
        y0 = int(rng.integers(0, image_h - crop_h + 1))
        out[qy : qy + crop_h, qx : qx + crop_w] = image[y0 : y0 + crop_h, x0 : x0 + crop_w]
        inside = (
            (points[:, 0] >= x0)
            & (points[:, 0] <= x0 + crop_w - 1)
            & (points[:, 1] >= y0)
            & (points[:, 1] <= y0 + crop_h - 1)
        )
        moved = points[inside].astype(np.float32, copy=True)
        moved[:, 0] += qx - x0
        moved[:, 1] += qy - y0
        kept.append(moved)
    columns = max(2, *(p.shape[1] for _, p in frames))
    return out, np.concatenate(kept).astype(np.float32).reshape(-1, columns)


def with_altitude(sample: dict[str, Any]) -> np.ndarray:
    """A raw sample's points as (N, 3) rows of x, y and the altitude each point was seen at."""
    points = np.asarray(sample["points"], dtype=np.float32).reshape(-1, 2)
    altitude = sample.get("point_altitude")
    if altitude is None:
        altitude = np.full(len(points), sample.get("altitude", math.nan), dtype=np.float32)
    return np.concatenate([points, np.asarray(altitude, dtype=np.float32).reshape(-1, 1)], axis=1)


class MosaicDataset(Dataset):
    """Raw samples of ``source``; with probability ``p`` one is replaced by a mosaic of it and
    three others drawn at random (without replacement when the set is large enough).

    The mosaic keeps the replaced sample's identity (sequence, frame, stem, index) and size;
    its altitude is nan, since its quadrants come from different frames, but every point keeps
    its own frame's altitude in ``point_altitude``. Randomness comes from
    the torch seed, the epoch and the sample index (see :class:`~dotloc.data.seeding.SampleRandom`),
    so Lightning's ``seed_everything`` makes it reproducible, resumed runs included.

    Args:
        source: a dataset of raw samples.
        config: probability and split range.
        on_error: ``skip`` replaces an unreadable partner by another one, with a warning.
        issues: where skipped partners are counted.
    """

    def __init__(
        self,
        source: Dataset,
        config: MosaicConfig | None = None,
        on_error: str = "raise",
        issues: IssueLog | None = None,
    ) -> None:
        self.source = source
        self.config = config or MosaicConfig()
        self.on_error = on_error
        self.issues = issues if issues is not None else IssueLog("mosaic")
        self.random = SampleRandom(salt=1)
        self._recent: deque[tuple[int, dict[str, Any]]] = deque(maxlen=self.config.recent_frames)

    def __len__(self) -> int:
        return len(self.source)

    def set_epoch(self, epoch: int) -> None:
        """Draw the mosaics of ``epoch``; a source with epochs of its own (the synthetic
        stream's new frames) is told too."""
        self.random.set_epoch(epoch)
        if hasattr(self.source, "set_epoch"):
            self.source.set_epoch(epoch)

    def __getitem__(self, index: int) -> dict[str, Any]:
        rng = self.random.generator(index)
        use_mosaic = rng.random() < self.config.p
        base = self.source[index]
        if self.config.partners == "recent":
            return self._with_recent(index, base, use_mosaic, rng)
        if not use_mosaic:
            return base
        return self._combine(base, self._partners(index, rng), rng)

    def _with_recent(
        self, index: int, base: dict[str, Any], use_mosaic: bool, rng: np.random.Generator
    ) -> dict[str, Any]:
        """``partners=recent``: partners from this worker's buffer, then ``base`` joins it."""
        out = base
        if use_mosaic:
            full = len(self._recent) == self._recent.maxlen
            others = [sample for other, sample in self._recent if other != index] if full else []
            if len(others) >= 3:
                chosen = rng.choice(len(others), size=3, replace=False)
                partners = [others[int(k)] for k in chosen]
            else:
                partners = self._partners(index, rng)
            out = self._combine(base, partners, rng)
        base["image"].flags.writeable = False  # kept for later mosaics: nothing may change it
        self._recent.append((index, base))
        return out

    def shares_batch(self, size: int) -> bool:
        """Whether a batch of ``size`` samples draws its mosaic partners among its own frames."""
        return self.config.partners == "batch" and size >= 4

    def batch(
        self, indices: Sequence[int], load: Callable[[int], dict[str, Any]]
    ) -> list[dict[str, Any]]:
        """Raw samples of ``indices``, one training batch, with ``partners=batch``: each frame
        is loaded once (``load(index)`` -> the reader's raw sample) and a mosaic's partners
        are three distinct others of the batch (see :meth:`shares_batch`)."""
        if not self.shares_batch(len(indices)):
            return [self[int(i)] for i in indices]
        bases = [load(int(i)) for i in indices]
        out = []
        for k, index in enumerate(indices):
            rng = self.random.generator(int(index))
            if rng.random() >= self.config.p:
                out.append(bases[k])
                continue
            others = [j for j in range(len(bases)) if j != k]
            chosen = rng.choice(others, size=3, replace=False)
            out.append(self._combine(bases[k], [bases[int(j)] for j in chosen], rng))
        return out

    def _combine(
        self, base: dict[str, Any], others: Sequence[dict[str, Any]], rng: np.random.Generator
    ) -> dict[str, Any]:
        frames = [(s["image"], with_altitude(s)) for s in (base, *others)]
        order = rng.permutation(4)
        size = (base["image"].shape[1], base["image"].shape[0])
        image, points = mosaic([frames[i] for i in order], size, rng, self.config.split_range)
        return {
            **base, "image": image, "points": np.ascontiguousarray(points[:, :2]),
            "point_altitude": np.ascontiguousarray(points[:, 2]), "altitude": math.nan,
        }

    def _partners(self, index: int, rng: np.random.Generator) -> list[dict[str, Any]]:
        """Three other samples, distinct when the set has them; unreadable ones replaced (skip).
        A source with a ``partner_pool(index)`` (:class:`~dotloc.data.stream.SyntheticStream`)
        names the candidates; any other source offers all its samples."""
        n = len(self.source)
        pool = getattr(self.source, "partner_pool", None)  # a stream: frames it renders anyway
        others = pool(index) if callable(pool) else np.delete(np.arange(n), index)
        if len(others) >= 3:
            candidates = rng.choice(others, size=min(13, len(others)), replace=False)
        elif callable(pool):  # a small pool: with replacement, the base itself included
            candidates = rng.choice(np.append(others, index), size=13)
        else:  # tiny sets: draw with replacement, the base itself included
            candidates = rng.integers(0, n, size=13)
        partners: list[dict[str, Any]] = []
        for other in candidates:
            try:
                partners.append(self.source[int(other)])
            except DataError as error:
                if self.on_error != "skip":
                    raise
                self.issues.add("skipped")
                warn(f"on_error=skip: mosaic partner {int(other)} skipped: {error}")
            if len(partners) == 3:
                return partners
        raise DataError(
            f"{getattr(self.source, 'name', 'dataset')}: found fewer than 3 readable mosaic "
            f"partners in {len(candidates)} tries; the dataset looks broken"
        )
