"""The one reader of a run directory's JSON records, ``run.json`` and ``metrics.json``.

Training reads its own record back when a run continues (:func:`dotloc.training.records.read_record`,
which moves a damaged one aside); the run browser reads every record below a folder
(:func:`dotloc.reporting.run_records.find_runs`, which skips a damaged one). Both go through
:func:`read_json_object`. :func:`metrics_problems` says which values of a ``metrics.json`` have
the wrong type (a hand-edited or truncated file), so that a report names them instead of
failing on a number it cannot add up.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from dotloc.evaluation.scores import lookup

RUN_FILE = "run.json"


def read_json_object(path: str | os.PathLike) -> tuple[dict[str, Any], str | None]:
    """The JSON object in ``path``, or ``({}, what is wrong with it)`` when the file is not
    JSON, not UTF-8 or holds something other than an object. An unreadable file (permissions,
    a folder) raises :class:`OSError` as usual."""
    path = Path(path)
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        return {}, f"cannot be read as JSON ({err})"
    if not isinstance(value, dict):
        return {}, f"holds a JSON {type(value).__name__}, not an object"
    return value, None


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _shown(value: Any) -> str:
    text = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) else str(value)
    return (text[:40] + "...") if len(text) > 43 else text


def metrics_problems(doc: Mapping[str, Any], prefix: str = "") -> list[str]:
    """What is wrong with the values of a ``metrics.json`` document: each registered metric
    (:mod:`dotloc.evaluation.scores`) must be a number or null, ``ap`` an object of numbers,
    and a further test's block (``test_held_out``) an object of the same form. Other keys are
    not checked. [] for a sound document."""
    problems = []
    for key, value in doc.items():
        name = f"{prefix}{key}"
        if key == "ap":
            if not isinstance(value, Mapping):
                problems.append(f"{name!r} is {_shown(value)}, not an object of AP per threshold")
                continue
            problems += [f"'{name}.{t}' is {_shown(v)}, not a number" for t, v in value.items()
                         if v is not None and not _is_number(v)]
        elif key.startswith("test_") and not prefix:
            if isinstance(value, Mapping):
                problems += metrics_problems(value, prefix=f"{key}.")
            else:
                problems.append(f"{name!r} is {_shown(value)}, not an object of test metrics")
        elif lookup(key) is not None and value is not None and not _is_number(value):
            problems.append(f"{name!r} is {_shown(value)}, not a number")
    return problems
