"""Mapped people as records, and their CSV and GeoJSON files.

A :class:`MappedPoint` is one detected person in one frame: its pixel position, its track
(-1 when not tracked), its ground position in metres east / north of the point below the
drone, and its latitude / longitude when the drone's GPS position was known. Unknown values
are NaN in memory, empty cells in CSV and ``null`` in GeoJSON.

CSV columns, in this order::

    frame, track_id, x_px, y_px, east_m, north_m, lat, lon, confidence, time_s, direction

``direction`` is ``"down"`` / ``"up"`` for counted line crossings and empty otherwise.
The GeoJSON is a ``FeatureCollection`` of ``Point`` features with ``[lon, lat]``
coordinates (RFC 7946 order); a point without latitude / longitude keeps its feature with a
``null`` geometry rather than being dropped. The other columns are feature properties.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from dotloc.errors import DataError


@dataclass(frozen=True)
class MappedPoint:
    """One person in one frame, in pixels and (when mappable) on the ground."""

    frame: int
    track_id: int
    x_px: float
    y_px: float
    east_m: float = math.nan
    north_m: float = math.nan
    lat: float = math.nan
    lon: float = math.nan
    confidence: float = math.nan
    time_s: float = math.nan
    direction: str = ""


COLUMNS = tuple(f.name for f in fields(MappedPoint))
_INTS = {"frame", "track_id"}
_STRS = {"direction"}


def _cell(value: object) -> str:
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def write_points_csv(points: Iterable[MappedPoint], path: str | Path) -> Path:
    """Write points to ``path`` as CSV (columns in :data:`COLUMNS`); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        for p in points:
            writer.writerow([_cell(getattr(p, c)) for c in COLUMNS])
    return path


def read_points_csv(path: str | Path) -> list[MappedPoint]:
    """Read a CSV written by :func:`write_points_csv` back into records."""
    path = Path(path)
    if not path.is_file():
        raise DataError(f"Points CSV {path} does not exist.")
    with path.open(newline="", encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in COLUMNS if c not in (reader.fieldnames or [])]
        if missing:
            raise DataError(f"Points CSV {path} lacks column(s) {', '.join(missing)}.")
        out = []
        for line, row in enumerate(reader, start=2):
            try:
                values = {
                    c: row[c]
                    if c in _STRS
                    else int(row[c])
                    if c in _INTS
                    else (float(row[c]) if row[c] != "" else math.nan)
                    for c in COLUMNS
                }
            except ValueError as err:
                raise DataError(f"Points CSV {path}, line {line}: {err}.") from None
            out.append(MappedPoint(**values))
    return out


def points_to_geojson(points: Iterable[MappedPoint]) -> dict:
    """A GeoJSON FeatureCollection (a dict) of the points; see module docs."""
    features = []
    for p in points:
        props = {
            k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in asdict(p).items()
        }
        lat, lon = props.pop("lat"), props.pop("lon")
        geometry = (
            None if lat is None or lon is None else {"type": "Point", "coordinates": [lon, lat]}
        )
        features.append({"type": "Feature", "geometry": geometry, "properties": props})
    return {"type": "FeatureCollection", "features": features}


def write_points_geojson(points: Iterable[MappedPoint], path: str | Path) -> Path:
    """Write points to ``path`` as a GeoJSON FeatureCollection; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(points_to_geojson(points), allow_nan=False), encoding="utf-8")
    return path


class PointStreamWriter:
    """Write points to CSV and / or GeoJSON as they come, without holding them in memory.

    Use as a context manager, or call :meth:`close`; the GeoJSON is complete only after closing.
    """

    def __init__(
        self, csv_path: str | Path | None = None, geojson_path: str | Path | None = None
    ) -> None:
        self.count = 0
        self._csv_fh = self._geo_fh = None
        if csv_path is not None:
            Path(csv_path).parent.mkdir(parents=True, exist_ok=True)
            self._csv_fh = Path(csv_path).open("w", newline="", encoding="utf-8")  # noqa: SIM115 (closed in close())
            self._csv = csv.writer(self._csv_fh)
            self._csv.writerow(COLUMNS)
        if geojson_path is not None:
            Path(geojson_path).parent.mkdir(parents=True, exist_ok=True)
            self._geo_fh = Path(geojson_path).open("w", encoding="utf-8")  # noqa: SIM115 (closed in close())
            self._geo_fh.write('{"type": "FeatureCollection", "features": [')

    def write(self, points: Iterable[MappedPoint]) -> None:
        """Append points to the open files."""
        points = list(points)
        if self._csv_fh is not None:
            self._csv.writerows([_cell(getattr(p, c)) for c in COLUMNS] for p in points)
        if self._geo_fh is not None:
            for feature in points_to_geojson(points)["features"]:
                self._geo_fh.write(
                    ("," if self.count else "") + "\n" + json.dumps(feature, allow_nan=False)
                )
                self.count += 1
        else:
            self.count += len(points)

    def close(self) -> None:
        """Finish and close the files."""
        if self._csv_fh is not None:
            self._csv_fh.close()
            self._csv_fh = None
        if self._geo_fh is not None:
            self._geo_fh.write("\n]}\n")
            self._geo_fh.close()
            self._geo_fh = None

    def __enter__(self) -> PointStreamWriter:  # noqa: PYI034
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
