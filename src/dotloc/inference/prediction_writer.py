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
:mod:`dotloc.inference.sources`). Coordinates are original image pixels; every file holds the
same float64 values (Python's shortest exact text), so they agree exactly. Nothing is held in
memory across images, and ``points.json`` is complete once :meth:`PredictionWriter.close` ran.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import cv2
import numpy as np

from dotloc.errors import DataError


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
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.loc_txt = loc_txt
        self.overlays = overlays
        self.overlay_quality = int(overlay_quality)
        self.n_images = 0
        self.n_points = 0
        self.paths: dict[str, Path] = {}
        self._csv_fh = self._json_fh = None
        self._counts_fh = (self.out_dir / "counts.csv").open("w", newline="", encoding="utf-8")
        self._counts = csv.writer(self._counts_fh)
        self._counts.writerow(["image", "count"])
        self.paths["counts_csv"] = self.out_dir / "counts.csv"
        if csv_points:
            self._csv_fh = (self.out_dir / "points.csv").open("w", newline="", encoding="utf-8")
            self._csv = csv.writer(self._csv_fh)
            self._csv.writerow(["image", "x", "y", "confidence"])
            self.paths["points_csv"] = self.out_dir / "points.csv"
        if json_points:
            self._json_fh = (self.out_dir / "points.json").open("w", encoding="utf-8")
            self._json_fh.write("{")
            self.paths["points_json"] = self.out_dir / "points.json"
        if loc_txt:
            self.paths["loc_dir"] = self.out_dir / "loc"
        if overlays:
            self.paths["overlays_dir"] = self.out_dir / "overlays"

    def write(
        self, name: str, stem: str, points: np.ndarray, image: np.ndarray | None = None
    ) -> None:
        """Record one image's (N, 3) points; ``image`` (RGB uint8) is needed for its overlay."""
        from dotloc.evaluation.prediction_files import write_prediction_file

        pts = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        if not np.isfinite(pts).all():
            raise DataError(f"Points of {name} hold NaN or inf; refusing to write them.")
        rows = pts.tolist()
        self._counts.writerow([name, len(rows)])
        if self._csv_fh is not None:
            self._csv.writerows([name, repr(x), repr(y), repr(c)] for x, y, c in rows)
        if self._json_fh is not None:
            entry = json.dumps({"count": len(rows), "points": rows}, allow_nan=False)
            sep = "," if self.n_images else ""
            self._json_fh.write(f"{sep}\n{json.dumps(name)}: {entry}")
        if self.loc_txt:
            write_prediction_file(self.out_dir / "loc" / f"{stem}_loc.txt", pts)
        if self.overlays:
            if image is None:
                raise ValueError(f"the overlay of {name} needs its image")
            self._write_overlay(stem, image, pts)
        self.n_images += 1
        self.n_points += len(rows)

    def _write_overlay(self, stem: str, image: np.ndarray, points: np.ndarray) -> None:
        from dotloc.reporting.plots import draw_points

        path = self.out_dir / "overlays" / f"{stem}.jpg"
        path.parent.mkdir(parents=True, exist_ok=True)
        radius = max(2, round(min(image.shape[:2]) / 400))
        overlay = draw_points(image, points, radius=radius, count=True)
        bgr = cv2.cvtColor(overlay, cv2.COLOR_RGB2BGR)
        if not cv2.imwrite(str(path), bgr, [cv2.IMWRITE_JPEG_QUALITY, self.overlay_quality]):
            raise DataError(f"Cannot write the overlay {path}; check the folder's permissions.")

    def close(self) -> dict[str, Path]:
        """Finish the files; returns what was written (``counts_csv``, ``points_csv``, ...)."""
        if self._counts_fh is not None:
            self._counts_fh.close()
            self._counts_fh = None
        if self._csv_fh is not None:
            self._csv_fh.close()
            self._csv_fh = None
        if self._json_fh is not None:
            self._json_fh.write("\n}\n" if self.n_images else "}\n")
            self._json_fh.close()
            self._json_fh = None
        return dict(self.paths)

    def __enter__(self) -> PredictionWriter:  # noqa: PYI034
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
