"""Fresh synthetic training frames every epoch, rendered in the loader workers.

A fixed synthetic set shows a model the same few hundred frames every epoch. The stream renders
its training frames instead, from seeds that differ every epoch, so no training frame repeats;
validation and the two test splits stay the fixed files of the set (``data=synthetic_stream``
reads them from the same root as ``data=synthetic``).

What an epoch holds (:class:`StreamOptions`): ``sequences`` sequences of ``frames`` frames each,
drawn like the set's training sequences (altitude, crowd size, one in-style family per factor;
the held-out families never appear). A fraction ``flight_fraction`` are segments of longer
flights: ``frames`` frames picked from a ``flight_length``-second flight at one frame per
second, so the camera has drifted, turned and yawed between them, as in the synthetic flights
and UP-COUNT-TRACK. ``empty_fraction`` of the sequences hold no or almost no people and
``distractor_density`` scales the person-sized things that are not people of the sequence's
distractor family; ``hard_negatives`` adds, in every family, the headless person-sized things a
trained detector mistakes most for people (bins, coloured shapes, chairs, dogs, head-sized blobs:
:data:`dotloc.data.synthetic.distractors.HARD_NEGATIVES`, per 100 m^2 x this value; 0: none).

Randomness. Sequence ``slot`` of epoch ``e`` is sequence number
``FIRST_INDEX + e * sequences + slot`` of a generator seeded from ``(data.synthetic.seed, the
run's seed)``: a function of the seeds, the epoch and the slot alone, never of the worker, the
number of workers or what was rendered before. A resumed run renders from the epoch it resumes
at what an uninterrupted run would have. Sequence numbers start at :data:`FIRST_INDEX`
(a million), so no stream sequence shares a random stream with a fixed set's sequence or a
scoring flight (those are numbered from 1, below 10,000).

Cost. Building a sequence's world costs several frames' rendering, so frames of the same
sequences are rendered together: :class:`StreamSampler` deals the sequences of an epoch to the
loader workers in groups of ``group``, and a batch takes one frame from each sequence of a
group; each worker keeps its groups' renderers and frames. Mosaic partners are drawn from the
same group (:meth:`SyntheticStream.partner_pool`), frames the worker renders anyway.
``benchmarks/bench_stream.py`` measures frames per second per worker against the training step.
"""

from __future__ import annotations

import dataclasses
import math
from collections import OrderedDict
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch.utils.data import Dataset

from dotloc.data.images import decode_jpeg
from dotloc.data.seeding import EpochSampler
from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.data.synthetic.families import draw_families
from dotloc.data.synthetic.generate import encode_jpeg
from dotloc.data.synthetic.sequence import SequencePlan, SequenceRenderer, draw_plan
from dotloc.errors import ConfigError
from dotloc.option_types import dataclass_from_mapping

#: The number of an epoch's first stream sequence, above every fixed set's and flight's.
FIRST_INDEX = 1_000_000
#: Stream frames a worker keeps (the renderers of two groups at most).
FRAME_CACHE_BYTES = 512 * 2**20


@dataclass(frozen=True)
class StreamOptions:
    """What one epoch of the stream holds (``data.stream``)."""

    sequences: int = 64
    frames: int = 8
    group: int = 8
    flight_fraction: float = 0.25
    flight_length: int = 20
    empty_fraction: float = 0.1
    distractor_density: float = 1.5
    hard_negatives: float = 0.0

    def __post_init__(self) -> None:
        for name in ("sequences", "frames", "group", "flight_length"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"data.stream.{name}: an integer >= 1, got {value!r}")
        if self.flight_length < self.frames:
            raise ConfigError(
                f"data.stream.flight_length={self.flight_length}: a flight segment picks "
                f"data.stream.frames={self.frames} frames from it, so it must be at least that long"
            )
        for name in ("flight_fraction", "empty_fraction"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not 0.0 <= float(value) <= 1.0:
                raise ConfigError(f"data.stream.{name}: a fraction in 0..1, got {value!r}")
        for name, meaning in (
            ("distractor_density", "1 = the fixed set's"),
            ("hard_negatives", "0 = none"),
        ):
            value = getattr(self, name)
            if (
                isinstance(value, bool)
                or not isinstance(value, (int, float))
                or not (0.0 <= float(value) <= 10.0)
            ):
                raise ConfigError(f"data.stream.{name}: in 0..10 ({meaning}), got {value!r}")

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any] | StreamOptions | None) -> StreamOptions:
        """Build from a dict (e.g. a Hydra node); unknown keys are a ConfigError."""
        return dataclass_from_mapping(cls, values, "data.stream")

    @property
    def frames_per_epoch(self) -> int:
        """Training frames in one epoch."""
        return self.sequences * self.frames


