"""The sweep definitions compose: ablation rows, launchers, the W&B sweep file."""

from __future__ import annotations

import re

import pytest
import yaml
from hydra import compose, initialize_config_dir

from dotloc.errors import ConfigError
from dotloc.training.config import resolve_train_config

from .conftest import CONF, ROOT, compose_train


@pytest.mark.parametrize(("row", "loss", "stem"), [("mse", "mse", "interpolate"), ("pdl", "pdl", "interpolate"), ("pdl_pd", "pdl", "pd")])
def test_ablation_rows(tmp_path, row, loss, stem) -> None:
    cfg = resolve_train_config(compose_train(["experiment=upcount_paper", f"ablation={row}"], tmp_path))
    assert cfg.loss.name == loss and cfg.model.stem == stem


def test_sliding_window_row_trains_on_native_tiles(tmp_path) -> None:
    cfg = resolve_train_config(compose_train(["experiment=quickstart", "ablation=sliding_window", "data.train_crop=[128,72]"], tmp_path))
    assert cfg.model.stem == "none" and cfg.model.factor == 1 and list(cfg.data.mask_size) == [512, 288]
    # whole-frame validation says nothing about a tile-trained model: it validates with tiles
    assert list(cfg.evaluation.tiles) == [4, 4]


@pytest.mark.parametrize("launcher", ["local_parallel", "slurm"])
def test_launcher_configs_compose(launcher: str) -> None:
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose("train", overrides=[f"hydra/launcher={launcher}"], return_hydra_config=True)
    target = cfg.hydra.launcher._target_
    assert ("Joblib" in target) if launcher == "local_parallel" else ("Slurm" in target)


def test_sweep_scripts_use_existing_choices(tmp_path) -> None:
    """Every 'group=a,b' choice named in the sweep scripts is a config that composes."""
    for script in sorted((ROOT / "sweeps").glob("*.sh")):
        text = script.read_text()
        for group, values in re.findall(r"\b(encoder|ablation|loss|data|test_data|experiment|switch)=(?:\"\$\{\w+:-)?([\w,]+)", text):
            for value in values.split(","):
                assert (CONF / group / f"{value}.yaml").is_file(), f"{script.name}: {group}={value}"


def test_wandb_sweep_parameters_are_config_choices() -> None:
    sweep = yaml.safe_load((ROOT / "sweeps" / "wandb_sweep.yaml").read_text())
    assert sweep["program"] == "src/train.py"
    for value in sweep["parameters"]["encoder"]["values"]:
        assert (CONF / "encoder" / f"{value}.yaml").is_file()
    assert sweep["parameters"]["pd"]["values"] == [False, True]


@pytest.mark.parametrize("row", ["mse", "pdl", "pdl_pd"])
def test_quickstart_geometry_holds_for_every_table4_row(tmp_path, row) -> None:
    # the quickstart sets one frame of reference (cell middle f / 2 for matching and points);
    # an MSE row laid over it must still build its loss
    from dotloc.losses.registry import build_loss

    cfg = resolve_train_config(compose_train(["experiment=quickstart", f"ablation={row}"], tmp_path))
    assert cfg.loss.match_offset == "center" and cfg.extraction.offset == 2.0
    options = {k: v for k, v in cfg.loss.items() if k != "name"}
    loss = build_loss(cfg.loss.name, factor=cfg.model.factor, **options)
    if cfg.loss.name == "pdl":
        assert loss.point_offset == cfg.model.factor / 2
    with pytest.raises(ConfigError, match="match_offset"):
        build_loss(cfg.loss.name, factor=cfg.model.factor, **{**options, "match_offset": "middle"})


SWITCHES = sorted(p.stem for p in (CONF / "switch").glob("*.yaml"))
# what each switch must change against the quickstart (besides its variant name)
SWITCH_CHANGES = {
    "none": {},
    "subpixel": {"targets.subpixel": True, "extraction.refine": "quadratic", "extraction.offset": "center"},
    "offset_head": {"loss.offset_weight": 1.0, "model.offset_head": True, "extraction.offset": "center"},
    "altitude_sigma": {"targets.sigma_mode": "altitude"},
    "cbam": {"model.decoder_attention": "cbam"},
    "scse": {"model.decoder_attention": "scse"},
    "no_ca": {"model.stem_options.coordinate_attention": False},
    "decay": {"scheduler.name": "warmup_cosine", "scheduler.warmup_epochs": 1},
    "stable": {"scheduler.name": "warmup_cosine", "scheduler.warmup_epochs": 1, "callbacks.ema.decay": 0.97},
    "no_quarter_turns": {"data.augment.quarter_turn_p": 0.0},
    "authors_flip": {"data.augment.flip_mode": "authors"},
}


def test_every_switch_is_listed() -> None:
    assert SWITCHES == sorted(SWITCH_CHANGES)


@pytest.mark.parametrize("switch", SWITCHES)
def test_switch_changes_only_what_it_says(tmp_path, switch) -> None:
    from omegaconf import OmegaConf

    from dotloc.reporting.seed_groups import flatten

    def flat(overrides):
        cfg = resolve_train_config(compose_train(["experiment=quickstart", *overrides], tmp_path))
        return flatten(OmegaConf.to_container(cfg, resolve=False))

    base, changed = flat([]), flat([f"switch={switch}"])
    assert base["variant"] is None and changed["variant"] == switch
    differ = {k for k in set(base) | set(changed) if base.get(k) != changed.get(k) and k != "variant"}
    want = SWITCH_CHANGES[switch]
    assert all(changed.get(k) == v for k, v in want.items()), {k: changed.get(k) for k in want}
    # nothing else moves (the EMA callback brings its own options; stem_options was {} before)
    extra = {k for k in differ - set(want) if not k.startswith(("callbacks.ema.", "model.stem_options"))}
    assert not extra, extra


def test_multirun_sweeps_pass_extra_arguments() -> None:
    """Every -m sweep hands its arguments to Hydra, so seed=1,7,42 is one more axis."""
    for script in sorted((ROOT / "sweeps").glob("*.sh")):
        text = script.read_text().replace("\\\n", " ")  # join continued lines
        for command in (line for line in text.splitlines() if "python src/train.py" in line):
            assert "python src/train.py -m" in command and '"$@"' in command, f"{script.name}: {command}"
