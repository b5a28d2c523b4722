"""Evaluation: L-AP / L-mAP (toolkit-exact and strict), F1 at a radius, counting errors.

Core records and functions (numpy):

- :class:`Frame` (sequence, frame, gt (N, 2), pred (M, 3), image_size, name);
- :func:`evaluate_lap` -> :class:`LapResult` (AP per threshold in percent, L-mAP, counts);
- :func:`frame_match_counts` / :func:`match_counts` -> :class:`MatchCounts` (precision, recall, F1);
- :func:`frame_count_errors` / :func:`count_errors` -> :class:`CountErrors` (MAE, RMSE,
  nMAE per image /(gt+1));
- prediction files ``<stem>_loc.txt``: :func:`read_prediction_file`, :func:`write_prediction_file`,
  :func:`load_frames`;
- :func:`score` -> :class:`Scores` and the registry of named metrics (:func:`metric`,
  :func:`registered`, :func:`summary_keys`, :func:`reported_keys`): every reported number
  (:mod:`dotloc.evaluation.scores`); :func:`metrics_document`, the ``metrics.json`` format
  (:mod:`dotloc.evaluation.metrics_file`);
- :class:`LocalizationMetrics`, a torchmetrics Metric for training loops.

This package is scoring only and imports no task. The evaluation task (``src/eval.py``'s
:func:`~dotloc.eval.run_eval` and the library API :func:`~dotloc.eval.evaluate_checkpoint`,
:func:`~dotloc.eval.evaluate_model`, :func:`~dotloc.eval.evaluate_predictions`,
:func:`~dotloc.eval.evaluate_blob` with their option groups) lives in :mod:`dotloc.eval`, the
layer above; asked of this package, those names are forwarded there lazily, with a
DeprecationWarning (:mod:`dotloc.evaluation.moved`).
"""

from typing import Any

from dotloc.evaluation.counting import (
    CountErrors,
    count_errors,
    count_errors_by_sequence,
    frame_count_errors,
)
from dotloc.evaluation.f1 import (
    MatchCounts,
    frame_match_counts,
    match_counts,
    match_counts_by_sequence,
)
from dotloc.evaluation.frames import Frame
from dotloc.evaluation.lap import (
    DEFAULT_THRESHOLDS,
    MODES,
    STRICT_RELATIVE_FRACTIONS,
    LapResult,
    SequenceSummary,
    evaluate_lap,
    toolkit_relative_fractions,
    voc_ap,
)
from dotloc.evaluation.metric import LocalizationMetrics, LocalizationReport
from dotloc.evaluation.metrics_file import metrics_document
from dotloc.evaluation.moved import TASK_NAMES
from dotloc.evaluation.prediction_files import (
    LoadReport,
    load_frames,
    parse_frame_name,
    prediction_path,
    read_label_file,
    read_label_tree,
    read_prediction_file,
    write_prediction_dir,
    write_prediction_file,
)
from dotloc.evaluation.scores import (
    Metric,
    Scores,
    metric,
    register,
    registered,
    reported_keys,
    score,
    summary_keys,
    unregister,
)
from dotloc.evaluation.tables import lap_table
from dotloc.evaluation.toolkit_gt import read_toolkit_anno
from dotloc.forwarding import forwarded

__all__ = [
    "DEFAULT_THRESHOLDS",
    "MODES",
    "STRICT_RELATIVE_FRACTIONS",
    "CountErrors",
    "Frame",
    "LapResult",
    "LoadReport",
    "LocalizationMetrics",
    "LocalizationReport",
    "MatchCounts",
    "Metric",
    "Scores",
    "SequenceSummary",
    "count_errors",
    "count_errors_by_sequence",
    "evaluate_lap",
    "frame_count_errors",
    "frame_match_counts",
    "lap_table",
    "load_frames",
    "match_counts",
    "match_counts_by_sequence",
    "metric",
    "metrics_document",
    "parse_frame_name",
    "prediction_path",
    "read_label_file",
    "read_label_tree",
    "read_prediction_file",
    "read_toolkit_anno",
    "register",
    "registered",
    "reported_keys",
    "score",
    "summary_keys",
    "toolkit_relative_fractions",
    "unregister",
    "voc_ap",
    "write_prediction_dir",
    "write_prediction_file",
]


def __getattr__(name: str) -> Any:
    if name not in TASK_NAMES:  # asked before the import: an unknown name loads no task
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import dotloc.eval  # a lazy forward: dotloc.eval imports this package

    return forwarded(dotloc.eval, name, __name__)
