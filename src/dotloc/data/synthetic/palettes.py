"""Palette families: what people wear, seen from above (clothes, hair, hats, umbrellas).

Each family is a set of colour pools with weights. Every family spans dark to light bodies
and dark to light heads (blond, grey, white hats, bald heads), so that no single colour rule
(e.g. "a dark disc on a coloured blob") tells a person from the ground or a distractor.

- ``everyday``: mixed dark, light and saturated tops; mostly dark or brown hair, some blond and
  grey, a few caps; the previous generator's look, widened.
- ``winter``: dark coats with a few bright jackets, many knitted hats (white, red, grey...),
  hoods the colour of the coat, umbrellas.
- ``summer``: white, light and bright tops, bare arms, light shorts, blond hair, caps and sun
  hats, bald heads.
- ``uniform``: one to three team/event colours shared by most people of the sequence.
- ``pastel`` (held out by default): washed-out pastel tops and trousers, grey or white hair.
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass

import numpy as np

_DARK = [(25, 25, 30), (40, 40, 50), (30, 35, 60), (62, 62, 64), (70, 50, 40), (45, 55, 40)]
_LIGHT = [(232, 232, 230), (200, 200, 195), (210, 198, 168), (180, 190, 205), (225, 215, 190)]
#: saturated clothing colours (distractors share them, so no colour alone tells a person)
BRIGHT = [
    (200, 40, 40),
    (40, 80, 180),
    (230, 200, 40),
    (40, 140, 60),
    (220, 110, 170),
    (240, 130, 30),
    (120, 60, 150),
    (60, 170, 200),
]
_LEGS = [(50, 60, 90), (28, 28, 32), (90, 90, 95), (190, 175, 140), (200, 160, 130), (40, 45, 70)]
_HAIR_DARK = [(20, 18, 18), (35, 28, 24), (50, 35, 25)]
_HAIR_BROWN = [(95, 65, 40), (120, 85, 55)]
_HAIR_LIGHT = [(190, 160, 100), (215, 190, 130), (150, 150, 150), (200, 200, 198)]
_HAIR_POOLS = (tuple(_HAIR_DARK), tuple(_HAIR_BROWN), tuple(_HAIR_LIGHT))
_SKIN = [(235, 200, 170), (215, 170, 135), (180, 130, 95), (120, 80, 55), (90, 60, 45)]


@dataclass(frozen=True)
class Palette:
    """Colour pools (RGB rows) and the probabilities of hats, hoods, bare heads and umbrellas."""

    tops: tuple[tuple[tuple[float, float, float], ...], ...]  # pools
    top_weights: tuple[float, ...]
    legs: tuple[tuple[float, float, float], ...]
    hair: tuple[tuple[tuple[float, float, float], ...], ...]  # pools
    hair_weights: tuple[float, ...]
    hats: tuple[tuple[float, float, float], ...]
    hat_p: float
    brim_p: float  # of hats: a wide brim (sun hat) or a cap's peak
    hood_p: float  # head the colour of the top
    bald_p: float  # head the colour of skin
    bare_arms_p: float
    umbrella_p: float
    umbrellas: tuple[tuple[float, float, float], ...]
    team: bool = False  # one to three per-sequence colours for most people
    pastel: bool = False


def _pastel(rng: np.random.Generator, n: int) -> np.ndarray:
    out = np.empty((n, 3))
    for k in range(n):
        rgb = colorsys.hsv_to_rgb(rng.uniform(0, 1), rng.uniform(0.15, 0.4), rng.uniform(0.7, 0.95))
        out[k] = np.array(rgb) * 255
    return out


PALETTES: dict[str, Palette] = {
    "everyday": Palette(
        tops=(tuple(_DARK), tuple(_LIGHT), tuple(BRIGHT)),
        top_weights=(0.45, 0.2, 0.35),
        legs=tuple(_LEGS),
        hair=_HAIR_POOLS,
        hair_weights=(0.55, 0.25, 0.2),
        hats=tuple(_DARK + _LIGHT + BRIGHT),
        hat_p=0.12,
        brim_p=0.4,
        hood_p=0.04,
        bald_p=0.05,
        bare_arms_p=0.2,
        umbrella_p=0.01,
        umbrellas=((20, 20, 24), (40, 60, 140), (170, 30, 40)),
    ),
    "winter": Palette(
        tops=(tuple(_DARK), ((90, 90, 95), (110, 85, 60), (70, 80, 70)), tuple(BRIGHT[:4])),
        top_weights=(0.65, 0.2, 0.15),
        legs=((28, 28, 32), (40, 45, 70), (50, 60, 90), (70, 70, 72)),
        hair=_HAIR_POOLS,
        hair_weights=(0.5, 0.25, 0.25),
        hats=(
            (235, 235, 232),
            (190, 40, 40),
            (120, 120, 125),
            (30, 30, 34),
            (40, 70, 150),
            (230, 190, 60),
            (200, 120, 160),
        ),
        hat_p=0.4,
        brim_p=0.05,
        hood_p=0.12,
        bald_p=0.0,
        bare_arms_p=0.0,
        umbrella_p=0.06,
        umbrellas=((20, 20, 24), (30, 40, 90), (150, 30, 40), (90, 90, 96), (200, 180, 40)),
    ),
    "summer": Palette(
        tops=(tuple(_LIGHT + [(245, 245, 245)]), tuple(BRIGHT), tuple(_DARK[:3])),
        top_weights=(0.45, 0.4, 0.15),
        legs=((190, 175, 140), (200, 160, 130), (90, 120, 170), (230, 225, 215), (50, 60, 90)),
        hair=_HAIR_POOLS,
        hair_weights=(0.35, 0.3, 0.35),
        hats=((240, 240, 238), (220, 200, 150), (200, 40, 40), (40, 80, 180), (30, 30, 34)),
        hat_p=0.25,
        brim_p=0.6,
        hood_p=0.0,
        bald_p=0.1,
        bare_arms_p=0.75,
        umbrella_p=0.01,
        umbrellas=((240, 240, 238), (230, 120, 40), (60, 160, 200)),
    ),
    "uniform": Palette(
        tops=(tuple(_DARK), tuple(_LIGHT), tuple(BRIGHT)),
        top_weights=(0.4, 0.25, 0.35),
        legs=tuple(_LEGS),
        hair=_HAIR_POOLS,
        hair_weights=(0.5, 0.25, 0.25),
        hats=tuple(_LIGHT + BRIGHT),
        hat_p=0.2,
        brim_p=0.5,
        hood_p=0.05,
        bald_p=0.05,
        bare_arms_p=0.3,
        umbrella_p=0.0,
        umbrellas=((20, 20, 24),),
        team=True,
    ),
    "pastel": Palette(
        tops=(tuple(_LIGHT), tuple(_DARK[:2])),
        top_weights=(0.3, 0.1),
        legs=((170, 170, 175), (150, 160, 185), (200, 190, 170), (120, 120, 125)),
        hair=_HAIR_POOLS,
        hair_weights=(0.3, 0.3, 0.4),
        hats=((230, 230, 228), (210, 190, 200), (190, 210, 220)),
        hat_p=0.15,
        brim_p=0.5,
        hood_p=0.03,
        bald_p=0.06,
        bare_arms_p=0.4,
        umbrella_p=0.03,
        umbrellas=((220, 200, 210), (190, 210, 230), (240, 240, 240)),
        pastel=True,
    ),
}


def _from_pools(rng, pools, weights, n: int) -> np.ndarray:
    p = np.asarray(weights, np.float64)
    which = rng.choice(len(pools), size=n, p=p / p.sum())
    out = np.empty((n, 3))
    for k, pool in enumerate(pools):
        sel = which == k
        out[sel] = np.asarray(pool, np.float64)[rng.integers(len(pool), size=int(sel.sum()))]
    return out


def sample_colours(rng: np.random.Generator, palette: Palette, n: int) -> dict[str, np.ndarray]:
    """Per-person colours and head kinds for ``n`` people of one sequence.

    Returns ``top``, ``legs``, ``skin``, ``arms``, ``hair`` (the colour at the head's centre:
    hair, hat crown, hood or bare skin), ``brim`` (NaN rows where no brim), ``umbrella`` (NaN
    rows where none), all (n, 3) float RGB.
    """
    season = rng.uniform(0.85, 1.1)  # the sequence's overall lightness of clothes
    top = _from_pools(rng, palette.tops, palette.top_weights, n)
    if palette.pastel:
        top = np.where((rng.random(n) < 0.75)[:, None], _pastel(rng, n), top)
    if palette.team and n:
        k = int(rng.integers(1, 4))
        team = np.array(
            [
                np.array(
                    colorsys.hsv_to_rgb(
                        rng.uniform(0, 1), rng.uniform(0.5, 1.0), rng.uniform(0.35, 0.95)
                    )
                )
                * 255
                for _ in range(k)
            ]
        )
        wears = rng.random(n) < rng.uniform(0.5, 0.9)
        top[wears] = team[rng.integers(k, size=int(wears.sum()))]
    top = top * season * rng.uniform(0.85, 1.1, (n, 1)) * rng.uniform(0.94, 1.06, (n, 3))
    legs = np.asarray(palette.legs, np.float64)[rng.integers(len(palette.legs), size=n)]
    legs = legs * rng.uniform(0.85, 1.12, (n, 1))
    if palette.pastel:
        legs = np.where((rng.random(n) < 0.4)[:, None], _pastel(rng, n), legs)
    skin = np.asarray(_SKIN, np.float64)[rng.integers(len(_SKIN), size=n)]
    hair = _from_pools(rng, palette.hair, palette.hair_weights, n) * rng.uniform(0.85, 1.15, (n, 1))
    hats = np.asarray(palette.hats, np.float64)[rng.integers(len(palette.hats), size=n)]
    u = rng.random(n)
    hat = u < palette.hat_p
    hood = (u >= palette.hat_p) & (u < palette.hat_p + palette.hood_p)
    bald = (u >= palette.hat_p + palette.hood_p) & (
        u < palette.hat_p + palette.hood_p + palette.bald_p
    )
    head = np.where(hat[:, None], hats, hair)
    head = np.where(hood[:, None], top * 0.9, head)
    head = np.where(bald[:, None], skin * 1.05, head)
    brim = np.where((hat & (rng.random(n) < palette.brim_p))[:, None], hats * 0.95, np.nan)
    arms = np.where((rng.random(n) < palette.bare_arms_p)[:, None], skin, top * 0.92)
    umb = np.asarray(palette.umbrellas, np.float64)[rng.integers(len(palette.umbrellas), size=n)]
    umbrella = np.where((rng.random(n) < palette.umbrella_p)[:, None], umb, np.nan)
    clip = lambda a: np.clip(a, 0, 255)
    return {
        "top": clip(top),
        "legs": clip(legs),
        "skin": clip(skin),
        "arms": clip(arms),
        "hair": clip(head),
        "brim": np.where(np.isnan(brim), np.nan, clip(np.nan_to_num(brim))),
        "umbrella": umbrella,
    }
