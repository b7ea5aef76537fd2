"""Per-instruction traces of one pixel that explain each rounding, in several number models.

:func:`trace` runs the reference engine on one pixel (or on the 2x2 quad holding an image pixel, so
that texture derivatives are as in the full render) once per model, and once more in ``ideal``
(what the listing means), and lines up for every instruction what each model wrote:

* the value and, for fixed-point models, its integer code (s3.12: value = code / 4096);
* ``err``: the model's value minus ``ideal``'s, in 8-bit steps (1/255), the component with the
  largest magnitude: what has accumulated up to this instruction;
* ``own``: the part this instruction's own rounding or clamp added: its result in the model minus
  the exact arithmetic on the model's own inputs (the registers as the model holds them), in 8-bit
  steps; docs/models.md ("The own error of an instruction") defines it for every kind of step;
* for texld: the coordinate, the cube face, the mip level, the texel addresses, the texels read
  and their filter weights, as the sampler recorded them (:class:`ps14.textures.sampler.SampleProbe`).

Inputs the program reads (c#, v#) get rows of their own: their conversion into the model is where
many differences start (r200 turns a constant 0.5 into 2056/4096, SwiftShader 1.0 into 4095/4096).

The same content is data: ``trace(...).rows`` is a tuple of :class:`Row` (one per instruction and
model), and a :class:`Trace` shows itself as an HTML table in a notebook (``_repr_html_``).
"""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import PS14Error
from ps14.engines import reference
from ps14.engines.common import MachineState, arith_value, texture_coords
from ps14.inputs import INPUT_NAMES
from ps14.job import Job
from ps14.machine import prepare
from ps14.models import NumberModel, get_model
from ps14.program import Plan, plan
from ps14.shader import Shader
from ps14.tree import Instruction

#: The model every ``err`` is measured against (docs/models.md).
IDEAL = "ideal"
#: Width of the text table, unless ``wide``: models are stacked under each instruction to fit.
WIDTH = 100
RowKind = Literal["input", "instruction", "phase", "output"]


@dataclass(frozen=True)
class Tap:
    """One texel a texld read: its address in the level, its stored value and its weight.

    Attributes
    ----------
    level: mip level.
    address: (column, row[, slice]) of the texel in the level (cube maps: on the face read).
    texel: the stored channel values (8-bit codes for 8-bit formats; floats for float formats).
    weight: the tap's filter weight as a fraction (the product of the axis weights, times the mip
        weight when two levels blend); 1 for point sampling.
    border: the tap lies outside the level and reads the border colour.
    """

    level: int
    address: tuple[int, ...]
    texel: tuple[float, ...]
    weight: float
    border: bool


@dataclass(frozen=True)
class TextureRead:
    """What a texld read for one pixel in one model.

    Attributes
    ----------
    stage: texture stage.
    coord: the (u, v, w) coordinate the sampler received (after the model's conversion of a
        phase-1 register and any _dz/_dw divide).
    face: the cube face (``+X`` ... ``-Z``) or None; ``face_coord`` its (s, t) in [0, 1].
    lod: the LOD (0 where it cannot change the result).
    filter: ``linear`` or ``point``.
    weight_unit: the resolution of the weights: ``1/256``, ``1/65536`` or ``float``.
    taps: the texels read.
    """

    stage: int
    coord: tuple[float, ...]
    face: str | None
    face_coord: tuple[float, ...] | None
    lod: float
    filter: str
    weight_unit: str
    taps: tuple[Tap, ...]

    def lines(self) -> list[str]:
        """The read as text lines (what the table prints under a texld)."""
        coord = ", ".join(f"{c:+.5f}" for c in self.coord)
        head = f"stage {self.stage} at ({coord})"
        if self.face is not None and self.face_coord is not None:
            head += f" -> face {self.face} (s, t) = ({self.face_coord[0]:.5f}, {self.face_coord[1]:.5f})"
        how = f"{self.filter}, lod {self.lod:.3f}" + (f", weights in {self.weight_unit}"
                                                      if self.filter == "linear" else "")
        out = [head + ", " + how] if len(head) + len(how) < WIDTH - 12 else [head, "  " + how]
        for tp in self.taps:
            where = ", ".join(str(a) for a in tp.address)
            texel = ", ".join(f"{v:g}" for v in tp.texel)
            out.append(f"level {tp.level} texel ({where}) = ({texel}) weight {tp.weight:.5f}"
                       + (" (border)" if tp.border else ""))
        return out


