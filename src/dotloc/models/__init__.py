"""The Dot localisation network and its parts."""

from dotloc.models.coordinate_attention import CoordinateAttention
from dotloc.models.dot_unet import DotNet
from dotloc.models.encoders import build_encoder, encoder_names
from dotloc.models.factory import build_model, model_from_config
from dotloc.models.pixel_distill import PixelDistill, PixelDistillBlock
from dotloc.models.reduction import (
    STEMS,
    check_factor,
    check_stem,
    factor_from_sizes,
    mask_size_for,
)
from dotloc.models.stems import InterpolateStem, build_stem

__all__ = [
    "STEMS",
    "CoordinateAttention",
    "DotNet",
    "InterpolateStem",
    "PixelDistill",
    "PixelDistillBlock",
    "build_encoder",
    "build_model",
    "build_stem",
    "check_factor",
    "check_stem",
    "encoder_names",
    "factor_from_sizes",
    "mask_size_for",
    "model_from_config",
]
