"""The evaluation program's layer: what ``dotloc-eval`` (``src/eval.py``) runs.

This package sits on top of :mod:`dotloc.evaluation` (scoring: L-AP, F1, counting errors,
bootstrap, the metric registry) and of the packages an evaluation drives: it loads a
checkpoint and runs it (:mod:`dotloc.inference`), tunes the blob baseline
(:mod:`dotloc.baselines`), reads the split through the data module (:mod:`dotloc.data`) and
draws the L-AP curve (:mod:`dotloc.reporting`). It is named after the program, as
``entry_points/eval.py`` and ``conf/eval.yaml`` are, and holds:

- :mod:`~dotloc.eval.eval_task`: :func:`run_eval`, a ``conf/eval.yaml`` config to one
  evaluation, its files and its summary;
- :mod:`~dotloc.eval.evaluate`: the library API, :func:`evaluate_checkpoint`,
  :func:`evaluate_model`, :func:`evaluate_predictions`, :func:`evaluate_blob`;
- :mod:`~dotloc.eval.options`: the option groups built once (:class:`InferenceOptions`,
  :class:`ScoringOptions`, :class:`BlobTuning`);
- :mod:`~dotloc.eval.loading`: the split's images and ground truth from the data module;
- :mod:`~dotloc.eval.outputs`: the files of a run directory and the console summary.

The old paths (``dotloc.evaluation.evaluate``, ``from dotloc.evaluation import
evaluate_checkpoint``, ...) forward here with a DeprecationWarning.
"""

from dotloc.eval.eval_task import check_config, evaluate_config, run_eval
from dotloc.eval.evaluate import (
    evaluate_blob,
    evaluate_checkpoint,
    evaluate_model,
    evaluate_predictions,
    predict_frames,
)
from dotloc.eval.options import BlobTuning, InferenceOptions, ScoringOptions, size_option
from dotloc.eval.outputs import summary_rows, summary_table, write_outputs

__all__ = [
    "BlobTuning",
    "InferenceOptions",
    "ScoringOptions",
    "check_config",
    "evaluate_blob",
    "evaluate_checkpoint",
    "evaluate_config",
    "evaluate_model",
    "evaluate_predictions",
    "predict_frames",
    "run_eval",
    "size_option",
    "summary_rows",
    "summary_table",
    "write_outputs",
]