@dataclass(frozen=True)
class StreamSequence:
    """One sequence of an epoch: its plan (``plan.n_frames`` seconds flown) and the frames of
    it the epoch trains on (0-based, ``frames`` of them)."""

    plan: SequencePlan
    frames: tuple[int, ...]
    flight: bool


def stream_seed(synthetic_seed: int, run_seed: int) -> int:
    """The generator seed of the stream of a run: both seeds mixed (a 32-bit integer)."""
    sequence = np.random.SeedSequence([int(synthetic_seed), int(run_seed) % 2**63, 0x57AE])
    return int(sequence.generate_state(1)[0])


class SyntheticStream(Dataset):
    """The raw training samples of one epoch, rendered on demand (see the module docstring).

    Sample ``index`` is frame ``index % options.frames`` of the epoch's sequence
    ``index // options.frames``. Samples are the readers' raw dicts
    (:class:`~dotloc.data.frames.FrameDataset`): ``image`` (RGB uint8, through the set's JPEG
    quality like the files), ``points``, ``altitude``, ``sequence``, ``sequence_id``, ``frame``,
    ``stem``, ``orig_size``, ``scale``, ``index`` and ``path`` (a description of the frame).

    Args:
        config: the fixed set's generator options (size, families, statistics).
        options: what an epoch holds.
        run_seed: the run's seed (None: ``torch.initial_seed()``, as the pipeline's).
        limit: at most this many samples an epoch (``data.max_samples``).
    """

    name = "synthetic/stream"

    def __init__(
        self,
        config: SyntheticConfig,
        options: StreamOptions | None = None,
        run_seed: int | None = None,
        limit: int | None = None,
    ) -> None:
        self.options = options or StreamOptions()
        self.config = dataclasses.replace(
            config,
            seed=stream_seed(config.seed, torch.initial_seed() if run_seed is None else run_seed),
            empty_sequence_fraction=float(self.options.empty_fraction),
            distractor_density=float(self.options.distractor_density),
        )
        self.in_style = self.config.pools()[0]
        total = self.options.frames_per_epoch
        self.length = total if limit is None else max(0, min(total, int(limit)))
        self._epoch = torch.zeros(1, dtype=torch.int64).share_memory_()
        self._renderers: OrderedDict[int, SequenceRenderer] = OrderedDict()
        self._frames: OrderedDict[tuple[int, int], dict[str, Any]] = OrderedDict()
        width, height = self.config.size
        self._max_frames = max(
            2 * self.options.group * self.options.frames,
            FRAME_CACHE_BYTES // (3 * width * height),
        )

    def __len__(self) -> int:
        return self.length

    @property
    def epoch(self) -> int:
        """The epoch the samples are rendered for."""
        return int(self._epoch[0])

    def set_epoch(self, epoch: int) -> None:
        """Render the following samples for ``epoch`` (loader workers see it too)."""
        self._epoch[0] = int(epoch)

    def sequence(self, slot: int, epoch: int | None = None) -> StreamSequence:
        """Sequence ``slot`` (0-based) of ``epoch`` (default: the current one)."""
        epoch = self.epoch if epoch is None else int(epoch)
        options, config = self.options, self.config
        index = FIRST_INDEX + epoch * options.sequences + int(slot)
        altitude, count = draw_plan(config, index)
        rng = np.random.default_rng([config.seed, index, 5])
        flight = bool(rng.random() < options.flight_fraction)
        length = options.flight_length if flight else options.frames
        frames = (
            tuple(int(t) for t in np.sort(rng.choice(length, options.frames, replace=False)))
            if flight
            else tuple(range(options.frames))
        )
        families = draw_families(np.random.default_rng([config.seed, index, 3]), self.in_style)
        plan = SequencePlan(
            index, f"e{epoch:04d}s{int(slot):04d}", "train", altitude, count, length, families
        )
        return StreamSequence(plan, frames, flight)

    def group_of(self, index: int) -> int:
        """The group (of ``options.group`` sequences) sample ``index`` belongs to."""
        return int(index) // self.options.frames // self.options.group

    def partner_pool(self, index: int) -> np.ndarray:
        """Mosaic partners of sample ``index``: the other samples of its group."""
        per_group = self.options.group * self.options.frames
        start = self.group_of(index) * per_group
        pool = np.arange(start, min(start + per_group, self.length))
        return pool[pool != int(index)]

    def __getitem__(self, index: int) -> dict[str, Any]:
        index = int(index)
        if not 0 <= index < self.length:
            raise IndexError(f"{self.name}: sample {index} is outside 0..{self.length - 1}")
        slot, k = divmod(index, self.options.frames)
        key = (self.epoch, index)
        cached = self._frames.get(key)
        if cached is None:
            cached = self._render(slot, k)
            self._frames[key] = cached
            while len(self._frames) > self._max_frames:
                self._frames.popitem(last=False)
        else:
            self._frames.move_to_end(key)
        return {
            **cached,
            "image": cached["image"].copy(),
            "points": cached["points"].copy(),
            "index": index,
        }

    def _renderer(self, sequence: StreamSequence) -> SequenceRenderer:
        index = sequence.plan.index
        renderer = self._renderers.get(index)
        if renderer is None:
            renderer = SequenceRenderer(
                self.config, sequence.plan, hard_negatives=float(self.options.hard_negatives)
            )
            self._renderers[index] = renderer
            while len(self._renderers) > 2 * self.options.group:
                self._renderers.popitem(last=False)
        else:
            self._renderers.move_to_end(index)
        return renderer

    def _render(self, slot: int, k: int) -> dict[str, Any]:
        sequence = self.sequence(slot)
        t = sequence.frames[k]
        frame = self._renderer(sequence).render(t)
        path = f"synthetic stream, epoch {self.epoch}, sequence {slot}, frame {t + 1}"
        image = decode_jpeg(encode_jpeg(frame.image, self.config.jpeg_quality), path)
        points = np.asarray(frame.points, dtype=np.float32).reshape(-1, 2)
        height, width = image.shape[:2]
        return {
            "image": image,
            "points": points,
            "altitude": float(sequence.plan.altitude),
            "sequence": sequence.plan.name,
            "sequence_id": int(sequence.plan.index),
            "frame": t + 1,
            "stem": frame.stem,
            "orig_size": (width, height),
            "scale": (1.0, 1.0),
            "path": path,
        }


