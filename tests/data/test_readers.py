"""UP-COUNT and DroneCrowd readers on tiny trees in their layouts, and the body every reader
shares (frames kept, every_nth checked)."""

from __future__ import annotations

import math
import random
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from dotloc.data import (
    DataWarning,
    DroneCrowdDataset,
    PointsCsvDataset,
    UpCountDataset,
    dronecrowd_records,
    fold_clips,
    get_dataset,
)
from dotloc.data.split_dataset import ReadOptions
from dotloc.data.upcount import read_label_tree
from dotloc.errors import ConfigError, DataError
from tests.data.trees import frame, write_dronecrowd, write_jpeg, write_points_csv, write_upcount

SPLITS = {
    "train": {"0002": [[[1, 2], [3, 4]], []], "0001": [[[10.5, 20.25]]]},
    "val": {"0003": [[[5, 5]]]},
    "test": {"0004": [[]]},
}


@pytest.fixture
def upcount(tmp_path: Path) -> Path:
    return write_upcount(tmp_path / "upcount", SPLITS)


def test_upcount_samples(upcount: Path) -> None:
    train = UpCountDataset(upcount, "train")
    assert len(train) == 3
    assert train.sequences == ["0001", "0002"]
    first = train[0]
    assert first["sequence"] == "0001" and first["sequence_id"] == 0
    assert first["frame"] == 0 and first["altitude"] == pytest.approx(62.5)  # 2nd listed -> +1
    assert first["stem"] == "0001__0000__62.5"
    assert first["orig_size"] == (64, 48) and first["scale"] == (1.0, 1.0)
    assert first["image"].shape == (48, 64, 3) and first["image"].dtype == np.uint8
    np.testing.assert_array_equal(first["points"], [[10.5, 20.25]])
    assert first["points"].dtype == np.float32
    second, third = train[1], train[2]
    assert (second["sequence"], second["sequence_id"], second["frame"]) == ("0002", 1, 0)
    assert second["altitude"] == pytest.approx(61.5)
    assert third["frame"] == 1 and third["points"].shape == (0, 2)  # empty label file
    assert [UpCountDataset(upcount, s)[0]["sequence"] for s in ("val", "test")] == ["0003", "0004"]


def test_upcount_missing_root(tmp_path: Path) -> None:
    with pytest.raises(DataError) as info:
        UpCountDataset(tmp_path / "nowhere", "train")
    message = str(info.value)
    assert (
        "nowhere" in message
        and "10.5281/zenodo.12683104" in message
        and "up-count.github.io" in message
    )
    assert "labels/<seq>/<seq>__<frame>__<altitude>.txt" in message


def test_upcount_missing_split_file(upcount: Path) -> None:
    (upcount / "val.txt").unlink()
    with pytest.raises(DataError, match=r"split file .*val.txt not found"):
        UpCountDataset(upcount, "val")


def test_split_naming_missing_sequence(upcount: Path) -> None:
    (upcount / "val.txt").write_text("0003\n0099\n")
    with pytest.raises(DataError, match=r"val.txt, line 2: sequence '0099' has no folder"):
        UpCountDataset(upcount, "val")
    with pytest.warns(DataWarning, match=r"(?s)1 problem.*left out.*'0099'"):
        assert len(UpCountDataset(upcount, "val", on_error="skip")) == 1


def test_missing_label_file(upcount: Path) -> None:
    label = upcount / "labels" / "0002" / "0002__0001__61.5.txt"
    label.unlink()
    with pytest.raises(DataError, match=r"label file .*0002__0001__61.5.txt .*not found"):
        UpCountDataset(upcount, "train")
    with pytest.warns(DataWarning, match=r"1 problem"):
        assert len(UpCountDataset(upcount, "train", on_error="skip")) == 2


def test_bad_image_name(upcount: Path) -> None:
    write_jpeg(upcount / "images" / "0003" / "frame7.jpg", frame())
    with pytest.raises(DataError, match=r"frame7.jpg: UP-COUNT image names are"):
        UpCountDataset(upcount, "val")


