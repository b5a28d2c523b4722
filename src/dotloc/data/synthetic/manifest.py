"""The manifest ``<root>/synthetic.json``: parameters, their hash, split lists, counts, mean/std.

It is written last, atomically, by the generator; a folder whose manifest is missing, does not
match the requested parameters, or still holds the ``.synthetic_incomplete`` marker is
regenerated. Bump ``GENERATOR_VERSION`` whenever rendering changes, so cached sets are redone.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path
from typing import Any

from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.errors import DataError

GENERATOR = "dotloc.data.synthetic"
#: 2: splits stratified by crowd size too; 3: style families, held-out test; 4: every held-out
#: sequence shows as many labelled heads as its in-style twin (in-style frames unchanged)
GENERATOR_VERSION = 4
MANIFEST = "synthetic.json"
MARKER = ".synthetic_incomplete"


def config_hash(config: SyntheticConfig) -> str:
    """SHA-256 of the generator version and every parameter (sorted JSON)."""
    blob = json.dumps(
        {"generator": GENERATOR, "version": GENERATOR_VERSION, "params": config.params()},
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode("utf-8")).hexdigest()


def read_manifest(root: str | os.PathLike) -> dict[str, Any]:
    """The parsed manifest of a generated set; DataError when it is missing or unreadable."""
    path = Path(root) / MANIFEST
    if not path.is_file():
        raise DataError(
            f"{path}: no synthetic dataset manifest here; generate the set with "
            "dotloc.data.synthetic.ensure_synthetic(root, config) or "
            "`python src/make_synthetic.py --root ...`"
        )
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as err:
        raise DataError(
            f"{path}: unreadable synthetic manifest ({err}); delete the folder and regenerate it"
        ) from err
    if not isinstance(manifest, dict) or manifest.get("generator") != GENERATOR:
        raise DataError(
            f"{path}: not a manifest written by {GENERATOR}; delete the folder and regenerate it"
        )
    return manifest


def write_manifest(root: str | os.PathLike, manifest: dict[str, Any]) -> Path:
    """Write the manifest atomically (temporary file, then rename)."""
    path = Path(root) / MANIFEST
    tmp = path.with_name(MANIFEST + ".tmp")
    tmp.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    os.replace(tmp, path)
    return path


def read_stats(
    root: str | os.PathLike,
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """(mean, std) of RGB in 0..1 over the set's train split, as stored in its manifest."""
    manifest = read_manifest(root)
    stats = manifest.get("stats")
    try:
        mean = tuple(float(v) for v in stats["mean"])
        std = tuple(float(v) for v in stats["std"])
    except (TypeError, KeyError, ValueError) as err:
        raise DataError(
            f"{Path(root) / MANIFEST}: no usable 'stats' entry ({err}); regenerate the set"
        ) from err
    if len(mean) != 3 or len(std) != 3:
        raise DataError(
            f"{Path(root) / MANIFEST}: 'stats' must hold 3 means and 3 stds; regenerate the set"
        )
    return mean, std  # type: ignore[return-value]


def is_current(root: str | os.PathLike, config: SyntheticConfig) -> bool:
    """True when ``root`` holds a complete set generated from exactly ``config``."""
    root = Path(root)
    if (root / MARKER).exists() or not (root / MANIFEST).is_file():
        return False
    try:
        manifest = read_manifest(root)
    except DataError:
        return False
    if manifest.get("hash") != config_hash(config) or manifest.get("version") != GENERATOR_VERSION:
        return False
    expected = sum(int(v) for v in manifest.get("frames", {}).values())
    for sub, ext in (("images", ".jpg"), ("labels", ".txt")):
        folder = root / sub
        if not folder.is_dir() or sum(1 for p in folder.rglob("*" + ext)) != expected:
            return False
    return all((root / f"{s}.txt").is_file() for s in manifest.get("splits", {}))


def differences(root: str | os.PathLike, config: SyntheticConfig) -> list[str]:
    """How the complete set in ``root`` differs from ``config``: one ``option: X here, Y
    requested`` per parameter (and the generator version); [] when it matches or when there is
    no complete set there to compare (missing, interrupted, unreadable)."""
    root = Path(root)
    if (root / MARKER).exists() or not (root / MANIFEST).is_file():
        return []
    try:
        manifest = read_manifest(root)
    except DataError:
        return []
    found: list[str] = []
    if manifest.get("version") != GENERATOR_VERSION:
        found.append(
            f"generator version: {manifest.get('version')} here, {GENERATOR_VERSION} in this dotloc"
        )
    here = manifest.get("params") if isinstance(manifest.get("params"), dict) else {}
    wanted = config.params()
    for key in sorted(set(here) | set(wanted)):
        if here.get(key) != wanted.get(key):
            found.append(f"{key}: {here.get(key)!r} here, {wanted.get(key)!r} requested")
    if not found and manifest.get("hash") != config_hash(config):
        found.append("the parameters' hash")
    return found
