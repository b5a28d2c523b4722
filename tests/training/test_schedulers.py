"""Learning-rate schedules by name: the authors' per-epoch cosine and one warm-up + cosine."""

from __future__ import annotations

import math
from itertools import pairwise

import pytest
import torch

from dotloc.errors import ConfigError
from dotloc.training.optim import SCHEDULERS, cosine_per_epoch, warmup_cosine


def _rates(build, steps: int) -> list[float]:
    param = torch.nn.Parameter(torch.zeros(1))
    optimizer = torch.optim.AdamW([param], lr=1e-3)
    scheduler = build(optimizer)
    rates = []
    for _ in range(steps):
        rates.append(optimizer.param_groups[0]["lr"])
        optimizer.step()
        scheduler.step()
    return rates


def test_warmup_then_one_decay():
    rates = _rates(lambda o: warmup_cosine(o, steps_per_epoch=10, total_steps=100, warmup_epochs=1), 100)
    assert math.isclose(rates[0], 1e-5, rel_tol=1e-6)  # 1 % of the peak
    assert all(a < b for a, b in pairwise(rates[:11]))  # rising during the warm-up
    assert math.isclose(rates[10], 1e-3, rel_tol=1e-6)
    assert all(a >= b for a, b in pairwise(rates[10:]))  # then only falling
    assert rates[-1] < 1e-6
    # half way through the decay the cosine is at half the peak
    assert math.isclose(rates[55], 0.5e-3, rel_tol=1e-6)


def test_no_warmup_is_a_plain_cosine():
    rates = _rates(lambda o: warmup_cosine(o, 10, 40, warmup_epochs=0), 40)
    assert math.isclose(rates[0], 1e-3) and math.isclose(rates[20], 0.5e-3, rel_tol=1e-6)


def test_authors_schedule_returns_to_its_peak_every_epoch():
    rates = _rates(lambda o: cosine_per_epoch(o, steps_per_epoch=10), 30)
    assert math.isclose(rates[5], 0.0, abs_tol=1e-12)  # lowest half way through an epoch
    assert math.isclose(rates[10], 1e-3, rel_tol=1e-6) and math.isclose(rates[20], 1e-3, rel_tol=1e-6)


def test_schedulers_are_registered_and_checked():
    assert set(SCHEDULERS) == {"cosine_epoch", "warmup_cosine"}
    param = torch.nn.Parameter(torch.zeros(1))
    with pytest.raises(ConfigError, match="warmup_epochs"):
        warmup_cosine(torch.optim.SGD([param], lr=0.1), 10, 100, warmup_epochs=-1)


def test_optimizers_and_schedules_are_built_from_their_registries():
    from dotloc.training.optim import OPTIMIZERS, build_optimizer, build_scheduler

    param = torch.nn.Parameter(torch.zeros(1))
    assert set(OPTIMIZERS) == {"adamw", "adam", "sgd"}
    opt = build_optimizer([param], name="AdamW", lr=1e-3, weight_decay=0.01, betas=(0.8, 0.9))
    assert type(opt) is torch.optim.AdamW and opt.param_groups[0]["betas"] == (0.8, 0.9)
    assert type(build_optimizer([param], name="sgd", lr=0.1, momentum=0.9)) is torch.optim.SGD
    with pytest.raises(ConfigError, match="Unknown optimizer 'lion'; choose one of adamw, adam, sgd"):
        build_optimizer([param], name="lion")
    assert build_scheduler(opt, 10, 100, "none") is None and build_scheduler(opt, 10, 100, None) is None
    sched = build_scheduler(opt, 10, 100, "warmup_cosine", warmup_epochs=1)
    assert type(sched) is torch.optim.lr_scheduler.SequentialLR
    with pytest.raises(ConfigError, match="Unknown scheduler 'step'; choose one of cosine_epoch, warmup_cosine or none"):
        build_scheduler(opt, 10, 100, "step")
