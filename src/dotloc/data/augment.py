"""Training augmentation: the authors' keypoint-aware albumentations recipe plus the D4 group.

method.md's list (the authors' code): flips, rotation +-30 deg with black border, one of ISO /
Gaussian noise (p 0.5), one of colour jitter (0.8, 0.2, 0.2, 0.1; weight 0.7) / RGB shift +-30
(weight 0.3) (p 0.5), random gamma 40..220 (p 0.8), random resized crop scale 0.5..1 ratio 1
(p 0.4) to the network input size. The paper adds the flip-and-rotate group of a camera looking
straight down: horizontal and vertical flips and quarter turns. A quarter turn of a frame that
is not square is fitted back into the frame (random crop of the long side, black bars on the
short one), so every sample keeps its size.

Beyond the authors: :class:`RandomCanvas` (p ``canvas_p``) cuts a crop of random width and height
(each side ``canvas_min_fraction``..1 of the sample's, so the aspect ratio varies too) and puts it
at a random place on a canvas of the sample's size, the rest filled like the network pads its
input (``canvas_fill``: replicate, or black). Trained on one frame size, a network otherwise
learns where the frame ends and the padding starts, and fires along that edge on frames of any
other size; with the canvas the frame's edge and the padding's phase move from sample to sample.

Noise, colour and gamma move no point: with ``photometric: device`` (the default) they run on
the uint8 batch once it is on the device (:mod:`dotloc.data.device_augment`, same
distributions), and the loader workers keep the transforms that move pixels and points;
``photometric: cpu`` runs them here, in the workers.

Rotation and resized crop are one affine warp with ``geometry: fused`` (the default,
:class:`dotloc.data.warp.RotateResizedCrop`: the same draws, one pass over the frame when both
apply); ``geometry: separate`` runs ``A.Rotate`` and ``A.RandomResizedCrop`` one after the
other. With ``photometric: cpu`` the fused path runs noise, colour and gamma after the crop (as
the device does), the separate one between rotation and crop. Tiles at the native scale
(``random_crop``) have no resized crop and always rotate separately.

Every probability and range is a field of :class:`AugmentConfig` (``augment:`` in the data
config). Note that the crop's ``ratio`` is its width / height, as in albumentations: with the
authors' (1, 1) the crop is square and is stretched to the 16:9 network input.

Randomness: albumentations 2.x gives each transform of a seeded Compose the *same* seed, which
makes e.g. the two flips always agree; :func:`seed_augmentation` instead hands one shared
generator pair to all of them.
"""

from __future__ import annotations

import dataclasses
import random
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import albumentations as A
import cv2
import numpy as np
from albumentations.augmentations.geometric import functional as fgeometric

from dotloc.data.warp import RotateResizedCrop
from dotloc.errors import ConfigError
from dotloc.option_types import dataclass_from_mapping

CANVAS_FILLS = {"replicate": cv2.BORDER_REPLICATE, "black": cv2.BORDER_CONSTANT}

# albumentations 1.x GaussNoise(var_limit=(10, 50)) on 0..255, as std in 0..1 (2.x's unit)
AUTHORS_GAUSS_STD = (10**0.5 / 255, 50**0.5 / 255)


#: ``independent``: horizontal and vertical flips each with their own p (25 % of samples
#: unflipped at 0.5 / 0.5); ``authors``: albumentations 1.x's ``A.Flip()`` of the authors' code,
#: with p = ``hflip_p``: one of horizontal, vertical or both, chosen uniformly (50 % unflipped).
FLIP_MODES = ("independent", "authors")

#: Where noise, colour and gamma run: ``device`` on the uint8 batch after it reaches the device
#: (:mod:`dotloc.data.device_augment`), ``cpu`` in the loader workers with albumentations.
PHOTOMETRIC = ("device", "cpu")

#: How rotation and resized crop run: ``fused`` as one warp (:mod:`dotloc.data.warp`),
#: ``separate`` as ``A.Rotate`` then ``A.RandomResizedCrop``. The same parameter draws.
GEOMETRY = ("fused", "separate")


