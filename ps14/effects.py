"""D3D9 effect files (``.fx``): techniques, passes, their ``asm { }`` pixel shaders and states.

An effect file is preprocessed as a whole (its own ``#define`` s and ``-D``), then scanned for what
ps14 runs: ``technique NAME { pass NAME { State = value; ... } }`` blocks, ``PixelShader = asm
{ ... }`` (or a top-level ``PixelShader NAME = asm { ... };`` that a pass names), sampler states
(``MinFilter[0] = Linear;``, ``Sampler[0] = (name);`` of a ``sampler_state { }``), the texture stage
states ps.1.1-1.3 read (``BumpEnvMat00[1] = 0.5;`` ... ``BumpEnvLOffset[n]``, ``TextureTransformFlags[0]
= Count4 | Projected;``), and parameters bound to constant registers (``float4 tint : register(c1) =
{1, 0, 0, 1};``). HLSL functions and any other
declarations are skipped by brace matching that respects strings; comments are gone after
preprocessing. ``compile ps_1_4 fn()`` passes and vertex shaders are listed, not run.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from ps14.diagnostics import Diagnostic, InputError, ShaderError, read_bytes
from ps14.preprocess import Defines, LineOrigin, SourceMap, preprocess

if TYPE_CHECKING:
    from ps14.shader import Shader

#: D3D9 sampler-state names (``D3DSAMP_*`` without the prefix, as effects write them) -> the key of
#: :meth:`ps14.textures.SamplerState.parse`.
SAMPLER_KEYS = {
    "minfilter": "min", "magfilter": "mag", "mipfilter": "mip", "addressu": "u", "addressv": "v",
    "addressw": "w", "mipmaplodbias": "lodbias", "maxmiplevel": "maxmip",
}
#: D3DTSS_BUMPENV* stage states (without the prefix, lower case) -> their entry of a stage's bump state
#: ``(M00, M01, M10, M11, LSCALE, LOFFSET)``, as ``ps14.run(bump=)`` and ``ps14 run --bump`` take it.
BUMP_KEYS = {"bumpenvmat00": 0, "bumpenvmat01": 1, "bumpenvmat10": 2, "bumpenvmat11": 3,
             "bumpenvlscale": 4, "bumpenvloffset": 5}
#: D3DTTFF_* names (without the prefix, lower case) -> their bits (d3d9types.h: D3DTTFF_DISABLE 0,
#: COUNT1-4 1-4, PROJECTED 256).
TRANSFORM_FLAGS = {"disable": 0, "count1": 1, "count2": 2, "count3": 3, "count4": 4, "projected": 256}
_PROJECTED = 256
#: D3D's word of the flag alone with an invalid count, which Wine's projected_textures_test runs as
#: D3DTTFF_PROJECTED without a count (:func:`ps14.lowering.resolve_projection`).
_ALL_BITS = 0xFFFFFFFF
#: D3DTEXF_* / D3DTADDRESS_* names -> ps14's values.
_VALUES = {"none": "none", "point": "point", "linear": "linear", "wrap": "wrap", "mirror": "mirror",
           "clamp": "clamp", "border": "border", "mirroronce": "mirroronce"}


@dataclass(frozen=True)
class EffectShader:
    """A shader a pass sets.

    Attributes
    ----------
    kind: ``"pixel"`` or ``"vertex"``.
    form: ``"asm"`` (an ``asm { }`` block ps14 assembles), ``"compile"`` (HLSL ``compile ps_1_4
        fn()``, not run) or ``"other"`` (``NULL`` or an expression ps14 does not read).
    text: the block's listing (``asm``), or the value as written.
    line: where it starts in the effect file.
    """

    kind: str
    form: str
    text: str
    line: int
    source_map: SourceMap | None = field(default=None, compare=False, repr=False)

    def assemble(self, validate: bool = True) -> Shader:
        """The block as a :class:`~ps14.Shader`; diagnostics point into the effect file."""
        from ps14.shader import assemble_preprocessed

        if self.form != "asm" or self.source_map is None:
            raise ShaderError(Diagnostic("E300", f"this {self.kind} shader is {self.form} ({self.text}); ps14 runs "
                                         "only asm { } blocks"))
        return assemble_preprocessed(self.source_map, validate)


@dataclass(frozen=True)
class State:
    """``name[index] = value;`` as written in a pass (``index`` -1 when there is none)."""

    name: str
    index: int
    value: str
    line: int


@dataclass(frozen=True)
class EffectPass:
    """One pass: its shaders, its states, and what of them ps14 applies."""

    name: str
    line: int
    pixel_shader: EffectShader | None
    vertex_shader: EffectShader | None
    states: tuple[State, ...]
    samplers: dict[int, str] = field(default_factory=dict, compare=False)
    constants: dict[str, tuple[float, ...]] = field(default_factory=dict, compare=False)
    not_applied: tuple[str, ...] = ()
    #: ``{stage: (M00, M01, M10, M11, LSCALE, LOFFSET)}`` of the stages whose D3DTSS_BUMPENV* states
    #: the pass sets; an entry it does not set is D3D's default 0 (as ``--bump`` absent).
    bump: dict[int, tuple[float, ...]] = field(default_factory=dict, compare=False)
    #: ``{stage: 3 | 4 | "last" | None}`` from TextureTransformFlags: the ``projected=`` count of a
    #: stage with D3DTTFF_PROJECTED (``"last"`` without a count), ``None`` for flags without it.
    projected: dict[int, int | str | None] = field(default_factory=dict, compare=False)

    def require_shader(self, validate: bool = True) -> Shader:
        """The pass's pixel shader, assembled; a clear error when it has none ps14 can run."""
        if self.pixel_shader is None:
            raise ShaderError(Diagnostic("E301", f"pass {self.name} sets no PixelShader"))
        return self.pixel_shader.assemble(validate)

    def summary(self) -> str:
        """One line: what the pass's states set that ps14 applies, and what it does not."""
        parts = []
        if self.samplers:
            parts.append("samplers " + "; ".join(f"{k}={v}" for k, v in sorted(self.samplers.items())))
        if self.constants:
            parts.append("constants " + ", ".join(sorted(self.constants)))
        if self.bump:
            parts.append("bump " + "; ".join(f"{k}=" + ",".join(f"{v:g}" for v in m)
                                             for k, m in sorted(self.bump.items())))
        if self.projected:
            parts.append("projected " + "; ".join(f"{k}={'off' if v is None else v}"
                                                  for k, v in sorted(self.projected.items())))
        applied = ("applies " + ", ".join(parts)) if parts else "applies no states"
        if self.not_applied:
            return f"{applied}; not applied: {', '.join(self.not_applied)}"
        return applied


