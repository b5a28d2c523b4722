"""``build_model``: the one place that turns names and numbers into a Dot network."""

from __future__ import annotations

import inspect
import types
import typing
from collections.abc import Sequence
from typing import Any

import torch

from dotloc.errors import CheckpointError, ConfigError, DotlocError
from dotloc.models.dot_unet import DotNet

#: Settings a stored model config must name; the others have defaults in :class:`DotNet`.
REQUIRED = ("encoder", "stem", "factor")


def build_model(
    encoder: str = "mit_b2",
    stem: str = "pd",
    factor: int = 4,
    encoder_weights: str | None = None,
    channels_last: bool = False,
    compile: bool = False,
    **options: Any,
) -> DotNet:
    """Build the Dot network.

    Args:
        encoder: an SMP encoder name (``mit_b0`` ... ``mit_b5``, ``resnet18/34/50``,
            ``efficientnet-b2``, ...) or ``tu-<timm model>``.
        stem: ``pd`` (Pixel Distill), ``interpolate`` (bilinear 1/f) or ``none``.
        factor: input/mask reduction factor f (a power of two; 1 allowed with ``stem=none``).
        encoder_weights: ``None``, ``"imagenet"`` or a path to a local weights file.
        channels_last: weights in NHWC memory order (faster convolutions on tensor cores).
        compile: ``torch.compile`` the network in place (its state dict keeps its keys).
        **options: further :class:`~dotloc.models.dot_unet.DotNet` arguments, e.g.
            ``decoder_attention="scse"``, ``n_heads=3``, ``readout="mse"``,
            ``stem_options={"coordinate_attention": False}``.

    Returns:
        The network; ``model(x)`` gives a list of ``n_heads`` logit masks at (H/f, W/f),
        finest first.
    """
    for name, flag in (("channels_last", channels_last), ("compile", compile)):
        if not isinstance(flag, bool):
            raise ConfigError(f"model.{name}: must be true or false, got {flag!r}")
    network = DotNet(encoder=encoder, stem=stem, factor=factor, encoder_weights=encoder_weights, **options)
    if channels_last:
        network = network.to(memory_format=torch.channels_last)
    if compile:
        network.compile()
    return network


def model_from_config(
    config: dict[str, Any], encoder_weights: str | None = None, source: str = "model config"
) -> DotNet:
    """Rebuild a network from ``DotNet.config`` (as stored in dotloc checkpoints).

    The config is checked first: unknown or missing settings and values of the wrong type
    (``factor: 'four'``) raise a :class:`CheckpointError` naming ``source`` and the setting,
    as does anything :class:`DotNet` refuses.
    """
    check_model_config(config, source)
    try:
        return DotNet(encoder_weights=encoder_weights, **dict(config))
    except (DotlocError, TypeError, ValueError) as err:
        raise CheckpointError(f"{source}: the model config it stores is not usable: {err}") from err


def check_model_config(config: Any, source: str = "model config") -> None:
    """Refuse a stored model config with unknown or missing keys or wrongly typed values."""
    if not isinstance(config, dict):
        raise CheckpointError(
            f"{source}: the model config is {config!r}, not a mapping of model settings."
        )
    params = _dotnet_parameters()
    unknown = sorted(set(config) - set(params))
    if unknown:
        raise CheckpointError(
            f"{source}: the model config has unknown key(s) {unknown}; known: {sorted(params)}. "
            "Was it written by a newer dotloc, or edited?"
        )
    missing = [k for k in REQUIRED if k not in config]
    if missing:
        raise CheckpointError(
            f"{source}: the model config has no {', '.join(repr(k) for k in missing)} "
            f"(it holds {sorted(config)}); a dotloc checkpoint always stores them."
        )
    for key, value in config.items():
        hint = params[key]
        if not _fits(value, hint):
            raise CheckpointError(
                f"{source}: model setting {key!r} is {value!r}, but it must be {_describe(hint)}."
            )


def _dotnet_parameters() -> dict[str, Any]:
    """DotNet's constructor parameters (but ``encoder_weights``) and their type hints."""
    hints = typing.get_type_hints(DotNet.__init__)
    names = [p for p in inspect.signature(DotNet.__init__).parameters if p != "self"]
    return {p: hints.get(p, Any) for p in names if p != "encoder_weights"}


def _args(hint: Any) -> tuple[Any, ...]:
    return typing.get_args(hint)


def _is_union(hint: Any) -> bool:
    return typing.get_origin(hint) in (typing.Union, types.UnionType)


def _fits(value: Any, hint: Any) -> bool:
    if hint is Any:
        return True
    if _is_union(hint):
        return any(_fits(value, h) for h in _args(hint))
    if hint is type(None):
        return value is None
    if hint is bool:
        return isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if hint is str:
        return isinstance(value, str)
    origin = typing.get_origin(hint) or hint
    if origin in (Sequence, list, tuple):
        inner = _args(hint)[0] if _args(hint) else Any
        return isinstance(value, (list, tuple)) and all(_fits(v, inner) for v in value)
    if origin is dict:
        return isinstance(value, dict)
    return True  # an annotation not understood here: DotNet checks the value itself


def _describe(hint: Any) -> str:
    if _is_union(hint):
        parts = [_describe(h) for h in _args(hint)]
        return " or ".join(parts)
    if hint is type(None):
        return "null"
    names = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}
    if hint in names:
        return names[hint]
    origin = typing.get_origin(hint) or hint
    if origin in (Sequence, list, tuple):
        inner = _args(hint)[0] if _args(hint) else Any
        return f"a list of {_describe(inner).removeprefix('an ').removeprefix('a ')}s"
    if origin is dict:
        return "a mapping"
    return str(hint)