@dataclass(frozen=True)
class AugmentConfig:
    """Probabilities and ranges of the training augmentation (defaults: the authors' + D4)."""

    enabled: bool = True
    hflip_p: float = 0.5
    vflip_p: float = 0.5
    flip_mode: str = "independent"
    quarter_turn_p: float = 0.25
    rotate_p: float = 0.5
    rotate_limit: float = 30.0
    noise_p: float = 0.5
    iso_noise_weight: float = 0.5
    iso_color_shift: tuple[float, float] = (0.01, 0.05)
    iso_intensity: tuple[float, float] = (0.1, 0.5)
    gauss_noise_weight: float = 0.5
    gauss_std: tuple[float, float] = AUTHORS_GAUSS_STD
    color_p: float = 0.5
    color_jitter_weight: float = 0.7
    brightness: float = 0.8
    contrast: float = 0.2
    saturation: float = 0.2
    hue: float = 0.1
    rgb_shift_weight: float = 0.3
    rgb_shift: float = 30.0
    gamma_p: float = 0.8
    gamma_limit: tuple[float, float] = (40.0, 220.0)
    crop_p: float = 0.4
    crop_scale: tuple[float, float] = (0.5, 1.0)
    crop_ratio: tuple[float, float] = (1.0, 1.0)
    canvas_p: float = 0.0
    canvas_min_fraction: float = 0.5
    canvas_fill: str = "replicate"
    photometric: str = "device"
    geometry: str = "fused"

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if field.name == "enabled":
                if not isinstance(value, bool):
                    raise ConfigError(f"data.augment.enabled: must be true or false, got {value!r}")
                continue
            if field.name == "flip_mode":
                if value not in FLIP_MODES:
                    raise ConfigError(
                        f"data.augment.flip_mode: got {value!r}; choose one of {list(FLIP_MODES)}"
                    )
                continue
            if field.name == "photometric":
                if value not in PHOTOMETRIC:
                    raise ConfigError(
                        f"data.augment.photometric: got {value!r}; choose one of {list(PHOTOMETRIC)}"
                    )
                continue
            if field.name == "geometry":
                if value not in GEOMETRY:
                    raise ConfigError(
                        f"data.augment.geometry: got {value!r}; choose one of {list(GEOMETRY)}"
                    )
                continue
            if field.name == "canvas_fill":
                if value not in CANVAS_FILLS:
                    raise ConfigError(
                        f"data.augment.canvas_fill: got {value!r}; choose one of {list(CANVAS_FILLS)}"
                    )
                continue
            if isinstance(field.default, tuple):
                try:
                    pair = tuple(float(v) for v in value)
                except (TypeError, ValueError):
                    pair = ()
                if len(pair) != 2 or pair[0] > pair[1]:
                    raise ConfigError(
                        f"data.augment.{field.name}: must be a range [low, high], got {value!r}"
                    )
                object.__setattr__(self, field.name, pair)
                continue
            try:
                number = float(value)
            except (TypeError, ValueError):
                raise ConfigError(
                    f"data.augment.{field.name}: must be a number, got {value!r}"
                ) from None
            if field.name.endswith("_p") and not 0.0 <= number <= 1.0:
                raise ConfigError(
                    f"data.augment.{field.name}: a probability in 0..1, got {value!r}"
                )
            if number < 0:
                raise ConfigError(f"data.augment.{field.name}: must be >= 0, got {value!r}")
            if field.name == "canvas_min_fraction" and not 0.0 < number <= 1.0:
                raise ConfigError(
                    f"data.augment.canvas_min_fraction: a fraction in (0, 1], got {value!r}"
                )
            object.__setattr__(self, field.name, number)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any] | AugmentConfig | None) -> AugmentConfig:
        """Build from a dict (e.g. a Hydra node); unknown keys are a ConfigError listing the known."""
        return dataclass_from_mapping(cls, values, "data.augment")


