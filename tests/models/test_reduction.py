"""Stem and reduction factor: the one set of checks (dotloc.models.reduction) that the training
config, the network, its stems and the authors' checkpoints all use."""

from __future__ import annotations

import pytest

from dotloc.errors import ConfigError
from dotloc.models import DotNet, InterpolateStem, PixelDistill
from dotloc.models.reduction import (
    STEMS,
    check_factor,
    check_stem,
    factor_from_sizes,
    mask_size_for,
)


def test_stems_and_their_errors() -> None:
    assert STEMS == ("pd", "interpolate", "none")
    assert [check_stem(s) for s in STEMS] == list(STEMS)
    with pytest.raises(ConfigError, match=r"Unknown model\.stem 'bilinear'; choose one of pd, interpolate, none\."):
        check_stem("bilinear", "model.stem")


@pytest.mark.parametrize(("stem", "factor"), [("pd", 2), ("pd", 16), ("interpolate", 4), ("none", 1), ("none", 8)])
def test_powers_of_two_are_valid(stem: str, factor: int) -> None:
    assert check_factor(factor, stem) == factor


@pytest.mark.parametrize(("stem", "factor"), [("pd", 1), ("interpolate", 1), ("pd", 3), ("none", 0), ("none", 6), ("pd", 2.0), ("pd", True)])
def test_other_factors_are_refused(stem: str, factor) -> None:
    with pytest.raises(ConfigError, match=rf"power of two >= {1 if stem == 'none' else 2} with stem '{stem}'"):
        check_factor(factor, stem)


def test_the_network_and_every_stem_use_the_same_check() -> None:
    for build in (lambda: PixelDistill(3), lambda: InterpolateStem(1), lambda: DotNet("resnet18", "none", 6)):
        with pytest.raises(ConfigError, match="The reduction factor must be a power of two"):
            build()


def test_factor_from_sizes() -> None:
    assert factor_from_sizes([3840, 2176], [960, 544]) == 4
    assert factor_from_sizes([512, 288], [512, 288]) == 1
    with pytest.raises(ConfigError, match=r"data\.image_size 512x288 is not one integer multiple of data\.mask_size 100x72"):
        factor_from_sizes([512, 288], [100, 72])
    with pytest.raises(ConfigError, match="image_size 512x288 is not one integer multiple of mask_size 128x144; edited"):
        factor_from_sizes([512, 288], [128, 144], "image_size", "mask_size", hint="edited")


def test_mask_size_for() -> None:
    assert mask_size_for([1920, 1088], 2) == [960, 544]
    with pytest.raises(ConfigError, match=r"Factor 16 does not fit test_data\.image_size 1920x1080: .*multiple of the model's factor 16; set test_data\.image_size=\[1920,1088\]\.$"):
        mask_size_for([1920, 1080], 16, "test_data.image_size")
    with pytest.raises(ConfigError, match="at least 8x8 cells"):
        mask_size_for([512, 288], 64, min_cells=8)