class StreamSampler(EpochSampler):
    """The training order of a :class:`SyntheticStream`: groups of sequences, one per worker.

    An epoch's sequences fall into groups of ``group`` consecutive slots (every slot is drawn
    alike, so nothing is lost by not mixing them); the groups, shuffled from ``seed + epoch``,
    are dealt to the DDP ranks, and each rank's to its loader workers' *lanes*. A lane
    lists its groups' frames round by round (one frame of each sequence of the group, the
    frames of a sequence in random order) and cuts them into batches. The DataLoader hands
    batch ``j`` to worker ``j % workers``, so the order interleaves the lanes batch by batch:
    every worker renders only its own groups' sequences, and every batch holds frames of
    ``group`` different sequences when ``batch_size`` is ``group``. The order changes which
    samples meet in a batch, never a sample's content.
    """

    def __init__(
        self,
        dataset: Dataset,
        stream: SyntheticStream,
        seed: int,
        epoch: int = 0,
        batch_size: int = 8,
        workers: int = 0,
    ) -> None:
        self.stream = stream
        self.batch = max(1, int(batch_size))
        self.lanes = max(1, int(workers))
        super().__init__(dataset, seed, epoch)

    def _rank_order(self) -> list[int]:
        options = self.stream.options
        rng = np.random.default_rng([self.seed % 2**62, self.epoch, 0x5A4])
        n = len(self.stream)
        slots = np.arange(math.ceil(n / options.frames))
        # the groups of the stream (partner_pool's): slots are drawn alike, so the order
        # shuffles whole groups, the sequences within each, and each sequence's frames
        groups = [slots[i : i + options.group] for i in range(0, len(slots), options.group)]
        groups = [rng.permutation(groups[g]) for g in rng.permutation(len(groups))]
        rounds = {int(s): rng.permutation(options.frames) for s in slots}

        def frames_of(group: np.ndarray) -> list[int]:
            order = []
            for k in range(options.frames):
                for slot in group:
                    index = int(slot) * options.frames + int(rounds[int(slot)][k])
                    if index < n:
                        order.append(index)
            return order

        per_rank = [
            [frames_of(g) for g in groups[rank :: self.num_replicas]]
            for rank in range(self.num_replicas)
        ]
        mine = per_rank[self.rank]
        lanes = []
        for lane in range(self.lanes):
            order = [i for frames in mine[lane :: self.lanes] for i in frames]
            lanes.append([order[i : i + self.batch] for i in range(0, len(order), self.batch)])
        out: list[int] = []
        for j in range(max((len(lane) for lane in lanes), default=0)):
            for lane in lanes:
                if j < len(lane) and len(lane[j]) == self.batch:
                    out.extend(lane[j])
        out.extend(i for lane in lanes for batch in lane if len(batch) < self.batch for i in batch)
        # every rank the same number of samples (DDP steps together): the shorter repeat theirs
        target = max(sum(len(f) for f in frames) for frames in per_rank)
        while out and len(out) < target:
            out.extend(out[: target - len(out)])
        return out

    def __iter__(self) -> Iterator[int]:
        return iter(self._rank_order())

    def __len__(self) -> int:
        return len(self._rank_order())
