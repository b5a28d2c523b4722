"""One evaluated image: its sequence, frame, ground-truth points and predictions.

Every evaluator in :mod:`dotloc.evaluation` takes an iterable of :class:`Frame` records. A frame
is identified by ``(sequence, frame)``; both may be ints or strings (the L-AP protocol sorts them,
so keep one type per dataset: UP-COUNT stems ``0007__0012__61.5`` give ``("0007", 12)``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from dotloc.errors import DataError

Key = int | str
MAX_COORDINATE = 1e12


def _as_points(values: object, columns: int, what: str, where: str) -> np.ndarray:
    """``values`` as a finite float64 array of shape (N, columns), or DataError naming ``where``."""
    if np.iscomplexobj(values):  # numpy would drop the imaginary parts with a mere warning
        raise DataError(f"{where}: {what} is complex; points are real pixel coordinates.")
    try:
        arr = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{where}: {what} is not numeric ({exc}).") from None
    if arr.size == 0:
        return np.zeros((0, columns), dtype=np.float64)
    if arr.ndim == 1 and arr.shape[0] == columns:
        arr = arr[None]
    if arr.ndim != 2 or arr.shape[1] != columns:
        raise DataError(f"{where}: {what} must have shape (N, {columns}); got {tuple(arr.shape)}.")
    if not np.isfinite(arr).all():
        row = int(np.flatnonzero(~np.isfinite(arr).all(axis=1))[0])
        raise DataError(f"{where}: {what} row {row} holds NaN or inf ({arr[row].tolist()}).")
    far = np.abs(arr[:, :2]) > MAX_COORDINATE
    if far.any():
        row = int(np.flatnonzero(far.any(axis=1))[0])
        raise DataError(
            f"{where}: {what} row {row} has a coordinate beyond +-{MAX_COORDINATE:g} px "
            f"({arr[row].tolist()}); points must be image pixels."
        )
    return np.ascontiguousarray(arr)


@dataclass(frozen=True)
class Frame:
    """Ground truth and predictions of one image, in original image pixels.

    ``gt`` is (N, 2) x, y; ``pred`` is (M, 3) x, y, confidence; ``image_size`` (w, h) is only
    needed for relative thresholds. ``name`` (e.g. the image stem) is used in messages.
    Arrays are validated and stored as float64; NaN / inf raise :class:`DataError`.
    """

    sequence: Key
    frame: Key
    gt: np.ndarray
    pred: np.ndarray
    image_size: tuple[int, int] | None = None
    name: str | None = None

    def __post_init__(self) -> None:
        where = self.label
        object.__setattr__(self, "gt", _as_points(self.gt, 2, "ground truth", where))
        object.__setattr__(self, "pred", _as_points(self.pred, 3, "predictions", where))
        if self.image_size is not None:
            try:
                w, h = (int(v) for v in self.image_size)
            except (TypeError, ValueError):
                raise DataError(
                    f"{where}: image_size must be (width, height); got {self.image_size!r}."
                ) from None
            if w <= 0 or h <= 0:
                raise DataError(f"{where}: image_size must be positive; got {self.image_size!r}.")
            object.__setattr__(self, "image_size", (w, h))

    @property
    def label(self) -> str:
        """A readable name for messages: ``name`` or ``sequence/frame``."""
        return (
            self.name
            if self.name is not None
            else f"sequence {self.sequence!r} frame {self.frame!r}"
        )


def sort_key(value: Key) -> tuple[int, int | str]:
    """Orders ints numerically and strings lexically (ints first), as the toolkit sorts ids."""
    if isinstance(value, (int, np.integer)):
        return (0, int(value))
    return (1, str(value))


def check_unique(frames: Iterable[Frame]) -> list[Frame]:
    """The frames as a list; DataError if a (sequence, frame) pair appears twice."""
    out = list(frames)
    seen: dict[tuple[object, object], Frame] = {}
    for f in out:
        if not isinstance(f, Frame):
            raise DataError(f"Expected dotloc.evaluation.Frame records; got {type(f).__name__}.")
        key = (sort_key(f.sequence), sort_key(f.frame))
        if key in seen:
            raise DataError(
                f"{f.label}: (sequence, frame) = ({f.sequence!r}, {f.frame!r}) appears twice "
                f"(also as {seen[key].label}); each image must be listed once."
            )
        seen[key] = f
    return out
