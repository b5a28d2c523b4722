"""Person models: how a person seen from a nadir drone is drawn, one family per sequence.

A person is a torso (shoulders ~0.4..0.5 m across, ~0.25 m deep) with a head on top, and, by
pose and chance, arms, legs (walking, sitting), a bag, a backpack, a stroller pushed ahead, a hat
brim or an umbrella. Families differ in the drawing primitives and proportions:

- ``ellipse``: flat ellipse torso, disc head (the previous generator's model, with arms,
  backpacks, strollers, sitting and lying people added);
- ``blocky``: rectangular torso and limbs, for renderers that draw people as boxes;
- ``shaded``: ellipse torso with a dark rim and a sun-lit side, heads with a highlight;
- ``capsule`` (held out by default): shoulders as two discs joined by a waist disc, thin arms.

Labels: the head point is the head disc's centre, on the 1/16 px drawing grid. Under an umbrella
the head is hidden, but the person is labelled where the head is (at the umbrella's centre), as
an annotator marks a person under an umbrella. Heads are drawn after every body, so a labelled
head is never covered by another person's body (from above, heads are a crowd's highest points).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dotloc.data.synthetic import drawing as D
from dotloc.data.synthetic.crowd_record import LIE, SIT, STAND, Crowd, head_offset_m


@dataclass(frozen=True)
class PersonModel:
    """Drawing primitive, proportions and the mix of poses and accessories of one family."""

    shape: str  # ellipse | box | capsule
    shoulder_m: float
    depth_ratio: tuple[float, float]
    head_scale: tuple[float, float]
    arms_p: float
    shading: float  # 0: flat; > 0 lit side brighter and dark rim by this much
    sit_p: float
    lie_p: float
    bag_p: float
    backpack_p: float
    stroller_p: float


PERSON_MODELS: dict[str, PersonModel] = {
    "ellipse": PersonModel(
        "ellipse", 0.45, (0.52, 0.62), (0.95, 1.05), 0.3, 0.0, 0.06, 0.02, 0.12, 0.12, 0.015
    ),
    "blocky": PersonModel(
        "box", 0.42, (0.5, 0.65), (0.9, 1.1), 0.6, 0.0, 0.08, 0.02, 0.1, 0.15, 0.02
    ),
    "shaded": PersonModel(
        "ellipse", 0.46, (0.5, 0.6), (0.95, 1.1), 0.5, 0.22, 0.06, 0.03, 0.12, 0.15, 0.02
    ),
    "capsule": PersonModel(
        "capsule", 0.44, (0.5, 0.62), (0.9, 1.08), 0.55, 0.12, 0.07, 0.03, 0.12, 0.12, 0.02
    ),
}


def _c(rgb) -> tuple[int, int, int]:
    return D.colour_tuple(rgb)


def draw_shadows(
    shadow: np.ndarray,
    body: np.ndarray,
    crowd: Crowd,
    index: np.ndarray,
    shadow_step: np.ndarray,
    heading: np.ndarray | None = None,
) -> None:
    """Draw the shadows of people ``index`` (bodies ``body``, view pixels) into a uint8 mask.

    ``shadow_step`` is where the shadow of a point one metre up lands, relative to it (view pixels);
    ``heading`` (view radians, per drawn person) orients lying people's shadows.
    """
    if heading is None:
        heading = crowd.heading[index]
    for k, i in enumerate(index):
        pose = crowd.pose[i]
        height = crowd.height_m[i] * (1.0, 0.72, 0.15)[pose]
        length = shadow_step * height
        reach = float(np.hypot(*length))
        angle = math.atan2(length[1], length[0])
        unit = crowd.shoulder[i] / 0.45
        if pose == LIE:
            fwd = np.array([math.cos(heading[k]), math.sin(heading[k])])
            D.ellipse(
                shadow,
                body[k] + length + fwd * 0.2 * unit,
                (0.9 * unit, 0.22 * unit),
                heading[k],
                255,
            )
            continue
        D.ellipse(
            shadow,
            body[k] + 0.5 * length,
            (reach / 2 + crowd.depth[i] / 2, crowd.shoulder[i] * 0.38),
            angle,
            255,
        )
        D.circle(shadow, body[k] + length * 0.96, crowd.head[i] / 2, 255)
        if crowd.has_umbrella[i]:
            D.circle(shadow, body[k] + length * 1.05, 0.5 * unit, 255)


def _torso(layer, model: PersonModel, centre, shoulder, depth, axis, colour, light) -> None:
    """The torso; ``axis`` is the shoulder line's direction (radians)."""
    a = np.array([math.cos(axis), math.sin(axis)])
    if model.shading > 0:  # a dark rim
        rim = colour * (1 - model.shading * 1.5)
        if model.shape == "capsule":
            for s in (-1, 1):
                D.circle(layer, centre + a * s * shoulder * 0.27, depth / 2 + 0.5, _c(rim))
        else:
            D.ellipse(layer, centre, (shoulder / 2 + 0.5, depth / 2 + 0.5), axis, _c(rim))
    if model.shape == "box":
        D.polygon(layer, D.rectangle(centre, shoulder, depth, axis), _c(colour))
    elif model.shape == "capsule":
        for s in (-1, 1):
            D.circle(layer, centre + a * s * shoulder * 0.27, depth / 2, _c(colour))
        D.circle(layer, centre, depth * 0.45, _c(colour * 0.96))
    else:
        D.ellipse(layer, centre, (shoulder / 2, depth / 2), axis, _c(colour))
    if model.shading > 0:  # the sun-lit side
        D.ellipse(
            layer,
            centre + light * depth * 0.18,
            (shoulder * 0.35, depth * 0.25),
            axis,
            _c(colour * (1 + model.shading)),
        )


