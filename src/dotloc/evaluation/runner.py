"""The old home of ``src/eval.py``'s evaluations, kept as a re-export until its importers move.

The library API is :mod:`dotloc.evaluation.evaluate` (its options in
:mod:`dotloc.evaluation.options`, the data loading in :mod:`dotloc.evaluation.loading`) and
the script's task :mod:`dotloc.evaluation.eval_task`. The evaluate functions here also take
the options as keywords, as they used to (``strategy=``, ``batch_size=``, ``mode=`` ...);
:func:`split_labels` is the label files of a data module's split.
"""

from __future__ import annotations

import functools
import inspect
from collections.abc import Callable
from dataclasses import fields
from typing import Any

from dotloc.evaluation import evaluate as _evaluate
from dotloc.evaluation.eval_task import DEVICES, check_config, run_eval
from dotloc.evaluation.ground_truth import SplitLabels, split_ground_truth
from dotloc.evaluation.loading import EVAL_SPLITS, build_datamodule, check_image_split, split_loader
from dotloc.evaluation.options import InferenceOptions, ScoringOptions
from dotloc.inference.options import extraction_options

_INFERENCE = tuple(f.name for f in fields(InferenceOptions))
_SCORING = tuple(f.name for f in fields(ScoringOptions))


def _keyword_options(function: Callable[..., Any]) -> Callable[..., Any]:
    """``function`` that also takes its option groups' fields as keywords (and the old
    ``extraction`` mapping of :func:`evaluate_model`)."""
    takes = inspect.signature(function).parameters

    @functools.wraps(function)
    def call(*args: Any, **kwargs: Any) -> Any:
        if "inference" in takes and "inference" not in kwargs:
            given = {k: kwargs.pop(k) for k in _INFERENCE if k in kwargs}
            given.update(kwargs.pop("extraction", None) or {})
            kwargs["inference"] = InferenceOptions(**given)
        if "scoring" not in kwargs:
            kwargs["scoring"] = ScoringOptions(**{k: kwargs.pop(k) for k in _SCORING if k in kwargs})
        return function(*args, **kwargs)

    return call


evaluate_model = _keyword_options(_evaluate.evaluate_model)
evaluate_checkpoint = _keyword_options(_evaluate.evaluate_checkpoint)
evaluate_predictions = _keyword_options(_evaluate.evaluate_predictions)
evaluate_blob = _keyword_options(_evaluate.evaluate_blob)
predict_frames = _evaluate.predict_frames


def split_labels(datamodule: Any, split: str) -> SplitLabels:
    """The label files of the data module's ``split``, unclipped (what the loader's
    ``orig_points`` hold)."""
    return split_ground_truth(
        datamodule.dataset, datamodule.root, datamodule.split_file(split), datamodule.fold
    )


__all__ = [
    "DEVICES",
    "EVAL_SPLITS",
    "build_datamodule",
    "check_config",
    "check_image_split",
    "evaluate_blob",
    "evaluate_checkpoint",
    "evaluate_model",
    "evaluate_predictions",
    "extraction_options",
    "predict_frames",
    "run_eval",
    "split_labels",
    "split_loader",
]
