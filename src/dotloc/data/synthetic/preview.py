"""A preview sheet of synthetic frames with their head labels drawn (docs/synthetic_samples.png)."""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from dotloc.data.synthetic.camera import head_diameter_px
from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.data.synthetic.sequence import Frame, SequenceRenderer, plan_sequences

RING = (255, 40, 40)


def draw_labels(
    image: np.ndarray, points: np.ndarray, radius: float, scale: float = 1.0
) -> np.ndarray:
    """A copy of ``image`` (RGB) with a ring around each head point (points scaled by ``scale``)."""
    out = image.copy()
    for x, y in np.asarray(points).reshape(-1, 2) * scale:
        cv2.circle(out, (round(x * 16), round(y * 16)), round(radius * 16), RING, 1, cv2.LINE_AA, 4)
    return out


def _caption(image: np.ndarray, text: str) -> np.ndarray:
    bar = np.full((22, image.shape[1], 3), 245, np.uint8)
    cv2.putText(bar, text, (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (20, 20, 20), 1, cv2.LINE_AA)
    return np.vstack([bar, image])


def _zoom(frame: Frame, radius: float, factor: int = 3) -> np.ndarray:
    """A ``factor``x nearest-neighbour zoom on the frame's most crowded spot, labels drawn."""
    h, w = frame.image.shape[:2]
    cw, ch = w // factor, h // factor
    if len(frame.points):
        centre = frame.points[
            np.argmin(np.linalg.norm(frame.points - np.median(frame.points, 0), axis=1))
        ]
    else:
        centre = np.array([w / 2, h / 2])
    x0 = int(np.clip(centre[0] - cw / 2, 0, w - cw))
    y0 = int(np.clip(centre[1] - ch / 2, 0, h - ch))
    crop = cv2.resize(
        frame.image[y0 : y0 + ch, x0 : x0 + cw],
        (cw * factor, ch * factor),
        interpolation=cv2.INTER_NEAREST,
    )
    pts = frame.points - (x0, y0)
    pts = pts[(pts[:, 0] >= 0) & (pts[:, 0] < cw) & (pts[:, 1] >= 0) & (pts[:, 1] < ch)]
    crop = draw_labels(crop, (pts + 0.5) * factor - 0.5, radius * factor)
    return cv2.resize(crop, (w, h), interpolation=cv2.INTER_NEAREST)


def make_preview(
    out: str | os.PathLike, config: SyntheticConfig | None = None, columns: int = 3
) -> Path:
    """Render six frames of ``config`` with labels, plus zooms, and write them as a PNG to ``out``.

    Top two rows: whole frames with a ring around every labelled head: the most crowded sequence
    of the low (< 45 m), middle and high (>= 70 m) altitudes, the most crowded overall, the
    emptiest, a typical one. Bottom row: 3x zooms of the first three.
    """
    config = config or SyntheticConfig()
    plans = plan_sequences(config)
    picks: list = []

    def pick(candidates) -> None:
        candidates = [p for p in candidates if p not in picks]
        if candidates:
            picks.append(max(candidates, key=lambda p: (p.target_count, -p.index)))

    for low, high in ((0, 45), (45, 70), (70, 1000)):  # the most crowded of each altitude band
        pick([p for p in plans if low <= p.altitude < high])
    pick(plans)  # the most crowded overall
    sparse = [p for p in plans if p not in picks]
    if sparse:
        picks.append(min(sparse, key=lambda p: (p.target_count, p.index)))  # an (almost) empty one
    rest = sorted((p for p in plans if p not in picks), key=lambda p: p.target_count)
    picks.extend(rest[len(rest) // 2 : len(rest) // 2 + 2 * columns - len(picks)])
    panels, frames = [], []
    for plan in picks[: 2 * columns]:
        renderer = SequenceRenderer(config, plan)
        frame = renderer.render(len(renderer) // 2)
        radius = head_diameter_px(plan.altitude, config.head_diameter_m) / 2 + 3
        frames.append((frame, radius))
        kind = renderer.world.kind
        text = f"{frame.stem}  {plan.altitude:.1f} m  {len(frame.points)} people  {kind}"
        panels.append(_caption(draw_labels(frame.image, frame.points, radius), text))
    for frame, radius in (frames[0], frames[1], frames[2]):
        panels.append(_caption(_zoom(frame, radius - 3 + 1.5), f"3x zoom of {frame.stem}"))
    rows = [
        np.hstack(panels[i : i + columns])
        for i in range(0, len(panels) - len(panels) % columns, columns)
    ]
    sheet = np.vstack(rows)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(out), cv2.cvtColor(sheet, cv2.COLOR_RGB2BGR))
    return out