def draw_people(
    layer: np.ndarray,
    head_mask: np.ndarray | None,
    body: np.ndarray,
    heads: np.ndarray,
    heading: np.ndarray,
    crowd: Crowd,
    index: np.ndarray,
    t: int,
    light_dir: np.ndarray | None = None,
) -> None:
    """Draw people ``index`` of ``crowd``: strollers, legs, bags, arms, bodies, heads, umbrellas.

    ``body``, ``heads`` (M, 2) and ``heading`` (M,) are in view pixels / radians; ``head_mask``
    (uint8) receives the head discs when given; ``light_dir`` is the unit vector towards the
    sun in the view (for shaded models).
    """
    model = PERSON_MODELS[crowd.model]
    light = np.array([0.0, -1.0]) if light_dir is None else np.asarray(light_dir, np.float64)
    fwd = np.stack([np.cos(heading), np.sin(heading)], 1)
    side = np.stack([-fwd[:, 1], fwd[:, 0]], 1)
    thin = 0.9 if model.shape == "capsule" else 1.0
    for k, i in enumerate(index):  # what lies below the torso
        unit = crowd.shoulder[i] / 0.45
        pose = crowd.pose[i]
        legs = _c(crowd.legs[i])
        if crowd.has_stroller[i]:
            p = body[k] + fwd[k] * 0.75 * unit
            D.polygon(
                layer, D.rectangle(p, 0.8 * unit, 0.5 * unit, heading[k]), _c(crowd.accessory[i])
            )
            D.polygon(
                layer,
                D.rectangle(p + fwd[k] * 0.2 * unit, 0.35 * unit, 0.48 * unit, heading[k]),
                _c(crowd.accessory[i] * 0.6),
            )
        if pose == LIE:
            D.ellipse(
                layer, body[k] - fwd[k] * 0.4 * unit, (0.44 * unit, 0.15 * unit), heading[k], legs
            )
        elif pose == SIT:
            for sign in (1, -1):
                D.ellipse(
                    layer,
                    body[k] + fwd[k] * 0.3 * unit + side[k] * sign * 0.1 * unit,
                    (0.22 * unit, 0.07 * unit),
                    heading[k],
                    legs,
                )
        elif crowd.moving[i]:
            swing = math.sin(crowd.phase[i] + math.pi * t) * 0.22 * unit
            for sign in (1, -1):
                p = body[k] + fwd[k] * swing * sign + side[k] * sign * 0.09 * unit
                if model.shape == "box":
                    D.polygon(layer, D.rectangle(p, 0.22 * unit, 0.11 * unit, heading[k]), legs)
                else:
                    D.ellipse(layer, p, (0.11 * unit, 0.06 * unit), heading[k], legs)
        if crowd.bag[i] and pose != LIE:
            D.ellipse(
                layer,
                body[k] + side[k] * crowd.shoulder[i] * 0.55,
                (0.16 * unit, 0.08 * unit),
                heading[k],
                _c(crowd.accessory[i] * 0.8),
            )
        if crowd.arms[i] and pose != LIE:
            swing = math.sin(crowd.phase[i] + math.pi * t) * 0.12 * unit if crowd.moving[i] else 0
            forward = 0.12 * unit if pose == SIT else 0.03 * unit
            for sign in (1, -1):
                p = (
                    body[k]
                    + side[k] * sign * crowd.shoulder[i] * 0.46
                    + fwd[k] * (forward - swing * sign)
                )
                if model.shape == "box":
                    D.polygon(
                        layer,
                        D.rectangle(p, 0.26 * unit, 0.09 * unit, heading[k]),
                        _c(crowd.arm_colour[i]),
                    )
                else:
                    D.ellipse(
                        layer,
                        p,
                        (0.14 * unit, 0.05 * unit * thin),
                        heading[k],
                        _c(crowd.arm_colour[i]),
                    )
    for k, i in enumerate(index):  # torsos
        unit = crowd.shoulder[i] / 0.45
        centre = body[k] + fwd[k] * 0.45 * unit if crowd.pose[i] == LIE else body[k]
        depth = crowd.depth[i] * (1.3 if crowd.pose[i] == LIE else 1.0)
        _torso(
            layer,
            model,
            centre,
            crowd.shoulder[i],
            depth,
            heading[k] + math.pi / 2,
            crowd.top[i],
            light,
        )
        if crowd.backpack[i] and crowd.pose[i] != LIE:
            D.polygon(
                layer,
                D.rectangle(
                    body[k] - fwd[k] * crowd.depth[i] * 0.42, 0.16 * unit, 0.3 * unit, heading[k]
                ),
                _c(crowd.accessory[i]),
            )
    for k, i in enumerate(index):  # heads
        r = crowd.head[i] / 2
        hair = crowd.hair[i]
        if not np.isnan(crowd.brim[i, 0]):
            D.circle(layer, heads[k], r * 1.6, _c(crowd.brim[i]))
        if model.shading > 0:
            D.circle(layer, heads[k], r + 0.4, _c(hair * (1 - model.shading * 1.5)))
        D.circle(layer, heads[k], r, _c(hair))
        if model.shading > 0:
            D.circle(
                layer,
                heads[k] + light * r * 0.45,
                r * 0.35,
                _c(hair * (1 + 1.5 * model.shading) + 12),
            )
        if head_mask is not None:
            D.circle(head_mask, heads[k], r, 1, aa=False)
    for k, i in enumerate(index):  # umbrellas, above everything
        if crowd.has_umbrella[i]:
            unit = crowd.shoulder[i] / 0.45
            colour = crowd.umbrella[i]
            D.circle(layer, heads[k], 0.5 * unit, _c(colour))
            for j in range(4):
                a = heading[k] + j * math.pi / 4
                d = np.array([math.cos(a), math.sin(a)]) * 0.5 * unit
                D.line(layer, heads[k] - d, heads[k] + d, max(0.03 * unit, 0.5), _c(colour * 0.75))


__all__ = [
    "LIE",
    "PERSON_MODELS",
    "SIT",
    "STAND",
    "PersonModel",
    "draw_people",
    "draw_shadows",
    "head_offset_m",
]