@dataclass(frozen=True)
class Technique:
    name: str
    line: int
    passes: tuple[EffectPass, ...]


@dataclass(frozen=True)
class Parameter:
    """A top-level parameter: ``type name [: register(cN)] [= value];``."""

    type: str
    name: str
    register: str | None
    values: tuple[float, ...] | None
    line: int


@dataclass(frozen=True)
class Effect:
    """A parsed effect file."""

    filename: str
    techniques: tuple[Technique, ...]
    parameters: tuple[Parameter, ...]

    def select(self, technique: str | None = None, pass_name: str | None = None) -> EffectPass:
        """A pass by technique and pass name (default the first of each)."""
        if not self.techniques:
            raise InputError(f"{self.filename}: the effect has no technique")
        if technique is None:
            tech = self.techniques[0]
        else:
            found = [t for t in self.techniques if t.name == technique]
            if not found:
                raise InputError(f"{self.filename}: no technique {technique!r}; it has "
                                 f"{', '.join(t.name for t in self.techniques)}")
            tech = found[0]
        if not tech.passes:
            raise InputError(f"{self.filename}: technique {tech.name} has no pass")
        if pass_name is None:
            return tech.passes[0]
        match = [p for p in tech.passes if p.name == pass_name]
        if not match:
            raise InputError(f"{self.filename}: technique {tech.name} has no pass {pass_name!r}; it has "
                             f"{', '.join(p.name for p in tech.passes)}")
        return match[0]


# -- scanning ---------------------------------------------------------------------------------------

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_REGISTER = re.compile(r":\s*register\s*\(\s*([cC][0-9]+)\s*\)")
_NUMBER = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?[fFhH]?")


