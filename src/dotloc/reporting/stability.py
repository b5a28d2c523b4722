"""How stable a run's validation curve is, and how fast it got there (``epochs.jsonl``).

- ``val_std_last10``: the sample std of the monitored validation metric over the last 10
  validated epochs. A schedule that restarts its learning rate at every epoch end makes the
  checkpoint choice a lottery; this says how big the lottery is.
- ``epochs_to_90``: the first epoch (1-based count of epochs trained) whose validation score
  reaches 90 % of the run's best, i.e. time to accuracy in epochs (an epoch's wall time is
  the run's duration in run.json over its epochs).
"""

from __future__ import annotations

import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from dotloc.errors import DataError

LAST_EPOCHS = 10
FRACTION = 0.9
#: The per-run curve columns of the run browser's report (keys of :func:`curve_stats`).
CURVE_KEYS = ("val_std_last10", "epochs_to_90")


def read_epochs(path: str | Path) -> list[dict[str, Any]]:
    """The rows of an ``epochs.jsonl``; a DataError naming the file and line if one is broken."""
    path = Path(path)
    rows = []
    for n, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError as exc:
            raise DataError(f"{path}:{n}: not a JSON line ({exc.msg}); the run record is damaged.") from None
    return rows


def curve_stats(
    rows: Sequence[dict[str, Any]], metric: str = "val/lmap", last: int = LAST_EPOCHS, fraction: float = FRACTION
) -> dict[str, float]:
    """``val_std_last10``, ``epochs_to_90``, ``best_val`` and ``n_epochs`` of one run (NaN
    where not defined)."""
    scored = [r for r in rows if isinstance(r.get(metric), (int, float)) and math.isfinite(r[metric])]
    out = {"val_std_last10": math.nan, "epochs_to_90": math.nan, "best_val": math.nan,
           "n_epochs": float(len(scored))}
    if not scored:
        return out
    values = np.array([r[metric] for r in scored], dtype=np.float64)
    tail = values[-last:]
    if len(tail) >= 2:
        out["val_std_last10"] = float(tail.std(ddof=1))
    best = float(values.max())
    out["best_val"] = best
    first = int(np.flatnonzero(values >= fraction * best)[0])
    out["epochs_to_90"] = float(scored[first].get("epoch", first) + 1)
    return out
