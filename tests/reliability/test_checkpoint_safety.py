"""Checkpoints that are tampered, malicious, or no checkpoint at all: a ``CheckpointError`` that says what the file is, never a traceback, never code run.

* a normalisation std of 0 (or one that is no normalisation) is refused, not turned into 0 points;
* a model config with an extra key or a wrong type (``factor: 'four'``) is a ``CheckpointError``;
* a file that fails the ``weights_only`` load is told apart: a published checkpoint is sent to
  ``src/convert.py``, an arbitrary pickle is named for what it would run, a text file is no
  checkpoint;
* ``src/convert.py`` reads the published files with an allow-list of exactly the classes they
  hold (Lightning's ``AttributeDict``, omegaconf containers), and unpickles without restriction
  only with ``trust=true``;
* ``src/export.py`` ends every user error as ``error: ...`` with exit status 2, like the other
  scripts.
"""

from __future__ import annotations

import copy
import functools
import os
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import pytest
import torch
from omegaconf import OmegaConf

import dotloc
from dotloc.checkpoint import load_model, read_checkpoint, save_model_checkpoint
from dotloc.errors import CheckpointError, ConfigError
from dotloc.inference.convert_task import run_convert
from dotloc.inference.export_task import run_export
from dotloc.models import official
from dotloc.models.factory import model_from_config
from dotloc.models.official import convert_official_checkpoint, load_official_checkpoint
from tests.models.official_layout import official_checkpoint as _official_checkpoint

from .conftest import ENV, ROOT

NORM = {"mean": [0.4, 0.4, 0.4], "std": [0.2, 0.2, 0.2]}


@functools.cache
def _official_cached() -> dict:
    return _official_checkpoint("mit_b0", "pixel", 2)


def official_checkpoint(*_args) -> dict:
    """The published layout (MiT-B0, PD x2), built once: a fresh copy per call."""
    return copy.deepcopy(_official_cached())


@pytest.fixture(scope="module")
def tiny_ckpt(tmp_path_factory) -> Path:
    torch.manual_seed(0)
    # a tiny network (0.4 M parameters): these tests write and read it many times
    model = dotloc.build_model(
        "tu-mobilenetv3_small_050", stem="pd", factor=4, decoder_channels=(32, 16, 16, 16, 8)
    )
    path = tmp_path_factory.mktemp("ckpt") / "tiny.ckpt"
    save_model_checkpoint(path, model, NORM)
    return path


def _tampered(src: Path, dst: Path, edit) -> Path:
    ckpt = torch.load(src, weights_only=True)
    edit(ckpt["hyper_parameters"])
    torch.save(ckpt, dst)
    return dst


class Payload:
    """A pickle that creates ``marker`` when unpickled: what a malicious checkpoint does."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def _malicious(tmp_path: Path, layout: bool = True) -> tuple[Path, Path]:
    marker = tmp_path / "payload-ran"
    path = tmp_path / "evil.ckpt"
    # the published layout (or a bare one), and a payload
    ckpt = official_checkpoint() if layout else {"state_dict": {}, "hyper_parameters": {}}
    ckpt["hyper_parameters"]["lr"] = Payload(marker)
    torch.save(ckpt, path)
    return path, marker


def _published(tmp_path: Path, name: str = "published.ckpt") -> Path:
    """A checkpoint in the published layout, pickled with the classes the published files hold:
    Lightning's AttributeDict around the hyper-parameters, omegaconf containers inside."""
    from lightning.fabric.utilities.data import AttributeDict

    ckpt = official_checkpoint("mit_b0", "pixel", 2)
    hp = dict(ckpt["hyper_parameters"])
    hp["image_size"] = OmegaConf.create(list(hp["image_size"]))
    hp["mask_size"] = OmegaConf.create(list(hp["mask_size"]))
    ckpt["hyper_parameters"] = AttributeDict(hp)
    ckpt["callbacks"] = {"ModelCheckpoint{'monitor': 'val_loss'}": {"best_model_score": torch.tensor(0.1)}}
    ckpt["datamodule_config"] = OmegaConf.create({"batch_size": 4, "sizes": [1, 2]})
    path = tmp_path / name
    torch.save(ckpt, path)
    return path


# -- item 10: the checkpoint's normalisation ------------------------------------------------


