"""The people of one sequence as arrays: where they are, how they move, what they look like.

:class:`Crowd` is the record that :mod:`.crowd` samples (positions, motion, looks) and
:mod:`.people` draws; a person's pose is one of :data:`STAND`, :data:`SIT` or :data:`LIE`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

STAND, SIT, LIE = 0, 1, 2


def head_offset_m(pose: np.ndarray) -> np.ndarray:
    """How far ahead of the body point the head sits, in (scaled) metres, by pose."""
    return np.select([pose == LIE, pose == SIT], [0.82, 0.02], 0.026)


@dataclass
class Crowd:
    """Every person of one sequence (arrays of length N; ``sway`` is (F, N, 2))."""

    pos0: np.ndarray
    vel: np.ndarray
    sway: np.ndarray
    heading: np.ndarray
    moving: np.ndarray
    shoulder: np.ndarray  # pixels
    depth: np.ndarray  # pixels
    head: np.ndarray  # head diameter, pixels
    height_m: np.ndarray
    top: np.ndarray
    legs: np.ndarray
    hair: np.ndarray
    bag: np.ndarray
    phase: np.ndarray
    skin: np.ndarray | None = None
    arm_colour: np.ndarray | None = None
    brim: np.ndarray | None = None  # NaN rows: no brim
    umbrella: np.ndarray | None = None  # NaN rows: no umbrella
    accessory: np.ndarray | None = None
    arms: np.ndarray | None = None
    backpack: np.ndarray | None = None
    has_stroller: np.ndarray | None = None
    pose: np.ndarray | None = None  # STAND, SIT or LIE
    model: str = "ellipse"  # the person model family (people.PERSON_MODELS)

    def __post_init__(self) -> None:
        n = len(self.pos0)
        nan3 = np.full((n, 3), np.nan)
        for name, default in (
            ("skin", np.full((n, 3), 200.0)),
            ("arm_colour", self.top),
            ("brim", nan3),
            ("umbrella", nan3),
            ("accessory", self.legs * 0.6),
            ("arms", np.zeros(n, bool)),
            ("backpack", np.zeros(n, bool)),
            ("has_stroller", np.zeros(n, bool)),
            ("pose", np.full(n, STAND, np.int64)),
        ):
            if getattr(self, name) is None:
                setattr(self, name, default)

    @property
    def has_umbrella(self) -> np.ndarray:
        """(N,) bool: whose head an umbrella hides (still labelled, at the head's centre)."""
        return ~np.isnan(self.umbrella[:, 0])

    @property
    def head_offset(self) -> np.ndarray:
        """(N,) how far ahead of the body point each head is drawn, in pixels."""
        return head_offset_m(self.pose) * self.shoulder / 0.45

    def __len__(self) -> int:
        return len(self.pos0)

    def positions(self, t: int) -> np.ndarray:
        """World positions (N, 2) of the body centres at frame ``t``."""
        return self.pos0 + self.vel * t + self.sway[t]

    def subset(self, keep: np.ndarray) -> Crowd:
        """The people ``keep`` (indices or a bool mask) of this crowd, in their order."""
        fields = {}
        for name, value in vars(self).items():
            if name == "sway":
                fields[name] = value[:, keep]
            elif isinstance(value, np.ndarray):
                fields[name] = value[keep]
            else:
                fields[name] = value
        return Crowd(**fields)

    @classmethod
    def empty(cls, n_frames: int) -> Crowd:
        """A crowd of nobody."""
        z1, z2, z3 = np.zeros(0), np.zeros((0, 2)), np.zeros((0, 3))
        looks = {"shoulder": z1, "depth": z1, "head": z1, "height_m": z1, "phase": z1}
        looks |= {"top": z3, "legs": z3, "hair": z3, "bag": z1.astype(bool)}
        return cls(z2, z2, np.zeros((n_frames, 0, 2)), z1, z1.astype(bool), **looks)
