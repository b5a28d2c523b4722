"""Runs grouped by configuration minus seed; mean, std and t intervals over seeds."""

from __future__ import annotations

import math

import pytest

from dotloc.errors import ConfigError
from dotloc.reporting.seed_groups import flatten, group_runs, matches, summarise


def _cfg(seed: int, loss: str = "pdl", pd: bool = True, out: str = "/tmp/a") -> dict:
    return {"seed": seed, "loss": {"name": loss}, "pd": pd, "paths": {"output_dir": out},
            "data": {"num_workers": seed, "train_crop": [512, 256]}, "experiment_name": f"x{seed}"}


def test_groups_ignore_seed_and_bookkeeping() -> None:
    configs = [_cfg(1), _cfg(2, out="/tmp/b"), _cfg(1, loss="mse"), _cfg(3), _cfg(2, loss="mse", pd=False)]
    groups = group_runs(configs)
    assert [g.members for g in groups] == [[0, 1, 3], [2], [4]]
    assert [g.label for g in groups] == ["loss.name=pdl pd=true", "loss.name=mse pd=true", "loss.name=mse pd=false"]
    assert group_runs([_cfg(1), _cfg(2)])[0].label == "all runs"
    # where a run writes never splits a group; a loss's own options follow its name
    a, b = _cfg(1), _cfg(2)
    a["trainer"], b["trainer"] = {"default_root_dir": "/r/0"}, {"default_root_dir": "/r/1"}
    b["loss"] = {"name": "mse", "scale": 2.0}
    a["loss"]["w_obj"] = 1.0
    assert [g.label for g in group_runs([a, b])] == ["loss.name=pdl", "loss.name=mse"]
    # an option older runs lack splits them, unless told to ignore it
    new = {**_cfg(3), "data": {"num_workers": 0, "train_crop": [512, 256], "test_styles": "in_style"}}
    assert len(group_runs([_cfg(1), new])) == 2
    assert len(group_runs([_cfg(1), new], ignore=["data.test_styles"])) == 1


def test_runs_before_and_after_the_instantiated_model_node_group_together() -> None:
    old = _cfg(1)
    old["model"] = {"stem": "pd", "factor": 4}
    old["encoder"] = {"name": "resnet18", "weights": None}
    new = _cfg(2)
    new["encoder"] = {"name": "resnet18", "weights": None}
    new["model"] = {"stem": "pd", "factor": 4, "_target_": "dotloc.models.build_model",
                    "encoder": "resnet18", "encoder_weights": None, "readout": "sigmoid",
                    "channels_last": False, "compile": False}
    new["data"].update(pin_memory=None, prefetch_factor=2, cache="none", cache_dir=None)
    new["callbacks"] = {"epoch_lines": {"enabled": "auto"}}
    assert [g.members for g in group_runs([old, new])] == [[0, 1]]
    # what the network computes still splits
    other = {**new, "model": {**new["model"], "factor": 2}}
    assert len(group_runs([old, other])) == 2


def test_flatten_keeps_lists() -> None:
    assert flatten({"a": {"b": 1, "c": [1, 2]}, "d": {}}) == {"a.b": 1, "a.c": [1, 2], "d": {}}


def test_selector() -> None:
    flat = group_runs([_cfg(1)])[0].config
    assert matches(flat, "loss.name=pdl pd=true") and matches(_cfg(5), "pd=True")
    assert not matches(flat, "loss.name=mse") and not matches(flat, "missing=1")
    with pytest.raises(ConfigError, match="key=value"):
        matches(flat, "pd")


def test_t_interval_by_hand() -> None:
    s = summarise([50.0, 52.0, 57.0])
    assert s.mean == pytest.approx(53.0) and s.std == pytest.approx(math.sqrt(13.0))
    half = 4.302652729911275 * math.sqrt(13.0) / math.sqrt(3)  # t(0.975, df=2)
    assert (s.ci_low, s.ci_high) == (pytest.approx(53.0 - half), pytest.approx(53.0 + half))
    assert s.text() == f"53.0 ± {half:.1f} (n=3)"


def test_one_seed_has_no_spread_and_identical_seeds_zero_width() -> None:
    one = summarise([58.0])
    assert one.n == 1 and math.isnan(one.std) and one.text() == "58.0 (n=1)"
    same = summarise([58.0, 58.0])
    assert same.ci_low == same.ci_high == 58.0
    assert summarise([]).text() == "-"
    with pytest.raises(ConfigError, match="level"):
        summarise([1.0, 2.0], level=95)


def test_curve_stats_by_hand(tmp_path) -> None:
    from dotloc.errors import DataError
    from dotloc.reporting.stability import curve_stats, read_epochs

    values = [0.0, 10.0, 40.0, 95.0, 80.0, 100.0, 90.0]
    path = tmp_path / "epochs.jsonl"
    path.write_text("\n".join(f'{{"epoch": {e}, "val/lmap": {v}}}' for e, v in enumerate(values)) + "\n")
    stats = curve_stats(read_epochs(path), last=3)
    assert stats["best_val"] == 100.0 and stats["n_epochs"] == 7
    assert stats["epochs_to_90"] == 4  # epoch index 3 (95 >= 90) is the 4th epoch
    assert stats["val_std_last10"] == pytest.approx(math.sqrt(((80 - 90) ** 2 + 10**2 + 0) / 2))
    path.write_text('{"epoch": 0, "val/lmap": 1}\n{"epoch": 1, "val/lm\n')
    with pytest.raises(DataError, match="epochs.jsonl:2"):
        read_epochs(path)
    assert math.isnan(curve_stats([{"epoch": 0}])["epochs_to_90"])