class QuarterTurn(A.DualTransform):
    """Rotate by 90 or 270 degrees and fit the result back into the frame's width and height.

    A square frame is simply turned. A W x H frame turned becomes H x W: its long side is
    cropped at a random offset and its short side padded with black at a random offset, so the
    output is W x H again. Keypoints follow; those cropped away are removed by Compose.
    """

    def __init__(self, p: float = 0.5) -> None:
        super().__init__(p=p)

    def get_params_dependent_on_data(
        self, params: dict[str, Any], data: dict[str, Any]
    ) -> dict[str, Any]:
        """Turn (1 = 90 deg CCW, 3 = 270 deg) and crop / pad offsets of the turned frame."""
        height, width = params["shape"][:2]
        turned_h, turned_w = width, height
        return {
            "factor": 1 if self.py_random.random() < 0.5 else 3,
            "crop_x": self.py_random.randint(0, max(0, turned_w - width)),
            "crop_y": self.py_random.randint(0, max(0, turned_h - height)),
            "pad_x": self.py_random.randint(0, max(0, width - turned_w)),
            "pad_y": self.py_random.randint(0, max(0, height - turned_h)),
        }

    def apply(self, img: np.ndarray, **params: Any) -> np.ndarray:
        """Turn the image, then crop / pad it to its own size (offsets from
        :meth:`get_params_dependent_on_data`)."""
        height, width = img.shape[:2]
        x, y = params["crop_x"], params["crop_y"]
        side = min(width, height)  # the turned frame keeps side x side pixels of it
        # Cut the part of the frame that stays, then turn only that (cv2's blocked rotation:
        # the same pixels as turning the whole frame and cropping, a third of the time at 4K).
        if params["factor"] == 1:  # 90 deg CCW: turned[i, j] = img[j, width - 1 - i]
            part = img[x : x + side, width - y - side : width - y]
            turned = cv2.rotate(np.ascontiguousarray(part), cv2.ROTATE_90_COUNTERCLOCKWISE)
        else:  # 270 deg: turned[i, j] = img[height - 1 - j, i]
            part = img[height - x - side : height - x, y : y + side]
            turned = cv2.rotate(np.ascontiguousarray(part), cv2.ROTATE_90_CLOCKWISE)
        out = np.zeros_like(img)
        px, py = params["pad_x"], params["pad_y"]
        out[py : py + turned.shape[0], px : px + turned.shape[1]] = turned
        return out

    def apply_to_keypoints(self, keypoints: np.ndarray, **params: Any) -> np.ndarray:
        """Turn the keypoints with the image, then shift them by the crop and pad offsets."""
        turned = fgeometric.keypoints_rot90(keypoints, params["factor"], params["shape"])
        turned[:, 0] += params["pad_x"] - params["crop_x"]
        turned[:, 1] += params["pad_y"] - params["crop_y"]
        return turned

    def get_transform_init_args_names(self) -> tuple[str, ...]:
        """Arguments that albumentations' serialisation records."""
        return ()


class RandomCanvas(A.DualTransform):
    """A crop of random size, placed at a random offset on a canvas of the input's size.

    Each side of the crop is drawn uniformly in ``min_fraction``..1 of the input's, its origin
    uniformly within the input, and its place on the canvas uniformly; the rest of the canvas
    is filled by ``fill`` (``replicate``: the crop's edge rows and columns repeated, as
    ``DotNet(pad_mode="replicate")`` pads; ``black``). Points outside the crop are removed.
    """

    def __init__(self, min_fraction: float = 0.5, fill: str = "replicate", p: float = 0.5) -> None:
        super().__init__(p=p)
        self.min_fraction = float(min_fraction)
        self.fill = fill

    def get_params_dependent_on_data(
        self, params: dict[str, Any], data: dict[str, Any]
    ) -> dict[str, Any]:
        """Crop size and origin, and the crop's place on the canvas."""
        height, width = params["shape"][:2]
        rnd = self.py_random
        crop_w = rnd.randint(min(width, max(1, int(np.ceil(self.min_fraction * width)))), width)
        crop_h = rnd.randint(min(height, max(1, int(np.ceil(self.min_fraction * height)))), height)
        return {
            "crop": (rnd.randint(0, width - crop_w), rnd.randint(0, height - crop_h), crop_w, crop_h),
            "place": (rnd.randint(0, width - crop_w), rnd.randint(0, height - crop_h)),
        }

    def apply(
        self, img: np.ndarray, crop: tuple[int, int, int, int], place: tuple[int, int], **params: Any
    ) -> np.ndarray:
        """Cut the crop and pad it back to the input's size around its place."""
        x0, y0, w, h = crop
        px, py = place
        height, width = img.shape[:2]
        cut = np.ascontiguousarray(img[y0 : y0 + h, x0 : x0 + w])
        out = cv2.copyMakeBorder(
            cut, py, height - h - py, px, width - w - px, CANVAS_FILLS[self.fill], value=0
        )
        return out.reshape(img.shape)

    def apply_to_keypoints(
        self,
        keypoints: np.ndarray,
        crop: tuple[int, int, int, int],
        place: tuple[int, int],
        **params: Any,
    ) -> np.ndarray:
        """Shift the points inside the crop to its place; move the others off the canvas."""
        x0, y0, w, h = crop
        px, py = place
        out = keypoints.copy()
        x, y = keypoints[:, 0], keypoints[:, 1]
        inside = (x >= x0) & (x < x0 + w) & (y >= y0) & (y < y0 + h)
        out[:, 0] = np.where(inside, x - x0 + px, -1.0)
        out[:, 1] = np.where(inside, y - y0 + py, -1.0)
        return out

    def get_transform_init_args_names(self) -> tuple[str, ...]:
        """Arguments that albumentations' serialisation records."""
        return ("min_fraction", "fill")