@dataclass(frozen=True)
class Row:
    """One instruction (or input, or the output) in one model.

    Attributes
    ----------
    kind: ``input`` (a c#/v# register as the model converted it), ``instruction``, ``phase``
        or ``output`` (the framebuffer bytes).
    line: source line (0 for inputs given at run time and for the output).
    instruction: the instruction as written (the source line without its comment), or a label.
    model: the number model.
    register: the destination as written, e.g. ``r0.rgb`` (None when nothing is written).
    components: the written components over ``xyzw``.
    value: the written components' values (output rows: the bytes).
    codes: fixed-point models' integer codes of them (value = code / ``code_scale``), else None.
    code_scale: 4096 for the s3.12 models, None for float models.
    error: the value minus ``ideal``'s, in 8-bit steps (1/255; output rows: bytes), the component
        with the largest magnitude; None where there is nothing to compare.
    own: the part of ``error`` this step's own rounding or clamp added (docs/models.md), same unit.
    texture: for texld, what the sampler read.
    """

    kind: RowKind
    line: int
    instruction: str
    model: str
    register: str | None
    components: str
    value: tuple[float, ...] | None
    codes: tuple[int, ...] | None
    code_scale: int | None
    error: float | None
    own: float | None
    texture: TextureRead | None = None


@dataclass(frozen=True)
class TraceStep:
    """One instruction and what it wrote in each model (the table's raw material)."""

    line: int
    text: str
    register: str | None
    mask: str
    values: dict[str, tuple[float, ...] | None]
    raw: dict[str, tuple[Any, ...] | None]


@dataclass(frozen=True)
class Trace:
    """A pixel's trace: the rows per instruction and model, and the final output per model.

    ``rows`` holds the explained content (:class:`Row`); ``steps`` the raw values and codes per
    instruction; ``rgba8``, ``killed`` and ``depth`` the outputs per model.
    """

    profiles: tuple[str, ...]
    steps: tuple[TraceStep, ...]
    rgba8: dict[str, tuple[int, ...]]
    killed: dict[str, bool]
    depth: dict[str, float | None]
    source: str
    rows: tuple[Row, ...] = ()
    #: The listing's name of each machine temporary r0-r5 (``Plan.registers``): a ps.1.1-1.3
    #: listing's steps are its lowering (:mod:`ps14.lowering`), on the machine's registers.
    registers: tuple[str, ...] = ("r0", "r1", "r2", "r3", "r4", "r5")

    def table(self, wide: bool = False) -> str:
        """The trace as text (what ``ps14 trace`` prints): a legend, then per instruction one line
        per model. Within :data:`WIDTH` columns the instruction and the first model share a line;
        where that does not fit (or ``wide`` is False and it would not), each instruction gets a
        line of its own with its models stacked under it. ``wide`` keeps one line per model."""
        return "\n".join(legend(self.profiles, self.registers) + _layout(self.rows, wide))

    def _repr_html_(self) -> str:
        head = ["line", "instruction", "model", "register", "value", "codes", "err", "own"]
        out = ["<table><thead><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr></thead><tbody>"]
        for r in self.rows:
            cells = _cells(r)
            tex = "" if r.texture is None else "<br>".join(html.escape(x) for x in r.texture.lines())
            out.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in
                                        [str(r.line or ""), r.instruction, r.model, r.register or "",
                                         cells[0], cells[1], cells[2], cells[3]])
                       + "</tr>" + (f"<tr><td></td><td colspan='7'><small>{tex}</small></td></tr>" if tex else ""))
        out.append("</tbody></table>")
        return ("<div>" + "<br>".join(html.escape(x) for x in legend(self.profiles, self.registers)) + "</div>"
                + "".join(out))