class _Scanner:
    """Positions, brace matching and statements over preprocessed effect text."""

    def __init__(self, text: str, sm: SourceMap, filename: str):
        self.text = text
        self.sm = sm
        self.filename = filename
        self.starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def line_col(self, off: int) -> tuple[int, int]:
        import bisect

        n = bisect.bisect_right(self.starts, off)
        return n, off - self.starts[n - 1] + 1

    def orig_line(self, off: int) -> int:
        n, col = self.line_col(off)
        if 0 < n <= len(self.sm.lines):
            return self.sm.lines[n - 1].line
        return n

    def error(self, off: int, message: str) -> ShaderError:
        n, col = self.line_col(off)
        d = Diagnostic("E302", message, n, col, col + 1, self.text.split("\n")[n - 1] if n <= len(self.starts) else "",
                       self.sm.filename)
        return ShaderError(self.sm.remap([d]))

    def skip_string(self, i: int) -> int:
        quote = self.text[i]
        i += 1
        while i < len(self.text) and self.text[i] != quote:
            i += 2 if self.text[i] == "\\" else 1
        return i + 1

    def match(self, i: int, open_: str = "{", close: str = "}") -> int:
        """Index just after the bracket that closes the one at ``i``."""
        opened = i
        depth = 0
        while i < len(self.text):
            c = self.text[i]
            if c in "\"'":
                i = self.skip_string(i)
                continue
            if c == open_:
                depth += 1
            elif c == close:
                depth -= 1
                if depth == 0:
                    return i + 1
            i += 1
        raise self.error(opened, f"'{open_}' without its closing '{close}'")

    def statement_end(self, i: int, stop: str = ";") -> int:
        """Index of the ``;`` that ends the statement from ``i`` (braces and strings skipped)."""
        while i < len(self.text):
            c = self.text[i]
            if c in "\"'":
                i = self.skip_string(i)
                continue
            if c == "(":
                i = self.match(i, "(", ")")
                continue
            if c == "{":
                close = self.match(i)
                after = self.skip_ws(close)
                if after < len(self.text) and self.text[after] in ";,=:":
                    i = close
                    continue
                # A block not followed by ';' ends the statement (a function's body).
                return close - 1

            if c in stop or c == "}":
                return i
            i += 1
        return i

    def skip_ws(self, i: int) -> int:
        while i < len(self.text) and self.text[i].isspace():
            i += 1
        return i

    def annotations(self, i: int) -> int:
        """Skip an annotation block ``< ... >`` at ``i`` if there is one."""
        i = self.skip_ws(i)
        if i < len(self.text) and self.text[i] == "<":
            return self.skip_ws(self.match(i, "<", ">"))
        return i

    def asm_block(self, brace: int) -> tuple[str, SourceMap, int]:
        """The listing of the ``asm { ... }`` whose ``{`` is at ``brace``: lines of the text with
        everything outside the braces blanked, so columns stay those of the text, mapped to the file."""
        end = self.match(brace)
        first, _ = self.line_col(brace)
        last, _ = self.line_col(end - 1)
        lines = []
        for n in range(first, last + 1):
            a, b = self.starts[n - 1], (self.starts[n] - 1 if n < len(self.starts) else len(self.text))
            lo, hi = max(a, brace + 1), min(b, end - 1)
            lines.append(" " * (lo - a) + self.text[lo:hi] if lo <= hi else "")
        origins: list[LineOrigin] = list(self.sm.lines[first - 1:last])
        body = "\n".join(lines) + "\n"
        return body, SourceMap(body, tuple(origins), self.sm.filename), end


def load_effect(path: str | os.PathLike[str], defines: Defines | None = None,
                include_dirs: Sequence[str | os.PathLike[str]] = ()) -> Effect:
    """Read and parse an effect file.

    Raises
    ------
    InputError: unreadable file. ShaderError: preprocessor errors and malformed blocks, at their
        line in the file.
    """
    p = Path(path)
    data = read_bytes(p)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"{p}: not a UTF-8 effect file (byte {err.start})") from None
    return parse_effect(text, str(p), defines, include_dirs)


