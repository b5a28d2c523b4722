"""The memory a frame needs with ``strategy=full``, estimated before it runs.

A 96-megapixel frame through the whole network ran out of memory after a minute, with no hint
of the sliding window. :func:`check_full_frame` estimates the peak memory of one forward pass
from a small probe (the largest activation per input pixel, measured once per model with
forward hooks, times :data:`PEAK_FACTOR` for what is alive beside it: skip features, the
input, the logits) and compares it with the memory free on the model's device
(``torch.cuda.mem_get_info``, or ``MemAvailable`` of ``/proc/meminfo``). A frame that does not
fit is refused with the command to run instead (``strategy=sliding_window tiles=[c,r]``);
:func:`tiles_for` gives the grid ``strategy=auto`` tiles by itself. Used by predict and eval
alike through :func:`dotloc.inference.predict_points.predict_points`.
"""

from __future__ import annotations

import math
import os
import shlex
import sys
from pathlib import Path
from typing import Any

import torch

from dotloc.errors import ConfigError

#: Peak memory of a forward pass as a multiple of its largest activation.
PEAK_FACTOR = 4.0
#: The share of the free memory a frame may use.
USABLE = 0.8
#: Side of the square probe input (a multiple of every reduction factor up to 64).
PROBE = 128
#: Frames up to this many pixels are not checked (4K is 8.3 million).
UNCHECKED_PIXELS = 16_000_000
#: Programs whose command line the refusal rewrites.
PROGRAMS = ("predict.py", "eval.py", "track.py", "dotloc-predict", "dotloc-eval", "dotloc-track")

_PER_PIXEL: dict[int, float] = {}


def bytes_per_pixel(model: Any) -> float:
    """Peak bytes of a forward pass of ``model`` per input pixel (measured once per model);
    0 for what is no ``torch.nn.Module`` (an ONNX session)."""
    if not isinstance(model, torch.nn.Module):
        return 0.0
    key = id(model)
    if key not in _PER_PIXEL:
        largest = [0]

        def hook(module: Any, inputs: Any, output: Any) -> None:
            for tensor in output if isinstance(output, (list, tuple)) else [output]:
                if isinstance(tensor, torch.Tensor):
                    largest[0] = max(largest[0], tensor.numel() * tensor.element_size())

        handles = [m.register_forward_hook(hook) for m in model.modules()]
        try:
            device = next((p.device for p in model.parameters()), torch.device("cpu"))
            with torch.inference_mode():
                model(torch.zeros(1, 3, PROBE, PROBE, device=device))
        finally:
            for handle in handles:
                handle.remove()
        _PER_PIXEL[key] = PEAK_FACTOR * largest[0] / (PROBE * PROBE)
    return _PER_PIXEL[key]


def free_bytes(device: torch.device) -> int | None:
    """Memory free for a forward pass on ``device``; None when unknown."""
    if device.type == "cuda":
        free, _ = torch.cuda.mem_get_info(device)
        return int(free)
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def tiles_for(need: float, budget: float) -> tuple[int, int]:
    """The smallest square grid whose tiles each need at most ``budget`` bytes (>= 2 x 2)."""
    n = max(2, math.ceil(math.sqrt(need / max(budget, 1.0))))
    return n, n


def command_with(tiles: tuple[int, int], argv: list[str] | None = None) -> str:
    """The program's command line with ``strategy=sliding_window tiles=[c,r]`` in place of its
    strategy and tiles; the library call when not run as a dotloc program."""
    argv = list(sys.argv if argv is None else argv)
    grid = f"[{tiles[0]},{tiles[1]}]"
    if not argv or not argv[0].endswith(PROGRAMS):
        return f"strategy='sliding_window', tiles=({tiles[0]}, {tiles[1]})"
    program = argv[0]
    shown = f"python {os.path.relpath(program)}" if program.endswith(".py") else Path(program).name
    kept = [a for a in argv[1:] if not a.lstrip("+").startswith(("strategy=", "tiles="))]
    return " ".join([shown, *map(shlex.quote, kept), "strategy=sliding_window", f"tiles={grid}"])


def check_full_frame(
    model: Any, width: int, height: int, device: torch.device, batch: int = 1,
    free: int | None = None,
) -> tuple[int, int] | None:
    """None when ``batch`` frames of ``width`` x ``height`` fit the free memory whole, else the
    tile grid that fits (see :func:`tiles_for`); the caller refuses or tiles."""
    if width * height <= UNCHECKED_PIXELS:
        return None
    per_pixel = bytes_per_pixel(model)
    if per_pixel <= 0:
        return None
    free = free_bytes(device) if free is None else free
    if free is None:
        return None
    need = per_pixel * width * height * batch
    budget = USABLE * free
    return None if need <= budget else tiles_for(need, budget)


def refusal(width: int, height: int, tiles: tuple[int, int], model: Any, device: torch.device,
            batch: int = 1, free: int | None = None) -> ConfigError:
    """The error for a frame too large for ``strategy=full``, naming the command to use."""
    need = bytes_per_pixel(model) * width * height * batch
    free = free_bytes(device) if free is None else free
    return ConfigError(
        f"strategy=full on a {width}x{height} frame needs about {need / 2**30:.1f} GiB for one "
        f"forward pass (estimated), more than the {(free or 0) / 2**30:.1f} GiB free on "
        f"{device.type}. Run it with the sliding window: {command_with(tiles)} (or "
        f"strategy=auto to tile such frames by itself)."
    )
