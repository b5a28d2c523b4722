"""Rotation and resized crop as one warp: same draws, same pictures, points on their content."""

from __future__ import annotations

import math

import albumentations as A
import cv2
import numpy as np
import pytest

from dotloc.data.augment import AugmentConfig, augment, build_augmentation, seed_augmentation
from dotloc.data.warp import RotateResizedCrop, crop_matrix
from dotloc.errors import ConfigError

FRAME = (384, 216)  # w, h: the 16:9 of a 4K frame, small
NETWORK = (384, 224)  # its network input (padded height), the crop's output size
KEYPOINTS = A.KeypointParams(format="xy", remove_invisible=True)


def textured(seed: int = 0) -> np.ndarray:
    """A smooth RGB test image of ``FRAME`` (bicubic upsampling of random blocks)."""
    low = np.random.default_rng(seed).integers(0, 255, (FRAME[1] // 8, FRAME[0] // 8, 3))
    return cv2.resize(low.astype(np.uint8), FRAME, interpolation=cv2.INTER_CUBIC)


def pair(rotate_p: float, crop_p: float) -> tuple[A.Rotate, A.RandomResizedCrop]:
    """The recipe's rotation and resized crop with the given probabilities."""
    rotate = A.Rotate(limit=30, border_mode=cv2.BORDER_CONSTANT, fill=0, p=rotate_p)
    crop = A.RandomResizedCrop(size=NETWORK[::-1], scale=(0.5, 1.0), ratio=(1.0, 1.0), p=crop_p)
    return rotate, crop


def composes(rotate_p: float, crop_p: float) -> tuple[A.Compose, A.Compose, RotateResizedCrop]:
    """The chain (Rotate, RandomResizedCrop) and the fused transform, each in a Compose."""
    chain = A.Compose(list(pair(rotate_p, crop_p)), keypoint_params=KEYPOINTS)
    fused = RotateResizedCrop(*pair(rotate_p, crop_p))
    return chain, A.Compose([fused], keypoint_params=KEYPOINTS), fused


def run(compose: A.Compose, seed: int, image: np.ndarray, points: np.ndarray):
    seed_augmentation(compose, seed)
    return augment(compose, image, points)


def matched_distance(a: np.ndarray, b: np.ndarray, size: tuple[int, int]) -> float:
    """Largest distance from a point of ``a`` (2 px or more inside ``size``) to its nearest in
    ``b``: points within a shift of an edge may be kept by one and dropped by the other."""
    inner = (a[:, 0] >= 2) & (a[:, 0] < size[0] - 2) & (a[:, 1] >= 2) & (a[:, 1] < size[1] - 2)
    distance = np.linalg.norm(a[inner, None, :] - b[None, :, :], axis=2).min(axis=1)
    return float(distance.max()) if len(distance) else 0.0


POINTS = np.random.default_rng(1).uniform(0, [FRAME[0] - 1, FRAME[1] - 1], (300, 2))
POINTS = POINTS.astype(np.float32)


@pytest.mark.parametrize(
    ("rotate_p", "crop_p", "max_mad"),
    # one transform alone runs its own albumentations code: the same pixels; both: one
    # bilinear interpolation instead of two, within 1.5 grey levels on the smooth image
    [(1.0, 0.0, 0.01), (0.0, 1.0, 0.01), (1.0, 1.0, 1.5)],
    ids=["rotate_alone", "crop_alone", "both"],
)
def test_fused_matches_the_chain(rotate_p: float, crop_p: float, max_mad: float) -> None:
    chain, fused, _ = composes(rotate_p, crop_p)
    image = textured()
    for seed in range(8):
        want, want_points = run(chain, seed, image, POINTS)
        got, got_points = run(fused, seed, image, POINTS)
        assert got.shape == want.shape and got.dtype == np.uint8
        assert np.abs(got.astype(float) - want).mean() <= max_mad
        size = (got.shape[1], got.shape[0])
        assert abs(len(got_points) - len(want_points)) <= 0.03 * len(want_points)
        # the crop moves points as cv2.resize moves pixels, albumentations' keypoints sit
        # 0.5 (sx - 1) px from it, at most 0.44 px with these sizes
        assert matched_distance(want_points, got_points, size) < 0.5
        assert matched_distance(got_points, want_points, size) < 0.5


def test_same_seed_draws_the_same_angle_and_box() -> None:
    """Fused and chain take their draws from the shared generator in the same order."""
    image = textured()
    for seed in range(40):
        chain, fused_compose, fused = composes(0.5, 0.4)
        rotate, crop = chain.transforms
        run(chain, seed, image, POINTS)
        run(fused_compose, seed, image, POINTS)
        rotation, box = fused.params["rotation"], fused.params["crop_coords"]
        assert (rotation is None) == (not rotate.params)
        assert (box is None) == (not crop.params)
        if rotation is not None:
            np.testing.assert_allclose(rotation, rotate.params["matrix"])
        if box is not None:
            assert tuple(box) == tuple(crop.params["crop_coords"])


def drawn(compose: A.Compose, fused: bool, seeds: range) -> dict[str, np.ndarray]:
    """Angles (deg) and crop boxes over ``seeds``, and how often each transform applied."""
    image = textured()
    angles, boxes, rotated, cropped = [], [], 0, 0
    for seed in seeds:
        run(compose, seed, image, POINTS[:1])
        if fused:
            params = compose.transforms[0].params
            matrix, box = params["rotation"], params["crop_coords"]
        else:
            rotate, crop = compose.transforms
            matrix = rotate.params.get("matrix")
            box = crop.params.get("crop_coords")
        if matrix is not None:
            rotated += 1
            angles.append(math.degrees(math.atan2(matrix[0, 1], matrix[0, 0])))
        if box is not None:
            cropped += 1
            boxes.append(box)
    return {
        "angle": np.array(angles),
        "box": np.array(boxes, dtype=float),
        "rotate_rate": np.float64(rotated / len(seeds)),
        "crop_rate": np.float64(cropped / len(seeds)),
    }


def test_drawn_distributions_match_albumentations() -> None:
    """Disjoint seeds, 1500 samples each (about 600 crops): rates within 0.05, angle mean within
    2 deg and range [-30, 30] reached to 1 deg, crop side mean within 3 px, x0 mean within 8 px
    (about 3 standard errors), and the share of the central fallback crop (the whole frame
    height; 0.263 in theory) within 0.08 (3 standard errors)."""
    chain, fused, _ = composes(0.5, 0.4)
    want = drawn(chain, False, range(1500))
    got = drawn(fused, True, range(10_000, 11_500))
    assert abs(got["rotate_rate"] - 0.5) < 0.05 and abs(want["rotate_rate"] - 0.5) < 0.05
    assert abs(got["crop_rate"] - want["crop_rate"]) < 0.05
    assert abs(got["angle"].mean() - want["angle"].mean()) < 2.0
    for angles in (got["angle"], want["angle"]):
        assert -30.0 <= angles.min() < -29.0 and 29.0 < angles.max() <= 30.0
    side_got = got["box"][:, 2] - got["box"][:, 0]
    side_want = want["box"][:, 2] - want["box"][:, 0]
    assert (got["box"][:, 3] - got["box"][:, 1] == side_got).all()  # ratio 1: square boxes
    assert abs(side_got.mean() - side_want.mean()) < 3.0
    assert side_got.min() >= math.floor(math.sqrt(0.5 * FRAME[0] * FRAME[1]))
    assert side_got.max() == FRAME[1]
    assert abs(got["box"][:, 0].mean() - want["box"][:, 0].mean()) < 8.0
    fallback = [float((side == FRAME[1]).mean()) for side in (side_got, side_want)]
    assert abs(fallback[0] - fallback[1]) < 0.08


def blob(center: tuple[float, float]) -> np.ndarray:
    """Black ``FRAME`` image with a bright Gaussian dot (sigma 1.5 px) at ``center``."""
    xs, ys = np.meshgrid(np.arange(FRAME[0]), np.arange(FRAME[1]))
    dot = 255 * np.exp(-((xs - center[0]) ** 2 + (ys - center[1]) ** 2) / (2 * 1.5**2))
    return np.repeat(np.rint(dot).astype(np.uint8)[..., None], 3, axis=2)


def test_points_land_on_the_moved_content() -> None:
    """A dot drawn at a point: the warped image's brightest pixel is within 1 px of the moved
    point, and the dot's weighted centre within 0.25 px (measured: 0.05 px; albumentations'
    chain, whose crop moves points 0.5 (sx - 1) px off the content, is 0.41 px off)."""
    _, fused, _ = composes(1.0, 1.0)
    rng = np.random.default_rng(5)
    checked = 0
    for seed in range(40):
        center = tuple(rng.uniform([120, 60], [FRAME[0] - 120, FRAME[1] - 60]))
        out, kept = run(fused, seed, blob(center), np.array([center], dtype=np.float32))
        if not len(kept):
            continue  # the crop left the dot out
        x, y = kept[0]
        gray = out[..., 0].astype(float)
        row, col = np.unravel_index(np.argmax(gray), gray.shape)
        assert math.hypot(col - x, row - y) <= 1.0
        if not (10 <= x < out.shape[1] - 10 and 10 <= y < out.shape[0] - 10):
            continue  # the centre is measured on a whole 17 x 17 window
        top, left = int(y) - 8, int(x) - 8
        window = gray[top : top + 17, left : left + 17]
        wy, wx = np.mgrid[top : top + 17, left : left + 17]
        cx, cy = (wx * window).sum() / window.sum(), (wy * window).sum() / window.sum()
        assert math.hypot(cx - x, cy - y) <= 0.25
        checked += 1
    assert checked >= 15


def test_crop_matrix_maps_pixel_centres_like_resize() -> None:
    """Hand case: a 100 x 50 box at (10, 20) stretched to 200 x 100 doubles both sides."""
    matrix = crop_matrix((10, 20, 110, 70), (100, 200))
    expected = [[2, 0, 2 * (0.5 - 10) - 0.5], [0, 2, 2 * (0.5 - 20) - 0.5]]
    np.testing.assert_allclose(matrix[:2], expected)
    # the box's first pixel centre (10, 20) lands half a source pixel in: (0.5, 0.5)
    np.testing.assert_allclose(matrix @ [10, 20, 1], [0.5, 0.5, 1])


def test_reproducible_from_the_seed() -> None:
    compose = build_augmentation(AugmentConfig(noise_p=0, color_p=0, gamma_p=0), NETWORK)
    image = textured(2)
    first, first_points = run(compose, 11, image, POINTS)
    again, again_points = run(compose, 11, image, POINTS)
    assert np.array_equal(first, again) and np.array_equal(first_points, again_points)
    outputs = {run(compose, seed, image, POINTS)[0].tobytes() for seed in range(6)}
    assert len(outputs) > 1


def test_build_augmentation_geometry_option() -> None:
    fused = build_augmentation(AugmentConfig(), NETWORK)
    separate = build_augmentation(AugmentConfig(geometry="separate"), NETWORK)
    assert sum(isinstance(t, RotateResizedCrop) for t in fused.transforms) == 1
    assert not any(isinstance(t, (A.Rotate, A.RandomResizedCrop)) for t in fused.transforms)
    kinds = [type(t) for t in separate.transforms]
    assert A.Rotate in kinds and A.RandomResizedCrop in kinds
    assert not any(isinstance(t, RotateResizedCrop) for t in separate.transforms)
    # tiles at the native scale keep the plain rotation and crop
    tiles = build_augmentation(AugmentConfig(), (64, 64), random_crop=True)
    assert A.Rotate in [type(t) for t in tiles.transforms]
    with pytest.raises(ConfigError, match=r"data.augment.geometry: got 'one'; choose one of"):
        AugmentConfig(geometry="one")


def test_recipe_fused_and_separate_agree_for_a_seed() -> None:
    """Photometric augmentation on the device: the two recipes draw the same geometry."""
    config = {"canvas_p": 0.5}
    fused = build_augmentation(AugmentConfig(**config), NETWORK)
    separate = build_augmentation(AugmentConfig(**config, geometry="separate"), NETWORK)
    image = textured(3)
    for seed in range(12):
        want, want_points = run(separate, seed, image, POINTS)
        got, got_points = run(fused, seed, image, POINTS)
        assert got.shape == want.shape
        assert np.abs(got.astype(float) - want).mean() <= 1.5
        size = (got.shape[1], got.shape[0])
        assert matched_distance(want_points, got_points, size) < 0.5