def parse_effect(text: str, filename: str = "<effect>", defines: Defines | None = None,
                 include_dirs: Sequence[str | os.PathLike[str]] = ()) -> Effect:
    """Parse effect text (see :func:`load_effect`)."""
    sm = preprocess(text, filename, defines, include_dirs, semicolon_comments=False)
    sc = _Scanner(sm.text, sm, filename)
    t = sm.text
    techniques: list[Technique] = []
    parameters: list[Parameter] = []
    shaders: dict[str, EffectShader] = {}
    sampler_states: dict[str, list[State]] = {}
    i = 0
    while True:
        i = sc.skip_ws(i)
        if i >= len(t):
            break
        m = _WORD.match(t, i)
        if m and m.group(0).lower() in ("technique", "technique9", "technique10", "technique11"):
            name_m = _WORD.match(t, sc.skip_ws(m.end()))
            name = name_m.group(0) if name_m else f"technique{len(techniques)}"
            j = sc.annotations(name_m.end() if name_m else m.end())
            if j >= len(t) or t[j] != "{":
                raise sc.error(j if j < len(t) else i, "a technique is written 'technique NAME { pass NAME { ... } }'")
            end = sc.match(j)
            techniques.append(Technique(name, sc.orig_line(i), tuple(_passes(sc, j + 1, end - 1, shaders,
                                                                              sampler_states, parameters))))
            i = end
            continue
        end = sc.statement_end(i)
        stmt = t[i:end]
        _declaration(sc, i, stmt, parameters, shaders, sampler_states)
        i = end + 1
    return Effect(filename, tuple(techniques), tuple(parameters))


def _declaration(sc: _Scanner, at: int, stmt: str, parameters: list[Parameter], shaders: dict[str, EffectShader],
                 sampler_states: dict[str, list[State]]) -> None:
    """A top-level statement: a parameter, a named shader, a sampler_state, or something skipped."""
    head = re.match(r"\s*(?:(?:static|uniform|const|shared|extern)\s+)*([A-Za-z_][A-Za-z0-9_]*)\s+"
                    r"([A-Za-z_][A-Za-z0-9_]*)", stmt)
    if not head:
        return
    typ, name = head.group(1), head.group(2)
    rest = stmt[head.end():]
    if typ.lower() in ("pixelshader", "vertexshader"):
        m = re.search(r"=\s*asm\s*\{", rest)
        kind = "pixel" if typ.lower() == "pixelshader" else "vertex"
        if m:
            brace = at + head.end() + m.end() - 1
            body, bsm, _ = sc.asm_block(brace)
            shaders[name] = EffectShader(kind, "asm", body, sc.orig_line(brace), bsm)
        else:
            shaders[name] = EffectShader(kind, "compile" if "compile" in rest else "other",
                                         rest.strip(" =\n\t"), sc.orig_line(at))
        return
    if typ.lower().startswith("sampler") and "sampler_state" in rest:
        brace = at + head.end() + rest.index("{")
        end = sc.match(brace)
        sampler_states[name] = _states(sc, brace + 1, end - 1)
        return
    if "(" in rest.split("=")[0] and "register" not in rest:
        return  # a function's declaration (its body was skipped as a brace block)
    reg = _REGISTER.search(rest)
    values = None
    if "=" in rest:
        init = rest.split("=", 1)[1]
        nums = _NUMBER.findall(init)
        if nums and re.fullmatch(r"[\s{}(),0-9.eE+\-fFhA-Za-z_]*", init):
            try:
                values = tuple(float(n.rstrip("fFhH")) for n in nums)
            except ValueError:
                values = None
    parameters.append(Parameter(typ, name, reg.group(1).lower() if reg else None, values, sc.orig_line(at)))


def _states(sc: _Scanner, start: int, end: int) -> list[State]:
    out = []
    i = start
    t = sc.text
    while i < end:
        i = sc.skip_ws(i)
        if i >= end:
            break
        stop = sc.statement_end(i)
        stmt = t[i:min(stop, end)]
        m = re.match(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[\s*([0-9]+)\s*\])?\s*=\s*(.*)\Z", stmt, re.S)
        if m:
            out.append(State(m.group(1), int(m.group(2)) if m.group(2) else -1, m.group(3).strip(), sc.orig_line(i)))
        i = stop + 1
    return out


def _passes(sc: _Scanner, start: int, end: int, shaders: dict[str, EffectShader],
            sampler_states: dict[str, list[State]], parameters: list[Parameter]) -> list[EffectPass]:
    t = sc.text
    out: list[EffectPass] = []
    i = start
    while True:
        i = sc.skip_ws(i)
        if i >= end:
            break
        m = _WORD.match(t, i)
        if not m or m.group(0).lower() != "pass":
            raise sc.error(i, "a technique holds 'pass NAME { ... }' blocks")
        name_m = _WORD.match(t, sc.skip_ws(m.end()))
        name = name_m.group(0) if name_m else f"p{len(out)}"
        j = sc.annotations(name_m.end() if name_m else m.end())
        if j >= len(t) or t[j] != "{":
            raise sc.error(j if j < len(t) else i, "a pass is written 'pass NAME { State = value; ... }'")
        close = sc.match(j)
        out.append(_pass(sc, name, sc.orig_line(i), j + 1, close - 1, shaders, sampler_states, parameters))
        i = close
    return out