@pytest.mark.parametrize(
    ("norm", "message"),
    [
        ({"mean": [0.4] * 3, "std": [0.2, 0.0, 0.2]}, r"std \[0.2, 0.0, 0.2\].*positive"),
        ({"mean": [0.4] * 3, "std": [0.2, -0.1, 0.2]}, r"std .*positive"),
        ({"mean": [0.4, float("nan"), 0.4], "std": [0.2] * 3}, r"mean .*finite"),
        ({"mean": [0.4] * 2, "std": [0.2] * 2}, r"3 input channels.*2 values"),
        ({"mean": [110.0, 112.0, 105.0], "std": [55.0] * 3}, r"0\.\.255 scale.*divide them by 255"),
        ({"mean": "0.4", "std": [0.2] * 3}, r"mean .*list of 3 numbers"),
        ({"mean": [0.4] * 3}, r"no 'std'"),
        ({}, r"no normalization"),
    ],
)
def test_an_unusable_normalisation_is_refused(tiny_ckpt, tmp_path, norm, message) -> None:
    path = _tampered(tiny_ckpt, tmp_path / "norm.ckpt", lambda hp: hp.update(normalization=norm))
    with pytest.raises(CheckpointError, match=message) as err:
        load_model(path)
    assert "norm.ckpt" in str(err.value)


def test_a_valid_normalisation_is_stored_on_the_model(tiny_ckpt) -> None:
    model, _ = load_model(tiny_ckpt)
    assert torch.allclose(model.std, torch.tensor(NORM["std"]))


# -- item 19: tampered model configs ------------------------------------------------------


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda m: m.update(extra_layers=3), r"unknown key.*'extra_layers'.*known:"),
        (lambda m: m.update(factor="four"), r"'factor' is 'four'.*an integer"),
        (lambda m: m.update(factor=True), r"'factor' is True.*an integer"),
        (lambda m: m.update(n_heads="3"), r"'n_heads' is '3'"),
        (lambda m: m.update(decoder_channels="abc"), r"'decoder_channels' is 'abc'"),
        (lambda m: m.update(encoder=["mit_b0"]), r"'encoder' is \['mit_b0'\].*a string"),
        (lambda m: m.update(stem_options=[1]), r"'stem_options' is \[1\]"),
        (lambda m: m.update(stem="wavelet"), r"Unknown stem 'wavelet'"),
        (lambda m: m.update(n_heads=9), r"n_heads must be"),
        (lambda m: m.pop("encoder"), r"no 'encoder'"),
    ],
)
def test_a_tampered_model_config_is_a_checkpoint_error(tiny_ckpt, tmp_path, edit, message) -> None:
    path = _tampered(tiny_ckpt, tmp_path / "tampered.ckpt", lambda hp: edit(hp["model"]))
    with pytest.raises(CheckpointError, match=message) as err:
        load_model(path)
    assert "tampered.ckpt" in str(err.value)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda c: c.update(hyper_parameters=[1, 2]), r"hyper_parameters is a list"),
        (lambda c: c["hyper_parameters"].update(model="resnet18"), r"model config is 'resnet18'"),
        (lambda c: c.update(state_dict=[1]), r"state_dict is a list"),
        (
            lambda c: c["state_dict"].update({"network.pre.conv_2.bias": [0.0, 0.0, 0.0]}),
            r"'network.pre.conv_2.bias' is a list, not a tensor",
        ),
    ],
)
def test_a_tampered_checkpoint_structure_is_a_checkpoint_error(
    tiny_ckpt, tmp_path, edit, message
) -> None:
    ckpt = torch.load(tiny_ckpt, weights_only=True)
    edit(ckpt)
    path = tmp_path / "odd.ckpt"
    torch.save(ckpt, path)
    with pytest.raises(CheckpointError, match=message):
        load_model(path)


def test_model_from_config_names_its_source() -> None:
    with pytest.raises(CheckpointError, match=r"^model.yaml: .*'factor' is 'four'"):
        model_from_config(
            {"encoder": "resnet18", "stem": "pd", "factor": "four"}, source="model.yaml"
        )


@pytest.mark.parametrize(
    ("key", "value", "message"),
    [
        ("input_channels", "three", r"input_channels 'three'"),
        ("output_channels", None, r"output_channels None"),
        ("encoder_name", 7, r"encoder_name 7"),
        ("loss_function", "l1", r"loss_function 'l1'.*dot, mse"),
    ],
)
def test_tampered_published_hyper_parameters_are_a_checkpoint_error(
    tmp_path, key, value, message
) -> None:
    ckpt = official_checkpoint("mit_b0", "pixel", 2)
    ckpt["hyper_parameters"][key] = value
    path = tmp_path / "official.ckpt"
    torch.save(ckpt, path)
    with pytest.raises(CheckpointError, match=message):
        load_official_checkpoint(path)


