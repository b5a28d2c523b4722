"""The Dot network: parameter counts of the authors' model, PD structure, padding, heads."""

from __future__ import annotations

import pytest
import torch
import torch.nn.functional as F

import dotloc
from dotloc.errors import ConfigError
from dotloc.models import CoordinateAttention, PixelDistill, build_stem

# The authors' mit_b2 model holds two extra heads on the coarsest decoder levels
# (128*9+1 + 256*9+1 = 3,458 parameters) that it never uses; dotloc leaves them out.
UNUSED_HEADS = 3458


def n_params(model: torch.nn.Module) -> int:
    return sum(p.numel() for p in model.parameters())


@pytest.mark.parametrize(
    ("stem", "factor", "authors"),
    [("pd", 2, 27_503_640), ("pd", 4, 27_508_824), ("interpolate", 2, 27_481_333)],
)
def test_mit_b2_parameter_counts_equal_the_authors_model(stem: str, factor: int, authors: int) -> None:
    model = dotloc.build_model("mit_b2", stem=stem, factor=factor)
    assert n_params(model) == authors - UNUSED_HEADS


@pytest.mark.parametrize(("factor", "stem_params"), [(2, 22_307), (4, 27_491)])
def test_pixel_distill_parameter_count(factor: int, stem_params: int) -> None:
    assert n_params(PixelDistill(factor)) == stem_params


@pytest.mark.parametrize("factor", [2, 4, 8, 16])
def test_pixel_distill_reduces_by_factor(factor: int) -> None:
    stem = PixelDistill(factor).eval()
    out = stem(torch.randn(2, 3, 64, 96))
    assert out.shape == (2, 3, 64 // factor, 96 // factor)


@pytest.mark.parametrize("factor", [0, 1, 3, 6, -4, 2.0])
def test_pixel_distill_rejects_factor_that_is_not_a_power_of_two(factor) -> None:
    with pytest.raises(ConfigError, match="power of two"):
        PixelDistill(factor)


def test_each_pd_block_sees_one_phase_shifted_rgb_image() -> None:
    stem = PixelDistill(2).eval()
    seen = {}
    for phase, block in enumerate(stem.blocks):
        block.register_forward_hook(lambda m, inp, out, phase=phase: seen.__setitem__(phase, inp[0]))
    x = torch.arange(2 * 3 * 4 * 4, dtype=torch.float32).view(2, 3, 4, 4)
    stem(x)
    for phase in range(4):
        dy, dx = divmod(phase, 2)
        assert torch.equal(seen[phase], x[:, :, dy::2, dx::2])


def test_pd_block_unshuffles_further_for_factor_4() -> None:
    stem = PixelDistill(4)
    assert stem.blocks[0].conv.in_channels == 12
    assert PixelDistill(8).blocks[0].conv.in_channels == 48


def test_coordinate_attention_matches_hand_computation() -> None:
    ca = CoordinateAttention(16).eval()
    x = torch.randn(1, 16, 5, 7)
    h = x.mean(3, keepdim=True)
    w = x.mean(2, keepdim=True).permute(0, 1, 3, 2)
    y = ca.act(ca.bn1(ca.conv1(torch.cat([h, w], 2))))
    a_h = torch.sigmoid(ca.conv_h(y[:, :, :5]))
    a_w = torch.sigmoid(ca.conv_w(y[:, :, 5:].permute(0, 1, 3, 2)))
    assert ca.conv1.out_channels == 8  # max(8, 16 // 32)
    torch.testing.assert_close(ca(x), x * a_h * a_w)


def test_interpolate_stem_is_bilinear_align_corners() -> None:
    x = torch.randn(1, 3, 32, 48)
    expected = F.interpolate(x, size=(8, 12), mode="bilinear", align_corners=True)
    torch.testing.assert_close(build_stem("interpolate", 4)(x), expected)


@pytest.mark.parametrize(("stem", "factor"), [("pd", 4), ("interpolate", 2), ("none", 2), ("none", 1)])
@pytest.mark.parametrize(("h", "w"), [(128, 128), (100, 150), (257, 33)])
def test_any_input_size_gives_masks_of_ceil_size(stem: str, factor: int, h: int, w: int) -> None:
    model = dotloc.build_model("resnet18", stem=stem, factor=factor).eval()
    with torch.no_grad():
        out = model(torch.randn(1, 3, h, w))
    assert len(out) == 3
    expect = (-(-h // factor), -(-w // factor))
    assert all(o.shape == (1, 1, *expect) for o in out)


def test_padding_is_added_at_the_bottom_right_only() -> None:
    """Image content at the top left must stay where it is: compare against manual padding."""
    model = dotloc.build_model("resnet18", stem="pd", factor=2).eval()
    x = torch.randn(1, 3, 60, 90)
    with torch.no_grad():
        auto = model(x)[0]
        manual = model(F.pad(x, (0, 128 - 90, 0, 64 - 60)))[0][..., :30, :45]
    torch.testing.assert_close(auto, manual)


def test_heads_sit_on_the_three_finest_decoder_levels() -> None:
    model = dotloc.build_model("mit_b0", stem="pd", factor=2)
    assert [h[0].in_channels for h in model.segmentation_head] == [16, 32, 64]
    assert model.config["decoder_channels"] == [256, 128, 64, 32, 16]


def test_scse_decoder_attention_adds_parameters() -> None:
    plain = dotloc.build_model("resnet18", stem="pd", factor=2)
    scse = dotloc.build_model("resnet18", stem="pd", factor=2, decoder_attention="scse")
    assert n_params(scse) > n_params(plain)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"stem": "bicubic"}, "Unknown stem 'bicubic'; choose one of pd, interpolate, none"),
        ({"encoder": "resnet19"}, "Unknown encoder 'resnet19'"),
        ({"encoder": "tu-no_such_model"}, "timm has no model 'no_such_model'"),
        ({"factor": 3}, "power of two"),
        ({"readout": "softmax"}, "Unknown readout"),
    ],
)
def test_bad_architecture_options_raise_clear_errors(kwargs: dict, message: str) -> None:
    args = {"encoder": "resnet18", "stem": "pd", "factor": 2, **kwargs}
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        dotloc.build_model(**args)


