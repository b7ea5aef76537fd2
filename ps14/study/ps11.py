"""The chapter in ps.1.1 form: EMBM with texm3x3vspec and the diffuse cube with texm3x3tex.

ps.1.1 has four texture registers: the normal map and the three matrix rows fill them, so the
chapter's single ps.1.4 pass (reflection, diffuse and base map) becomes two ps.1.1 passes, each one
texm3x3 sequence on the normal: ``texm3x3tex`` reads the diffuse cube at the world normal N,
``texm3x3vspec`` the reflection cube at the reflection of the eye vector, which ps.1.1 takes from
the rows' fourth components (so the rows carry it: :func:`ps11_inputs`). The base map has no
stage left; the comparison is of the two cube terms alone, against the same terms of the ps.1.4
listing rendered with a white base map (base 1, gloss 1), and both against the float64 truth.

What differs between the forms is the arithmetic before the reads: ps.1.4 computes the reflection
with dp3/mul/mad on texcrd'ed rows (2 N (N.E) - E (N.N), unnormalised), ps.1.1 with the
texm3x3vspec reflection 2 N (N.E) / (N.N) - E, each in the model's numbers (docs/reference.md,
"ps.1.1, ps.1.2 and ps.1.3: how they run").
"""

from __future__ import annotations

from dataclasses import asdict
from typing import Any

import numpy as np

from ps14.cubemaps import reflection_from_lights
from ps14.machine import run
from ps14.program import plan
from ps14.study.common import F64, chapter_plan, cube_texture, error_stats, lights_diffuse, make_setup
from ps14.textures.texture import texture_2d

#: The diffuse pass: the diffuse cube at the world normal.
PS11_DIFFUSE = """ps.1.1
; Stages: 0 = normal map (2D), 3 = diffuse cube map (cube)
tex t0                      ; normal
texm3x3pad t1, t0_bx2       ; rows of the tangent-to-world matrix
texm3x3pad t2, t0_bx2
texm3x3tex t3, t0_bx2       ; diffuse light at N
mov r0, t3
"""

#: The specular pass: the reflection cube at the eye vector reflected about the world normal.
PS11_SPECULAR = """ps.1.1
; Stages: 0 = normal map (2D), 3 = reflection cube map (cube)
tex t0
texm3x3pad t1, t0_bx2
texm3x3pad t2, t0_bx2
texm3x3vspec t3, t0_bx2     ; eye vector in the rows' w
mov r0, t3
"""


def ps11_inputs(inputs: Any) -> dict[str, F64]:
    """The chapter scene's registers for the ps.1.1 form: rows t1-t3 with the eye vector t4 in their w."""
    out = {k: np.array(inputs[k], dtype=np.float64) for k in ("t0", "t1", "t2", "t3")}
    eye = np.asarray(inputs["t4"], dtype=np.float64)
    for row in range(3):
        out[f"t{row + 1}"][..., 3] = eye[..., row]
    return out


def ps11_form(frame: int = 64, size: int = 32, models: tuple[str, ...] = ("r200", "float32")) -> list[dict[str, Any]]:
    """Error of the diffuse and reflection terms, ps.1.4 listing and ps.1.1 form, per model.

    Returns rows ``{model, form, term, mean, p99, max, pixels}`` (8-bit steps of the float output
    against ``clip(truth.diffuse)`` and ``clip(truth.specular)`` over the object).
    """
    setup = make_setup("lights", frame)
    sc, truth = setup.scene, setup.truth
    refl = cube_texture(reflection_from_lights(sc.lights, size, sc.exponent, sc.reflection_ambient, "hardware",
                                               sc.center), "linear")
    diff = cube_texture(lights_diffuse("hardware", sc.lights, sc.ambient, size, sc.center), "linear")
    black = cube_texture(np.zeros((6, 1, 1, 3), dtype=np.uint8), "linear")
    white = texture_2d(np.full((2, 2, 4), 255, dtype=np.uint8), filter="linear")
    normal = setup.textures[0]
    chapter = chapter_plan()
    ps11_in = ps11_inputs(setup.inputs)
    truths = {"diffuse": np.clip(truth.diffuse, 0.0, 1.0), "specular": np.clip(truth.specular, 0.0, 1.0)}
    rows: list[dict[str, Any]] = []
    for model in models:
        outs = {
            ("ps.1.4 chapter", "diffuse"): run(chapter, setup.inputs, textures={0: normal, 2: black, 3: white,
                                                                                  4: diff}, profile=model).color,
            ("ps.1.4 chapter", "specular"): run(chapter, setup.inputs, textures={0: normal, 2: refl, 3: white,
                                                                                   4: black}, profile=model).color,
            ("ps.1.1 two passes", "diffuse"): run(plan(PS11_DIFFUSE), ps11_in, textures={0: normal, 3: diff},
                                                  profile=model).color,
            ("ps.1.1 two passes", "specular"): run(plan(PS11_SPECULAR), ps11_in, textures={0: normal, 3: refl},
                                                   profile=model).color,
        }
        for (form, term), color in outs.items():
            st = error_stats(color, truths[term], truth.mask)
            rows.append({"model": model, "form": form, "term": term, **asdict(st)})
    return rows


__all__ = ["PS11_DIFFUSE", "PS11_SPECULAR", "ps11_form", "ps11_inputs"]
