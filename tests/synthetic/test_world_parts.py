"""The world's parts: the public builder, object placers, layouts and the old import paths."""

from __future__ import annotations

import numpy as np
import pytest

from dotloc.data.synthetic import objects
from dotloc.data.synthetic.canvas import World, WorldBuilder
from dotloc.data.synthetic.distractors import PLACERS, scatter_distractors
from dotloc.data.synthetic.layouts import KINDS, LAYOUTS


def _builder(flat: bool = False, seed: int = 0) -> WorldBuilder:
    return WorldBuilder(np.random.default_rng(seed), (200, 120), 10.0, "plaza", flat)


def test_builder_geometry_is_in_canvas_pixels():
    b = _builder()
    assert b.m(1.5) == 15.0
    assert b.area_m2() == pytest.approx(20 * 12)
    assert b.full_mask().shape == (120, 200)
    # a point 1 m up casts its shadow 1 / tan(elevation) m along the shadow direction
    expected = b.shadow_dir * 10.0 / np.tan(b.sun_elevation)
    assert np.allclose(b.offset(1.0), expected)


def test_a_solid_object_blocks_ground_and_draws_later():
    b = _builder()
    objects.bin(b, np.array([100.0, 60.0]))
    assert b.blocked[60, 100] == 1 and b.blocked[5, 5] == 0
    assert len(b.low) == 1 and b.shadow.any()


def test_solid_objects_do_nothing_in_a_flat_world():
    b = _builder(flat=True)
    state = b.rng.bit_generator.state
    for place in (objects.tree, objects.bin, objects.lamp, objects.bush, objects.bollard):
        place(b, np.array([100.0, 60.0]))
    objects.car(b, np.array([100.0, 60.0]), 0.3)
    assert b.rng.bit_generator.state == state  # no draw taken
    assert not b.blocked.any() and not b.shadow.any() and not b.low and not b.tall


def test_spots_mark_a_flat_world_too():
    b = _builder(flat=True)
    objects.spots(b, b.full_mask(), 50)
    assert len(b.markings) == 1


def test_distractors_draw_through_the_public_builder():
    b = _builder()
    PLACERS["parasol"](b, np.array([100.0, 60.0]))
    assert b.occluder[60, 100] == 1 and len(b.tall) == 1
    placed = scatter_distractors(_builder(seed=1), "clutter", density=5.0)
    assert set(placed) >= {"orphan_shadow", "shape", "car"} and sum(placed.values()) > 0


@pytest.mark.parametrize("kind", KINDS)
def test_every_layout_finishes_into_a_world(kind):
    b = WorldBuilder(np.random.default_rng(2), (300, 200), 8.0, kind)
    LAYOUTS[kind](b)
    world = b.finish()
    assert isinstance(world, World) and world.kind == kind
    assert world.image.shape == (200, 300, 3) and world.image.dtype == np.uint8
    assert world.blocked.any()  # every layout places at least one solid thing here


def test_old_world_names_still_import():
    from dotloc.data.synthetic import world

    assert world.World is World and world.KINDS == KINDS
    assert set(world.LIGHTING) == {"midday", "low_sun", "overcast", "hazy"}
    built = world.build_world(np.random.default_rng(0), (160, 90), 8.0, "park")
    assert isinstance(built, World)


def test_hard_negatives_add_headless_things_and_zero_draws_the_same_world():
    from dotloc.data.synthetic import world
    from dotloc.data.synthetic.distractors import HARD_NEGATIVES

    def build(hard: float) -> World:
        return world.build_world(
            np.random.default_rng(4), (400, 240), 10.0, "plaza", distractors="street",
            hard_negatives=hard,
        )

    plain, zero, hard = build(0.0), build(0.0), build(3.0)
    assert np.array_equal(plain.image, zero.image) and plain.distractors == zero.distractors
    assert not np.array_equal(plain.image, hard.image)
    # 400 x 240 px at 10 px/m is 9.6 m^2 x 100 = 96 m^2: about 3 x 5.6 x 0.96 = 16 extra things
    extra = sum(hard.distractors.values()) - sum(plain.distractors.values())
    assert extra > 0 and set(hard.distractors) >= set(HARD_NEGATIVES) - {"manhole"}
    assert not {"crate", "table", "cone", "parasol"} & set(HARD_NEGATIVES)  # held-out family's own