def test_unknown_encoder_error_lists_choices() -> None:
    with pytest.raises(ConfigError) as info:
        dotloc.build_model("resnet19", stem="pd", factor=2)
    assert "resnet18" in str(info.value) and "tu-<timm name>" in str(info.value)


def test_timm_encoder_through_tu_name() -> None:
    model = dotloc.build_model("tu-resnet10t", stem="interpolate", factor=2).eval()
    with torch.no_grad():
        out = model(torch.randn(1, 3, 128, 128))
    assert out[0].shape == (1, 1, 64, 64)


def test_normalize_uses_stored_statistics() -> None:
    model = dotloc.build_model("resnet18", stem="pd", factor=2)
    model.set_normalization([0.5, 0.25, 0.0], [0.5, 0.25, 1.0])
    images = torch.full((1, 3, 2, 2), 255, dtype=torch.uint8)
    out = model.normalize(images)
    torch.testing.assert_close(out[0, :, 0, 0], torch.tensor([1.0, 3.0, 1.0]))


@pytest.mark.parametrize("attention", ["scse", "cbam"])
def test_decoder_attention_has_no_unused_parameters(attention: str) -> None:
    model = dotloc.build_model("resnet18", stem="pd", factor=2, decoder_attention=attention)
    outputs = model(torch.randn(1, 3, 128, 128))
    sum(o.sum() for o in outputs).backward()
    unused = [n for n, p in model.named_parameters() if p.grad is None]
    assert unused == []
    assert n_params(model) > n_params(dotloc.build_model("resnet18", stem="pd", factor=2))


def test_pd_without_coordinate_attention() -> None:
    model = dotloc.build_model("resnet18", stem="pd", factor=2, stem_options={"coordinate_attention": False})
    assert not any("attn" in k for k in model.state_dict())
    assert model.eval()(torch.randn(1, 3, 64, 64))[0].shape == (1, 1, 32, 32)