def legend(profiles: Sequence[str], registers: Sequence[str] = ("r0", "r1", "r2", "r3", "r4", "r5")) -> list[str]:
    """The lines explaining the table's columns for these models (each under :data:`WIDTH`), and
    for a ps.1.1-1.3 listing which machine register holds which of its registers."""
    fixed = [p for p in profiles if get_model(p).kind == "fixed"]
    out = []
    if tuple(registers) != ("r0", "r1", "r2", "r3", "r4", "r5"):
        names = ", ".join(f"r{i} = {n}" for i, n in enumerate(registers) if n != f"r{i}")
        out.append(f"ps.1.1-1.3 run as ps.1.4 steps (docs/reference.md); machine {names}")
    if fixed:
        out.append(f"codes [..]: {', '.join(fixed)}: s3.12 integers, value = code/4096; float models: the float")
        if any(get_model(p).filter_kind == "swiftshader" for p in fixed):
            out.append("  (swiftshader converts constants and the output with 4095 as 1.0)")
    out.append("err: value - ideal's value in 8-bit steps (1/255), the component with the largest |err|")
    out.append("own: the part of err this step's own rounding or clamp added: its result - exact")
    out.append("  arithmetic on this model's own inputs (docs/models.md, \"own error\")")
    return out


def _fmt_steps(x: float | None) -> str:
    if x is None:
        return ""
    return f"{0.0 if abs(x) < 0.005 else x:+.2f}"  # no "-0.00" for a difference that rounds to zero


def _cells(r: Row) -> tuple[str, str, str, str]:
    """(value, codes, err, own) of a row as text."""
    if r.value is None:
        return "", "", "", ""
    if r.kind == "output":
        value = "(" + ", ".join(str(int(v)) for v in r.value) + ")"
    else:
        value = " ".join(f"{v:+.5f}" for v in r.value)
    codes = "" if r.codes is None else "[" + " ".join(str(c) for c in r.codes) + "]"
    return value, codes, _fmt_steps(r.error), _fmt_steps(r.own)


def _layout(rows: Sequence[Row], wide: bool) -> list[str]:
    """Text lines of the rows. Merged layout (one line per instruction and model, the instruction
    on the first model's line) where it fits :data:`WIDTH` or ``wide``; else stacked (the
    instruction on a line of its own, its models under it, each with the register written)."""
    recs = [(r, _cells(r)) for r in rows]
    models = list(dict.fromkeys(r.model for r in rows))
    w_line = max([4] + [len(str(r.line)) for r, _ in recs])
    w_ins = max([11] + [len(r.instruction) for r, _ in recs])
    w_mod = max([5] + [len(m) for m in models]) if len(models) > 1 else 0
    w_reg = max([3] + [len(r.register or "") for r, _ in recs])
    w_val = max([5] + [len(c[0]) for _, c in recs])
    w_code = max([5] + [len(c[1]) for _, c in recs])

    def model_part(r: Row | None, c: tuple[str, ...], reg: bool) -> str:
        cells = [] if not w_mod else [f"{(r.model if r else c[4]):<{w_mod}}"]
        if reg:
            cells.append(f"{((r.register or '') if r else c[5]):<{w_reg}}")
        cells += [f"{c[0]:<{w_val}}", f"{c[1]:<{w_code}}", f"{c[2]:>5}", f"{c[3]:>5}"]
        return " ".join(cells).rstrip()

    head = ("value", "codes", "err", "own", "model", "reg")
    merged = wide or w_line + 1 + w_ins + 2 + len(model_part(None, head, False)) <= WIDTH
    out: list[str] = []
    if merged:
        out.append(f"{'line':>{w_line}} {'instruction':<{w_ins}}  {model_part(None, head, False)}")
        pad = " " * (w_line + 1 + w_ins + 2)
    else:
        out.append(f"{'line':>{w_line}} instruction")
        pad = " " * (w_line + 3)
        out.append(pad + model_part(None, head, True))
    out.append("-" * min(WIDTH, max(len(x) for x in out)) if not wide else "-" * max(len(x) for x in out))
    last: tuple[RowKind, int, str] | None = None
    for r, c in recs:
        key = (r.kind, r.line, r.instruction)
        first = key != last
        last = key
        line = str(r.line) if r.line else ""
        if merged:
            lead = f"{line:>{w_line}} {r.instruction:<{w_ins}}  " if first else pad
            out.append((lead + model_part(r, c, False)).rstrip())
        else:
            if first:
                out.append(f"{line:>{w_line}} {r.instruction}")
            out.append((pad + model_part(r, c, True)).rstrip())
        if r.texture is not None:
            out.extend(" " * (w_line + 3) + x for x in r.texture.lines())
    return out


