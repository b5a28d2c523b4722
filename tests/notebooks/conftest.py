"""Fixtures of the notebook tests: a tiny synthetic set, two tiny runs, a notebook runner.

Parameters reach a notebook the papermill way: a cell tagged ``injected-parameters`` holding
``NAME = value`` lines is inserted right after the cell tagged ``parameters`` (see
``notebooks/README.md``). ``run_notebook`` can also append a *probe* cell whose printed JSON
the test reads back, so the committed notebooks carry nothing for the tests.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import nbformat
import pytest

from tests.training.conftest import compose_train, tiny_overrides

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOKS = ROOT / "notebooks"
CELL_TIMEOUT_S = 120

#: The notebooks' tiny synthetic set: 3 test sequences at 51, 64 and 82 m holding about 74, 11
#: and 7 people (seed 4), so the breakdown has several altitude and crowd-size bands.
NB_SYNTHETIC = {
    "preset": "small",
    "n_train_sequences": 2,
    "n_val_sequences": 1,
    "n_test_sequences": 3,
    "frames_per_sequence": 2,
    "eval_frames_per_sequence": 2,
    "seed": 4,
}
#: A training step or two: what makes a run record, a checkpoint and test metrics.
FAST = ["trainer.max_epochs=1", "trainer.limit_train_batches=1", "trainer.limit_val_batches=1"]
#: The two runs of the results notebook: two rows of the ablation table.
RUNS = {"mse": ["experiment=quickstart", "ablation=mse"], "pdl_pd": ["experiment=quickstart", "ablation=pdl_pd"]}


def parameter_cell(values: dict[str, Any]) -> nbformat.NotebookNode:
    """A code cell tagged ``injected-parameters`` assigning ``values`` (as Python literals)."""
    lines = ["# Injected parameters"] + [f"{name} = {value!r}" for name, value in values.items()]
    return nbformat.v4.new_code_cell("\n".join(lines), metadata={"tags": ["injected-parameters"]})


def inject(nb: nbformat.NotebookNode, values: dict[str, Any]) -> nbformat.NotebookNode:
    """Insert :func:`parameter_cell` right after the cell tagged ``parameters``."""
    tagged = [i for i, c in enumerate(nb.cells) if "parameters" in c.metadata.get("tags", [])]
    assert len(tagged) == 1, f"expected one cell tagged 'parameters', found {len(tagged)}"
    nb.cells.insert(tagged[0] + 1, parameter_cell(values))
    return nb


def run_notebook(name: str, values: dict[str, Any], probe: str | None = None):
    """Execute ``notebooks/<name>`` with ``values`` injected (cwd: notebooks/, like Jupyter).

    ``probe``: code appended as a last cell; it must print one JSON document, returned as the
    second item. Raises nbclient's CellExecutionError, naming the cell, when a cell fails.
    """
    from nbclient import NotebookClient

    nb = inject(nbformat.read(NOTEBOOKS / name, as_version=4), values)
    if probe is not None:
        nb.cells.append(nbformat.v4.new_code_cell(probe))
    client = NotebookClient(
        nb,
        timeout=CELL_TIMEOUT_S,
        kernel_name="python3",
        resources={"metadata": {"path": str(NOTEBOOKS)}},
    )
    client.execute()
    found = None
    if probe is not None:
        text = "".join(o.get("text", "") for o in nb.cells[-1].outputs if o.output_type == "stream")
        found = json.loads(text.strip().splitlines()[-1])
    return nb, found


def outputs_text(nb: nbformat.NotebookNode) -> str:
    """Everything the notebook printed or displayed as text or markdown, concatenated."""
    parts = []
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            if out.output_type == "stream":
                parts.append(out.text)
            elif "data" in out:
                parts.append(out.data.get("text/markdown", out.data.get("text/plain", "")))
    return "\n".join(parts)


def n_images(nb: nbformat.NotebookNode) -> int:
    """PNG figures the notebook displayed."""
    return sum("image/png" in o.get("data", {}) for c in nb.cells for o in c.get("outputs", []))


@pytest.fixture(scope="session")
def nb_data(tmp_path_factory) -> Path:
    """Data directory holding the notebooks' tiny synthetic set in ``synthetic/``."""
    from dotloc.data.synthetic import ensure_synthetic

    data_dir = tmp_path_factory.mktemp("nb_data")
    ensure_synthetic(data_dir / "synthetic", NB_SYNTHETIC, workers=2, progress=False)
    return data_dir


@pytest.fixture(scope="session")
def nb_runs(nb_data, tmp_path_factory) -> Path:
    """A log directory holding two tiny finished runs (resnet18 MSE, resnet18 PDL + PD)."""
    from dotloc.training.train_task import train

    logs = tmp_path_factory.mktemp("nb_logs")
    synthetic = [f"data.synthetic.{k}={v}" for k, v in NB_SYNTHETIC.items()]
    for name, extra in RUNS.items():
        run_dir = logs / "train" / "runs" / name
        base = [o for o in tiny_overrides(nb_data, run_dir) if not o.startswith("data.synthetic.")]
        train(compose_train([*extra, *base, *synthetic, *FAST], run_dir))
    return logs
