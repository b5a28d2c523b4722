"""Rotation and random resized crop of the training augmentation as one affine warp.

``A.Rotate`` (about the frame's centre, same size, black border) followed by
``A.RandomResizedCrop`` (a box of the rotated frame stretched to the network input) are two
affine maps. When both apply, :class:`RotateResizedCrop` composes their matrices and warps the
frame once, straight onto the output canvas, instead of a full-frame rotation followed by a
crop and resize (and one interpolation instead of two). When only one applies it runs that
transform's own albumentations code, which is already one pass.

The parameters are drawn by the two albumentations transforms themselves (their
``should_apply``, ``get_params_dependent_on_data``) from the generator the Compose hands
down (see :func:`dotloc.data.augment.seed_augmentation`), in the order the two-transform chain
draws them: with the same seed the fused transform and the chain get the same angle and crop box.

Coordinates: pixel centres at integers, as albumentations' rotation centre (w/2 - 0.5,
h/2 - 0.5) has it. The crop maps x to (x - x0 + 0.5) * sx - 0.5, which is where cv2.resize
moves the image content; albumentations moves keypoints by (x - x0) * sx, up to 0.5 (sx - 1)
px from the content (0.44 px at the default recipe's strongest stretch, 1.89). Here points and
pixels move by the same matrix. Keypoints that leave the output are removed by the Compose
(``remove_invisible=True``); the crop box lies inside the frame, so a point inside the crop
was inside the rotated frame too, as the chain requires.
"""

from __future__ import annotations

from typing import Any

import albumentations as A
import numpy as np
from albumentations.augmentations.geometric import functional as fgeometric


def crop_matrix(crop_coords: tuple[int, int, int, int], size: tuple[int, int]) -> np.ndarray:
    """3 x 3 matrix of a crop box (x0, y0, x1, y1) stretched to ``size`` (h, w), pixel centres
    at integers (cv2.resize's mapping)."""
    x0, y0, x1, y1 = crop_coords
    out_h, out_w = size
    sx = out_w / (x1 - x0)
    sy = out_h / (y1 - y0)
    return np.array(
        [[sx, 0.0, sx * (0.5 - x0) - 0.5], [0.0, sy, sy * (0.5 - y0) - 0.5], [0.0, 0.0, 1.0]]
    )


class RotateResizedCrop(A.DualTransform):
    """``rotate`` then ``crop``, drawn by those transforms, applied as one warp when both apply.

    Args:
        rotate: the rotation (its ``p``, ``limit``, interpolation, border and fill are used;
            ``crop_border`` must be false).
        crop: the random resized crop (its ``p``, ``scale``, ``ratio`` and ``size`` are used).
    """

    def __init__(self, rotate: A.Rotate, crop: A.RandomResizedCrop) -> None:
        if rotate.crop_border:
            raise ValueError("RotateResizedCrop: the rotation must keep its size (no crop_border)")
        self.rotate = rotate
        self.crop = crop
        super().__init__(p=1.0)  # seeds itself: after the two, which then share its generators

    def set_random_state(self, random_generator: np.random.Generator, py_random: Any) -> None:
        """Share the generators with the two transforms that draw the parameters."""
        super().set_random_state(random_generator, py_random)
        self.rotate.set_random_state(random_generator, py_random)
        self.crop.set_random_state(random_generator, py_random)

    def set_random_seed(self, seed: int | None) -> None:
        """Seed this transform and share its generators with the two that draw."""
        super().set_random_seed(seed)
        self.rotate.set_random_state(self.random_generator, self.py_random)
        self.crop.set_random_state(self.random_generator, self.py_random)

    def get_params_dependent_on_data(
        self, params: dict[str, Any], data: dict[str, Any]
    ) -> dict[str, Any]:
        """Whether each applies and its parameters: the rotation's 3 x 3 matrix, the crop box."""
        rotation = crop_coords = None
        if self.rotate.should_apply():
            drawn = self.rotate.update_transform_params(self.rotate.get_params(), data)
            rotation = self.rotate.get_params_dependent_on_data(drawn, data)["matrix"]
        if self.crop.should_apply():  # the rotation keeps the shape: the crop sees the same one
            drawn = self.crop.update_transform_params(self.crop.get_params(), data)
            crop_coords = self.crop.get_params_dependent_on_data(drawn, data)["crop_coords"]
        return {"rotation": rotation, "crop_coords": crop_coords}

    def matrix(
        self, rotation: np.ndarray | None, crop_coords: tuple[int, int, int, int] | None
    ) -> np.ndarray | None:
        """The composed 3 x 3 matrix (input pixels -> output pixels); None when neither applies."""
        if rotation is None and crop_coords is None:
            return None
        total = np.eye(3) if rotation is None else np.asarray(rotation, dtype=np.float64)
        if crop_coords is not None:
            total = crop_matrix(crop_coords, self.crop.size) @ total
        return total

    def apply(
        self,
        img: np.ndarray,
        rotation: np.ndarray | None = None,
        crop_coords: tuple[int, int, int, int] | None = None,
        **params: Any,
    ) -> np.ndarray:
        """Warp the image once (both), or run the one transform that applies."""
        if rotation is None and crop_coords is None:
            return img
        if rotation is None:  # crop and resize: one pass, cheaper than a warp
            return self.crop.apply(img, crop_coords)
        size = params["shape"][:2] if crop_coords is None else self.crop.size
        return fgeometric.warp_affine(
            img,
            self.matrix(rotation, crop_coords),
            self.rotate.interpolation,
            self.rotate.fill,
            self.rotate.border_mode,
            size,
        )

    def apply_to_keypoints(
        self,
        keypoints: np.ndarray,
        rotation: np.ndarray | None = None,
        crop_coords: tuple[int, int, int, int] | None = None,
        **params: Any,
    ) -> np.ndarray:
        """Move the keypoints by the image's matrix (angle and scale columns as albumentations)."""
        total = self.matrix(rotation, crop_coords)
        if total is None:
            return keypoints
        sx = sy = 1.0
        if crop_coords is not None:
            x0, y0, x1, y1 = crop_coords
            sy, sx = self.crop.size[0] / (y1 - y0), self.crop.size[1] / (x1 - x0)
        return fgeometric.keypoints_affine(
            keypoints,
            total,
            params["shape"][:2],
            scale={"x": sx, "y": sy},
            border_mode=self.rotate.border_mode,
        )

    def get_transform_init_args_names(self) -> tuple[str, ...]:
        """Arguments that albumentations' serialisation records."""
        return ()