# -- computing a trace ------------------------------------------------------------------------------

def _steps8(x: NDArray[np.float64]) -> float | None:
    """The component with the largest magnitude of a difference, in 8-bit steps."""
    x = np.asarray(x, dtype=np.float64).reshape(-1)
    if x.size == 0 or not np.all(np.isfinite(x)):
        return None
    k = int(np.argmax(np.abs(x)))
    return float(x[k] * 255.0)


def as_written(ins: Instruction) -> tuple[str, str | None]:
    """(the instruction, its destination) as the listing spells them: the source line without its
    comment, and e.g. ``r0.rgb``; the canonical text for programs without source (bytecode)."""
    text = ins.text.split(";")[0].split("//")[0].strip() if ins.text else ""
    canon = str(ins)
    if not text or text.split()[0].lstrip("+").lower() != canon.split()[0].lstrip("+").lower():
        text = canon
    dest = None
    if ins.dest is not None:
        dest = str(ins.dest)
        mp = ins.dest.mask_pos
        line = ins.text
        if mp is not None and line and 0 < mp.col <= mp.end_col <= len(line) + 1:
            written = line[mp.col - 1:mp.end_col - 1].strip()
            mask = written.lstrip(".")
            if mask and all(ch in "xyzwrgba" for ch in mask.lower()):
                dest = f"{ins.dest.reg}.{mask}"
    return text, dest


def _exact_state(model: NumberModel, row: reference.TraceRow) -> MachineState:
    """The pixel's state before ``row``'s instruction, as float64 values of the model's registers:
    the inputs of the exact re-run (docs/models.md, own error)."""
    st = row.state
    assert st is not None and row.before is not None
    return MachineState(r=model.to_float(row.before), t=st.t,
                        v=[None if x is None else model.to_float(x) for x in st.v],
                        c=model.to_float(st.c), killed=np.zeros((), dtype=bool),
                        bump={k: tuple(model.to_float(np.asarray(b)) for b in m) for k, m in st.bump.items()})


def own_values(model: NumberModel, job: Job, row: reference.TraceRow) -> NDArray[np.float64] | None:
    """The exact result of ``row``'s instruction on the model's own inputs, for the written
    components (float64), or None where the row writes nothing.

    Arithmetic: the instruction's body in ``ideal`` on the model's register values. texcrd: the
    coordinates themselves (no conversion). texld: the ``ideal`` sampler at the coordinates the
    model's registers give exactly (a phase-1 register r is read as its value, not through the
    model's coordinate scale), with the LOD of the model's own quad (the same derivatives)."""
    ins = row.instr
    if ins is None or ins.dest is None or row.value is None or row.before is None or row.state is None:
        return None
    ideal = get_model(IDEAL)
    comps = list(ins.dest.components)
    if ins.opcode == "texld":
        from ps14.textures.sampler import sample

        assert row.texture is not None
        tex, st = job.textures[row.texture.stage]
        exact = _exact_state(model, row)
        mine = texture_coords(model, _state_with(row, row.before), ins.sources[0])
        shift = np.asarray(texture_coords(ideal, exact, ins.sources[0]), dtype=np.float64) - mine
        coords = row.texture.coords + shift
        if coords.ndim == 4:  # a whole frame (ps14.html_trace): the image layout
            val = sample(tex, coords[0], ideal, st)
        else:
            shape = (2, 2, 3) if coords.shape[0] == 4 else coords.shape
            val = sample(tex, coords.reshape(shape), ideal, st).reshape(-1, 4)[row.texture.index]
        return np.asarray(val, dtype=np.float64)[..., comps]
    if ins.opcode == "texcrd":
        c = texture_coords(model, _state_with(row, row.before), ins.sources[0])
        return np.asarray(c, dtype=np.float64)[..., [k for k in comps if k < 3]]
    if ins.info.kind != "arith":
        return None
    value = np.asarray(arith_value(ideal, ins, _exact_state(model, row)), dtype=np.float64)
    return np.broadcast_to(value, value.shape[:-1] + (len(comps),))


