"""The static world a sequence is filmed over: ground, markings, objects, shadows, occluders.

A world is a canvas larger than the view (the camera drifts over it), of one of the layout
kinds of :mod:`.layouts` (``park``, ``plaza``, ``street``, ``parking``). :func:`build_world`
makes one: a :class:`.canvas.WorldBuilder` for the canvas, the layout (surfaces and the
objects of :mod:`.objects`), the distractors (:mod:`.distractors`), then the finished
:class:`.canvas.World`.

The surfaces' textures come from the sequence's ground family (:data:`.textures.GROUND_FAMILIES`)
and the light from its lighting family (:data:`.lighting.LIGHTING`); its distractor family
scatters extra non-people. Shadows fall in one per-sequence sun direction, with lengths from
object heights and the sun's elevation, and softness from the lighting.
"""

from __future__ import annotations

import numpy as np

from dotloc.data.synthetic.canvas import World, WorldBuilder
from dotloc.data.synthetic.distractors import HARD_NEGATIVES, scatter, scatter_distractors
from dotloc.data.synthetic.layouts import KINDS, LAYOUTS
from dotloc.data.synthetic.lighting import LIGHTING, Lighting

__all__ = ["KINDS", "LIGHTING", "Lighting", "World", "WorldBuilder", "build_world"]


def build_world(
    rng: np.random.Generator,
    size: tuple[int, int],
    px_per_m: float,
    kind: str | None = None,
    flat: bool = False,
    ground: str = "temperate",
    lighting: str = "midday",
    distractors: str | None = None,
    distractor_density: float = 1.0,
    hard_negatives: float = 0.0,
) -> World:
    """Build a world canvas of ``size`` (width, height) at ``px_per_m``; ``kind`` is drawn if None.

    ``ground``, ``lighting`` and ``distractors`` name the style families (None: no extra
    distractors). ``flat=True`` keeps only the ground, its markings and spots (no objects,
    shadows, occluders or distractors). ``hard_negatives`` > 0 adds
    :data:`~dotloc.data.synthetic.distractors.HARD_NEGATIVES` at that density (0: none, and the
    world is drawn exactly as without the option).
    """
    if kind is None:
        kind = str(rng.choice(KINDS, p=[0.3, 0.3, 0.25, 0.15]))
    builder = WorldBuilder(rng, size, px_per_m, kind, flat, ground, lighting)
    LAYOUTS[kind](builder)
    if distractors is not None and not flat and distractor_density > 0:
        builder.placed = scatter_distractors(builder, distractors, distractor_density)
    if hard_negatives > 0 and not flat:
        for thing, n in scatter(builder, HARD_NEGATIVES, hard_negatives).items():
            builder.placed[thing] = builder.placed.get(thing, 0) + n
    return builder.finish()
