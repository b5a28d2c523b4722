"""The evaluation task's old paths under dotloc.evaluation forward to dotloc.eval."""

from __future__ import annotations

import subprocess
import sys

import pytest

import dotloc.eval
import dotloc.evaluation
from dotloc.eval import evaluate, options
from dotloc.evaluation.moved import TASK_NAMES


@pytest.mark.parametrize("name", TASK_NAMES)
def test_the_task_names_of_dotloc_evaluation_forward_with_a_warning(name: str) -> None:
    moved = rf"dotloc\.evaluation\.{name} moved to dotloc\.eval\.{name}"
    with pytest.warns(DeprecationWarning, match=moved):
        value = getattr(dotloc.evaluation, name)
    assert value is getattr(dotloc.eval, name)


def test_the_old_module_paths_forward_their_names() -> None:
    with pytest.warns(DeprecationWarning, match="import it from dotloc.eval.evaluate"):
        from dotloc.evaluation.evaluate import evaluate_checkpoint
    assert evaluate_checkpoint is evaluate.evaluate_checkpoint
    with pytest.warns(DeprecationWarning, match="dotloc.evaluation.options.ScoringOptions"):
        from dotloc.evaluation.options import ScoringOptions
    assert ScoringOptions is options.ScoringOptions


def test_unknown_names_are_still_attribute_errors() -> None:
    with pytest.raises(AttributeError, match="'dotloc.evaluation' has no attribute 'nothing'"):
        dotloc.evaluation.nothing  # noqa: B018
    import dotloc.evaluation.loading as old_loading

    with pytest.raises(AttributeError, match="'dotloc.evaluation.loading' has no attribute"):
        old_loading.nothing  # noqa: B018
    assert not hasattr(old_loading, "__wrapped__")  # dunder names are never forwarded


def test_scoring_imports_no_task() -> None:
    code = (
        "import sys, dotloc.evaluation, dotloc.evaluation.evaluate; "
        "print(sorted(m for m in sys.modules if m.startswith(('dotloc.eval.', 'dotloc.inference',"
        " 'dotloc.baselines', 'dotloc.reporting')) or m == 'dotloc.eval'))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
