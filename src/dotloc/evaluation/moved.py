"""Names that moved up from :mod:`dotloc.evaluation` to :mod:`dotloc.eval`.

:mod:`dotloc.evaluation` is scoring only; the evaluation task (``eval_task``, ``evaluate``,
``options``, ``loading``, ``outputs``) lives in :mod:`dotloc.eval`, the layer above it. The old
module paths (``dotloc.evaluation.evaluate`` ...) and the task's names asked of
:mod:`dotloc.evaluation` still work: each is a lazy forward (:mod:`dotloc.forwarding`), with a
DeprecationWarning naming the new home.
"""

#: The evaluation task's names that ``dotloc.evaluation`` forwards to ``dotloc.eval``.
TASK_NAMES = (
    "BlobTuning",
    "InferenceOptions",
    "ScoringOptions",
    "evaluate_blob",
    "evaluate_checkpoint",
    "evaluate_model",
    "evaluate_predictions",
    "run_eval",
    "write_outputs",
)
