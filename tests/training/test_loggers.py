"""Runs in a web UI: a tiny run logged to MLflow and TensorBoard, read back through their own
readers (MLflow's client, TensorBoard's EventAccumulator)."""

from __future__ import annotations

import pytest

from dotloc.training.loggers import run_identity, run_tags, run_title
from dotloc.training.train_task import train

from .conftest import compose_train, tiny_overrides

FAST = ["encoder=resnet18", "trainer.max_epochs=1", "trainer.limit_train_batches=1",
        "trainer.limit_val_batches=1", "trainer.limit_test_batches=1"]


def test_run_tags_and_identity_by_hand() -> None:
    run = {"encoder": "resnet18", "loss": "pdl", "pd": True, "data": "synthetic", "seed": 7, "stem": "pd",
           "sweep": "grid", "name": "3"}
    assert run_tags(run) == {"encoder": "resnet18", "loss": "pdl", "pd": "true", "data": "synthetic",
                             "seed": "7", "sweep": "grid"}
    assert run_title(run) == "grid/3" and run_title({"name": "2026-12-24_10-00-00"}) == "2026-12-24_10-00-00"
    summary = {"encoder": "resnet18"}
    assert run_identity({"_target_": "lightning.pytorch.loggers.CSVLogger"}, summary, "r") == {}
    assert run_identity({"_target_": "dotloc.training.loggers.make_mlflow_logger"}, summary, "r") == {
        "run": {"encoder": "resnet18", "name": "r"}}


def test_a_tiny_run_reads_back_from_mlflow_and_tensorboard(tiny_data, tmp_path) -> None:
    pytest.importorskip("mlflow")
    pytest.importorskip("tensorboard")
    from mlflow.tracking import MlflowClient
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    run_dir = tmp_path / "run"
    store = tmp_path / "logs" / "mlflow"
    overrides = [*tiny_overrides(tiny_data, run_dir), *FAST, "logger=[csv,mlflow,tensorboard]", "seed=7",
                 "tags=[smoke]"]
    train(compose_train(overrides, run_dir))

    client = MlflowClient(tracking_uri=f"sqlite:///{store / 'mlflow.db'}")
    experiment = client.get_experiment_by_name("dotloc")
    (run,) = client.search_runs([experiment.experiment_id])
    assert run.info.run_name == "run" and run.info.status == "FINISHED"
    tags = run.data.tags
    assert {k: tags[k] for k in ("encoder", "loss", "pd", "data", "seed", "tags")} == {
        "encoder": "resnet18", "loss": "pdl", "pd": "true", "data": "synthetic", "seed": "7", "tags": "smoke"}
    params = run.data.params
    assert params["encoder/name"] == "resnet18" and params["seed"] == "7" and params["trainer/max_epochs"] == "1"
    assert params["data/test_styles"] == "in_style"  # the config's, not the held-out test's module
    history = client.get_metric_history(run.info.run_id, "val/lmap")
    assert len(history) == 1  # one validation epoch
    assert {"val/f1_at_5", "test/lmap", "test_held_out/lmap"} <= set(run.data.metrics)
    assert abs(run.data.metrics["test/lmap"] - _metrics(run_dir)["lmap"]) < 1e-4
    artifacts = {a.path for a in client.list_artifacts(run.info.run_id)}
    assert "lap_curve.png" in artifacts
    images = [a.path for a in client.list_artifacts(run.info.run_id, "images")]
    assert any("val~samples" in p for p in images) and any("test~lap_curve" in p for p in images)

    assert list((run_dir / "tensorboard").glob("events.out.tfevents.*"))
    acc = EventAccumulator(str(run_dir / "tensorboard"), size_guidance={"images": 0, "scalars": 0, "tensors": 0})
    acc.Reload()
    tb = acc.Tags()
    assert "val/lmap" in tb["scalars"] and "val/f1@5" in tb["scalars"]
    assert len(acc.Scalars("val/lmap")) == 1
    assert "val/samples" in tb["images"] and "test/lap_curve" in tb["images"]
    text = acc.Tensors("tags/text_summary")[0].tensor_proto.string_val[0].decode()
    assert "encoder: resnet18" in text and "seed: 7" in text
    assert (run_dir / "tensorboard" / "hparams.yaml").is_file()


def _metrics(run_dir) -> dict:
    import json

    return json.loads((run_dir / "metrics.json").read_text())
