"""The pinhole model and the drone's path."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from dotloc.data.synthetic import (
    FOCAL_PX,
    SequenceRenderer,
    SyntheticConfig,
    head_diameter_px,
    plan_sequences,
)
from dotloc.data.synthetic.camera import (
    CameraPose,
    sample_camera_path,
    view_to_world,
    world_to_view,
)


def test_pinhole_head_sizes_span_upcounts_range():
    assert FOCAL_PX == pytest.approx(1920 / math.tan(math.radians(41.5)))
    assert head_diameter_px(26.0) == pytest.approx(12.52, abs=0.01)
    assert head_diameter_px(60.0) == pytest.approx(5.43, abs=0.01)
    assert head_diameter_px(101.0) == pytest.approx(3.22, abs=0.01)
    assert head_diameter_px(26.0, head_diameter_m=0.2) == pytest.approx(16.69, abs=0.01)


def test_world_to_view_inverts_view_to_world():
    pose = CameraPose(400.0, 300.0, 0.7)
    uv = np.array([[0.0, 0.0], [511.0, 287.0], [255.5, 143.5], [10.25, 200.0]])
    m = view_to_world(pose, (512, 288))
    world = uv @ m[:, :2].T + m[:, 2]
    assert world[2] == pytest.approx([400.0, 300.0])  # the view centre is the pose
    assert world_to_view(world, pose, (512, 288)) == pytest.approx(uv)


@pytest.mark.parametrize("seed", range(20))
def test_consecutive_frames_overlap(seed):
    rng = np.random.default_rng(seed)
    poses = sample_camera_path(rng, 10, (512, 288), px_per_m=FOCAL_PX / 26.0)  # the fastest case
    steps = [math.hypot(b.x - a.x, b.y - a.y) for a, b in itertools.pairwise(poses)]
    assert max(steps) <= 0.3 * 288 + 1e-9
    turns = [abs(b.angle - a.angle) for a, b in itertools.pairwise(poses)]
    assert max(turns) < math.radians(10)


def test_the_world_holds_every_view_of_the_sequence():
    config = SyntheticConfig(n_train_sequences=4, n_val_sequences=0, n_test_sequences=0, seed=8)
    for plan in plan_sequences(config):
        renderer = SequenceRenderer(config, plan)
        w, h = renderer.world.size
        for pose in renderer.poses:
            m = view_to_world(pose, config.size)
            corners = np.array([[0, 0], [511, 0], [511, 287], [0, 287]]) @ m[:, :2].T + m[:, 2]
            assert (
                (corners >= 0).all()
                and (corners[:, 0] <= w - 1).all()
                and (corners[:, 1] <= h - 1).all()
            )
        moved = [
            math.hypot(b.x - a.x, b.y - a.y) for a, b in zip(renderer.poses, renderer.poses[1:])
        ]
        assert max(moved) > 0  # a moving camera
