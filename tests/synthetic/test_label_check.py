"""The label check on generated sets: heads that pass within a pixel of each other are the
generator's truth and raise no DataWarning; a repeated row still does, as in any other set."""

from __future__ import annotations

import shutil
import warnings

import numpy as np
import pytest

from dotloc.data import DataWarning, DotDataModule, read_points
from dotloc.data.labels import duplicate_count, generated_label_file
from dotloc.data.synthetic import generate_synthetic
from dotloc.data.synthetic.config import SyntheticConfig
from dotloc.data.upcount import read_label_tree

#: A small set whose crowds are large enough for a walker to pass within a pixel of another
#: head: frame 2 of sequences 0001 (train) and 0002 (test) hold such a pair.
CROWDED = {
    "n_train_sequences": 2,
    "n_val_sequences": 1,
    "n_test_sequences": 1,
    "frames_per_sequence": 4,
    "eval_frames_per_sequence": 2,
    "seed": 0,
    "count_median": 120.0,
    "count_sigma": 0.3,
    "held_out_test": False,
}


@pytest.fixture(scope="module")
def crowded_root(tmp_path_factory):
    root = tmp_path_factory.mktemp("crowded") / "synthetic"
    return generate_synthetic(root, SyntheticConfig(**CROWDED), workers=1, progress=False)


def _pixel_repeats(root) -> list[str]:
    out = []
    for path in sorted((root / "labels").rglob("*.txt")):
        points = np.loadtxt(path, ndmin=2).reshape(-1, 2)
        if duplicate_count(points)[0]:
            out.append(path.name)
    return out


def test_the_set_holds_heads_within_a_pixel(crowded_root):
    repeats = _pixel_repeats(crowded_root)
    assert [name.rsplit("__", 1)[0] for name in repeats] == ["0001__0002", "0002__0002"]
    # distinct heads, not repeated rows: no two rows of those files are the same
    for name in repeats:
        path = next((crowded_root / "labels").rglob(name))
        assert duplicate_count(np.loadtxt(path), exact=True) == (0, -1)
        assert generated_label_file(path)


def test_loading_a_generated_set_warns_nothing(crowded_root, recwarn):
    module = DotDataModule(
        "synthetic",
        crowded_root,
        image_size=[512, 288],
        mask_size=[128, 72],
        num_workers=0,
        batch_size=2,
        synthetic=CROWDED,
    )
    module.prepare_data()
    for stage in ("fit", "test"):
        module.setup(stage)
    for split in ("train", "val", "test"):
        dataset = module.datasets[split]
        for i in range(len(dataset)):
            dataset[i]
    read_label_tree(crowded_root / "labels", ["0002"])  # evaluation's reader of the same files
    data_warnings = [str(w.message) for w in recwarn if issubclass(w.category, DataWarning)]
    assert data_warnings == []


def test_a_repeated_row_warns_in_a_generated_set_too(crowded_root, tmp_path):
    root = tmp_path / "copy"
    shutil.copytree(crowded_root, root)
    path = min((root / "labels" / "0001").glob("0001__0001__*.txt"))
    first = path.read_text().splitlines()[0]
    path.write_text(path.read_text() + first + "\n")
    with pytest.warns(DataWarning, match="repeat the coordinates of an earlier point"):
        read_points(path)


def test_heads_within_a_pixel_warn_outside_a_generated_set(crowded_root, tmp_path):
    """The same file in a hand-made set (no generator manifest) warns, as real labels do."""
    source = next((crowded_root / "labels").rglob("0001__0002__*.txt"))
    path = tmp_path / "mine" / "labels" / "0001" / source.name
    path.parent.mkdir(parents=True)
    shutil.copy(source, path)
    assert not generated_label_file(path)
    with pytest.warns(DataWarning, match="1 of .* point.s. repeat the pixel of an earlier point"):
        read_points(path)


def test_a_hand_made_duplicate_warns(tmp_path):
    path = tmp_path / "labels" / "0001" / "0001__0000__50.0.txt"
    path.parent.mkdir(parents=True)
    path.write_text("10 20\n30 40\n10 20\n")
    with pytest.warns(DataWarning, match="line 3: 10 20"):
        assert len(read_points(path)) == 3
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataWarning)
        path.write_text("10 20\n30 40\n")
        assert len(read_points(path)) == 2