def test_points_outside_are_clipped_counted_and_warned_once(tmp_path: Path) -> None:
    root = write_upcount(
        tmp_path / "u", {"train": {"0001": [[[-0.5, 3], [64.4, 47]], [[80, 10], [90, -20]]]}}
    )
    data = UpCountDataset(root, "train")
    np.testing.assert_array_equal(data[0]["points"], [[0, 3], [63, 47]])  # a pixel or two: quiet
    assert data.issues.counts() == {"skipped": 0, "clipped_points": 2, "clipped_files": 1}
    with pytest.warns(DataWarning, match=r"0001__0001__61.5.txt: 2 point\(s\) lie outside"):
        np.testing.assert_array_equal(data[1]["points"], [[63, 10], [63, 0]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        data[1]  # warned once only; still counted
    assert data.issues.counts()["clipped_points"] == 6


def test_frame_size_mismatch(tmp_path: Path) -> None:
    root = write_upcount(tmp_path / "u", {"train": {"0001": [[[32, 24], [63, 47]]]}}, size=(64, 48))
    with pytest.raises(DataError, match=r"0001__0000__61.5.jpg: image is 64x48, expected 128x96"):
        UpCountDataset(root, "train", frame_size=(128, 96))[0]
    resized = UpCountDataset(root, "train", frame_size=(128, 96), on_size_mismatch="resize")[0]
    assert resized["image"].shape == (96, 128, 3) and resized["orig_size"] == (64, 48)
    np.testing.assert_allclose(resized["points"], [[64, 48], [126, 94]])
    assert resized["scale"] == (0.5, 0.5)
    padded = UpCountDataset(root, "train", frame_size=(128, 96), on_size_mismatch="pad")[0]
    assert padded["image"].shape == (96, 128, 3) and padded["image"][60:, 70:].max() == 0
    np.testing.assert_array_equal(padded["points"], [[32, 24], [63, 47]])
    with pytest.raises(DataError, match=r"expected 32x32.*on_size_mismatch=resize"):
        UpCountDataset(root, "train", frame_size=(32, 32), on_size_mismatch="pad")[0]


def test_every_nth_and_max_samples(tmp_path: Path) -> None:
    root = write_upcount(tmp_path / "u", {"train": {"0001": [[]] * 5, "0002": [[]] * 3}})
    assert [s["frame"] for s in UpCountDataset(root, "train", every_nth=3)] == [0, 3, 1]
    limited = UpCountDataset(root, "train", max_samples=2)
    assert len(limited) == 2 and limited.sequences == ["0001"]


# ---- DroneCrowd -----------------------------------------------------------------------------


@pytest.fixture
def dronecrowd(tmp_path: Path) -> Path:
    return write_dronecrowd(
        tmp_path / "dc", {"train": {11: 8, 12: 4}, "val": {21: 3}, "test": {31: 3}}
    )


def test_dronecrowd_samples_and_mat_shapes(dronecrowd: Path) -> None:
    train = DroneCrowdDataset(dronecrowd, "train")
    assert len(train) == 12 and train.sequences == ["011", "012"]
    counts = [len(train[i]["points"]) for i in range(3)]  # plain, struct, empty .mat in turn
    assert counts == [3, 3, 0]
    sample = train[8]
    assert (sample["sequence"], sample["sequence_id"], sample["frame"]) == ("012", 1, 1)
    assert sample["stem"] == "img012001" and math.isnan(sample["altitude"])
    assert sample["orig_size"] == (64, 48)
    points = scipy.io.loadmat(str(dronecrowd / "train_data/ground_truth/GT_img011001.mat"))[
        "image_info"
    ]
    np.testing.assert_allclose(train[0]["points"], points, rtol=1e-6)


def test_dronecrowd_every_4th_training_frame(dronecrowd: Path) -> None:
    records = dronecrowd_records(dronecrowd, "train", every_nth=4)
    assert [(r.sequence, r.frame) for r in records] == [("011", 1), ("011", 5), ("012", 1)]


def test_dronecrowd_folds(tmp_path: Path) -> None:
    clips = [f"{c:03d}" for c in range(1, 13)]
    seen_test = []
    for fold in range(5):
        parts = fold_clips(clips, fold)
        assert sorted(parts["train"] + parts["val"] + parts["test"]) == clips
        seen_test += parts["test"]
    assert sorted(seen_test) == clips  # every clip is tested in exactly one fold
    shuffled = sorted(clips)
    random.Random(42).shuffle(shuffled)
    assert (
        fold_clips(clips, 0)["test"] == shuffled[4::5]
        and fold_clips(clips, 0)["val"] == shuffled[3::5]
    )
    assert fold_clips(clips, 1)["test"] == shuffled[3::5]
    with pytest.raises(ConfigError, match="data.fold"):
        fold_clips(clips, 5)

    root = write_dronecrowd(
        tmp_path / "dc", {"train": {1: 2, 2: 2}, "val": {3: 2}, "test": {4: 2, 5: 2}}
    )
    expected = fold_clips(["001", "002", "003", "004", "005"], 2)
    for split in ("train", "val", "test"):
        got = sorted({r.sequence for r in dronecrowd_records(root, split, fold=2)})
        assert got == sorted(expected[split])


def test_dronecrowd_missing_root_and_gt(tmp_path: Path, dronecrowd: Path) -> None:
    with pytest.raises(
        DataError, match=r"DroneCrowd not found at .*github.com/VisDrone/DroneCrowd"
    ):
        DroneCrowdDataset(tmp_path / "none", "train")
    (dronecrowd / "val_data/ground_truth/GT_img021002.mat").unlink()
    with pytest.raises(DataError, match=r"GT_img021002.mat of image .* not found"):
        DroneCrowdDataset(dronecrowd, "val")
    with pytest.warns(DataWarning, match="1 problem"):
        assert len(DroneCrowdDataset(dronecrowd, "val", on_error="skip")) == 2


def test_dronecrowd_bad_mat_names_file(dronecrowd: Path) -> None:
    scipy.io.savemat(
        str(dronecrowd / "test_data/ground_truth/GT_img031002.mat"), {"image_info": np.ones((2, 5))}
    )
    data = DroneCrowdDataset(dronecrowd, "test")
    with pytest.raises(
        DataError, match=r"GT_img031002.mat: 'image_info' has an unexpected structure"
    ):
        data[1]


# ---- the body every reader shares -----------------------------------------------------------


@pytest.mark.parametrize("layout", ["upcount", "dronecrowd", "points_csv"])
@pytest.mark.parametrize("every_nth", [0, -2, 1.5, "2"])
def test_every_reader_refuses_a_bad_every_nth_alike(
    tmp_path: Path, layout: str, every_nth: object
) -> None:
    # refused before any file is read: the roots do not exist
    reader = {
        "upcount": UpCountDataset,
        "dronecrowd": DroneCrowdDataset,
        "points_csv": PointsCsvDataset,
    }[layout]
    with pytest.raises(ConfigError, match=r"data\.train_every_nth: got .*; use an integer >= 1"):
        reader(tmp_path / "missing", "train", every_nth=every_nth)
    with pytest.raises(ConfigError, match=r"data\.train_every_nth"):
        ReadOptions(every_nth=every_nth)


def test_every_reader_keeps_every_nth_then_max_samples_and_renumbers(tmp_path: Path) -> None:
    up = write_upcount(tmp_path / "u", {"train": {"0001": [[]] * 2, "0002": [[]] * 4}})
    dc = write_dronecrowd(tmp_path / "dc", {"train": {11: 2, 12: 4}, "val": {}, "test": {}})
    names = [f"s{s}/{s}{f:03d}.jpg" for s, n in ((1, 2), (2, 4)) for f in range(n)]
    csv = write_points_csv(tmp_path / "csv", {name: [] for name in names})
    read = ReadOptions(every_nth=2, max_samples=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)  # points_csv: no split column
        datasets = [
            get_dataset("upcount").read(up, "train", read),
            get_dataset("dronecrowd").read(dc, "train", read),
            get_dataset("points_csv").read(csv, "train", read),
        ]
    for data in datasets:
        # frames 0..5 in order: every 2nd is 0, 2, 4 (sequence 1 frame 0, sequence 2 frames 0
        # and 2); the first two of those are one frame of each sequence, numbered 0 and 1
        assert len(data) == 2
        assert [r.sequence_id for r in data.records] == [0, 1]
        assert data.sequences == sorted({r.sequence for r in data.records})
    assert [(r.sequence, r.frame) for r in datasets[0].records] == [("0001", 0), ("0002", 0)]
    assert [(r.sequence, r.frame) for r in datasets[1].records] == [("011", 1), ("012", 1)]
    assert [(r.sequence, r.frame) for r in datasets[2].records] == [("s1", 0), ("s2", 0)]


def test_upcount_label_tree_is_read_by_the_training_reader(upcount: Path) -> None:
    tree = read_label_tree(upcount / "labels", ["0001", "0002"])
    train = UpCountDataset(upcount, "train")
    assert sorted(tree) == sorted(r.stem for r in train.records)
    for i, record in enumerate(train.records):
        np.testing.assert_array_equal(tree[record.stem], train[i]["label_points"])
        assert tree[record.stem].dtype == np.float32
    (upcount / "labels" / "0001" / "0001__0000__62.5.txt").write_text("1,2\n")  # commas read
    again = read_label_tree(upcount / "labels", ["0001"])
    np.testing.assert_array_equal(again["0001__0000__62.5"], [[1, 2]])
    with pytest.raises(DataError, match=r"0009: sequence label folder not found"):
        read_label_tree(upcount / "labels", ["0009"])