# -- item 20: what a file that fails the weights_only load is ------------------------------


def test_a_malicious_pickle_is_named_not_sent_to_convert_and_not_run(tmp_path) -> None:
    path, marker = _malicious(tmp_path)
    with pytest.raises(CheckpointError) as err:
        read_checkpoint(path)
    message = str(err.value)
    assert "system" in message and "no published or dotloc checkpoint holds" in message
    assert "convert.py" not in message
    with pytest.raises(CheckpointError, match=r"system.*trust=true"):
        convert_official_checkpoint(path, tmp_path / "out.ckpt")
    with pytest.raises(CheckpointError, match="system"):
        load_official_checkpoint(path)
    assert not marker.exists() and not (tmp_path / "out.ckpt").exists()


def _zip_of_text() -> bytes:
    import io
    import zipfile

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr("notes.txt", "not a model")
    return buffer.getvalue()


@pytest.mark.parametrize("content", [b"hello world\n", b"\x80\x02}q\x00.", _zip_of_text()])
def test_a_file_that_is_no_checkpoint_is_not_sent_to_convert(tmp_path, content) -> None:
    path = tmp_path / "notes.ckpt"
    path.write_bytes(content)
    with pytest.raises(CheckpointError, match="is not a PyTorch checkpoint") as err:
        read_checkpoint(path)
    assert "convert.py" not in str(err.value)


def test_a_published_checkpoint_is_recognised_and_sent_to_convert(tmp_path) -> None:
    path = _published(tmp_path)
    with pytest.raises(CheckpointError, match=r"authors' published.*mit_b0.*src/convert.py official="):
        read_checkpoint(path)


def test_another_lightning_checkpoint_is_told_apart_from_a_published_one(tmp_path) -> None:
    from lightning.fabric.utilities.data import AttributeDict

    path = tmp_path / "other.ckpt"
    torch.save({"state_dict": {"layer.w": torch.ones(1)}, "hyper_parameters": AttributeDict(lr=1)}, path)
    with pytest.raises(CheckpointError, match="not in the layout of dotloc's or the published") as err:
        read_checkpoint(path)
    assert "convert.py" not in str(err.value)


def test_convert_reads_the_published_layout_through_the_allow_list_only(tmp_path, monkeypatch) -> None:
    path = _published(tmp_path)
    assert set(torch.serialization.get_unsafe_globals_in_checkpoint(str(path))) <= set(official.PUBLISHED_GLOBALS)
    calls = []
    real_load = torch.load

    def load(*args, **kwargs):
        calls.append(kwargs.get("weights_only"))
        return real_load(*args, **kwargs)

    monkeypatch.setattr(torch, "load", load)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no "full unpickling" warning
        info = convert_official_checkpoint(path, tmp_path / "model.ckpt")
    assert calls and all(c is True for c in calls)
    assert info["official"]["image_size"] == [128, 64] and info["model"]["factor"] == 2
    model, hparams = load_model(tmp_path / "model.ckpt")
    assert hparams["official"]["encoder_name"] == "mit_b0" and model.factor == 2


def test_the_allow_list_matches_what_lightning_writes(tmp_path) -> None:
    """A checkpoint written by Lightning itself, with hyper-parameters from a Hydra config (the
    authors' set-up), needs nothing beyond the allow-list."""
    import lightning as L
    from lightning.pytorch.callbacks import EarlyStopping, ModelCheckpoint

    class Authors(L.LightningModule):
        def __init__(self, encoder_name="mit_b0", spatial_mode="pixel", image_size=(8, 8),
                     mask_size=(4, 4), lr=1e-3):
            super().__init__()
            self.save_hyperparameters()
            self.network = torch.nn.Linear(2, 1)

        def training_step(self, batch, batch_idx):
            return self.network(batch).sum()

        def validation_step(self, batch, batch_idx):
            self.log("val_loss", self.network(batch).sum())

        def configure_optimizers(self):
            opt = torch.optim.AdamW(self.parameters(), lr=self.hparams.lr)
            return [opt], [torch.optim.lr_scheduler.OneCycleLR(opt, 1e-3, total_steps=4)]

        def train_dataloader(self):
            return torch.utils.data.DataLoader(torch.randn(2, 2), batch_size=2)

        val_dataloader = train_dataloader

    cfg = OmegaConf.create({"image_size": [8, 8], "mask_size": [4, 4]})
    trainer = L.Trainer(
        max_epochs=1, accelerator="cpu", logger=False, enable_progress_bar=False,
        enable_model_summary=False, default_root_dir=tmp_path,
        callbacks=[ModelCheckpoint(dirpath=tmp_path, monitor="val_loss"), EarlyStopping("val_loss")],
    )
    trainer.fit(Authors(image_size=cfg.image_size, mask_size=cfg.mask_size))
    path = tmp_path / "lightning.ckpt"
    trainer.save_checkpoint(path)
    needed = set(torch.serialization.get_unsafe_globals_in_checkpoint(str(path)))
    assert needed and needed <= set(official.PUBLISHED_GLOBALS)
    with torch.serialization.safe_globals(list(official.PUBLISHED_GLOBALS.values())):
        assert torch.load(path, weights_only=True)["hyper_parameters"]["image_size"] == [8, 8]


