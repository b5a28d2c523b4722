"""The folder + CSV layout (data=points_csv) and the dataset registry that routes it."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from dotloc.data import (
    DATASETS,
    DataWarning,
    PointsCsvDataset,
    get_dataset,
    parse_frame_name,
    points_csv_records,
    read_split_labels,
)
from dotloc.data.datamodule import DotDataModule
from dotloc.errors import ConfigError, DataError
from dotloc.evaluation.ground_truth import split_ground_truth
from tests.data.trees import frame, write_dronecrowd, write_jpeg, write_points_csv, write_upcount

FRAMES = {
    "a/0001.jpg": [[1.0, 2.0], [10.5, 20.25]],
    "a/0002.jpg": [],
    "b/0001x.jpg": [[30.0, 40.0]],
    "top.jpg": [[5.0, 5.0]],
}
SPLITS = {"a/0001.jpg": "train", "a/0002.jpg": "train", "b/0001x.jpg": "val", "top.jpg": "test"}


def write_csv(root: Path, text: str, images: tuple[str, ...] = ("0001.jpg",)) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    (root / "points.csv").write_text(text)
    for name in images:
        write_jpeg(root / "images" / name, frame())
    return root


def test_registry_knows_every_layout() -> None:
    assert DATASETS == ("upcount", "dronecrowd", "synthetic", "points_csv")
    assert get_dataset("dronecrowd").folds == 5 and get_dataset("points_csv").folds == 0
    assert get_dataset("points_csv").normalization(Path(".")) == (
        (0.485, 0.456, 0.406),
        (0.229, 0.224, 0.225),
    )
    with pytest.raises(ConfigError, match=r"unknown dataset 'visdrone'; choose one of .*points_csv"):
        get_dataset("visdrone")
    assert parse_frame_name("0007__0012__61.5") == ("0007", 12)
    assert parse_frame_name("img011042") == ("011", 42)
    with pytest.raises(DataError, match="Cannot tell sequence and frame"):
        parse_frame_name("0001")


def test_records_follow_the_split_column(tmp_path: Path) -> None:
    root = write_points_csv(tmp_path / "set", FRAMES, SPLITS)
    train = points_csv_records(root, "train")
    assert [(r.image.relative_to(root).as_posix(), r.sequence, r.frame) for r in train] == [
        ("images/a/0001.jpg", "a", 0),
        ("images/a/0002.jpg", "a", 1),
    ]
    np.testing.assert_array_equal(train[0].points, [[1.0, 2.0], [10.5, 20.25]])
    assert train[1].points.shape == (0, 2)
    test = points_csv_records(root, "test")
    assert [(r.stem, r.sequence, r.sequence_id) for r in test] == [("top", "images", 0)]


def test_dataset_samples_carry_the_csv_points(tmp_path: Path) -> None:
    root = write_points_csv(tmp_path / "set", FRAMES, SPLITS, size=(64, 48))
    sample = PointsCsvDataset(root, "train")[0]
    assert sample["image"].shape == (48, 64, 3) and sample["stem"] == "0001"
    np.testing.assert_array_equal(sample["points"], [[1.0, 2.0], [10.5, 20.25]])
    assert sample["points"].dtype == np.float32 and np.isnan(sample["altitude"])
    assert PointsCsvDataset(root, "train")[1]["points"].shape == (0, 2)


def test_labels_only_mode_agrees_with_the_image_reader(tmp_path: Path) -> None:
    root = write_points_csv(tmp_path / "set", FRAMES, SPLITS)
    for split in ("train", "val", "test"):
        labels = read_split_labels("points_csv", root, split)
        records = points_csv_records(root, split)
        assert [(f.stem, f.sequence, f.frame) for f in labels] == [
            (r.stem, r.sequence, r.frame) for r in records
        ]
    gt = split_ground_truth("points_csv", root, "train")
    assert gt.parse("0002") == ("a", 1) and gt.points["0002"].shape == (0, 2)
    np.testing.assert_array_equal(gt.points["0001"], [[1.0, 2.0], [10.5, 20.25]])
    # labels-only needs no image: without images/ the CSV alone names the frames
    (root / "images" / "top.jpg").unlink()
    assert [f.stem for f in read_split_labels("points_csv", root, "test")] == ["top"]


def test_without_split_column_every_split_is_the_folder(tmp_path: Path) -> None:
    root = write_points_csv(tmp_path / "set", FRAMES)
    assert len(points_csv_records(root, "test")) == 4
    with pytest.warns(DataWarning, match=r"no split column: train, val and test are all 4"):
        points_csv_records(root, "train")


def test_unlisted_images_are_counted_in_a_warning(tmp_path: Path) -> None:
    images = [*FRAMES, "extra1.jpg", "extra2.jpg"]
    root = write_points_csv(tmp_path / "set", FRAMES, images=images)
    with pytest.warns(DataWarning, match=r"2 image\(s\) under .* have no row, they count as "
                      r"frames with no people \(extra1.jpg, extra2.jpg\)"):
        labels = read_split_labels("points_csv", root, "test")
    assert {f.stem: len(f.points) for f in labels}["extra1"] == 0
    root = write_points_csv(tmp_path / "split", FRAMES, SPLITS, images=images)
    with pytest.warns(DataWarning, match=r"2 image\(s\) .* have no row, so no split: they are left"):
        records = points_csv_records(root, "test")
    assert [r.stem for r in records] == ["top"]


def test_listed_images_that_are_missing_raise_or_are_skipped(tmp_path: Path) -> None:
    root = write_points_csv(tmp_path / "set", FRAMES, SPLITS, images=["a/0001.jpg", "top.jpg"])
    with pytest.raises(DataError, match=r"image a/0002.jpg is listed but .*a/0002.jpg does not"):
        points_csv_records(root, "train")
    with pytest.warns(DataWarning, match=r"points_csv train: 1 problem"):
        records = points_csv_records(root, "train", on_error="skip")
    assert [r.stem for r in records] == ["0001"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("name,x,y\n0001.jpg,1,2\n", r"points.csv, line 1: the header row must name .* without image"),
        ("0001.jpg,1,2\n", r"line 1: the header row must name the columns image,x,y"),
        ("", r"points.csv: empty file"),
        ("image,x,y\n0001.jpg,1,2\n0001.jpg,abc,2\n", r"points.csv, line 3: non-numeric value 'abc'"),
        ("image,x,y\n0001.jpg,1,\n", r"line 2: give both x and y, or neither"),
        ("image,x,y\n0001.jpg,nan,2\n", r"line 2: NaN or inf"),
        ("image,x,y\n0001.jpg,1e999,2\n", r"line 2: "),
        ("image,x,y\n../0001.jpg,1,2\n", r"line 2: image '../0001.jpg' must be a file's path under"),
        ("image,x,y,split\n0001.jpg,1,2,training\n", r"line 2: split 'training' of 0001.jpg"),
        (
            "image,x,y,split\n0001.jpg,1,2,train\n0001.jpg,3,4,test\n",
            r"line 3: 0001.jpg is in the test split here but in the train split on line 2",
        ),
    ],
)
def test_bad_rows_name_the_file_and_line(tmp_path: Path, text: str, message: str) -> None:
    root = write_csv(tmp_path / "set", text)
    with pytest.raises(DataError, match=message):
        read_split_labels("points_csv", root, "test")


def test_missing_files_and_shared_stems(tmp_path: Path) -> None:
    with pytest.raises(DataError, match=r"(?s)points_csv dataset not found at .*nowhere.*points.csv"):
        read_split_labels("points_csv", tmp_path / "nowhere", "test")
    (tmp_path / "empty").mkdir()
    with pytest.raises(DataError, match=r"empty.points.csv not found: a points_csv root holds"):
        points_csv_records(tmp_path / "empty", "test")
    root = write_csv(tmp_path / "csv_only", "image,x,y\n0001.jpg,1,2\n", images=())
    with pytest.raises(DataError, match=r"csv_only.images: folder not found"):
        points_csv_records(root, "test")
    root = write_csv(tmp_path / "twins", "image,x,y\na/1.jpg,1,2\nb/1.jpg,3,4\n", ("a/1.jpg", "b/1.jpg"))
    with pytest.raises(DataError, match=r"images/a/1.jpg and images/b/1.jpg share the stem '1'"):
        read_split_labels("points_csv", root, "test")
    root = write_points_csv(tmp_path / "noval", {"x.jpg": [[1, 1]]}, {"x.jpg": "train"})
    with pytest.raises(DataError, match=r"no image of the val split; nothing to evaluate"):
        read_split_labels("points_csv", root, "val")
    with pytest.raises(ConfigError, match=r"folds exist for DroneCrowd only, not points_csv"):
        read_split_labels("points_csv", root, "test", fold=1)


def test_extra_columns_quotes_and_repeated_points(tmp_path: Path) -> None:
    text = 'id,IMAGE,x,y,note\n1,"0001.jpg",1,2,"a, b"\n2,0001.jpg,1.2,2.1,\n'
    root = write_csv(tmp_path / "set", text)
    with pytest.warns(DataWarning, match=r"points.csv \(0001.jpg\): 1 of 2 point\(s\) repeat"):
        (labels,) = read_split_labels("points_csv", root, "test")
    np.testing.assert_allclose(labels.points, [[1, 2], [1.2, 2.1]], rtol=1e-6)


def test_data_module_reads_points_csv(tmp_path: Path) -> None:
    root = write_points_csv(tmp_path / "set", FRAMES, SPLITS, size=(64, 48))
    dm = DotDataModule(
        "points_csv", root, image_size=(64, 48), mask_size=(16, 12), batch_size=2,
        num_workers=0, mosaic={"p": 0.0}, augment={"enabled": False},
    )
    assert dm.mean == (0.485, 0.456, 0.406)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dm.check_splits()
    batch = next(iter(dm.test_dataloader()))
    assert batch["stem"] == ["top"] and batch["image"].shape == (1, 3, 48, 64)
    np.testing.assert_array_equal(batch["orig_points"][0].numpy(), [[5.0, 5.0]])
    with pytest.raises(ConfigError, match="folds exist for DroneCrowd only"):
        DotDataModule("points_csv", root, (64, 48), (16, 12), fold=1)
    empty = write_points_csv(tmp_path / "noval", {"x.jpg": [[1, 1]]}, {"x.jpg": "train"})
    dm = DotDataModule("points_csv", empty, (64, 48), (16, 12), num_workers=0)
    with pytest.raises(DataError, match=r"The val split has no frames \(.*points.csv, rows of split val\)"):
        dm.check_splits()


@pytest.mark.parametrize("dataset", ["upcount", "dronecrowd", "points_csv"])
def test_loader_ground_truth_is_the_labels_only_mode(tmp_path: Path, dataset: str) -> None:
    """The test loader's ``orig_points`` equal the labels-only reader's points exactly, points
    outside the frame included (unclipped), so an evaluation may take either."""
    outside = [[70.0, 3.0], [-1.5, 47.25], [12.125, 30.5]]  # 64 x 48 frames
    if dataset == "upcount":
        root = write_upcount(tmp_path / "u", {"test": {"0001": [outside, []], "0002": [[[1, 1]]]}})
    elif dataset == "dronecrowd":
        root = write_dronecrowd(tmp_path / "d", {"test": {1: 3, 2: 2}})
    else:
        root = write_points_csv(tmp_path / "c", {"x.jpg": outside, "y.jpg": [], "z.jpg": [[1, 1]]})
    dm = DotDataModule(
        dataset, root, image_size=(64, 48), mask_size=(16, 12), batch_size=2, num_workers=0
    )
    gt = split_ground_truth(dataset, root, "test")
    seen = []
    for batch in dm.test_dataloader():
        for stem, points in zip(batch["stem"], batch["orig_points"]):
            np.testing.assert_array_equal(points.numpy().astype(np.float64), gt.points[stem])
            seen.append(stem)
    assert sorted(seen) == sorted(gt.points) and len(seen) > 1
