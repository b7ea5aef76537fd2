"""Number models, chosen by name everywhere: ``r200`` (default), ``swiftshader``, ``float32``, ``ideal``.

Derive a custom model from one with :func:`dataclasses.replace`, e.g.
``replace(get_model("r200"), name="r200-trunc", rounding="trunc")``, and pass it wherever a
profile name is accepted. Without a name of its own, a derived model names what differs:
``replace(get_model("r200"), rounding="trunc").name == "r200(rounding=trunc)"``.
"""

from __future__ import annotations

from ps14.diagnostics import PS14Error
from ps14.models.base import NumberModel
from ps14.models.fixed import R200
from ps14.models.float import FLOAT32, IDEAL, FloatModel
from ps14.models.swiftshader import SwiftShader

MODELS: dict[str, NumberModel] = {
    "r200": R200(),
    "swiftshader": SwiftShader(),
    "float32": FLOAT32,
    "ideal": IDEAL,
}
DEFAULT_MODEL = "r200"
FIXED_MODELS = tuple(name for name, m in MODELS.items() if m.kind == "fixed")


def get_model(profile: str | NumberModel) -> NumberModel:
    """A model by name (or the model itself); unknown names list the valid ones."""
    if isinstance(profile, NumberModel):
        return profile
    try:
        return MODELS[profile]
    except KeyError:
        raise PS14Error(f"unknown number model {profile!r}; choose one of {', '.join(MODELS)}") from None


__all__ = ["MODELS", "DEFAULT_MODEL", "FIXED_MODELS", "NumberModel", "R200", "SwiftShader", "FloatModel",
           "get_model"]
