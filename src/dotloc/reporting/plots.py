"""Plots of L-AP against the distance threshold, and point overlays on images."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np


def plot_lap_curves(
    curves: Mapping[str, Mapping[str | int | float, float]],
    path: str | os.PathLike | None = None,
    title: str = "L-AP vs distance threshold",
    ax=None,
):
    """One L-AP-vs-threshold line per entry of ``curves`` (label -> {tau: AP %}).

    Draws into ``ax`` when given (e.g. in a notebook), else into a new figure; writes a PNG to
    ``path`` when given and returns it, else returns the axes. Uses matplotlib's object API, so
    it never switches the backend of a running session.
    """
    from matplotlib.figure import Figure  # speed: matplotlib loads only when a plot is drawn

    fig = None
    if ax is None:
        fig = Figure(figsize=(6.4, 4.0), dpi=120)
        ax = fig.add_subplot()
    for label, curve in curves.items():
        taus = sorted(float(t) for t in curve)
        values = [float(curve[_key(curve, t)]) for t in taus]
        lmap = float(np.mean(values)) if values else float("nan")
        ax.plot(taus, values, marker="o", markersize=3, label=f"{label} (L-mAP {lmap:.2f})")
    ax.set_xlabel("distance threshold τ (px)")
    ax.set_ylabel("L-AP (%)")
    ax.set_ylim(0, 100)
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    ax.set_title(title)
    if curves:
        ax.legend(fontsize=8, loc="lower right")
    if path is None:
        return ax
    figure = fig or ax.figure
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path)
    return path


def plot_lap_bands(
    groups: Mapping[str, Sequence[Mapping[str | int | float, float]]],
    path: str | os.PathLike,
    title: str = "L-AP vs distance threshold (mean over seeds, band: min..max)",
) -> Path:
    """One mean L-AP curve per group (label -> the curves of its seeds), with a band from the
    lowest to the highest seed at each threshold; a group of one seed is a plain line."""
    from matplotlib.figure import Figure  # speed: matplotlib loads only when a plot is drawn

    fig = Figure(figsize=(6.4, 4.0), dpi=120)
    ax = fig.add_subplot()
    for label, curves in groups.items():
        curves = [c for c in curves if c]
        if not curves:
            continue
        taus = sorted(float(t) for t in curves[0])
        values = np.array([[float(c[_key(c, t)]) for t in taus] for c in curves])
        mean = values.mean(axis=0)
        (line,) = ax.plot(taus, mean, marker="o", markersize=3,
                          label=f"{label} (L-mAP {mean.mean():.1f}, n={len(curves)})")
        if len(curves) > 1:
            ax.fill_between(taus, values.min(axis=0), values.max(axis=0), color=line.get_color(), alpha=0.2)
    ax.set_xlabel("distance threshold τ (px)")
    ax.set_ylabel("L-AP (%)")
    ax.set_ylim(0, 100)
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    ax.set_title(title, fontsize=9)
    if groups:
        ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    return path


def _key(curve: Mapping, tau: float):
    for k in curve:
        if float(k) == tau:
            return k
    raise KeyError(tau)


def draw_points(
    image: np.ndarray,
    pred: np.ndarray | None = None,
    gt: np.ndarray | None = None,
    radius: int = 3,
    count: bool = True,
) -> np.ndarray:
    """RGB uint8 overlay: ground truth as green rings, predictions as red dots, and the count."""
    import cv2  # speed: OpenCV loads only when an overlay is drawn

    out = np.ascontiguousarray(image.copy())
    if gt is not None:
        for x, y in np.rint(np.asarray(gt)[:, :2]).astype(int):
            cv2.circle(out, (int(x), int(y)), radius + 2, (0, 255, 0), 1, cv2.LINE_AA)
    if pred is not None:
        for x, y in np.rint(np.asarray(pred)[:, :2]).astype(int):
            cv2.circle(out, (int(x), int(y)), radius, (255, 0, 0), -1, cv2.LINE_AA)
    if count:
        n_pred = 0 if pred is None else len(pred)
        text = f"count {n_pred}" + ("" if gt is None else f" / gt {len(gt)}")
        scale = max(0.5, out.shape[1] / 1600)
        cv2.putText(out, text, (10, int(30 * scale)), cv2.FONT_HERSHEY_SIMPLEX, scale, (0, 0, 0), 4, cv2.LINE_AA)
        cv2.putText(out, text, (10, int(30 * scale)), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, cv2.LINE_AA)
    return out
