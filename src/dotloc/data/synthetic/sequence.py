"""Sequences: a drone flight over one world, rendered frame by frame with exact head points.

Randomness is split into independent streams so that any sequence, and any frame of it, can be
rendered alone, in any order or process, with identical results:

- ``default_rng([seed, index, 0])``: the sequence's altitude and crowd size (its *plan*);
- ``default_rng([seed, index, 3])``: its style families (one per factor, see :mod:`.families`);
- ``default_rng([seed, index, 1])``: camera path, world, people and sensor style;
- ``default_rng([seed, index, 2, t])``: frame ``t``'s sensor noise and jitter;
- ``default_rng([seed, index, 4])``: a held-out sequence's choice of people (below).

Splits: ``train``, ``val`` and ``test`` draw from the in-style families; ``test_held_out``
(sequences numbered after all the others, one per test sequence, its *twin*, with that
sequence's altitude and crowd size) draws every factor from the held-out families, and its
crowd is matched to show as many labelled heads as its twin's frames do (:mod:`.mirror`).

Names follow UP-COUNT: sequence ``0007`` (1-based, 4 digits), frame ``0012`` (1-based, 4 digits),
altitude with one decimal, e.g. ``0007__0012__61.5``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass

import cv2
import numpy as np

from dotloc.data.synthetic.camera import (
    CameraPose,
    pixels_per_metre,
    sample_camera_path,
    view_corners_in_world,
    view_to_world,
    world_to_view,
)
from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.data.synthetic.crowd import (
    Crowd,
    draw_people,
    draw_shadows,
    head_positions,
    sample_crowd,
    view_capacity,
)
from dotloc.data.synthetic.families import DEFAULT_FAMILIES, draw_families
from dotloc.data.synthetic.mirror import (
    labelled_heads,
    labelled_matrix,
    match_crowd,
    occluder_view,
)
from dotloc.data.synthetic.sensor import SensorStyle, apply_sensor, sample_style
from dotloc.data.synthetic.world import World, build_world
from dotloc.errors import ConfigError

SPLITS = ("train", "val", "test")
HELD_OUT_SPLIT = "test_held_out"
ALL_SPLITS = (*SPLITS, HELD_OUT_SPLIT)


@dataclass(frozen=True)
class SequencePlan:
    """What a sequence will be: number, name, split, altitude, crowd size, length, style families.

    ``families`` is ``((factor, family), ...)`` in :data:`.families.FACTORS` order; empty means
    the first family of each factor. ``twin`` (held-out sequences) is the index of the in-style
    test sequence whose labelled heads this one matches; 0: none.
    """

    index: int
    name: str
    split: str
    altitude: float
    target_count: int
    n_frames: int
    families: tuple[tuple[str, str], ...] = ()
    twin: int = 0

    def family(self, factor: str) -> str:
        """The family this sequence uses for ``factor``."""
        return dict(self.families).get(factor, DEFAULT_FAMILIES[factor])

    @property
    def held_out(self) -> bool:
        """True for a held-out-style sequence (split ``test_held_out``)."""
        return self.split == HELD_OUT_SPLIT


@dataclass
class Frame:
    """One rendered frame: RGB image, head points (N, 2) x, y and the person id of each point."""

    image: np.ndarray
    points: np.ndarray
    ids: np.ndarray
    sequence: str
    frame: int
    altitude: float
    head_mask: np.ndarray | None = None

    @property
    def stem(self) -> str:
        """The UP-COUNT file stem, e.g. ``0007__0012__61.5``."""
        return frame_stem(self.sequence, self.frame, self.altitude)


def frame_stem(sequence: str, frame: int, altitude: float) -> str:
    """``<seq>__<frame:04d>__<altitude:.1f>``."""
    return f"{sequence}__{frame:04d}__{altitude:.1f}"


def sequence_name(index: int) -> str:
    """4-digit zero-padded sequence folder name of a 1-based index."""
    return f"{index:04d}"


def draw_plan(config: SyntheticConfig, index: int) -> tuple[float, int]:
    """Altitude (0.1 m steps) and per-view crowd size of sequence ``index``."""
    rng = np.random.default_rng([config.seed, index, 0])
    low, high = config.altitude_range
    altitude = round(low + (high - low) * float(rng.beta(1.6, 1.8)), 1)
    u = rng.random()
    count = float(rng.lognormal(math.log(config.count_median), config.count_sigma))
    dense = rng.uniform(0.15, 0.7)
    cap = view_capacity(config.size, pixels_per_metre(altitude))
    if u < config.empty_sequence_fraction:
        count = 0 if rng.random() < 0.5 else float(rng.integers(1, 4))
    elif u < config.empty_sequence_fraction + config.dense_sequence_fraction:
        count = max(count, dense * cap)  # a dense crowd
    return altitude, int(min(round(count), config.max_count, cap))


def plan_sequences(config: SyntheticConfig) -> list[SequencePlan]:
    """All sequences of a config with their splits, stratified by crowd size and altitude.

    UP-COUNT stratifies its 202 sequences by altitude. With a few dozen sequences, crowd size
    must be balanced too, or one dense sequence decides a split's score (AP pools every point):
    sequences are sorted by crowd size into as many strata as the smallest split has sequences,
    ordered by altitude within each stratum (rotated from one stratum to the next), and dealt in
    that order to the split furthest below its share so far. So every split spans the range of
    crowd sizes and of altitudes.
    """
    n = config.n_sequences
    drawn = [draw_plan(config, i) for i in range(1, n + 1)]
    quota = {
        "train": config.n_train_sequences,
        "val": config.n_val_sequences,
        "test": config.n_test_sequences,
    }
    given = dict.fromkeys(SPLITS, 0)
    split_of = {}
    by_crowd = sorted(range(n), key=lambda k: (drawn[k][1], k))
    n_strata = max(1, min((q for q in quota.values() if q > 0), default=1))
    ranked = []
    for j, stratum in enumerate(np.array_split(np.asarray(by_crowd, dtype=int), n_strata)):
        by_altitude = sorted(stratum.tolist(), key=lambda k: (drawn[k][0], k))
        shift = j % max(1, len(by_altitude))
        ranked.extend(by_altitude[shift:] + by_altitude[:shift])
    for rank, i in enumerate(ranked):
        open_splits = [s for s in SPLITS if given[s] < quota[s]]
        best = max(
            open_splits, key=lambda s: (quota[s] * (rank + 1) / n - given[s], -SPLITS.index(s))
        )
        split_of[i] = best
        given[best] += 1
    in_style, held_out = config.pools()
    plans = []
    for i in range(n):
        split = split_of[i]
        frames = config.frames_per_sequence if split == "train" else config.eval_frames_per_sequence
        families = draw_families(np.random.default_rng([config.seed, i + 1, 3]), in_style)
        plans.append(
            SequencePlan(
                i + 1, sequence_name(i + 1), split, drawn[i][0], drawn[i][1], frames, families
            )
        )
    tests = [p for p in plans if p.split == "test"][: config.n_held_out_sequences]
    for k, twin in enumerate(tests):
        index = n + k + 1
        families = draw_families(np.random.default_rng([config.seed, index, 3]), held_out)
        plans.append(
            SequencePlan(
                index,
                sequence_name(index),
                HELD_OUT_SPLIT,
                twin.altitude,
                twin.target_count,
                config.eval_frames_per_sequence,
                families,
                twin.index,
            )
        )
    return plans


class SequenceRenderer:
    """Builds a sequence's world, crowd, camera path and look once; renders any of its frames.

    ``hard_negatives`` > 0 scatters the extra person-sized non-people of
    :data:`~dotloc.data.synthetic.distractors.HARD_NEGATIVES` at that density (the training
    stream's ``data.stream.hard_negatives``; 0 renders exactly what the fixed sets hold).
    """

    def __init__(self, config: SyntheticConfig, plan: SequencePlan, hard_negatives: float = 0.0):
        self.config, self.plan = config, plan
        self.view = config.size
        rng = np.random.default_rng([config.seed, plan.index, 1])
        self.px_per_m = pixels_per_metre(plan.altitude)
        poses = sample_camera_path(rng, plan.n_frames, self.view, self.px_per_m)
        margin = 3.0 * self.px_per_m + 8
        corners = np.concatenate([view_corners_in_world(p, self.view, margin) for p in poses])
        low = np.floor(corners.min(axis=0))
        size = tuple(int(v) for v in np.ceil(corners.max(axis=0)) - low + 1)
        self.poses = [CameraPose(p.x - low[0], p.y - low[1], p.angle) for p in poses]
        self.world: World = build_world(
            rng,
            size,
            self.px_per_m,
            ground=plan.family("ground"),
            lighting=plan.family("lighting"),
            distractors=plan.family("distractors"),
            distractor_density=config.distractor_density,
            hard_negatives=hard_negatives,
        )
        focus = np.array([[p.x, p.y] for p in self.poses])
        start = rng.bit_generator.state

        def sample(target: int) -> Crowd:
            rng.bit_generator.state = start
            return sample_crowd(
                rng,
                self.world.blocked,
                self.px_per_m,
                self.view,
                target,
                plan.n_frames,
                focus,
                config.head_diameter_m,
                palette=plan.family("palette"),
                person=plan.family("person"),
            )

        if plan.twin:
            cap = min(config.max_count, view_capacity(self.view, self.px_per_m))
            self.crowd: Crowd = match_crowd(
                sample,
                self.labelled,
                twin_heads(config, plan),
                plan.target_count,
                max(cap, plan.target_count),
                np.random.default_rng([config.seed, plan.index, 4]),
            )
        else:
            self.crowd = sample(plan.target_count)
        style = sample_style(rng, plan.family("sensor"))
        tint = np.array(self.world.light_tint)
        self.style: SensorStyle = dataclasses.replace(
            style, white_balance=tuple(float(v) for v in np.array(style.white_balance) * tint)
        )

    def __len__(self) -> int:
        return self.plan.n_frames

    def __iter__(self) -> Iterator[Frame]:
        for t in range(len(self)):
            yield self.render(t)

    def background(self, t: int) -> tuple[np.ndarray, np.ndarray]:
        """The world seen in frame ``t`` without people or sensor effects, and its occluder mask."""
        matrix = view_to_world(self.poses[t], self.view)
        base = cv2.warpAffine(
            self.world.image,
            matrix,
            self.view,
            flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
            borderMode=cv2.BORDER_REFLECT,
        )
        return base, occluder_view(self.world.occluder, self.poses[t], self.view)

    def labelled(self, crowd: Crowd | None = None) -> np.ndarray:
        """(F, N) bool: which people of ``crowd`` (default: the sequence's) each frame labels."""
        crowd = self.crowd if crowd is None else crowd
        occluded = [occluder_view(self.world.occluder, p, self.view) for p in self.poses]
        return labelled_matrix(crowd, self.poses, occluded, self.view)

    def shade(self, t: int) -> np.ndarray | None:
        """The world's cast shadows (uint8, 255 = full shadow) seen in frame ``t``, or None."""
        if self.world.shade is None:
            return None
        matrix = view_to_world(self.poses[t], self.view)
        return cv2.warpAffine(
            self.world.shade,
            matrix,
            self.view,
            flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
            borderMode=cv2.BORDER_REFLECT,
        )

    def render(self, t: int, with_head_mask: bool = False) -> Frame:
        """Render frame ``t`` (0-based); its ``frame`` number in names is ``t + 1``."""
        cfg = self.config
        base, occluded = self.background(t)
        image, points, ids, head_mask = render_people(
            base,
            occluded,
            self.crowd,
            self.crowd.positions(t),
            self.poses[t],
            self.world,
            self.view,
            t,
            with_head_mask,
            self.shade(t),
        )
        frame_rng = np.random.default_rng([cfg.seed, self.plan.index, 2, t])
        image = apply_sensor(image, self.style, frame_rng, cfg.photometric, cfg.blur, cfg.noise)
        return Frame(image, points, ids, self.plan.name, t + 1, self.plan.altitude, head_mask)


def twin_heads(config: SyntheticConfig, plan: SequencePlan) -> int:
    """Labelled heads, all frames together, of held-out ``plan``'s in-style twin, flown for as
    many frames as ``plan``."""
    twin = dataclasses.replace(plan_sequences(config)[plan.twin - 1], n_frames=plan.n_frames)
    return int(SequenceRenderer(config, twin).labelled().sum())


def render_people(
    base: np.ndarray,
    occluded: np.ndarray,
    crowd: Crowd,
    world_positions: np.ndarray,
    pose: CameraPose,
    world: World,
    view: tuple[int, int],
    t: int,
    with_head_mask: bool = False,
    shade: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray | None]:
    """Draw the crowd (body centres ``world_positions``) into a view crop ``base`` of the world.

    ``shade`` (uint8, the world's cast shadows in this view) darkens people who stand in the
    shadow of a building, tree or object, as it darkens the ground.

    Returns the image, the head points (N, 2) of people whose head centre lies inside
    [0, w-1] x [0, h-1] and is not under an occluder, their person ids, and the head mask.
    """
    w, h = view
    layer = base.copy()
    head_mask = np.zeros((h, w), np.uint8) if with_head_mask else None
    if len(crowd) == 0:
        return layer, np.zeros((0, 2)), np.zeros(0, np.int64), head_mask
    body = world_to_view(world_positions, pose, view)
    heading = crowd.heading - pose.angle
    heads = head_positions(body, heading, crowd.head_offset)
    c, s = math.cos(pose.angle), math.sin(pose.angle)
    d = world.shadow_dir
    shadow_step = (
        np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
        * world.px_per_m
        / math.tan(world.sun_elevation)
    )
    pad = 2.5 * world.px_per_m + float(np.hypot(*shadow_step)) * 2.0
    near = np.nonzero(
        (heads[:, 0] > -pad)
        & (heads[:, 0] < w - 1 + pad)
        & (heads[:, 1] > -pad)
        & (heads[:, 1] < h - 1 + pad)
    )[0]
    if len(near):
        shadow = np.zeros((h, w), np.uint8)
        draw_shadows(shadow, body[near], crowd, near, shadow_step, heading[near])
        sigma = max(world.shadow_softness_m * world.px_per_m, 0.5)
        soft = cv2.GaussianBlur(shadow, (0, 0), sigma).astype(np.float32) / 255.0
        tint = np.array([1.0, 0.97, 0.85], np.float32) * world.shadow_strength
        layer = np.clip(layer.astype(np.float32) * (1.0 - soft[..., None] * tint), 0, 255).astype(
            np.uint8
        )
        towards_sun = -shadow_step / max(float(np.hypot(*shadow_step)), 1e-9)
        lit = layer.copy() if shade is not None else None
        draw_people(
            layer, head_mask, body[near], heads[near], heading[near], crowd, near, t, towards_sun
        )
        if shade is not None:
            drawn = (layer != lit).any(axis=2) & (shade > 0)
            factor = 1.0 - (shade[drawn].astype(np.float32) / 255.0)[:, None] * tint
            layer[drawn] = np.clip(layer[drawn] * factor, 0, 255).astype(np.uint8)
    layer = np.where(occluded[..., None] > 0, base, layer)
    idx = labelled_heads(heads, occluded, view)
    if head_mask is not None:
        head_mask[occluded > 0] = 0
    return layer, heads[idx].copy(), idx.astype(np.int64), head_mask


def render_sequence(
    config: SyntheticConfig, index: int, n_frames: int | None = None, with_head_mask: bool = False
) -> Iterator[Frame]:
    """Yield the frames of sequence ``index`` (1-based); ``n_frames`` overrides its length."""
    plans = plan_sequences(config)
    if not 1 <= index <= len(plans):
        raise ConfigError(f"synthetic dataset: sequence index {index} is outside 1..{len(plans)}")
    plan = plans[index - 1]
    if n_frames is not None:
        plan = dataclasses.replace(plan, n_frames=int(n_frames))
    renderer = SequenceRenderer(config, plan)
    for t in range(plan.n_frames):
        yield renderer.render(t, with_head_mask)


def flight_renderer(
    config: SyntheticConfig, index: int, n_frames: int, what: str = "flights"
) -> SequenceRenderer:
    """The renderer of sequence ``index`` (1-based) of ``config``, flown for ``n_frames``
    frames; ``what`` names the caller in errors."""
    plans = plan_sequences(config)
    if not 1 <= index <= len(plans):
        raise ConfigError(f"{what}: sequence index {index} is outside 1..{len(plans)}.")
    if n_frames < 2:
        raise ConfigError(f"{what}: n_frames must be >= 2, got {n_frames}.")
    return SequenceRenderer(config, dataclasses.replace(plans[index - 1], n_frames=int(n_frames)))