def _pass(sc: _Scanner, name: str, line: int, start: int, end: int, shaders: dict[str, EffectShader],
          sampler_states: dict[str, list[State]], parameters: list[Parameter]) -> EffectPass:
    t = sc.text
    states: list[State] = []
    ps: EffectShader | None = None
    vs: EffectShader | None = None
    i = start
    while True:
        i = sc.skip_ws(i)
        if i >= end:
            break
        stop = min(sc.statement_end(i), end)
        stmt = t[i:stop]
        m = re.match(r"\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[\s*([0-9]+)\s*\])?\s*=\s*", stmt)
        if not m:
            raise sc.error(i, "a pass state is written 'Name = value;' or 'Name[stage] = value;'")
        key = m.group(1)
        value_at = i + m.end()
        value = t[value_at:stop].strip()
        if key.lower() in ("pixelshader", "vertexshader"):
            kind = "pixel" if key.lower() == "pixelshader" else "vertex"
            am = re.match(r"asm\s*\{", t[value_at:stop])
            if am:
                body, bsm, _ = sc.asm_block(value_at + am.end() - 1)
                shader = EffectShader(kind, "asm", body, sc.orig_line(value_at), bsm)
            elif re.match(r"compile\b", value):
                shader = EffectShader(kind, "compile", value, sc.orig_line(value_at))
            else:
                ref = value.strip("()<> \t\n")
                shader = shaders.get(ref) or EffectShader(kind, "other", value, sc.orig_line(value_at))
            if kind == "pixel":
                ps = shader
            else:
                vs = shader
        else:
            states.append(State(key, int(m.group(2)) if m.group(2) else -1, value, sc.orig_line(i)))
        i = stop + 1
    version = _VERSION.match(ps.text) if ps is not None and ps.form == "asm" else None
    samplers, constants, bump, projected, skipped = _apply(
        states, sampler_states, parameters, ps14_listing=version is not None and version.groups() == ("1", "4"))
    if vs is not None:
        skipped.append("VertexShader (ps14 runs pixel shaders)")
    return EffectPass(name, line, ps, vs, tuple(states), samplers, constants, tuple(skipped), bump, projected)


_VERSION = re.compile(r"\s*ps[._]([0-9])[._]([0-9])\b", re.I)


def _transform_flags(value: str) -> int | None:
    """A TextureTransformFlags value -> its D3DTTFF_* bits: names (any case, with or without the
    ``D3DTTFF_`` prefix) joined by ``|``, or one integer (decimal or 0x hex); None for anything else."""
    text = value.strip().strip("()").strip()
    if re.fullmatch(r"[0-9]+|0[xX][0-9a-fA-F]+", text):
        return int(text, 0)
    bits = 0
    for word in text.split("|"):
        name = word.strip().lower()
        name = name[len("d3dttff_"):] if name.startswith("d3dttff_") else name
        if name not in TRANSFORM_FLAGS:
            return None
        bits |= TRANSFORM_FLAGS[name]
    return bits


def _projection(bits: int) -> int | str | None:
    """D3DTTFF_* bits -> ``projected=``'s value: the count 3 or 4 with D3DTTFF_PROJECTED, ``"last"``
    for the flag alone or the all-bits word, None without the flag.

    Raises
    ------
    ValueError: D3DTTFF_PROJECTED with COUNT1 or COUNT2, or bits D3DTTFF does not define: no
        recorded ps.1.x result (Wine's projected_textures_test) says what they do.
    """
    if bits == _ALL_BITS:
        return "last"
    if bits & ~(_PROJECTED | 0xFF) or (bits & 0xFF) > 4:
        raise ValueError("bits D3DTTFF does not define")
    if not bits & _PROJECTED:
        return None
    count = bits & 0xFF
    if count == 0:
        return "last"
    if count in (3, 4):
        return count
    raise ValueError(f"PROJECTED with COUNT{count}: no recorded ps.1.x result")


