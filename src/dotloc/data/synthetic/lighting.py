"""Lighting families: sun elevation, shadow strength and softness, and the light's colour.

A world draws its sun direction and elevation, shadow strength and softness from its sequence's
lighting family (:data:`LIGHTING`); the frame's white balance is multiplied by the tint.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Lighting:
    """A lighting family: ranges of sun elevation (deg), shadow strength and softness (m), tint."""

    elevation_deg: tuple[float, float]
    strength: tuple[float, float]
    softness_m: tuple[float, float]
    tint: tuple[float, float, float]  # multiplies the frame's white balance (light colour)


#: lighting families: high sun, low sun (long shadows, warm), overcast (faint soft shadows),
#: hazy (held out by default: medium, soft shadows, cool light)
LIGHTING: dict[str, Lighting] = {
    "midday": Lighting((45, 75), (0.35, 0.6), (0.02, 0.05), (1.0, 1.0, 1.0)),
    "low_sun": Lighting((10, 28), (0.4, 0.65), (0.03, 0.08), (1.08, 1.0, 0.86)),
    "overcast": Lighting((30, 70), (0.05, 0.2), (0.15, 0.4), (0.97, 1.0, 1.04)),
    "hazy": Lighting((22, 45), (0.2, 0.35), (0.08, 0.16), (0.95, 1.0, 1.08)),
}
