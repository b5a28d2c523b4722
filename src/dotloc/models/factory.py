"""``build_model``: the one place that turns names and numbers into a Dot network."""

from __future__ import annotations

from typing import Any

from dotloc.models.dot_unet import DotNet


def build_model(
    encoder: str = "mit_b2",
    stem: str = "pd",
    factor: int = 4,
    encoder_weights: str | None = None,
    **options: Any,
) -> DotNet:
    """Build the Dot network.

    Args:
        encoder: an SMP encoder name (``mit_b0`` ... ``mit_b5``, ``resnet18/34/50``,
            ``efficientnet-b2``, ...) or ``tu-<timm model>``.
        stem: ``pd`` (Pixel Distill), ``interpolate`` (bilinear 1/f) or ``none``.
        factor: input/mask reduction factor f (a power of two; 1 allowed with ``stem=none``).
        encoder_weights: ``None``, ``"imagenet"`` or a path to a local weights file.
        **options: further :class:`~dotloc.models.dot_unet.DotNet` arguments, e.g.
            ``decoder_attention="scse"``, ``n_heads=3``, ``readout="mse"``,
            ``stem_options={"coordinate_attention": False}``.

    Returns:
        The network; ``model(x)`` gives a list of ``n_heads`` logit masks at (H/f, W/f),
        finest first.
    """
    return DotNet(encoder=encoder, stem=stem, factor=factor, encoder_weights=encoder_weights, **options)


def model_from_config(config: dict[str, Any], encoder_weights: str | None = None) -> DotNet:
    """Rebuild a network from ``DotNet.config`` (as stored in dotloc checkpoints)."""
    config = dict(config)
    return DotNet(encoder_weights=encoder_weights, **config)