def _state_with(row: reference.TraceRow, r: Any) -> MachineState:
    st = row.state
    assert st is not None
    return MachineState(r=r, t=st.t, v=st.v, c=st.c, killed=st.killed, bump=st.bump)


def _texture_read(model: NumberModel, job: Job, row: reference.TraceRow) -> TextureRead | None:
    from ps14.textures.cubegeom import FACE_NAMES

    tr = row.texture
    if tr is None or tr.probe is None:
        return None
    pr = tr.probe
    k = tr.index
    tex, _ = job.textures[tr.stage]
    taps: list[Tap] = []
    mip_w = 0.0 if pr.mip_weight is None else float(pr.mip_weight[k])
    levels = [] if pr.mip is None else [int(x) for x in pr.mip[k]]
    for ts, j in pr.taps_of(k):
        table = np.asarray(tex.levels[ts.level]).reshape(-1, 4)
        area = int(np.prod(ts.sizes[:2]))
        lw = 1.0
        if len(levels) == 2 and levels[0] != levels[1]:
            lw = (1.0 - mip_w) if ts.level == levels[0] else mip_w
        for t, (idx, bmask) in enumerate(zip(ts.index, ts.border, strict=True)):
            flat = int(idx[j])
            w = lw
            for a, (w0, w1) in enumerate(ts.weights):
                w *= float((w1 if (t >> a) & 1 else w0)[j])
            within = flat % area if tex.kind == "cube" else flat
            address: tuple[int, ...] = (within % ts.sizes[0], (within // ts.sizes[0]) % ts.sizes[1])
            if len(ts.sizes) == 3:
                address += (within // area,)
            texel = tuple(v.item() for v in table[flat])
            taps.append(Tap(ts.level, address, texel, w, bool(bmask is not None and bmask[j])))
    coord = tuple(float(x) for x in tr.coords[k])
    face = None if pr.faces is None else FACE_NAMES[int(pr.faces[k])]
    fc = None if pr.faces is None else tuple(float(u[k]) for u in pr.uvw)
    linear = bool(pr.linear[k]) if pr.linear is not None else False
    unit = next((ts.unit for ts, _ in pr.taps_of(k)), "float")
    lod = float(pr.lod[k]) if pr.lod is not None else 0.0
    return TextureRead(tr.stage, coord, face, fc, lod, "linear" if linear else "point", unit, tuple(taps))


def _codes(model: NumberModel, raw: Any) -> tuple[tuple[int, ...] | None, int | None]:
    if model.kind != "fixed":
        return None, None
    return tuple(int(x) for x in np.asarray(raw).reshape(-1)), int(getattr(model, "one", 4096))


def explain(models: Sequence[NumberModel], per_model: Mapping[str, reference.PixelTrace],
            jobs: Mapping[str, Job], ideal: reference.PixelTrace, ideal_job: Job,
            rgba8: Mapping[str, tuple[int, ...]], ideal_rgba8: tuple[int, ...],
            finals: Mapping[str, Any]) -> tuple[Row, ...]:
    """The :class:`Row` table of one pixel from its reference-engine traces (one per model, plus
    the ``ideal`` run every ``err`` is measured against)."""
    rows: list[Row] = []
    first = per_model[models[0].name]
    read = inputs_read(first)
    for name in read:
        for m in models:
            job = jobs[m.name]
            ours = input_value(job, per_model[m.name], name)
            theirs = input_value(ideal_job, ideal, name)
            if ours is None or theirs is None:
                continue
            codes, scale = _codes(m, ours)
            val = m.to_float(ours)
            ref = ideal_job.model.to_float(theirs)
            d = _steps8(val - ref)
            given = "given" if name[0] == "v" or int(name[1]) not in job.plan.defines else "def"
            rows.append(Row("input", 0, f"{name} ({given})", m.name, name, "xyzw", tuple(float(x) for x in val),
                            codes, scale, d, d))
    for i, base in enumerate(first.rows):
        ins = base.instr
        text, dest = as_written(ins) if ins is not None else ("phase", None)
        kind: RowKind = "phase" if ins is None else "instruction"
        for m in models:
            r = per_model[m.name].rows[i]
            ref_row = ideal.rows[i]
            if r.value is None or ins is None or ins.dest is None:
                rows.append(Row(kind, r.line, text, m.name, None, "", None, None, None, None, None))
                continue
            comps = list(ins.dest.components)
            val = np.asarray(r.value)[comps]
            codes, scale = _codes(m, np.asarray(r.raw)[comps])
            err = None if ref_row.value is None else _steps8(val - np.asarray(ref_row.value)[comps])
            exact = own_values(m, jobs[m.name], r)
            own = None
            if exact is not None:
                mine = val if exact.shape[-1] == len(comps) else val[: exact.shape[-1]]
                own = _steps8(mine - exact)
            rows.append(Row(kind, r.line, text, m.name, dest, ins.dest.mask, tuple(float(x) for x in val), codes,
                            scale, err, own, _texture_read(m, jobs[m.name], r)))
    for m in models:
        out = rgba8[m.name]
        # The output step's own part: the model's bytes minus the exact conversion of its own r0.
        exact8 = get_model(IDEAL).output(m.to_float(np.asarray(finals[m.name])))[1]
        own_b = np.asarray(out, dtype=np.float64) - exact8.astype(np.float64)
        err_b = np.asarray(out, dtype=np.float64) - np.asarray(ideal_rgba8, dtype=np.float64)
        k = int(np.argmax(np.abs(err_b)))
        ko = int(np.argmax(np.abs(own_b)))
        rows.append(Row("output", 0, "output rgba8" + (" (killed)" if per_model[m.name].killed else ""), m.name,
                        None, "xyzw", tuple(float(x) for x in out), None, None, float(err_b[k]), float(own_b[ko])))
    return tuple(rows)


def inputs_read(pt: reference.PixelTrace) -> list[str]:
    """The c# and v# registers the traced instructions read, sorted."""
    names: list[str] = []
    for row in pt.rows:
        if row.instr is None:
            continue
        for src in row.instr.sources:
            n = str(src.reg)
            if src.reg.file in "cv" and n not in names:
                names.append(n)
    return sorted(names)


def input_value(job: Job, pt: reference.PixelTrace, name: str) -> Any:
    """Input register ``name`` (c# or v#) as the model converted it (its representation), or None."""
    state = next((r.state for r in pt.rows if r.state is not None), None)
    if state is None:
        return None
    if name[0] == "c":
        return np.asarray(state.c[int(name[1])])
    v = state.v[int(name[1])]
    return None if v is None else np.asarray(v)


def _run(p: Plan, given: Mapping[str, Any], consts: Mapping[str, Any], textures: Mapping[Any, Any] | None,
         bump: Mapping[Any, Any] | None, model: NumberModel, temps: Mapping[str, Any],
         pixel: tuple[int, int] | None) -> tuple[reference.PixelTrace, Job, Any]:
    """One model's reference-engine trace of the pixel, its job, and the final r0."""
    job = prepare(p, given, consts, textures, bump, model, temps)
    if pixel is not None:
        if len(job.shape) != 2:
            raise PS14Error("pixel=(x, y) needs image-shaped inputs (h, w, k)")
        x, y = pixel
        h, w = job.shape
        if not (0 <= x < w and 0 <= y < h):
            raise PS14Error(f"pixel ({x}, {y}) is outside the {w}x{h} image")
        target: tuple[int, ...] = (y, x)
        y0, x0 = y & ~1, x & ~1  # the 2x2 quad holding the pixel, as the engines group them
        group: list[tuple[int, ...]] = ([(y0, x0), (y0, x0 + 1), (y0 + 1, x0), (y0 + 1, x0 + 1)]
                                        if job.quads else [target])
    else:
        if job.shape != ():
            raise PS14Error("trace takes one pixel: give single values, or image inputs with pixel=(x, y)")
        target, group = (), [()]  # one pixel
    pt = reference.PixelTrace()
    states = reference.run_group(job, group, {target: pt})
    return pt, job, states[group.index(target)].r[0]


def trace(program: str | Shader | Plan, profiles: Sequence[str | NumberModel] = ("r200", "ideal"),
          textures: Mapping[Any, Any] | None = None, bump: Mapping[Any, Any] | None = None,
          inputs: Mapping[str, Any] | None = None, pixel: tuple[int, int] | None = None,
          **registers: Any) -> Trace:
    """Trace one pixel through every instruction in each model.

    Parameters
    ----------
    program: listing text, a Shader or a plan.
    profiles: the models, side by side (at least one); ``err`` is against ``ideal`` whether or not
        it is among them.
    textures, bump: as for :func:`ps14.run`.
    inputs: image-shaped inputs ``{"t0": (h, w, k) ...}`` together with ``pixel=(x, y)``: traces that
        pixel of the image (its 2x2 quad runs, for texture derivatives).
    registers: one pixel's registers by name (``t0=(...)``, ``v0=(...)``, ``c0=(...)``, ``r1=(...)``).

    Returns
    -------
    A :class:`Trace`: ``.rows`` per instruction and model, ``.table()`` the text ``ps14 trace`` prints.
    """
    if isinstance(profiles, (str, NumberModel)):
        profiles = (profiles,)
    if len(profiles) == 0:
        raise PS14Error("trace needs at least one number model in profiles, e.g. profiles=('r200', 'ideal')")
    p = program if isinstance(program, Plan) else plan(program)
    given = dict(inputs or {})
    consts = {k: v for k, v in registers.items() if k.lower().startswith("c")}
    temps = {k: v for k, v in registers.items() if k.lower().startswith("r")}
    given.update({k: v for k, v in registers.items() if k.lower() in INPUT_NAMES})
    other = sorted(set(registers) - set(consts) - set(temps) - {k for k in registers if k.lower() in INPUT_NAMES})
    if other:
        raise PS14Error(f"unknown register {', '.join(other)}; give t0-t5, v0-v1, c0-c7 or r0-r5 (initial)")
    models = [get_model(m) for m in profiles]
    names = tuple(m.name for m in models)
    if len(set(names)) != len(names):
        raise PS14Error(f"profiles name a model twice: {', '.join(names)}")
    per_model: dict[str, reference.PixelTrace] = {}
    jobs: dict[str, Job] = {}
    finals: dict[str, Any] = {}
    outputs: dict[str, tuple[int, ...]] = {}
    for model in models:
        pt, job, r0 = _run(p, given, consts, textures, bump, model, temps, pixel)
        per_model[model.name], jobs[model.name], finals[model.name] = pt, job, r0
        outputs[model.name] = tuple(int(c) for c in model.output(r0)[1])
    if IDEAL in per_model and models[names.index(IDEAL)] == get_model(IDEAL):
        ideal_pt, ideal_job, ideal_r0 = per_model[IDEAL], jobs[IDEAL], finals[IDEAL]
    else:
        ideal_pt, ideal_job, ideal_r0 = _run(p, given, consts, textures, bump, get_model(IDEAL), temps, pixel)
    ideal8 = tuple(int(c) for c in get_model(IDEAL).output(ideal_r0)[1])
    tr = side_by_side(names, per_model, outputs, p.shader.program.source)
    rows = explain(models, per_model, jobs, ideal_pt, ideal_job, outputs, ideal8, finals)
    return Trace(tr.profiles, tr.steps, tr.rgba8, tr.killed, tr.depth, tr.source, rows, p.registers)


def side_by_side(names: Sequence[str], per_model: Mapping[str, reference.PixelTrace],
                 rgba8: Mapping[str, tuple[int, ...]], source: str) -> Trace:
    """One pixel's reference-engine traces in several models, lined up instruction by instruction
    (the raw ``steps``; :func:`trace` adds the explained ``rows``)."""
    steps = []
    for i, row in enumerate(per_model[names[0]].rows):
        vals: dict[str, tuple[float, ...] | None] = {}
        raws: dict[str, tuple[Any, ...] | None] = {}
        for name in names:
            r = per_model[name].rows[i]
            vals[name] = None if r.value is None else tuple(float(x) for x in r.value)
            raws[name] = None if r.raw is None else tuple(x.item() for x in r.raw)
        steps.append(TraceStep(row.line, row.label, row.register, row.mask, vals, raws))
    return Trace(tuple(names), tuple(steps), dict(rgba8), {n: per_model[n].killed for n in names},
                 {n: per_model[n].depth for n in names}, source)


__all__ = ["IDEAL", "Row", "Tap", "TextureRead", "Trace", "TraceStep", "WIDTH", "as_written", "explain", "input_value",
           "inputs_read", "legend", "own_values", "side_by_side", "trace"]