def _stage_state(st: State, label: str, ps14_listing: bool, bump: dict[int, list[float]],
                 projected: dict[int, int | str | None]) -> str | None:
    """Apply one texture stage state that ps.1.1-1.3 read (stage 0-5): a D3DTSS_BUMPENV* entry of
    the stage's bump state (the entries a pass does not set stay D3D's default 0), or the projection
    of its D3DTSS_TEXTURETRANSFORMFLAGS. Returns None when applied, else how :attr:`EffectPass.not_applied`
    names it. A ps.1.4 listing ignores D3DTTFF_PROJECTED (it divides with texld's ``_dz``/``_dw``),
    so its pass names the flag as not applied."""
    stage = max(st.index, 0)
    if st.name.lower() in BUMP_KEYS:
        value = st.value.strip()
        if not _NUMBER.fullmatch(value):
            return label  # an expression ps14 does not evaluate
        bump.setdefault(stage, [0.0] * 6)[BUMP_KEYS[st.name.lower()]] = float(value.rstrip("fFhH"))
        return None
    bits = _transform_flags(st.value)
    if bits is None:
        return label
    try:
        count = _projection(bits)
    except ValueError as err:
        return f"{label} ({err})"
    if ps14_listing and count is not None:
        return f"{label} (a ps.1.4 listing ignores D3DTTFF_PROJECTED)"
    projected[stage] = count
    return None


def _apply(states: list[State], sampler_states: dict[str, list[State]], parameters: list[Parameter],
           ps14_listing: bool = False,
           ) -> tuple[dict[int, str], dict[str, tuple[float, ...]], dict[int, tuple[float, ...]],
                      dict[int, int | str | None], list[str]]:
    """What a pass sets that ps14 applies: sampler settings by stage (``SamplerState.parse`` text),
    constants (from ``PixelShaderConstant[F][n]`` states and register-bound parameters), the bump
    state and projection of each stage (:func:`_stage_state`; ``ps14_listing``: the pass's shader
    is ps.1.4); and the names of the states it does not apply."""
    settings: dict[int, list[str]] = {}
    constants: dict[str, tuple[float, ...]] = {}
    bump: dict[int, list[float]] = {}
    projected: dict[int, int | str | None] = {}
    skipped: list[str] = []

    def sampler(stage: int, st: State) -> None:
        key = SAMPLER_KEYS.get(st.name.lower())
        value = _VALUES.get(st.value.strip().lower())
        if key in ("lodbias", "maxmip"):
            value = st.value.strip().rstrip("fF")
            if not re.fullmatch(r"-?[0-9]+" if key == "maxmip" else r"-?(?:[0-9]+\.?[0-9]*|\.[0-9]+)", value):
                value = None  # an expression ps14 does not evaluate: named as not applied
        if key is None or value is None or not 0 <= stage <= 5:
            skipped.append(f"{st.name}[{stage}]" if st.index >= 0 else st.name)
            return
        settings.setdefault(stage, []).append(f"{key}:{value}")

    for p in parameters:
        if p.register and p.values and len(p.values) in (1, 4):
            vals = p.values * 4 if len(p.values) == 1 else p.values
            constants[p.register] = vals
    for st in states:
        low = st.name.lower()
        if low in SAMPLER_KEYS:
            sampler(max(st.index, 0), st)
        elif low == "sampler" and st.value.strip("()<> \t") in sampler_states:
            for inner in sampler_states[st.value.strip("()<> \t")]:
                if inner.name.lower() == "texture":
                    skipped.append(f"Sampler[{max(st.index, 0)}].Texture")
                    continue
                sampler(max(st.index, 0), State(inner.name, st.index, inner.value, inner.line))
        elif low in ("pixelshaderconstant", "pixelshaderconstantf", "pixelshaderconstant4"):
            nums = _NUMBER.findall(st.value)
            if len(nums) >= 4 and st.index >= 0:
                vals = tuple(float(n.rstrip("fFhH")) for n in nums)
                for k in range(len(vals) // 4):
                    constants[f"c{st.index + k}"] = vals[4 * k:4 * k + 4]
            else:
                skipped.append(st.name)
        else:
            label = f"{st.name}[{st.index}]" if st.index >= 0 else st.name
            staged = (low in BUMP_KEYS or low == "texturetransformflags") and 0 <= max(st.index, 0) <= 5
            why = _stage_state(st, label, ps14_listing, bump, projected) if staged else label
            if why is not None:
                skipped.append(why)
    return ({k: ",".join(v) for k, v in settings.items()}, constants, {k: tuple(v) for k, v in bump.items()},
            projected, skipped)


__all__ = ["Effect", "EffectPass", "EffectShader", "Parameter", "State", "Technique", "load_effect", "parse_effect"]
