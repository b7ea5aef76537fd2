"""Where a command's shader comes from: ``-D``/``-U``/``-I`` for the preprocessor, and the
``--technique``/``--pass`` of an effect file (``.fx``). Shared by ``check``, ``asm``, ``run`` and
``trace``."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Any

from ps14.diagnostics import InputError


class _MacroAction(argparse.Action):
    """``-D NAME[=VALUE]`` and ``-U NAME`` into one ordered list, as a C compiler applies them."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        items = list(getattr(namespace, "macros", None) or [])
        items.append((self.const, str(values)))
        namespace.macros = items


def add_source_options(p: argparse.ArgumentParser, effects: bool = True) -> None:
    """``-D``, ``-U``, ``-I`` and (with ``effects``) ``--technique``/``--pass``."""
    g = p.add_argument_group("preprocessor and effect files")
    g.add_argument("-D", action=_MacroAction, const="D", dest="macros", metavar="NAME[=VALUE]",
                   help="define a macro for the preprocessor (NAME alone is 1); repeatable")
    g.add_argument("-U", action=_MacroAction, const="U", dest="macros", metavar="NAME",
                   help="undefine a macro defined before it on the command line; repeatable")
    g.add_argument("-I", action="append", dest="include_dirs", metavar="DIR", default=None,
                   help="a folder #include searches (after the including file's folder); repeatable")
    if effects:
        g.add_argument("--technique", metavar="NAME", help="the technique of a .fx effect (default the first)")
        g.add_argument("--pass", dest="pass_name", metavar="NAME",
                       help="the pass of that technique (default the first)")


def defines_of(args: argparse.Namespace) -> dict[str, str]:
    """The ``-D``/``-U`` options in order -> ``{name: value}``."""
    from ps14.preprocess import parse_define

    out: dict[str, str] = {}
    for kind, item in getattr(args, "macros", None) or ():
        if kind == "U":
            out.pop(item.strip(), None)
            continue
        try:
            name, value = parse_define(item)
        except ValueError as err:
            raise InputError(str(err)) from None
        out[name] = value
    return out


@dataclass(frozen=True)
class Loaded:
    """A command's shader, and the effect pass it came from (``None`` for a plain file)."""

    shader: Any
    effect_pass: Any = None


def is_effect(path: str) -> bool:
    return path.lower().endswith(".fx")


def load_effect_of(args: argparse.Namespace, path: str) -> Any:
    from ps14.effects import load_effect

    return load_effect(path, defines=defines_of(args), include_dirs=args.include_dirs or ())


def load_source(args: argparse.Namespace, path: str, validate: bool = True) -> Loaded:
    """The shader of ``path``: a listing (preprocessed with ``-D``/``-I``), bytecode, or the pixel
    shader of the chosen pass of an effect; ``--technique``/``--pass`` on another file is an error."""
    from ps14.shader import load_shader

    technique, pass_name = getattr(args, "technique", None), getattr(args, "pass_name", None)
    if is_effect(path):
        chosen = load_effect_of(args, path).select(technique, pass_name)
        return Loaded(chosen.require_shader(validate), chosen)
    if technique or pass_name:
        raise InputError(f"{path}: --technique and --pass select a pass of a .fx effect file")
    return Loaded(load_shader(path, validate, defines=defines_of(args), include_dirs=args.include_dirs or ()))


def pass_note(loaded: Loaded, path: str) -> str | None:
    """The line saying which pass runs and what of its states ps14 applies (None for plain files)."""
    p = loaded.effect_pass
    if p is None:
        return None
    return f"{path}: pass {p.name}: {p.summary()}"


def merge_samplers(loaded: Loaded, cli: dict[int, str]) -> dict[int, str]:
    """The pass's sampler settings with the command line's ``--sampler`` after them (which win)."""
    out = dict(loaded.effect_pass.samplers) if loaded.effect_pass is not None else {}
    for stage, text in cli.items():
        out[stage] = f"{out[stage]},{text}" if stage in out else text
    return out


def merge_constants(loaded: Loaded, cli: dict[str, tuple[float, ...]]) -> dict[str, tuple[float, ...]]:
    """The pass's constants (register-bound parameters, PixelShaderConstant states), ``--const`` winning."""
    out = dict(loaded.effect_pass.constants) if loaded.effect_pass is not None else {}
    out.update(cli)
    return out


def merge_bump(loaded: Loaded, cli: dict[int, tuple[float, ...]]) -> dict[int, tuple[float, ...]]:
    """The pass's D3DTSS_BUMPENV* states by stage with ``--bump`` winning: the entries a flag gives
    (four: the matrix; six: and the luminance scale and offset) replace the pass's, the rest stay."""
    out = dict(loaded.effect_pass.bump) if loaded.effect_pass is not None else {}
    for stage, vec in cli.items():
        out[stage] = tuple(vec) + out[stage][len(vec):] if stage in out else vec
    return out


def merge_projected(loaded: Loaded, cli: dict[int, int | str]) -> dict[int, int | str]:
    """The stages the pass's TextureTransformFlags project, with ``--projected`` winning per stage."""
    out: dict[int, int | str] = {}
    if loaded.effect_pass is not None:
        out = {k: v for k, v in loaded.effect_pass.projected.items() if v is not None}
    out.update(cli)
    return out


__all__ = ["Loaded", "add_source_options", "defines_of", "is_effect", "load_effect_of", "load_source",
           "merge_bump", "merge_constants", "merge_projected", "merge_samplers", "pass_note"]