def flips(config: AugmentConfig) -> list:
    """The flip transforms of ``config.flip_mode`` (see :data:`FLIP_MODES`)."""
    if config.flip_mode == "authors":
        both = A.Sequential([A.HorizontalFlip(p=1.0), A.VerticalFlip(p=1.0)], p=1.0)
        return [A.OneOf([A.HorizontalFlip(p=1.0), A.VerticalFlip(p=1.0), both], p=config.hflip_p)]
    return [A.HorizontalFlip(p=config.hflip_p), A.VerticalFlip(p=config.vflip_p)]


def photometric_transforms(config: AugmentConfig) -> list:
    """Noise (one of ISO / Gaussian), colour (one of jitter / RGB shift) and gamma, in order."""
    return [
        A.OneOf(
            [
                A.ISONoise(
                    color_shift=config.iso_color_shift,
                    intensity=config.iso_intensity,
                    p=config.iso_noise_weight,
                ),
                A.GaussNoise(std_range=config.gauss_std, p=config.gauss_noise_weight),
            ],
            p=config.noise_p,
        ),
        A.OneOf(
            [
                A.ColorJitter(
                    brightness=config.brightness,
                    contrast=config.contrast,
                    saturation=config.saturation,
                    hue=config.hue,
                    p=config.color_jitter_weight,
                ),
                A.RGBShift(
                    r_shift_limit=config.rgb_shift,
                    g_shift_limit=config.rgb_shift,
                    b_shift_limit=config.rgb_shift,
                    p=config.rgb_shift_weight,
                ),
            ],
            p=config.color_p,
        ),
        A.RandomGamma(gamma_limit=config.gamma_limit, p=config.gamma_p),
    ]


def build_augmentation(
    config: AugmentConfig,
    image_size: tuple[int, int],
    random_crop: bool = False,
    photometric: bool | None = None,
) -> A.Compose | None:
    """The training Compose for ``config``, cropping to ``image_size`` (w, h); None if disabled.

    ``photometric``: include noise, colour and gamma (None: when ``config.photometric`` is
    ``cpu``; with ``device`` they run on the batch, see :mod:`dotloc.data.device_augment`).

    ``random_crop`` ends it with a plain random crop of ``image_size`` at the native resolution
    (no resizing): how a sliding-window model is trained on tiles of the full frames.

    Call it with ``image=`` (H x W x 3 uint8) and ``keypoints=`` ((N, 2) float32 x, y); keypoints
    leaving the image (crop, rotation) are removed: they left the picture.
    """
    width, height = image_size
    crop = A.RandomCrop(height=height, width=width, pad_if_needed=True, fill=0, p=1.0)
    keypoints = A.KeypointParams(format="xy", remove_invisible=True)
    if not config.enabled:
        return A.Compose([crop], keypoint_params=keypoints) if random_crop else None
    rotate = A.Rotate(
        limit=config.rotate_limit, border_mode=cv2.BORDER_CONSTANT, fill=0, p=config.rotate_p
    )
    resized_crop = A.RandomResizedCrop(
        size=(height, width), scale=config.crop_scale, ratio=config.crop_ratio, p=config.crop_p
    )
    if photometric is None:
        photometric = config.photometric == "cpu"
    colour = photometric_transforms(config) if photometric else []
    transforms = [*flips(config), QuarterTurn(p=config.quarter_turn_p)]
    if random_crop:  # tiles at the native scale: no resized crop
        transforms += [rotate, *colour, crop]
    elif config.geometry == "fused":
        transforms += [RotateResizedCrop(rotate, resized_crop), *colour]
    else:
        transforms += [rotate, *colour, resized_crop]
    if config.canvas_p > 0:
        transforms.append(
            RandomCanvas(config.canvas_min_fraction, config.canvas_fill, p=config.canvas_p)
        )
    return A.Compose(transforms, keypoint_params=keypoints)


def seed_augmentation(compose: A.Compose, rng: np.random.Generator | int) -> None:
    """Give every transform of ``compose`` one shared generator pair drawn from ``rng`` (a
    generator, or the seed it would draw)."""
    seed = int(rng) if isinstance(rng, (int, np.integer)) else int(rng.integers(2**63))
    compose.set_random_state(np.random.default_rng(seed), random.Random(seed))


def augment(
    compose: A.Compose | None, image: np.ndarray, points: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Run ``compose`` on one image and its (N, 2) points; returns the new image and points.

    Columns after x, y (e.g. each point's altitude) travel with their points unchanged.
    """
    if compose is None:
        return image, points
    out = compose(image=image, keypoints=points)
    kept = np.asarray(out["keypoints"], dtype=np.float32)
    columns = points.shape[1] if points.ndim == 2 else 2
    if kept.size == 0:
        return out["image"], np.zeros((0, columns), dtype=np.float32)
    return out["image"], np.ascontiguousarray(kept[:, :columns])
