"""Test helpers: checkpoints in exactly the layout of the authors' published files.

The authors' network holds five segmentation heads (finest first; the two coarsest unused)
and, for Pixel Distill, a ``pre`` module; its Lightning checkpoint stores ``network.``-prefixed
keys and hyper-parameters ``encoder_name, input_channels, output_channels, spatial_mode,
loss_function, lr, train_steps, obj_threshold, image_size, mask_size, visualize_test_images``.
The reference forward below is written independently of dotloc's modules (functional ops on
the state dict for the stem and head), so comparing against it checks dotloc's model.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from segmentation_models_pytorch.decoders.unet.decoder import UnetDecoder
from segmentation_models_pytorch.encoders import get_encoder

DECODER = (256, 128, 64, 32, 16)


def random_official_state(encoder: str, spatial_mode: str, factor: int, seed: int = 0) -> dict:
    """A state dict of the authors' network with random weights and BN statistics."""
    g = torch.Generator().manual_seed(seed)
    enc = get_encoder(encoder, in_channels=3, depth=5, weights=None)
    dec = UnetDecoder(enc.out_channels, DECODER, n_blocks=5)
    state = {f"encoder.{k}": v for k, v in enc.state_dict().items()}
    state.update({f"decoder.{k}": v for k, v in dec.state_dict().items()})
    for i, c in enumerate(DECODER[::-1]):
        state[f"segmentation_head.{i}.0.weight"] = torch.empty(1, c, 3, 3)
        state[f"segmentation_head.{i}.0.bias"] = torch.empty(1)
    if spatial_mode == "pixel":
        cin = 3 * (factor // 2) ** 2
        for b in range(4):
            p = f"pre.blocks.{b}."
            state[p + "conv.weight"] = torch.empty(16, cin, 3, 3)
            state[p + "conv.bias"] = torch.empty(16)
            for bn, c in (("bn", 16), ("attn.bn1", 8)):
                state[p + f"{bn}.weight"] = torch.empty(c)
                state[p + f"{bn}.bias"] = torch.empty(c)
                state[p + f"{bn}.running_mean"] = torch.empty(c)
                state[p + f"{bn}.running_var"] = torch.empty(c)
                state[p + f"{bn}.num_batches_tracked"] = torch.tensor(7)
            state[p + "attn.conv1.weight"] = torch.empty(8, 16, 1, 1)
            state[p + "attn.conv1.bias"] = torch.empty(8)
            for d in ("h", "w"):
                state[p + f"attn.conv_{d}.weight"] = torch.empty(16, 8, 1, 1)
                state[p + f"attn.conv_{d}.bias"] = torch.empty(16)
        state["pre.conv_1.weight"] = torch.empty(32, 64, 3, 3)
        state["pre.conv_1.bias"] = torch.empty(32)
        for k in ("weight", "bias", "running_mean", "running_var"):
            state[f"pre.bn_1.{k}"] = torch.empty(32)
        state["pre.bn_1.num_batches_tracked"] = torch.tensor(7)
        state["pre.conv_2.weight"] = torch.empty(3, 32, 1, 1)
        state["pre.conv_2.bias"] = torch.empty(3)
    for k, v in state.items():
        if not v.is_floating_point():
            continue
        if k.endswith(("running_var", "bn.weight", "bn1.weight", "bn_1.weight")) or ".1.weight" in k and v.dim() == 1:
            state[k] = torch.rand(v.shape, generator=g) + 0.5
        else:
            state[k] = torch.randn(v.shape, generator=g) * (0.1 if v.dim() > 1 else 0.05)
    return state


def official_checkpoint(encoder: str, spatial_mode: str, factor: int, loss: str = "dot") -> dict:
    """A Lightning checkpoint dict as the authors published it."""
    mask = (64, 32)
    return {
        "epoch": 41,
        "global_step": 12345,
        "pytorch-lightning_version": "2.0.2",
        "state_dict": {f"network.{k}": v for k, v in random_official_state(encoder, spatial_mode, factor).items()},
        "hyper_parameters": {
            "encoder_name": encoder,
            "input_channels": 3,
            "output_channels": 1,
            "spatial_mode": spatial_mode,
            "loss_function": loss,
            "lr": 3e-4,
            "train_steps": 1000,
            "obj_threshold": 0.2,
            "image_size": (mask[0] * factor, mask[1] * factor),
            "mask_size": mask,
            "visualize_test_images": False,
        },
        "optimizer_states": [],
        "lr_schedulers": [],
    }


def _bn(x, state, p):
    return F.batch_norm(x, state[p + "running_mean"], state[p + "running_var"], state[p + "weight"], state[p + "bias"])


def _coordinate_attention(x, state, p):
    h, _w = x.shape[-2:]
    pooled = torch.cat([x.mean(3, keepdim=True), x.mean(2, keepdim=True).permute(0, 1, 3, 2)], 2)
    y = F.hardswish(_bn(F.conv2d(pooled, state[p + "conv1.weight"], state[p + "conv1.bias"]), state, p + "bn1."))
    a_h = torch.sigmoid(F.conv2d(y[:, :, :h], state[p + "conv_h.weight"], state[p + "conv_h.bias"]))
    a_w = torch.sigmoid(F.conv2d(y[:, :, h:].permute(0, 1, 3, 2), state[p + "conv_w.weight"], state[p + "conv_w.bias"]))
    return x * a_h * a_w


def reference_forward(state: dict, x: torch.Tensor, encoder: str, spatial_mode: str, factor: int) -> torch.Tensor:
    """The authors' main-head output, computed from the state dict."""
    if spatial_mode == "pixel":
        branches = []
        for b in range(4):
            dy, dx = divmod(b, 2)
            sub = x[:, :, dy::2, dx::2]
            if factor > 2:
                sub = F.pixel_unshuffle(sub, factor // 2)
            p = f"pre.blocks.{b}."
            y = F.relu(_bn(F.conv2d(sub, state[p + "conv.weight"], state[p + "conv.bias"], padding=1), state, p + "bn."))
            branches.append(_coordinate_attention(y, state, p + "attn."))
        z = F.conv2d(torch.cat(branches, 1), state["pre.conv_1.weight"], state["pre.conv_1.bias"], padding=1)
        z = F.conv2d(F.relu(_bn(z, state, "pre.bn_1.")), state["pre.conv_2.weight"], state["pre.conv_2.bias"])
    else:
        h, w = x.shape[-2:]
        z = F.interpolate(x, size=(h // factor, w // factor), mode="bilinear", align_corners=True)
    enc = get_encoder(encoder, in_channels=3, depth=5, weights=None).eval()
    enc.load_state_dict({k[8:]: v for k, v in state.items() if k.startswith("encoder.")})
    dec = UnetDecoder(enc.out_channels, DECODER, n_blocks=5).eval()
    dec.load_state_dict({k[8:]: v for k, v in state.items() if k.startswith("decoder.")})
    finest = dec(enc(z))
    return F.conv2d(finest, state["segmentation_head.0.0.weight"], state["segmentation_head.0.0.bias"], padding=1)
