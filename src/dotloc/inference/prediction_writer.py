"""Per-image prediction files written by ``src/predict.py``, streamed image by image.

Into ``out_dir``:

* ``points.csv``: one row per point, columns ``image, x, y, confidence``;
* ``points.json``: ``{image: {"count": n, "points": [[x, y, confidence], ...]}}``;
* ``counts.csv``: one row per image, ``image, count`` (always written);
* ``loc/<stem>_loc.txt``: the evaluation toolkit's prediction files
  (:func:`dotloc.evaluation.prediction_files.write_prediction_file`), an empty file for an
  image without points;
* ``overlays/<stem>.jpg``: the image with red dots and the count
  (:func:`dotloc.reporting.plots.draw_points`).

``image`` is the image's name (its path relative to the input), ``stem`` its output stem (see
:mod:`dotloc.data.sources`). Coordinates are original image pixels; every file holds the
same float64 values (Python's shortest exact text), so they agree exactly. Nothing is held in
memory across images, and ``points.json`` is complete once :meth:`PredictionWriter.close` ran.
Every file is flushed after each image, so a full disk is noticed at the image that filled it
and reported as a :class:`~dotloc.errors.DiskFullError` naming the file and the bytes it needed
(:mod:`dotloc.inference.writing`), never as a permission problem.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import IO

import cv2
import numpy as np

from dotloc.errors import DataError
from dotloc.evaluation.prediction_files import write_prediction_file
from dotloc.inference.writing import write_bytes, writing


class PredictionWriter:
    """Stream per-image points to the files listed in the module docs (each can be turned off).

    Use as a context manager, or call :meth:`close`.
    """

    def __init__(
        self,
        out_dir: str | Path,
        csv_points: bool = True,
        json_points: bool = True,
        loc_txt: bool = True,
        overlays: bool = True,
        overlay_quality: int = 90,
    ) -> None:
        self.out_dir = Path(out_dir)
        with writing(self.out_dir):
            self.out_dir.mkdir(parents=True, exist_ok=True)
        self.loc_txt = loc_txt
        self.overlays = overlays
        self.overlay_quality = int(overlay_quality)
        self.n_images = 0
        self.n_points = 0
        self.paths: dict[str, Path] = {}
        self._files: dict[str, IO[str]] = {}
        self._open("counts_csv", "counts.csv", _csv_row(["image", "count"]))
        if csv_points:
            self._open("points_csv", "points.csv", _csv_row(["image", "x", "y", "confidence"]))
        if json_points:
            self._open("points_json", "points.json", "{")
        if loc_txt:
            self.paths["loc_dir"] = self.out_dir / "loc"
        if overlays:
            self.paths["overlays_dir"] = self.out_dir / "overlays"

    def _open(self, key: str, name: str, first: str) -> None:
        path = self.out_dir / name
        with writing(path):
            self._files[key] = path.open("w", newline="", encoding="utf-8")
        self.paths[key] = path
        self._append(key, first)

    def _append(self, key: str, text: str) -> None:
        """Write ``text`` to the stream ``key`` and flush it (a full disk shows up here)."""
        with writing(self.paths[key], len(text.encode("utf-8"))):
            handle = self._files[key]
            handle.write(text)
            handle.flush()

    def write(
        self, name: str, stem: str, points: np.ndarray, image: np.ndarray | None = None
    ) -> None:
        """Record one image's (N, 3) points; ``image`` (RGB uint8) is needed for its overlay."""
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if not np.isfinite(pts).all():
            raise DataError(f"Points of {name} hold NaN or inf; refusing to write them.")
        rows = pts.tolist()
        self._append("counts_csv", _csv_row([name, len(rows)]))
        if "points_csv" in self._files:
            text = "".join(_csv_row([name, repr(x), repr(y), repr(c)]) for x, y, c in rows)
            self._append("points_csv", text)
        if "points_json" in self._files:
            entry = json.dumps({"count": len(rows), "points": rows}, allow_nan=False)
            sep = "," if self.n_images else ""
            self._append("points_json", f"{sep}\n{json.dumps(name)}: {entry}")
        if self.loc_txt:
            path = self.out_dir / "loc" / f"{stem}_loc.txt"
            try:
                write_prediction_file(path, pts)
            except OSError as err:
                size = sum(len(f"{x!r} {y!r} {c!r}\n") for x, y, c in rows)  # the file's text
                with writing(path, size):
                    raise err from None
        if self.overlays:
            if image is None:
                raise ValueError(f"the overlay of {name} needs its image")
            self._write_overlay(stem, image, pts)
        self.n_images += 1
        self.n_points += len(rows)

    def _write_overlay(self, stem: str, image: np.ndarray, points: np.ndarray) -> None:
        from dotloc.reporting.plots import draw_points  # matplotlib: only for overlays

        path = self.out_dir / "overlays" / f"{stem}.jpg"
        path.parent.mkdir(parents=True, exist_ok=True)
        radius = max(2, round(min(image.shape[:2]) / 400))
        overlay = draw_points(image, points, radius=radius, count=True)
        bgr = cv2.cvtColor(overlay, cv2.COLOR_RGB2BGR)
        ok, encoded = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, self.overlay_quality])
        if not ok:
            raise DataError(f"Cannot encode the overlay {path} as JPEG ({image.shape} image).")
        write_bytes(path, encoded.tobytes())

    def close(self) -> dict[str, Path]:
        """Finish the files; returns what was written (``counts_csv``, ``points_csv``, ...)."""
        if "points_json" in self._files:
            self._append("points_json", "\n}\n" if self.n_images else "}\n")
        while self._files:
            key, handle = self._files.popitem()
            with writing(self.paths[key]):
                handle.close()
        return dict(self.paths)

    def abort(self) -> None:
        """Close the files after a failure, leaving them as they are (errors ignored)."""
        while self._files:
            _, handle = self._files.popitem()
            try:
                handle.close()
            except OSError:
                pass

    def __enter__(self) -> PredictionWriter:  # noqa: PYI034
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def _csv_row(values: list[object]) -> str:
    """One CSV row as ``csv.writer`` writes it (``\\r\\n`` line ending)."""
    buffer = io.StringIO()
    csv.writer(buffer).writerow(values)
    return buffer.getvalue()