def test_trust_true_is_the_only_way_to_unrestricted_unpickling(tmp_path) -> None:
    ckpt = official_checkpoint("mit_b0", "pixel", 2)
    ckpt["hyper_parameters"]["lr"] = Fraction(3, 10000)  # harmless, but not allow-listed
    path = tmp_path / "fraction.ckpt"
    torch.save(ckpt, path)
    with pytest.raises(CheckpointError, match=r"fractions.Fraction.*trust=true"):
        convert_official_checkpoint(path, tmp_path / "a.ckpt")
    with pytest.warns(UserWarning, match="trust=true: .*full unpickling"):
        info = convert_official_checkpoint(path, tmp_path / "a.ckpt", trust=True)
    assert info["official"]["lr"] == "3/10000"
    load_model(tmp_path / "a.ckpt")


# -- the scripts: src/convert.py and src/export.py ----------------------------------------


def _compose(name: str, overrides: list[str]):
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(str(ROOT / "conf"), version_base="1.3"):
        return compose(name, overrides=overrides)


def _run(script: str, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(ROOT / "src" / f"{script}.py"), *args],
        capture_output=True, text=True, check=False, cwd=cwd,
        env={**os.environ, **ENV}, timeout=600,
    )


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ([], "official= is required"),
        (["official=x.ckpt"], "out= is required"),
        (["official=a.ckpt", "out=a.ckpt"], "would overwrite the published file"),
        (["official=a.ckpt", "out=.", "dataset=visdrone"], "dataset=visdrone"),
        (["official=a.ckpt", "out=b.ckpt", "trust=maybe"], "trust must be true or false"),
    ],
)
def test_convert_refuses_bad_options_before_reading(tmp_path, overrides, message) -> None:
    (tmp_path / "a.ckpt").write_bytes(b"x")
    cfg = _compose("convert", overrides)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises((ConfigError, CheckpointError), match=message):
            run_convert(cfg)
    finally:
        os.chdir(cwd)


def test_convert_script_refuses_a_malicious_pickle_with_status_2(tmp_path) -> None:
    path, marker = _malicious(tmp_path, layout=False)
    done = _run("convert", f"official={path}", f"out={tmp_path / 'm.ckpt'}",
                f"hydra.run.dir={tmp_path / 'run'}", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr.strip().splitlines()[-1].startswith("error: ")
    assert "Traceback" not in done.stderr and not marker.exists()


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ([], "ckpt is required"),
        (["ckpt=missing.ckpt"], "does not exist"),
        (["ckpt=tiny.ckpt", "height=abc"], "height must be a positive integer"),
        (["ckpt=tiny.ckpt", "opset=0"], "opset must be"),
        (["ckpt=tiny.ckpt", "out=sub"], "is a folder"),
    ],
)
def test_export_user_errors_are_dotloc_errors(tiny_ckpt, tmp_path, overrides, message) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "tiny.ckpt").write_bytes(tiny_ckpt.read_bytes())
    cfg = _compose("export", overrides)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        with pytest.raises((ConfigError, CheckpointError), match=message):
            run_export(cfg)
    finally:
        os.chdir(cwd)


def test_export_script_ends_user_errors_with_status_2(tmp_path) -> None:
    path, marker = _malicious(tmp_path, layout=False)
    done = _run("export", f"ckpt={path}", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    last = done.stderr.strip().splitlines()[-1]
    assert last.startswith("error: ") and "system" in last
    assert "Traceback" not in done.stderr and not marker.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["evil.ckpt"]  # no outputs/ folder
