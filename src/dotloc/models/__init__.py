"""The Dot localisation network and its parts."""

from dotloc.models.coordinate_attention import CoordinateAttention
from dotloc.models.dot_unet import DotNet
from dotloc.models.encoders import build_encoder, encoder_names
from dotloc.models.factory import build_model, model_from_config
from dotloc.models.pixel_distill import PixelDistill, PixelDistillBlock
from dotloc.models.stems import STEMS, InterpolateStem, build_stem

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
    "encoder_names",
    "model_from_config",
]
