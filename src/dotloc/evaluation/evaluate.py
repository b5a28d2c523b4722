"""Moved to :mod:`dotloc.eval.evaluate` (the evaluation task sits above scoring).

Its names are forwarded from here with a DeprecationWarning (:mod:`dotloc.evaluation.moved`).
"""

from __future__ import annotations

from typing import Any

from dotloc.forwarding import forwarded


def __getattr__(name: str) -> Any:
    from dotloc.eval import evaluate  # a lazy forward: dotloc.eval imports dotloc.evaluation

    return forwarded(evaluate, name, __name__)
