"""The DataModule: one batch of each loader, configs, bad input, skipping, workers, Hydra."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import torch

from dotloc.data import DATASET_STATS, DataWarning, DotDataModule
from dotloc.data.loader_worker import init_worker
from dotloc.errors import ConfigError, DataError
from tests.data.trees import frame, write_dronecrowd, write_jpeg, write_upcount

SIZES = {"image_size": (64, 48), "mask_size": (16, 12)}


@pytest.fixture
def upcount(tmp_path: Path) -> Path:
    rng = np.random.default_rng(0)

    def points(n: int) -> list[list[float]]:
        return rng.uniform(0, [63, 39], (n, 2)).round(2).tolist()

    splits = {
        "train": {"0001": [points(5), points(0), points(3)], "0002": [points(7), points(2)]},
        "val": {"0003": [points(4), []]},
        "test": {"0004": [points(6)], "0005": [points(1)]},
    }
    return write_upcount(tmp_path / "upcount", splits, size=(64, 40))


def module(root: Path, **options) -> DotDataModule:
    defaults = dict(
        dataset="upcount", root=root, batch_size=2, num_workers=0, frame_size=(64, 40), **SIZES
    )
    return DotDataModule(**{**defaults, **options})


def test_train_batch(upcount: Path) -> None:
    dm = module(upcount)
    assert dm.factor == 4 and dm.image_size == (64, 48) and dm.mask_size == (16, 12)
    assert (dm.mean, dm.std) == DATASET_STATS["upcount"]
    batch = next(iter(dm.train_dataloader()))
    # uint8: noise, colour and gamma (augment.photometric=device) and normalisation on the device
    assert batch["image"].shape == (2, 3, 48, 64) and batch["image"].dtype == torch.uint8
    assert batch["content_size"].tolist() == [[64, 40], [64, 40]]
    assert (batch["image"][:, :, 40:] == 0).all()  # the padding to 64 x 48
    cpu = module(upcount, augment={"photometric": "cpu"})
    assert next(iter(cpu.train_dataloader()))["image"].dtype == torch.float32
    assert len(batch["points"]) == 2 and all(
        p.dtype == torch.float32 and p.shape[1] == 2 for p in batch["points"]
    )
    for p in batch["points"]:
        assert (p[:, 0] <= 63).all() and (p[:, 1] <= 47).all() and (p >= 0).all()
    assert batch["altitude"].shape == (2,) and batch["sequence"].dtype == torch.long
    assert batch["frame"].dtype == torch.long and batch["index"].dtype == torch.long
    assert batch["orig_size"].tolist() == [[64, 40], [64, 40]]
    assert batch["scale"].tolist() == [[1.0, 1.0], [1.0, 1.0]]
    assert len(batch["stem"]) == 2 and set(batch["sequence_name"]) <= {"0001", "0002"}
    assert "orig_points" not in batch
    assert len(dm.train_dataloader()) == 2  # 5 frames, batch 2, last dropped


def test_val_and_test_batches_carry_ground_truth(upcount: Path) -> None:
    dm = module(upcount, batch_size=4)
    val = next(iter(dm.val_dataloader()))
    assert val["image"].shape == (2, 3, 48, 64)
    assert val["stem"] == ["0003__0000__61.5", "0003__0001__61.5"]
    assert val["altitude"].tolist() == [61.5, 61.5]
    assert [len(p) for p in val["orig_points"]] == [4, 0]
    gt = np.loadtxt(upcount / "labels/0003/0003__0000__61.5.txt").reshape(-1, 2)
    np.testing.assert_allclose(val["orig_points"][0].numpy(), gt, rtol=1e-6)
    torch.testing.assert_close(val["points"][0], val["orig_points"][0])  # padding: same pixels
    # the padded rows are black in normalised terms
    black = -torch.tensor(dm.mean) / torch.tensor(dm.std)
    torch.testing.assert_close(val["image"][0, :, 45, 10], black)
    test = next(iter(dm.test_dataloader()))
    assert test["sequence"].tolist() == [0, 1] and test["sequence_name"] == ["0004", "0005"]


def test_resize_mode_scale_maps_back(upcount: Path) -> None:
    dm = module(upcount, pad_mode="resize", batch_size=4)
    batch = next(iter(dm.val_dataloader()))
    sx, sy = batch["scale"][0].tolist()
    assert sx == pytest.approx(1.0) and sy == pytest.approx(40 / 48)
    back = batch["points"][0] * batch["scale"][0]
    torch.testing.assert_close(back, batch["orig_points"][0], rtol=1e-5, atol=1e-4)


def test_predict_folder(tmp_path: Path) -> None:
    for i, size in enumerate([(64, 40), (50, 30)]):
        write_jpeg(tmp_path / "frames" / f"shot{i}.jpg", frame(*size))
    dm = module(tmp_path / "unused", predict_path=str(tmp_path / "frames"), dataset="dronecrowd")
    batch = next(iter(dm.predict_dataloader()))
    assert batch["image"].shape == (2, 3, 48, 64)
    assert batch["stem"] == ["shot0", "shot1"] and batch["orig_size"].tolist() == [
        [64, 40],
        [50, 30],
    ]
    assert all(len(p) == 0 for p in batch["points"])
    with pytest.raises(DataError, match="no images found"):
        module(tmp_path, predict_path=str(tmp_path / "none/*.jpg")).predict_dataloader()


def test_dronecrowd_batch(tmp_path: Path) -> None:
    root = write_dronecrowd(
        tmp_path / "dc", {"train": {1: 8}, "val": {2: 3}, "test": {3: 3}}, size=(64, 40)
    )
    dm = DotDataModule(
        "dronecrowd", root, (64, 48), (32, 24), batch_size=2, num_workers=0, train_every_nth=4
    )
    assert dm.factor == 2 and (dm.mean, dm.std) == DATASET_STATS["dronecrowd"]
    assert len(dm.train_dataloader().dataset) == 2
    batch = next(iter(dm.val_dataloader()))
    assert [len(p) for p in batch["orig_points"]] == [0, 3] and math.isnan(batch["altitude"][0])


def test_uint8_batches_normalised_after_transfer(upcount: Path) -> None:
    dm = module(upcount, normalize_on_device=True)
    batch = next(iter(dm.val_dataloader()))
    assert batch["image"].dtype == torch.uint8
    reference = next(iter(module(upcount).val_dataloader()))
    torch.testing.assert_close(
        dm.on_after_batch_transfer(batch, 0)["image"], reference["image"], atol=1e-5, rtol=0
    )


def test_synthetic_uses_the_generator(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, upcount: Path
) -> None:
    import sys
    import types

    calls = []
    fake = types.ModuleType("dotloc.data.synthetic")
    fake.ensure_synthetic = lambda root, config: calls.append((Path(root), dict(config))) or upcount
    fake.read_stats = lambda root: ((0.1, 0.2, 0.3), (0.4, 0.5, 0.6))
    fake.split_for_test_styles = {"in_style": "test", "held_out": "test_held_out"}.__getitem__
    monkeypatch.setitem(sys.modules, "dotloc.data.synthetic", fake)
    dm = module(tmp_path / "synth", dataset="synthetic", synthetic={"preset": "small", "seed": 3})
    dm.prepare_data()
    assert calls[0] == (tmp_path / "synth", {"preset": "small", "seed": 3})
    assert dm.mean == (0.1, 0.2, 0.3) and dm.std == (0.4, 0.5, 0.6)
    assert next(iter(dm.train_dataloader()))["image"].shape == (2, 3, 48, 64)


def test_config_errors(upcount: Path) -> None:
    with pytest.raises(ConfigError, match=r"unknown dataset 'visdrone'; choose one of"):
        module(upcount, dataset="visdrone")
    with pytest.raises(ConfigError, match="same integer factor"):
        module(upcount, mask_size=(16, 16))
    with pytest.raises(ConfigError, match="data.pad_mode"):
        module(upcount, pad_mode="stretch")
    with pytest.raises(ConfigError, match="data.on_error"):
        module(upcount, on_error="ignore")
    with pytest.raises(ConfigError, match=r"data.augment: unknown option"):
        module(upcount, augment={"flip": 1})
    with pytest.raises(ConfigError, match="data.on_size_mismatch"):
        module(upcount, on_size_mismatch="crop")
    with pytest.raises(ConfigError, match="data.fold"):
        module(upcount, dataset="dronecrowd", fold=7)
    with pytest.raises(ConfigError, match="data.train_every_nth"):
        module(upcount, train_every_nth=0)
    with pytest.raises(ConfigError, match="folds exist for DroneCrowd only"):
        module(upcount, fold=1).train_dataloader()


def test_missing_root_says_where_to_get_the_data(tmp_path: Path) -> None:
    with pytest.raises(DataError, match=r"UP-COUNT not found at .*zenodo"):
        module(tmp_path / "absent").train_dataloader()
    with pytest.raises(DataError, match=r"DroneCrowd not found at .*VisDrone"):
        module(tmp_path / "absent", dataset="dronecrowd").val_dataloader()


def test_corrupt_image_raises_or_is_skipped_and_counted(upcount: Path) -> None:
    broken = upcount / "images/0004/0004__0000__61.5.jpg"
    broken.write_bytes(broken.read_bytes()[:200])
    with pytest.raises(DataError, match=r"0004__0000__61.5.jpg"):
        next(iter(module(upcount).test_dataloader()))
    dm = module(upcount, on_error="skip", batch_size=4)
    with pytest.warns(DataWarning, match=r"sample 0 skipped: .*0004__0000__61.5.jpg"):
        batch = next(iter(dm.test_dataloader()))
    assert batch["stem"] == ["0005__0000__62.5"] and batch["image"].shape[0] == 1
    assert dm.issue_counts()["test"]["skipped"] == 1
    with pytest.warns(DataWarning, match=r"upcount/test: 1 sample\(s\) could not be read"):
        dm.teardown("test")
    # training replaces an unreadable sample by another one: batches stay full
    train_broken = upcount / "images/0001/0001__0001__61.5.jpg"
    train_broken.write_bytes(b"")
    dm = module(upcount, on_error="skip", batch_size=5, mosaic={"p": 0.0})
    with pytest.warns(DataWarning, match="0 bytes"):
        batch = next(iter(dm.train_dataloader()))
    assert batch["image"].shape[0] == 5


def test_workers_and_reproducibility(upcount: Path) -> None:
    from lightning.pytorch import seed_everything

    def epoch() -> list[torch.Tensor]:
        seed_everything(5, workers=True, verbose=False)
        dm = module(upcount, num_workers=2, mosaic={"p": 1.0})
        loader = dm.train_dataloader()
        assert loader.persistent_workers and loader.num_workers == 2
        assert loader.worker_init_fn.func is init_worker  # seeding, then freed memory kept
        return [b["image"] for b in loader]

    first, second = epoch(), epoch()
    assert len(first) == 2
    for a, b in zip(first, second):
        torch.testing.assert_close(a, b)
    assert not torch.equal(first[0][0], first[0][1])


def test_hydra_configs_instantiate(upcount: Path, tmp_path: Path) -> None:
    from hydra import compose, initialize_config_dir
    from hydra.utils import instantiate

    conf = Path(__file__).resolve().parents[2] / "conf"
    with initialize_config_dir(config_dir=str(conf), version_base="1.3"):
        for name, size, mask in [
            ("upcount", [3840, 2176], [960, 544]),
            ("dronecrowd", [1920, 1088], [960, 544]),
            ("synthetic", [512, 288], [128, 72]),
        ]:
            cfg = compose(
                config_name=None,
                overrides=[f"+data={name}", "+paths=default", f"paths.data_dir={tmp_path}"],
            )
            dm = instantiate(cfg.data)
            assert isinstance(dm, DotDataModule) and dm.dataset == name
            assert list(dm.image_size) == size and list(dm.mask_size) == mask
            assert dm.root == tmp_path / name
            assert dm.augment_config.crop_p == 0.4 and dm.mosaic_config.p == 0.8
        assert instantiate(cfg.data).synthetic["preset"] == "small"


def test_lightning_trainer_gets_normalised_batches(upcount: Path) -> None:
    import lightning.pytorch as pl

    seen: list[dict] = []

    class Probe(pl.LightningModule):
        def __init__(self) -> None:
            super().__init__()
            self.weight = torch.nn.Parameter(torch.zeros(1))

        def training_step(self, batch, batch_idx):
            seen.append({"dtype": batch["image"].dtype, "n": len(batch["points"])})
            return (self.weight * batch["image"].mean()).sum()

        def validation_step(self, batch, batch_idx):
            seen.append({"dtype": batch["image"].dtype, "gt": len(batch["orig_points"])})

        def configure_optimizers(self):
            return torch.optim.SGD(self.parameters(), lr=0.1)

    dm = module(upcount, normalize_on_device=True)
    trainer = pl.Trainer(
        max_epochs=1,
        limit_train_batches=1,
        limit_val_batches=1,
        num_sanity_val_steps=0,
        accelerator="cpu",
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
    )
    trainer.fit(Probe(), datamodule=dm)
    assert [s["dtype"] for s in seen] == [torch.float32, torch.float32]
    assert seen[0]["n"] == 2 and seen[1]["gt"] == 2


def test_workers_do_not_hang_after_parallel_opencv_in_the_main_process(tmp_path) -> None:
    """OpenCV's thread pool does not survive fork; loaders must still work after cv2 ran threaded."""
    import subprocess
    import sys
    import textwrap

    from tests.data.trees import write_dronecrowd

    root = write_dronecrowd(tmp_path / "dc", {"test": {4: 3}}, size=(256, 128))
    script = textwrap.dedent(
        f"""
        import cv2, numpy as np
        img = np.zeros((2160, 3840, 3), np.uint8)
        for _ in range(3):
            cv2.GaussianBlur(img, (15, 15), 3)
        from dotloc.data import DotDataModule
        dm = DotDataModule("dronecrowd", {str(root)!r}, image_size=[256, 128], mask_size=[64, 32],
                           frame_size=[256, 128], num_workers=2, batch_size=2)
        dm.setup("test")
        print(sum(b["image"].shape[0] for b in dm.test_dataloader()))
        """
    )
    result = subprocess.run([sys.executable, "-c", script], check=False, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip().endswith("3")


def test_evaluation_ground_truth_is_the_label_file_as_written(tmp_path) -> None:
    """Training targets use points clipped to the frame; metrics use the labels as written,
    as the evaluation toolkit does (UP-COUNT has points a pixel or two outside the frame)."""
    from dotloc.data import DotDataModule
    from tests.data.trees import write_upcount

    pts = [[[-1.5, 10.0], [64.8, 20.0], [30.0, 30.0]]]
    root = write_upcount(tmp_path / "up", {"test": {"0001": pts}}, size=(64, 48))
    dm = DotDataModule("upcount", root, image_size=[64, 64], mask_size=[16, 16], frame_size=[64, 48],
                       num_workers=0, batch_size=1)
    dm.setup("test")
    batch = next(iter(dm.test_dataloader()))
    torch.testing.assert_close(batch["orig_points"][0], torch.tensor([[-1.5, 10.0], [64.8, 20.0], [30.0, 30.0]]))
    torch.testing.assert_close(batch["points"][0], torch.tensor([[0.0, 10.0], [63.0, 20.0], [30.0, 30.0]]))
