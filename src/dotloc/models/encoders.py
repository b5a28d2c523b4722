"""Encoders by name, from segmentation-models-pytorch (and timm through ``tu-`` names).

``weights`` is ``None`` (random init), ``"imagenet"`` (or another tag SMP knows, taken from the
Hugging Face cache or downloaded), or the path of a local weights file. Without network and
without a cached copy, asking for pretrained weights fails at once with a message that says
what to pass instead, rather than retrying for half a minute.
"""

from __future__ import annotations

import contextlib
import os
import socket
import warnings
from collections.abc import Iterator
from pathlib import Path
from urllib.parse import urlparse

import segmentation_models_pytorch as smp
import torch
from torch import nn

from dotloc.errors import ConfigError, WeightsUnavailableError


def encoder_names() -> list[str]:
    """Names of the segmentation-models-pytorch encoders (``tu-<timm name>`` works too)."""
    return list(smp.encoders.get_encoder_names())


def check_encoder_name(name: str) -> str:
    """Return ``name`` if it names a known SMP encoder or a timm model, else raise ConfigError."""
    if name in smp.encoders.encoders:
        return name
    if name.startswith("tu-"):
        import timm

        model = name[3:].split(".")[0]
        if timm.is_model(model):
            return name
        raise ConfigError(
            f"Unknown timm encoder {name!r}: timm has no model {model!r}. "
            f"List them with `python -c \"import timm; print(timm.list_models('*{model[:4]}*'))\"`."
        )
    close = [n for n in encoder_names() if n.split("_")[0].split("-")[0] in name] or encoder_names()
    raise ConfigError(
        f"Unknown encoder {name!r}. Choose a segmentation-models-pytorch encoder such as "
        f"{', '.join(close[:12])}, or any timm model as 'tu-<timm name>' (e.g. tu-convnext_tiny)."
    )


def _hub_reachable(timeout: float = 3.0) -> bool:
    """Whether the Hugging Face hub (or the configured HTTPS proxy) accepts a TCP connection."""
    from huggingface_hub import constants

    proxy = os.environ.get("HTTPS_PROXY") or os.environ.get("https_proxy")
    url = urlparse(proxy or constants.ENDPOINT)
    port = url.port or (443 if url.scheme == "https" else 80)
    try:
        with socket.create_connection((url.hostname, port), timeout=timeout):
            return True
    except OSError:
        return False


@contextlib.contextmanager
def _hub_offline() -> Iterator[None]:
    """Make huggingface_hub answer from its cache only, without network retries."""
    from huggingface_hub import constants

    saved = constants.HF_HUB_OFFLINE
    constants.HF_HUB_OFFLINE = True
    try:
        yield
    finally:
        constants.HF_HUB_OFFLINE = saved


def _offline_message(name: str, weights: str) -> str:
    return (
        f"Pretrained weights {weights!r} for encoder {name!r} are not in the local cache and the "
        f"Hugging Face hub cannot be reached (offline?). Pass encoder_weights=null to start from "
        f"random weights, or encoder_weights=/path/to/weights.pth (a state dict of the encoder) "
        f"to use a local file. The cache is read from HF_HOME (default ~/.cache/huggingface)."
    )


def load_encoder_state(encoder: nn.Module, path: str | os.PathLike, name: str) -> None:
    """Load a local weights file (``.pth``/``.pt``/``.bin``/``.safetensors``) into ``encoder``.

    The file holds the encoder's state dict; keys may carry an ``encoder.`` prefix (as in a
    whole SMP model's state dict), which is stripped; other keys of a whole model are ignored.
    """
    path = Path(path).expanduser()
    if not path.is_file():
        raise WeightsUnavailableError(
            f"encoder_weights={str(path)!r} is neither 'imagenet', null, nor an existing file."
        )
    try:
        if path.suffix == ".safetensors":
            from safetensors.torch import load_file

            state = load_file(str(path), device="cpu")
        else:
            state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as err:  # corrupt file, pickled objects, wrong format
        raise WeightsUnavailableError(
            f"Cannot read encoder weights from {path}: {err}. Expected a state dict saved with "
            f"torch.save(encoder.state_dict(), ...) or a .safetensors file."
        ) from err
    if isinstance(state, dict) and "state_dict" in state and isinstance(state["state_dict"], dict):
        state = state["state_dict"]
    if not isinstance(state, dict):
        raise WeightsUnavailableError(f"{path} does not hold a state dict (got {type(state).__name__}).")
    own = set(encoder.state_dict())
    for prefix in ("network.encoder.", "model.encoder.", "encoder."):
        if any(k.startswith(prefix) for k in state):
            state = {k[len(prefix):]: v for k, v in state.items() if k.startswith(prefix)}
            break
    missing = sorted(own - set(state))
    unexpected = sorted(set(state) - own)
    if missing or unexpected:
        raise WeightsUnavailableError(
            f"Encoder weights in {path} do not fit encoder {name!r}: {len(missing)} missing keys "
            f"(e.g. {missing[:3]}), {len(unexpected)} unexpected keys (e.g. {unexpected[:3]})."
        )
    try:
        encoder.load_state_dict(state)
    except RuntimeError as err:  # shape mismatch
        raise WeightsUnavailableError(
            f"Encoder weights in {path} do not fit encoder {name!r}: {err}"
        ) from err


def build_encoder(
    name: str,
    weights: str | os.PathLike | None = None,
    in_channels: int = 3,
    depth: int = 5,
) -> nn.Module:
    """Create encoder ``name`` with ``weights`` (None, a pretrained tag such as 'imagenet', or a path)."""
    name = check_encoder_name(name)
    if weights in (None, "null", "none", "None", False):
        return smp.encoders.get_encoder(name, in_channels=in_channels, depth=depth, weights=None)
    weights_str = str(weights)
    if Path(weights_str).expanduser().suffix or os.sep in weights_str or Path(weights_str).exists():
        encoder = smp.encoders.get_encoder(name, in_channels=in_channels, depth=depth, weights=None)
        load_encoder_state(encoder, weights_str, name)
        return encoder
    if not name.startswith("tu-"):
        known = smp.encoders.encoders[name]["pretrained_settings"]
        if weights_str not in known:
            raise WeightsUnavailableError(
                f"Encoder {name!r} has no pretrained weights {weights_str!r}; available: "
                f"{', '.join(known)}, or null, or a path to a local file."
            )
    request = True if name.startswith("tu-") else weights_str
    online = _hub_reachable()
    context = contextlib.nullcontext() if online else _hub_offline()
    try:
        with context, warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            return smp.encoders.get_encoder(name, in_channels=in_channels, depth=depth, weights=request)
    except Exception as err:
        if not online:
            raise WeightsUnavailableError(_offline_message(name, weights_str)) from None
        raise WeightsUnavailableError(
            f"Downloading weights {weights_str!r} for encoder {name!r} failed: {err}. Pass "
            f"encoder_weights=null or a local weights file instead."
        ) from err
