"""The ``metrics.json`` document, written by training (its test) and by ``src/eval.py`` alike.

``{"mode", "lmap", "ap": {threshold: AP}, <every other metric with document=True>}`` in the
registry's order (:mod:`dotloc.evaluation.scores`), each as its ``kind`` (``n_images``,
``n_gt`` and ``n_pred`` as integers). ``src/eval.py`` adds what it evaluated
(:meth:`~dotloc.evaluation.results.EvaluationResult.metrics`); a training run with a held-out
test adds that test's document under its name.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from dotloc.evaluation.scores import F1_RADIUS, registered

METRICS_FILE = "metrics.json"


def _threshold(t: float) -> str:
    return str(int(t) if float(t).is_integer() else t)


def metrics_document(
    values: dict[str, Any], mode: str, f1_radius: float = F1_RADIUS
) -> dict[str, Any]:
    """The ``metrics.json`` document of computed values (:meth:`Scores.values`, or
    :meth:`LocalizationMetrics.compute`'s result): the L-AP mode, L-mAP, the curve ``ap`` with
    the thresholds as strings, then every registered metric present in ``values``."""
    doc: dict[str, Any] = {"mode": mode, "lmap": float(values["lmap"])}
    doc["ap"] = {_threshold(t): float(v) for t, v in (values.get("ap") or {}).items()}
    for m in registered():
        key = m.name(f1_radius)
        if m.document and key in values and key not in doc:
            doc[key] = m.kind(values[key])
    return doc


def _default(value: Any) -> Any:
    if hasattr(value, "item"):
        return value.item()
    return str(value)


def write_json(path: str | os.PathLike, data: dict[str, Any]) -> None:
    """Write JSON atomically (temporary file, then rename); numpy / torch scalars as numbers,
    paths and anything else as text."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(json.dumps(data, indent=2, default=_default) + "\n")
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
