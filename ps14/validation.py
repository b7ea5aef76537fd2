"""Every rule a parsed :class:`~ps14.tree.ParsedListing` must follow, reported all at once: ps.1.4's,
and ps.1.1-1.3's (:func:`_operands_1x`, :func:`_dataflow_1x`, with the structure and slot passes shared).

The validator makes four passes over the statements, each reading the opcode table in
``ps14.isa`` for counts, phases, slots, read ports and pairing:

1. **structure** (:func:`_structure`): the version line, ``def`` placement and destination, phase
   markers, the phase of every instruction, and the co-issue groups (an instruction, or a pair
   joined by ``+``);
2. **operands** (:func:`_operands`): register ranges and files, destinations, source modifiers and
   selectors, the closed list of texld/texcrd forms, ``bem``, read ports, co-issue masks;
3. **slots** (:func:`_slots`): texture and arithmetic slots per phase, texture-before-arithmetic
   order, repeated texture destinations;
4. **read before write** (:func:`_dataflow`): per-component tracking of r0-r5 across the phase
   marker, texcrd's undefined components, co-issued pairs, texdepth's retirement of r5, and r0 as
   the output.

A ps.1.1-1.3 listing takes passes 1 and 3 as they are (one phase, its version's slot counts) and
passes 2 and 4 of its own: t# as the stages' results, the texm3x* sequences, the version's masks,
selectors and modifiers, cnd's r0.a, and read before write of r0-r1 and t0-t3. A version ps14 does
not take stops after pass 1 with its one diagnostic (V202).

A later pass skips operands an earlier pass already rejected (an ``r6`` is reported once, as a
range error, not again as an unwritten register), so each problem gives one diagnostic.
:data:`CODES` describes every code; ``ps14 check --codes`` prints it.

References
----------
docs/reference.md.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache

from ps14 import isa
from ps14.diagnostics import Diagnostic, DiagnosticSink, ShaderError
from ps14.options import DEFAULT_OPTIONS, LanguageOptions
from ps14.parse import _collector_paused, parse, unsupported_version
from ps14.tree import Define, Dest, Instruction, ParsedListing, PhaseMarker, Pos, Register, Source, slot_init

#: Every diagnostic code ps14 gives for a listing, with the rule it enforces (``ps14 check --codes``).
CODES: dict[str, str] = {
    # -- syntax (ps14.parse) ---------------------------------------------------------------------
    "P100": "a line that is not ps.1.x syntax (unexpected character or token)",
    "P101": "a /* block comment */ without its closing */",
    "P102": "an instruction name that is unknown, or not of the listing's version (tex is ps.1.1-1.3, texld ps.1.4)",
    "P103": "phase and nop take no modifiers and no operands",
    "P104": "phase and nop cannot be co-issued with '+'",
    "P105": "an instruction with the wrong number of operands",
    "P106": "a number where an instruction takes a register",
    "P107": "a bad instruction modifier: unknown, repeated, two shifts, or _sat before the shift",
    "P108": "def with a modifier or a '+'",
    "P109": "def not written as 'def c#, x, y, z, w' with four numbers",
    "P110": "a name that is not a register of the files r#, c#, t#, v#",
    "P111": "a number other than 1 before '-' (only the invert modifier '1-' exists)",
    "P112": "an unknown source modifier suffix (the suffixes are _bias _bx2 _x2 _dz/_db _dw/_da)",
    "P113": "invert '1-' combined with another source modifier",
    "P114": "negate '-' combined with a modifier other than _bias, _bx2 or _x2",
    "P115": "a source modifier on a destination register",
    "P116": "a def value beyond the float32 range (bytecode stores def values as float32)",
    "P120": "a selector or write mask with letters outside xyzw/rgba or more than four",
    "P121": "a selector or write mask mixing the xyzw and rgba letter sets",
    "P122": "a write mask whose components are repeated or out of x, y, z, w order",
    "P130": "a preprocessor error: a malformed directive or macro call, an #if expression, an unterminated #if",
    "P131": "an #error directive that was reached",
    "P132": "an #include file that is not found or not UTF-8 text",
    "P133": "an unknown preprocessor directive",
    "E300": "an effect pass whose shader is not an asm { } block (HLSL compile, NULL), which ps14 does not run",
    "E301": "an effect pass that sets no PixelShader",
    "E302": "an effect file whose technique, pass or state is malformed",
    # -- structure ---------------------------------------------------------------------------------
    "V201": "the listing has no version line; it must start with ps.1.4 (or ps_1_4), ps.1.1, ps.1.2 or ps.1.3",
    "V202": "a version ps14 does not run (ps.1.0, ps.2.0 and later, vs.*): one diagnostic, the rest is not checked",
    "V203": "more than one version line",
    "V204": "the version line is not the first statement",
    "V205": "def after an instruction or the phase marker; defs come right after the version",
    "V206": "def writes a register other than a constant c#",
    "V207": "def with a write mask; def writes all four components",
    "V208": "a second phase marker; ps.1.4 has two phases, so one marker at most",
    "V209": "a phase marker with no instruction before it (options.empty_phase1 = False only)",
    # -- registers ---------------------------------------------------------------------------------
    "V210": "a register index outside r0-r5, c0-c7, t0-t5, v0-v1 (ps.1.1-1.3: r0-r1, c0-c7, t0-t3, v0-v1)",
    "V211": "a destination that is not a temporary r# (texkill may also name a t#); in ps.1.1-1.3 arithmetic "
            "writes r# or t# and texture instructions name a t#",
    "V212": "a texture-coordinate register t# as an arithmetic source (only texld, texcrd, texkill read t#)",
    "V213": "a colour register v# in phase 1 (v0 and v1 exist only in phase 2)",
    "V214": "an instruction reads more distinct registers of one file than it has ports (r 3, c 2, t 1, v 2; "
            "ps.1.1: r 2, c 2, t 2, v 2; ps.1.2-1.3: t 3)",
    "V215": "a co-issued pair reads more than 3 distinct registers of one file",
    # -- phases, order and slots -----------------------------------------------------------------------
    "V220": "an instruction outside its phase (texkill and texdepth phase 2 only, bem phase 1 only)",
    "V221": "a texture instruction after an arithmetic instruction of the same phase",
    "V222": "more than 6 texture instructions in a phase (more than 4 in a ps.1.1-1.3 shader)",
    "V223": "more than 8 arithmetic slots in a phase (bem 2, a co-issued pair 1, nop 0; ps.1.2-1.3 dp4 2)",
    # -- co-issue ----------------------------------------------------------------------------------------
    "V230": "a '+' instruction that does not follow a lone arithmetic instruction of the same phase",
    "V231": "a co-issued instruction that never pairs (texture instructions, bem, dp4)",
    "V232": "a co-issued pair whose write masks break options.coissue_masks (default: .a in one half, "
            "a subset of .rgb in the other)",
    # -- modifiers and selectors ---------------------------------------------------------------------------
    "V240": "a source modifier on a constant c# (ps.1.4 allows none)",
    "V241": "an instruction modifier (_x2 ... _sat) on a texture instruction",
    "V242": "a source modifier other than _dz/_dw on a texld or texcrd source (ps.1.1-1.3: other than _bx2 where "
            "the version allows it)",
    "V243": "_dz/_db or _dw/_da on an arithmetic source (texld and texcrd only)",
    "V244": "an arithmetic source selector other than none or a replicate .r .g .b .a (ps.1.1-1.3: .a, or .b "
            "into .a alone)",
    "V245": "a selector on a constant c# (options.constant_selectors = False only)",
    # -- texture instructions ----------------------------------------------------------------------------
    "V250": "a texld source that is not t# or r#, or a texcrd source that is not t# (ps.1.1-1.3: a texture "
            "instruction source that is not t#, or texm3x3spec's eye ray not c#)",
    "V251": "a texld with an r# source in phase 1 (dependent reads are phase 2 only)",
    "V252": "a texld/texcrd source not in the closed list of forms (spec 1.3, texld and texcrd rows of 4)",
    "V253": "a write mask on texld, texkill or texdepth, or on a ps.1.1-1.3 texture instruction (they name a whole "
            "register)",
    "V254": "a texcrd write mask other than .rgb (.xyz), or .rg (.xy) with t(n)_dw.xyw",
    "V255": "a t(n) read with .xyz in one place and .xyw in another (no selector counts as .xyz)",
    "V256": "_dz/_db used more than twice in the shader",
    "V258": "an r# written by two texture instructions in one phase (options.repeated_texture_dest = False)",
    "V259": "texdepth names a register other than r5",
    # -- ps.1.1-1.3 ------------------------------------------------------------------------------------------
    "V246": "an instruction modifier ps.1.1-1.3 do not have (_x8 _d4 _d8 are ps.1.4's)",
    "V247": "a ps.1.1-1.3 arithmetic write mask other than .rgb, .a or .rgba (dp3: .rgb or .rgba)",
    "V248": "the scale-by-two source modifier _x2 in ps.1.1-1.3 (ps.1.4 only)",
    "V249": "a fifth dp4 or fourth cmp in a ps.1.2-1.3 shader",
    "V257": "a ps.1.2-1.3 cmp whose destination is also one of its sources",
    "V263": "a ps.1.1-1.3 cnd whose condition is not r0.a",
    "V264": "a t# written by two texture instructions (ps.1.1-1.3: each t# is one stage's result)",
    "V265": "a ps.1.1-1.3 texture instruction reading t(n) with n not below its own t(m)",
    "V266": "a selector on a ps.1.1-1.3 texture instruction's source",
    "V267": "a texm3x2*/texm3x3* instruction outside its sequence (pads first, one after the other)",
    "V268": "a texm3x2/texm3x3 sequence on registers that are not consecutive, or reading different t(n)",
    "V269": "a read of a t# that texm3x2pad, texm3x3pad or texm3x2depth leaves without a value",
    "V277": "a read of a t# that a texbem or texbeml read, by another kind of instruction",
    # -- bem -------------------------------------------------------------------------------------------------
    "V260": "more than one bem in the shader",
    "V261": "a bem write mask other than .rg (.xy)",
    "V262": "a bem source of the wrong file (src0 r# or c#, src1 r#)",
    # -- read before write ---------------------------------------------------------------------------
    "V270": "a read of a component of r# that no earlier instruction wrote (the second half of a co-issued "
            "pair does not see the first half's writes)",
    "V271": "a read of r#.a in phase 2 that was written only in phase 1 (alpha is lost at the phase marker)",
    "V272": "a read of a component texcrd left undefined (w always; z with .rg, _dw.xyw)",
    "V273": "a phase-2 texld r# source whose x, y, z were not all written in phase 1, or were overwritten "
            "by a texture instruction of phase 2",
    "V274": "a use of r5 after texdepth (texdepth retires r5)",
    "V275": "r0 is never written; the value of r0 at the end of the shader is the pixel colour",
    "V276": "texkill reads an r# written by a texld of the same phase (options.texkill_after_texld = False)",
    # -- malformed programs (only from bytecode or programs built by hand) -----------------------------------
    "V290": "an instruction whose operands do not match the opcode table (count or destination)",
    # -- run requests (ps14.machine and the engines; ShaderError from a message, no source position) ----------
    "R000": "a run request that cannot be met: a missing or malformed input, an unbound texture stage, a bad bump "
            "matrix or initial register, or bytecode framing",
}

_COMP = "rgba"
_TEX_LD, _TEX_CRD, _TEX_KILL, _TEX_DEPTH = "texld", "texcrd", "texkill", "texdepth"

#: The closed list of texld/texcrd source forms (spec 1.3 and the texld/texcrd rows of section 4):
#: (opcode, source file, source modifier, selector) -> the destination mask the form writes.
#: A written ``.xyzw`` selector is the identity and so reads as the bare ``t(n)``/``r(n)`` form.
_TEXTURE_FORMS: dict[tuple[str, str, str, tuple[int, int, int, int]], str] = {
    (_TEX_LD, "t", "none", isa.IDENTITY): "xyzw",
    (_TEX_LD, "t", "none", isa.SEL_XYZ): "xyzw",
    (_TEX_LD, "t", "none", isa.SEL_XYW): "xyzw",
    (_TEX_LD, "t", "dw", isa.SEL_XYW): "xyzw",
    (_TEX_LD, "r", "none", isa.IDENTITY): "xyzw",
    (_TEX_LD, "r", "none", isa.SEL_XYZ): "xyzw",
    (_TEX_LD, "r", "dz", isa.IDENTITY): "xyzw",
    (_TEX_LD, "r", "dz", isa.SEL_XYZ): "xyzw",
    (_TEX_CRD, "t", "none", isa.IDENTITY): "xyz",
    (_TEX_CRD, "t", "none", isa.SEL_XYZ): "xyz",
    (_TEX_CRD, "t", "none", isa.SEL_XYW): "xyz",
    (_TEX_CRD, "t", "dw", isa.SEL_XYW): "xy",
}
_FORM_TEXT = {
    _TEX_LD: "texld r(m), t(n) | t(n).xyz | t(n).xyw | t(n)_dw.xyw, and in phase 2 "
             "r(n) | r(n).xyz | r(n)_dz | r(n)_dz.xyz",
    _TEX_CRD: "texcrd r(m).rgb, t(n) | t(n).xyz | t(n).xyw, and texcrd r(m).rg, t(n)_dw.xyw",
}
#: Source files each texture instruction with a source accepts (spec section 3).
_TEXTURE_SOURCE_FILES = {_TEX_LD: ("t", "r"), _TEX_CRD: ("t",)}


# ---------------------------------------------------------------------------------------------------
# helpers


@slot_init
@dataclass(frozen=True, slots=True)
class _Issue:
    """One issue: a lone instruction, or a co-issued pair, and the phase it belongs to (1 or 2)."""

    instrs: tuple[Instruction, ...]
    phase: int

    @property
    def first(self) -> Instruction:
        return self.instrs[0]


@dataclass
class _Layout:
    """What the structure pass learns: the issues in order, phase markers, whether a marker exists."""

    issues: list[_Issue]
    has_phase: bool
    #: index into ``issues`` of the first issue after the (first) phase marker, if there is one
    marker_index: int | None


#: Registers of each file (a lookup per operand, so a flat table).
_COUNTS: dict[str, int] = {f: rf.count for f, rf in isa.REGISTER_FILES.items()}
#: Read-port limits per file: of one instruction (V214) and of a co-issued pair (V215).
_READ_PORTS: dict[str, int] = {f: rf.read_ports for f, rf in isa.REGISTER_FILES.items()}
_PAIR_READ_PORTS: dict[str, int] = {f: isa.COISSUE_READ_PORTS for f in isa.REGISTER_FILES}
#: Every swizzle a Source may hold: four component indices 0-3.
_SWIZZLES = frozenset((a, b, c, d) for a in range(4) for b in range(4) for c in range(4) for d in range(4))
_SHIFTS = frozenset((0, *isa.SHIFT_TEXT))


def _in_range(reg: Register, rules: isa.VersionRules | None = None) -> bool:
    if rules is None or rules is isa.PS14:  # (ps.1.4's register files are isa.REGISTER_FILES)
        return 0 <= reg.index < _COUNTS.get(reg.file, 0)
    rf = rules.registers.get(reg.file)
    return rf is not None and 0 <= reg.index < rf.count


def _comps(indices: Iterable[int]) -> str:
    return "".join(_COMP[i] for i in sorted(set(indices)))


def _modifier_pos(src: Source) -> Pos:
    """The register with its modifier prefix and suffix, without the selector."""
    end = src.selector_pos.col if src.selector_pos is not None else src.pos.end_col
    return Pos(src.pos.line, src.pos.col, end)


def _mask_pos(dest: Dest) -> Pos:
    return dest.mask_pos if dest.mask_pos is not None else dest.pos


def _phase_name(phase: int, has_phase: bool) -> str:
    if not has_phase:
        return "this shader (all phase 2: it has no phase marker)"
    return f"phase {phase}"


def _written(sink: DiagnosticSink, pos: Pos | None, fallback: object) -> str:
    """The text at ``pos`` as the listing spells it (``fallback`` for decoded programs)."""
    if pos is not None and 0 < pos.line <= len(sink.lines) and pos.end_col > pos.col > 0:
        return sink.lines[pos.line - 1][pos.col - 1:pos.end_col - 1]
    return str(fallback)


def _is_replicate(sw: tuple[int, int, int, int]) -> bool:
    return len(set(sw)) == 1


def _well_formed(ins: Instruction, minor: int = 4) -> bool:
    """Whether an instruction fits the opcode table of ps.1.``minor`` and the tree's value ranges.

    The parser only builds such instructions; a bytecode decoder or a hand-built program may not,
    and the later passes rely on it (known opcode, operand count, files, modifiers, components).
    """
    info = isa.ALL_OPCODES.get(ins.opcode)
    if info is None or minor not in info.versions or len(ins.sources) != info.n_src or ins.shift not in _SHIFTS:
        return False
    dest = ins.dest
    if (dest is not None) != (info.has_dest and info.kind != "nop"):
        return False
    for s in ins.sources:
        sw = s.swizzle
        if (s.reg.file not in _COUNTS or s.modifier not in isa.SOURCE_MODIFIERS
                or not (sw in _SWIZZLES if isinstance(sw, tuple) else len(sw) == 4 and all(c in range(4) for c in sw))):
            return False
    return dest is None or (dest.reg.file in _COUNTS and _mask_ok(dest.mask))


@lru_cache(maxsize=256)
def _mask_ok(mask: str) -> bool:
    """Whether a write mask is a non-empty string over ``xyzw``."""
    return bool(mask) and set(mask) <= set(isa.XYZW)


# ---------------------------------------------------------------------------------------------------
# pass 1: structure


def _structure(program: ParsedListing, sink: DiagnosticSink, options: LanguageOptions) -> _Layout:
    """Version line, defs, phase markers, phase numbers and co-issue grouping (spec 1.1, 1.4, 1.5, 6)."""
    versions = program.versions
    statements = program.statements
    first_line = min((s.pos.line for s in statements if s.pos.line > 0), default=0)
    if not versions:
        at = statements[0].pos if statements else Pos(1, 1, 1)
        sink.add("V201", "the listing has no version line; write 'ps.1.4' (or 'ps_1_4') as its first "
                 "statement", at)
    for k, v in enumerate(versions):
        if k > 0:
            sink.add("V203", f"a second version line ('{v.spelling}'); a listing has exactly one, 'ps.1.4', "
                     "first", v.pos)
            continue
        why = unsupported_version(v)
        if why is not None:
            sink.add("V202", why, v.pos)
        if 0 < first_line < v.pos.line:
            sink.add("V204", "the version line must come first; a statement precedes it on line "
                     f"{first_line}", v.pos)

    minor = program.minor
    has_phase = any(isinstance(s, PhaseMarker) for s in statements)
    phase = 1 if has_phase else 2
    issues: list[_Issue] = []
    marker_index: int | None = None
    seen_instruction = False  # any instruction or phase marker so far (defs must precede them)
    seen_marker: PhaseMarker | None = None
    prev: Instruction | None = None  # the statement just before, when it is an instruction
    for stmt in statements:
        if isinstance(stmt, Define):
            _define(stmt, seen_instruction, sink)
            prev = None
            continue
        if isinstance(stmt, PhaseMarker):
            if seen_marker is not None:
                sink.add("V208", f"a second phase marker (the first is on line {seen_marker.pos.line}); "
                         "ps.1.4 has two phases, so at most one 'phase'", stmt.pos)
            else:
                if not options.empty_phase1 and not issues:
                    sink.add("V209", "phase 1 is empty; put at least one instruction before 'phase', or "
                             "leave the marker out (a shader without it is all phase 2)", stmt.pos)
                seen_marker = stmt
                phase = 2
                marker_index = len(issues)
            seen_instruction = True
            prev = None
            continue
        seen_instruction = True
        if not _well_formed(stmt, minor):
            sink.add("V290", f"this '{stmt.opcode}' does not match the opcode table (operand count, "
                     "destination, register files, modifiers or components); re-encode it", stmt.pos)
            prev = None
            continue
        if stmt.coissue and _coissue_ok(stmt, prev, issues, sink):
            assert prev is not None
            issues[-1] = _Issue((prev, stmt), phase)
        else:
            issues.append(_Issue((stmt,), phase))
        prev = stmt
    return _Layout(issues, has_phase, marker_index)


def _define(d: Define, late: bool, sink: DiagnosticSink) -> None:
    """``def c#, x, y, z, w`` before any instruction, constant destination, full mask (spec 1.4)."""
    indent = len(d.text) - len(d.text.lstrip())
    head = Pos(d.pos.line, indent + 1, indent + 4) if d.text else d.pos
    if late:
        sink.add("V205", "def must come before every instruction and the phase marker; move it up to just "
                 "after the version line", head)
    if d.reg.file != "c":
        sink.add("V206", f"def writes constants only; '{d.reg}' is not a constant register, use one of "
                 f"c0-c{isa.REGISTER_FILES['c'].count - 1}", d.reg.pos)
    elif not _in_range(d.reg):
        _range(d.reg, sink)
    if d.mask != "xyzw":
        # Define carries no mask position: find the '.mask' that follows the register in the line
        start = d.reg.pos.end_col
        end = start
        while end - 1 < len(d.text) and (d.text[end - 1] == "." or d.text[end - 1].isalpha()):
            end += 1
        at = Pos(d.pos.line, start, end) if end > start else d.reg.pos
        sink.add("V207", f"def writes all four components of {d.reg}; remove the write mask '.{d.mask}'", at)


def _coissue_ok(ins: Instruction, prev: Instruction | None, issues: list[_Issue],
                sink: DiagnosticSink) -> bool:
    """Report why a ``+`` instruction cannot pair; True when it forms a pair with ``prev`` (spec 6)."""
    ok = True
    if not ins.info.can_coissue:
        what = "a texture instruction" if ins.info.kind == "tex" else "never co-issued"
        sink.add("V231", f"{ins.opcode} cannot be co-issued ({what}); only arithmetic instructions other "
                 "than bem and dp4 pair: remove the '+'", ins.pos)
        ok = False
    if prev is None:
        sink.add("V230", "'+' joins an instruction to the arithmetic instruction just before it, and there "
                 "is none here (start of a phase, or after a def); remove the '+'", ins.pos)
        return False
    if prev.coissue and issues and len(issues[-1].instrs) == 2:
        sink.add("V230", f"'+' pairs two instructions, and line {prev.pos.line} is already the second half "
                 "of a pair; remove the '+'", ins.pos)
        return False
    if prev.coissue or prev.info.kind != "arith":
        kind = "a texture instruction" if prev.info.kind == "tex" else prev.opcode
        sink.add("V230", f"'+' must follow a lone arithmetic instruction, not {kind} (line {prev.pos.line}); "
                 "remove the '+'", ins.pos)
        return False
    if not prev.info.can_coissue:
        sink.add("V231", f"{prev.opcode} cannot be co-issued (it uses both the vector and the alpha pipe); "
                 f"the '+' on line {ins.pos.line} cannot pair with it", prev.pos)
        return False
    return ok


# ---------------------------------------------------------------------------------------------------
# pass 2: operands


def _range(reg: Register, sink: DiagnosticSink, rules: isa.VersionRules = isa.PS14) -> bool:
    """Report an out-of-range register; True when it is in range."""
    if _in_range(reg, rules):
        return True
    rf = rules.registers[reg.file]
    sink.add("V210", f"{reg}: no such {rf.name} register; {rf.letter}0-{rf.letter}{rf.count - 1} exist in "
             f"{rules.name}", reg.pos)
    return False


def _operands(layout: _Layout, sink: DiagnosticSink, options: LanguageOptions) -> None:
    """Registers, destinations, modifiers, selectors, texture forms, bem, read ports, pair masks."""
    t_family: dict[int, tuple[str, Pos]] = {}  # t(n) -> (".xyz" or ".xyw", where first read)
    dz_count = 0
    bem_at: Instruction | None = None
    for issue in layout.issues:
        for ins in issue.instrs:
            info = ins.info
            if info.kind == "tex":
                dz_count = _texture_operands(ins, issue.phase, layout.has_phase, t_family, dz_count, sink)
            elif info.kind == "arith":
                _arith_operands(ins, issue.phase, sink, options)
                if ins.opcode == "bem":
                    if bem_at is not None:
                        sink.add("V260", f"a second bem (the first is on line {bem_at.pos.line}); a ps.1.4 "
                                 "shader may use bem once", ins.pos)
                    else:
                        bem_at = ins
            if info.kind != "nop" and ins.opcode not in (_TEX_KILL, _TEX_DEPTH):
                _read_ports(ins.sources, _READ_PORTS, "V214", ins.opcode, sink)
            if issue.phase not in info.phases:
                allowed = " and ".join(f"phase {p}" for p in sorted(info.phases))
                where = _phase_name(issue.phase, layout.has_phase)
                sink.add("V220", f"{ins.opcode} is not allowed in {where}; it may appear only in {allowed}"
                         + (" (before the phase marker)" if info.phases == isa.PHASE1 else
                            " (after the phase marker, or in a shader without one)"), ins.pos)
        if len(issue.instrs) == 2:
            _pair_masks(issue.instrs[0], issue.instrs[1], sink, options)
            both = issue.instrs[0].sources + issue.instrs[1].sources
            _read_ports(both, _PAIR_READ_PORTS, "V215", None, sink,
                        skip=len(issue.instrs[0].sources))


def _dest_is_temp(dest: Dest, sink: DiagnosticSink, what: str) -> bool:
    if not _range(dest.reg, sink):
        return False
    if dest.reg.file != "r":
        rf = isa.REGISTER_FILES[dest.reg.file]
        sink.add("V211", f"{dest.reg} cannot be written: {rf.name} registers are read-only; {what} writes a "
                 f"temporary register r0-r{isa.REGISTER_FILES['r'].count - 1}", dest.reg.pos)
        return False
    return True


def _arith_operands(ins: Instruction, phase: int, sink: DiagnosticSink, options: LanguageOptions) -> None:
    """Arithmetic and bem operands (spec 2, 3, 5.1, 5.2 and the bem row of section 4)."""
    assert ins.dest is not None
    dest_ok = _dest_is_temp(ins.dest, sink, "an arithmetic instruction")
    if ins.opcode == "bem":
        if dest_ok and ins.dest.mask != "xy":
            sink.add("V261", f"bem writes exactly .rg; write '{ins.dest.reg}.rg' instead of "
                     f"'{_written(sink, ins.dest.pos, ins.dest)}'",
                     _mask_pos(ins.dest))
        for k, (src, files) in enumerate(zip(ins.sources, (("r", "c"), ("r",)), strict=True)):
            if _in_range(src.reg) and src.reg.file not in files:
                allowed = " or ".join(f"{f}#" for f in files)
                sink.add("V262", f"bem source {k} cannot be {src.reg}; it must be {allowed}", src.reg.pos)
    for src in ins.sources:
        reg = src.reg
        if not _range(reg, sink):
            continue
        mod = isa.SOURCE_MODIFIERS.get(src.modifier)
        if reg.file == "t":
            sink.add("V212", f"{reg}: arithmetic instructions cannot read texture-coordinate registers; copy "
                     f"it to a temporary first, e.g. 'texcrd r0.rgb, {reg}'", reg.pos)
        elif reg.file == "v" and phase == 1:
            sink.add("V213", f"{reg}: colour registers exist only in phase 2; read {reg} after the phase "
                     "marker", reg.pos)
        if mod is not None and mod.texture_only:
            sink.add("V243", f"{mod.suffix} is a texture-coordinate divide for texld/texcrd only; arithmetic "
                     "sources take -, 1-, _bias, _bx2, _x2", _modifier_pos(src))
        elif reg.file == "c" and src.modifier != "none":
            sink.add("V240", f"'{_without_selector(src)}': ps.1.4 allows no source modifier on a constant; "
                     f"put the modified value in the def, or mov {reg} to a temporary first",
                     _modifier_pos(src))
        if src.swizzle != isa.IDENTITY:
            at = src.selector_pos or src.pos
            if not _is_replicate(src.swizzle):
                sink.add("V244", f"'{_written(sink, src.pos, src)}': ps.1.4 arithmetic sources take no "
                         "selector or one replicate .r .g .b .a (.x .y .z .w); arbitrary swizzles are ps.2.0 "
                         "and later", at)
            elif reg.file == "c" and not options.constant_selectors:
                sink.add("V245", f"'{_written(sink, src.pos, src)}': a selector on a constant is not "
                         "allowed with constant_selectors=False; def the replicated value instead", at)


def _texture_operands(ins: Instruction, phase: int, has_phase: bool, t_family: dict[int, tuple[str, Pos]],
                      dz_count: int, sink: DiagnosticSink) -> int:
    """texld, texcrd, texkill, texdepth operands (spec 1.3, 3, 4, 5.2-5.4); returns the _dz count."""
    assert ins.dest is not None
    if ins.shift or ins.saturate:
        sink.add("V241", f"texture instructions take no instruction modifier; write '{ins.opcode}' without "
                 "_x2 _x4 _x8 _d2 _d4 _d8 _sat", ins.pos)
    dest = ins.dest
    if ins.opcode == _TEX_KILL:
        if _range(dest.reg, sink) and dest.reg.file not in ("r", "t"):
            sink.add("V211", f"texkill cannot test {dest.reg}; it tests a texture-coordinate register t# "
                     "or a temporary r#", dest.reg.pos)
        if dest.mask != "xyzw":
            sink.add("V253", f"texkill takes no write mask (it always tests x, y, z); write '{dest.reg}'",
                     _mask_pos(dest))
        return dz_count
    if ins.opcode == _TEX_DEPTH:
        if _range(dest.reg, sink) and (dest.reg.file, dest.reg.index) != ("r", 5):
            sink.add("V259", f"texdepth works on r5 only (depth = r5.r / r5.g); write 'texdepth r5', not "
                     f"'{dest.reg}'", dest.reg.pos)
        if dest.mask != "xyzw":
            sink.add("V253", "texdepth takes no write mask; write 'texdepth r5'", _mask_pos(dest))
        return dz_count
    dest_ok = _dest_is_temp(dest, sink, ins.opcode)
    (src,) = ins.sources
    want: str | None = None  # the mask the source's form writes, once the form is known
    if _range(src.reg, sink):
        if src.reg.file not in _TEXTURE_SOURCE_FILES[ins.opcode]:
            sink.add("V250", f"{ins.opcode} cannot read {src.reg}; its source is "
                     + ("a texture-coordinate register t# or, in phase 2, a temporary r#"
                        if ins.opcode == _TEX_LD else "a texture-coordinate register t#"), src.reg.pos)
        elif src.modifier not in ("none", "dz", "dw"):
            sink.add("V242", f"'{_written(sink, src.pos, src)}': {ins.opcode} takes no source modifier "
                     f"except _dz (_db) and _dw (_da); the allowed forms are {_FORM_TEXT[ins.opcode]}",
                     _modifier_pos(src))
        else:
            want = _TEXTURE_FORMS.get((ins.opcode, src.reg.file, src.modifier, src.swizzle))
            if src.modifier == "dz":
                dz_count += 1
                if dz_count > isa.MAX_DZ:
                    sink.add("V256", f"_dz is used {dz_count} times; a shader may use it at most "
                             f"{isa.MAX_DZ} times", _modifier_pos(src))
            if want is None:
                hint = ""
                if src.modifier == "dz" and src.reg.file == "t":
                    hint = "_dz needs an r# source (texld r(m), r(n)_dz); "
                elif src.modifier == "dw" and src.reg.file == "r":
                    hint = "_dw needs a t# source with .xyw (t(n)_dw.xyw); "
                elif src.modifier == "dw":
                    hint = "_dw is written t(n)_dw.xyw; "
                sink.add("V252", f"'{_written(sink, src.pos, src)}' is not a {ins.opcode} source form; "
                         f"{hint}the allowed forms are {_FORM_TEXT[ins.opcode]}", src.pos)
            elif src.reg.file == "r" and phase == 1:
                sink.add("V251", "texld reads a temporary register only in phase 2 (a dependent read); in "
                         "phase 1 its source is a t#, or move this texld after the phase marker", src.reg.pos)
            if want is not None and src.reg.file == "t":
                family = "xyw" if src.swizzle == isa.SEL_XYW else "xyz"
                first = t_family.setdefault(src.reg.index, (family, src.pos))
                if first[0] != family:
                    sink.add("V255", f"{src.reg} is read with .{family} here but with .{first[0]} on line "
                             f"{first[1].line}; every texld/texcrd read of one t(n) uses the same selector "
                             "(.xyw may be mixed with _dw.xyw; no selector counts as .xyz)",
                             src.selector_pos or src.pos)
    if not dest_ok:
        return dz_count
    if ins.opcode == _TEX_LD:
        if dest.mask != "xyzw":
            sink.add("V253", f"texld writes all four components and takes no write mask; write '{dest.reg}'",
                     _mask_pos(dest))
    elif want is not None and dest.mask != want:
        spell = ".rgb (.xyz)" if want == "xyz" else ".rg (.xy)"
        sink.add("V254", f"with source '{_written(sink, src.pos, src)}' texcrd writes {spell}: write "
                 f"'{dest.reg}.{_mask_letters(want)}'", _mask_pos(dest))
    elif want is None and dest.mask not in ("xyz", "xy"):
        sink.add("V254", "texcrd writes .rgb (.xyz), or .rg (.xy) with t(n)_dw.xyw; no other mask",
                 _mask_pos(dest))
    return dz_count


def _without_selector(src: Source) -> str:
    mod = isa.SOURCE_MODIFIERS[src.modifier]
    return f"{mod.prefix}{src.reg}{mod.suffix}"


def _mask_letters(mask: str) -> str:
    return "".join(_COMP[isa.XYZW.index(c)] for c in mask)


def _read_ports(sources: tuple[Source, ...], limits: dict[str, int], code: str, opcode: str | None,
                sink: DiagnosticSink, skip: int = 0, rules: isa.VersionRules = isa.PS14) -> None:
    """Distinct registers per file against ``limits``; reports at the first source over the limit.

    ``opcode`` names the instruction that reads ``sources`` (``None``: a co-issued pair). ``skip``
    sources at the start are counted but never reported on (for a pair: the first half, which its
    own per-instruction check already covered). ``rules`` gives the register files.
    """
    files = [src.reg.file for src in sources]
    if len(set(files)) == len(files):
        return  # one register of each file is within every limit (each file has a read port)
    seen: dict[str, list[int]] = {}
    reported: set[str] = set()
    for k, src in enumerate(sources):
        reg = src.reg
        if not _in_range(reg, rules):
            continue
        regs = seen.setdefault(reg.file, [])
        if reg.index not in regs:
            regs.append(reg.index)
        if len(regs) > limits[reg.file] and reg.file not in reported and k >= skip:
            reported.add(reg.file)
            rf = rules.registers[reg.file]
            names = ", ".join(f"{reg.file}{i}" for i in regs)
            what = f"{opcode} reads" if opcode is not None else "this co-issued pair reads"
            sink.add(code, f"{what} {len(regs)} different {rf.name} registers ({names}); at most "
                     f"{limits[reg.file]} may be read" + (" per instruction" if code == "V214" else
                                                          " across a co-issued pair"), reg.pos)


def _pair_masks(a: Instruction, b: Instruction, sink: DiagnosticSink, options: LanguageOptions) -> None:
    """The write-mask rule of a co-issued pair (spec 6; the choice is ``options.coissue_masks``)."""
    assert a.dest is not None and b.dest is not None
    ma, mb = set(a.dest.mask), set(b.dest.mask)
    if options.coissue_masks == "rgb+a":
        ok = (ma == {"w"} and mb <= set("xyz")) or (mb == {"w"} and ma <= set("xyz"))
        if not ok:
            sink.add("V232", "a co-issued pair writes .a in one half and only colour components (a subset "
                     f"of .rgb) in the other; here .{_mask_letters(a.dest.mask)} and "
                     f".{_mask_letters(b.dest.mask)}", _mask_pos(b.dest))
    elif options.coissue_masks == "disjoint":
        # each component lane computes one half's result, whichever registers the halves write
        common = "".join(c for c in isa.XYZW if c in ma & mb)
        if common:
            sink.add("V232", f"both halves of this co-issued pair write .{_mask_letters(common)}; with "
                     "coissue_masks='disjoint' their masks must not overlap", _mask_pos(b.dest))


# ---------------------------------------------------------------------------------------------------
# pass 3: slots and order


def _arith_slots(issue: _Issue, rules: isa.VersionRules = isa.PS14) -> int:
    """Arithmetic slots of an issue: a co-issued pair takes one (spec 1.6; only 1-slot ops pair); in
    ps.1.2-1.3 a dp4 takes two."""
    if len(issue.instrs) == 2:
        return 1
    info = issue.first.info
    return info.slots_1x if rules.minor != 4 and info.slots_1x is not None else info.slots


def _slots(layout: _Layout, sink: DiagnosticSink, options: LanguageOptions,
           rules: isa.VersionRules = isa.PS14) -> None:
    """Per phase: 6 texture + 8 arithmetic slots, texture before arithmetic (spec 1.5, 1.6); ps.1.1-1.3
    have one phase of 4 texture and 8 arithmetic slots."""
    ps14 = rules.minor == 4
    rows: list[tuple[_Issue, isa.Kind, int]] = []  # each issue with its kind and arithmetic slots
    for issue in layout.issues:
        kind = issue.instrs[0].info.kind
        rows.append((issue, kind, _arith_slots(issue, rules) if kind == "arith" else 0))
    tex_total: dict[int, int] = {}
    arith_total: dict[int, int] = {}
    for issue, kind, n in rows:
        if kind == "tex":
            tex_total[issue.phase] = tex_total.get(issue.phase, 0) + 1
        elif kind == "arith":
            arith_total[issue.phase] = arith_total.get(issue.phase, 0) + n

    def where(p: int) -> str:
        return _phase_name(p, layout.has_phase) if ps14 else "this shader"

    room = "a phase" if ps14 else f"a {rules.name} shader"
    tex_n: dict[int, int] = {}
    arith_n: dict[int, int] = {}
    reported: set[tuple[str, int]] = set()
    tex_dests: dict[tuple[int, int], Instruction] = {}
    repeated: dict[tuple[int, int], str] = {}  # V258's message for (phase, r#)
    for issue, kind, n in rows:
        ins, p = issue.instrs[0], issue.phase
        if kind == "tex":
            tex_n[p] = tex_n.get(p, 0) + 1
            if arith_n.get(p, 0) and ("order", p) not in reported:
                reported.add(("order", p))
                sink.add("V221", f"{ins.opcode} follows an arithmetic instruction in {where(p)}; "
                         + ("each phase runs" if ps14 else f"a {rules.name} shader runs")
                         + " its texture instructions first, then its arithmetic: move it up", ins.pos)
            if tex_n[p] > rules.tex_slots and ("tex", p) not in reported:
                reported.add(("tex", p))
                sink.add("V222", f"{where(p)} has {tex_total[p]} texture instructions; at most "
                         f"{rules.tex_slots} fit in {room}", ins.pos)
            if (ins.opcode in (_TEX_LD, _TEX_CRD) and not options.repeated_texture_dest
                    and ins.dest is not None and ins.dest.reg.file == "r" and _in_range(ins.dest.reg)):
                key = (p, ins.dest.reg.index)
                if key in tex_dests:
                    if key not in repeated:  # the same words for every later texture result in the register
                        repeated[key] = (f"{ins.dest.reg} already took a texture result on line "
                                         f"{tex_dests[key].pos.line}, in {where(p)}; each r# takes one texture "
                                         "result per phase (r# names the texture stage): use another register")
                    sink.add("V258", repeated[key], ins.dest.reg.pos)
                else:
                    tex_dests[key] = ins
        elif kind == "arith":
            arith_n[p] = arith_n.get(p, 0) + n
            if arith_n[p] > rules.arith_slots and ("arith", p) not in reported:
                reported.add(("arith", p))
                sink.add("V223", f"{where(p)} uses {arith_total[p]} arithmetic slots; at most "
                         f"{rules.arith_slots} fit in {room} "
                         + ("(bem takes 2, a co-issued pair 1)" if ps14
                            else "(dp4 takes 2, a co-issued pair 1)"),
                         ins.pos)


# ---------------------------------------------------------------------------------------------------
# pass 4: read before write

#: Why a component of a temporary holds no value: the code reported when it is read.
_NEVER, _PHASE, _TEXCRD = "V270", "V271", "V272"


class _Temps:
    """Per-component state of r0-r5: ``None`` = written, else the code a read reports."""

    def __init__(self) -> None:
        n = isa.REGISTER_FILES["r"].count
        self.state: list[list[str | None]] = [[_NEVER] * 4 for _ in range(n)]

    def missing(self, index: int, comps: Iterable[int]) -> dict[str, list[int]]:
        out: dict[str, list[int]] = {}
        for c in comps:
            why = self.state[index][c]
            if why is not None:
                out.setdefault(why, []).append(c)
        return out

    def written(self, index: int) -> set[int]:
        return {c for c in range(4) if self.state[index][c] is None}


def _components_read(ins: Instruction, src: Source) -> tuple[int, ...]:
    """The components of ``src``'s register that ``ins`` reads, after the selector (spec 4, 5.2)."""
    info = ins.info
    if info.kind == "tex":
        return src.swizzle[:3]  # "texld and texcrd never read more than the first three components"
    if info.reads is not None:  # dp3 xyz, dp4 xyzw, bem rg: from the opcode table
        return _selected(src.swizzle, info.reads)
    assert ins.dest is not None
    return _selected(src.swizzle, ins.dest.components)  # per-component ops read what they write


@lru_cache(maxsize=1024)
def _selected(swizzle: tuple[int, int, int, int], lanes: tuple[int, ...]) -> tuple[int, ...]:
    """The register components a selector routes to ``lanes``."""
    return tuple(swizzle[c] for c in lanes)


def _dataflow(layout: _Layout, program: ParsedListing, sink: DiagnosticSink, options: LanguageOptions) -> None:
    """Read-before-write per component (spec 2, 2.1, 4 and rule 8.4), and r0 as the output."""
    temps = _Temps()
    state = temps.state
    phase1: list[set[int]] | None = None  # what each r# held at the phase marker
    tex_written: set[int] = set()  # r# written by a texture instruction in the current phase
    texld_written: set[int] = set()
    retired: Instruction | None = None  # the texdepth that retired r5
    r0_written = False
    for k, issue in enumerate(layout.issues):
        if k == layout.marker_index:
            phase1 = [temps.written(i) for i in range(len(state))]
            for row in state:
                if row[3] is None:
                    row[3] = _PHASE  # "the alpha component of temporary registers do not persist"
            tex_written.clear()
            texld_written.clear()
        pair = len(issue.instrs) == 2
        first_writes: set[tuple[int, int]] = set()  # what the first half of a pair writes
        writes: list[tuple[str, int, tuple[int, ...]]] = []
        for half, ins in enumerate(issue.instrs):
            opcode = ins.opcode
            for reg, comps, src in _reads(ins):
                if retired is not None and reg.index == 5:
                    sink.add("V274", f"r5 is unavailable after texdepth on line {retired.pos.line}; use "
                             "another temporary", reg.pos)
                    continue
                if opcode == _TEX_LD:
                    assert src is not None
                    _texld_coords(src, comps, phase1, tex_written, layout.has_phase, sink)
                    continue
                if opcode == _TEX_KILL and not options.texkill_after_texld and reg.index in texld_written:
                    sink.add("V276", f"texkill reads {reg}, written by a texld of this phase; with "
                             "texkill_after_texld=False texkill tests a t# or a phase-1 result", reg.pos)
                row = state[reg.index]
                for c in comps:
                    if row[c] is not None:
                        break
                else:
                    continue  # every component read holds a value
                at = src.pos if src is not None else reg.pos
                for code, missing in temps.missing(reg.index, comps).items():
                    sink.add(code, _unwritten_message(code, reg, missing, half == 1 and any(
                        (reg.index, c) in first_writes for c in missing)), at)
            dest = ins.dest
            if dest is not None and opcode not in (_TEX_KILL, _TEX_DEPTH) and dest.reg.file == "r" \
                    and _in_range(dest.reg):
                if retired is not None and dest.reg.index == 5:
                    sink.add("V274", f"r5 cannot be written after texdepth on line {retired.pos.line}; use "
                             "another temporary", dest.reg.pos)
                    continue
                writes.append((opcode, dest.reg.index, dest.components))
                if pair and half == 0:
                    first_writes |= {(dest.reg.index, c) for c in dest.components}
            if opcode == _TEX_DEPTH and dest is not None and dest.reg.file == "r" and dest.reg.index == 5:
                retired = retired or ins
        # both halves of a pair read before either writes (spec 6: "issued simultaneously")
        for opcode, index, lanes in writes:
            row = state[index]
            if opcode == _TEX_LD:
                lanes = (0, 1, 2, 3)
                texld_written.add(index)
                tex_written.add(index)
            elif opcode == _TEX_CRD:
                lanes = tuple(c for c in lanes if c < 3)  # texcrd never writes w
                tex_written.add(index)
                for c in (2, 3):
                    if c not in lanes:
                        row[c] = _TEXCRD
            for c in lanes:
                row[c] = None
            r0_written = r0_written or index == 0
    if not r0_written:
        last = program.statements[-1].pos if program.statements else (
            program.version.pos if program.version else Pos(1, 1, 1))
        sink.add("V275", "r0 is never written; the value of r0 at the end of the shader is the pixel "
                 "colour, so write it (e.g. 'mov r0, ...' or 'texld r0, t0')", last)


def _reads(ins: Instruction) -> list[tuple[Register, tuple[int, ...], Source | None]]:
    """The in-range temporaries ``ins`` reads: (register, components, the source operand if any)."""
    out: list[tuple[Register, tuple[int, ...], Source | None]] = []
    opcode = ins.opcode
    if opcode in (_TEX_KILL, _TEX_DEPTH):
        assert ins.dest is not None
        reg = ins.dest.reg
        if reg.file == "r" and _in_range(reg):
            # texkill tests x, y, z; texdepth divides r5.r by r5.g
            out.append((reg, (0, 1, 2) if opcode == _TEX_KILL else (0, 1), None))
        return out
    for src in ins.sources:
        reg = src.reg
        if reg.file == "r" and _in_range(reg):
            if opcode == _TEX_LD and (_TEX_LD, "r", src.modifier, src.swizzle) not in _TEXTURE_FORMS:
                continue  # not a valid form: already reported
            out.append((reg, _components_read(ins, src), src))
    return out


def _texld_coords(src: Source, comps: tuple[int, ...], phase1: list[set[int]] | None, tex_written: set[int],
                  has_phase: bool, sink: DiagnosticSink) -> None:
    """A phase-2 texld r# source reads x, y, z computed in phase 1 (spec 3, texld row)."""
    reg = src.reg
    if not has_phase:
        sink.add("V273", f"texld {reg} reads coordinates computed in phase 1, and this shader has no phase "
                 "marker; compute them before a 'phase' line", src.pos)
        return
    if phase1 is None:
        return  # a phase-1 texld from r#: already reported as V251
    missing = set(comps) - phase1[reg.index]
    if missing:
        sink.add("V273", f"texld {reg} needs {reg}.{_comps(missing)} written in phase 1; write all of "
                 f"{reg}.rgb before the phase marker", src.pos)
    elif reg.index in tex_written:
        sink.add("V273", f"{reg} was overwritten by a texture instruction of phase 2; a texld coordinate "
                 "register must hold its phase-1 value: sample from it before overwriting it", src.pos)


def _unwritten_message(code: str, reg: Register, comps: list[int], first_half_writes: bool) -> str:
    name = f"{reg}.{_comps(comps)}"
    if code == _PHASE:
        return (f"{name} was written in phase 1, but the alpha of temporary registers is lost at the phase "
                f"marker; write {reg}.a again in phase 2 before reading it")
    if code == _TEXCRD:
        return (f"{name} is undefined: texcrd writes only .rgb (and .rg with _dw.xyw, losing .b); write "
                f"{name} with an arithmetic instruction before reading it")
    tail = (" (the first half of this co-issued pair writes it, but both halves read their sources before "
            "either writes)" if first_half_writes else "")
    return (f"{name} is read before it is written{tail}; every component an instruction reads must be "
            "written by an earlier instruction")


# ---------------------------------------------------------------------------------------------------
# ps.1.1, ps.1.2 and ps.1.3: operands and read before write (structure and slots are shared above)

def _operands_1x(layout: _Layout, rules: isa.VersionRules, sink: DiagnosticSink,
                 options: LanguageOptions = DEFAULT_OPTIONS) -> None:
    """Registers, destinations, modifiers, selectors, texture sources, texm3x* sequences and read ports
    of a ps.1.1-1.3 shader (docs/reference.md, "ps.1.1, 1.2 and 1.3")."""
    ports = {f: rf.read_ports for f, rf in rules.registers.items()}
    pair_ports = {f: isa.COISSUE_READ_PORTS for f in rules.registers}
    tex_dests: dict[int, Instruction] = {}
    uses: dict[str, int] = {}
    for issue in layout.issues:
        for ins in issue.instrs:
            info = ins.info
            if info.kind == "tex":
                _texture_1x(ins, rules, tex_dests, sink)
            elif info.kind == "arith":
                _arith_1x(ins, rules, sink)
                uses[ins.opcode] = uses.get(ins.opcode, 0) + 1
                if info.max_1x is not None and uses[ins.opcode] == info.max_1x + 1:
                    sink.add("V249", f"this is {ins.opcode} number {info.max_1x + 1}; a {rules.name} shader may use "
                             f"{ins.opcode} at most {info.max_1x} times", ins.pos)
            if info.kind != "nop":
                _read_ports(ins.sources, ports, "V214", ins.opcode, sink, rules=rules)
        if len(issue.instrs) == 2:
            _pair_masks(issue.instrs[0], issue.instrs[1], sink, options)
            both = issue.instrs[0].sources + issue.instrs[1].sources
            _read_ports(both, pair_ports, "V215", None, sink,
                        skip=len(issue.instrs[0].sources), rules=rules)
    _matrix_sequences([i for issue in layout.issues for i in issue.instrs if i.info.kind == "tex"], sink)


def _shift_names(shifts: Iterable[int]) -> str:
    return " ".join(f"_{isa.SHIFT_TEXT[s]}" for s in sorted(shifts, reverse=True) if s)


def _arith_1x(ins: Instruction, rules: isa.VersionRules, sink: DiagnosticSink) -> None:
    """A ps.1.1-1.3 arithmetic instruction: destination r# or t#, the masks .rgb .a .rgba, the shifts
    _x2 _x4 _d2, no _x2 source modifier, the selectors .a and (writing .a only) .b, cnd's r0.a."""
    dest = ins.dest
    assert dest is not None
    if _range(dest.reg, sink, rules):
        rf = rules.registers[dest.reg.file]
        if not rf.writable:
            sink.add("V211", f"{dest.reg} cannot be written: {rf.name} registers are read-only; an arithmetic "
                     f"instruction of {rules.name} writes a temporary r0-r{rules.registers['r'].count - 1} or a "
                     f"texture register t0-t{rules.registers['t'].count - 1}", dest.reg.pos)
        elif rules.masks is not None and dest.mask not in rules.masks:
            sink.add("V247", f"'.{_mask_letters(dest.mask)}' is not a {rules.name} write mask; arithmetic "
                     "instructions write .rgb, .a or all of .rgba (no mask)", _mask_pos(dest))
        elif ins.info.masks_1x is not None and dest.mask not in ins.info.masks_1x:
            allowed = " or ".join("all of .rgba (no mask)" if m == "xyzw" else f".{_mask_letters(m)}"
                                  for m in sorted(ins.info.masks_1x, key=len))
            sink.add("V247", f"{ins.opcode} runs in the vector pipe in {rules.name}: it writes {allowed}, not "
                     f"'.{_mask_letters(dest.mask)}'", _mask_pos(dest))
    if ins.shift not in rules.shifts:
        sink.add("V246", f"_{isa.SHIFT_TEXT[ins.shift]} is a ps.1.4 instruction modifier; {rules.name} has "
                 f"{_shift_names(rules.shifts)} and _sat", ins.pos)
    for src in ins.sources:
        if not _range(src.reg, sink, rules):
            continue
        mod = isa.SOURCE_MODIFIERS[src.modifier]
        if mod.texture_only:
            sink.add("V243", f"{mod.suffix} is a ps.1.4 texld/texcrd modifier; {rules.name} arithmetic sources "
                     "take -, 1-, _bias, _bx2", _modifier_pos(src))
        elif src.modifier not in rules.source_modifiers:
            sink.add("V248", f"'{_without_selector(src)}': the scale-by-two source modifier _x2 is ps.1.4 "
                     f"only; in {rules.name} use an _x2 instruction modifier, or _bx2 for 2 * (x - 0.5)",
                     _modifier_pos(src))
        sw = src.swizzle
        if sw != isa.IDENTITY and sw != (3, 3, 3, 3):
            at = src.selector_pos or src.pos
            if sw == (2, 2, 2, 2) and dest.mask != "w":
                sink.add("V244", f"'{_written(sink, src.pos, src)}': in {rules.name} the blue replicate .b "
                         "reads only into an instruction that writes .a alone", at)
            elif sw != (2, 2, 2, 2):
                sink.add("V244", f"'{_written(sink, src.pos, src)}': {rules.name} arithmetic sources take no "
                         "selector, the alpha replicate .a, or (writing .a alone) the blue replicate .b", at)
    if ins.info.distinct_dest_1x and any(src.reg == dest.reg for src in ins.sources):
        sink.add("V257", f"{ins.opcode} in {rules.name} cannot write a register it reads; write {dest.reg}'s "
                 "result to another register", dest.reg.pos)
    if ins.opcode == "cnd":
        cond = ins.sources[0]
        if cond.reg != Register("r", 0) or cond.swizzle != (3, 3, 3, 3):
            sink.add("V263", f"cnd's condition in {rules.name} is r0.a (d = r0.a > 0.5 ? s1 : s2); write "
                     f"'cnd {dest}, r0.a, ...' instead of '{_written(sink, cond.pos, cond)}'", cond.pos)


def _texture_1x(ins: Instruction, rules: isa.VersionRules, tex_dests: dict[int, Instruction],
                sink: DiagnosticSink) -> None:
    """A ps.1.1-1.3 texture instruction: t(m) names its stage, each t(m) is the result of one texture
    instruction, sources are earlier t(n) (and texm3x3spec's c#), whole registers, only _bx2 where the
    version allows it, and no instruction modifier or write mask."""
    info = ins.info
    dest = ins.dest
    assert dest is not None
    if ins.shift or ins.saturate:
        sink.add("V241", f"texture instructions take no instruction modifier; write '{ins.opcode}' without "
                 f"{_shift_names(rules.shifts)} _sat", ins.pos)
    if dest.mask != "xyzw":
        sink.add("V253", f"{ins.opcode} names a whole texture register and takes no write mask; write "
                 f"'{dest.reg}'", _mask_pos(dest))
    dest_t = False
    if _range(dest.reg, sink, rules):
        if dest.reg.file != "t":
            sink.add("V211", f"{ins.opcode} cannot name {dest.reg}: a {rules.name} texture instruction names a "
                     f"texture register t0-t{rules.registers['t'].count - 1} (its stage and result)", dest.reg.pos)
        else:
            dest_t = True
            if ins.opcode != "texkill":
                first = tex_dests.setdefault(dest.reg.index, ins)
                if first is not ins:
                    sink.add("V264", f"{dest.reg} already took the result of '{first.opcode}' on line "
                             f"{first.pos.line}; each t# is written by one texture instruction (its stage's)",
                             dest.reg.pos)
    for k, src in enumerate(ins.sources):
        files = info.src_files[k]
        if not _range(src.reg, sink, rules):
            continue
        if src.reg.file not in files:
            allowed = " or ".join(f"{f}#" for f in files)
            what = "an earlier texture result t(n)" if files == ("t",) else "a constant holding the eye ray"
            sink.add("V250", f"{ins.opcode} source {k} cannot be {src.reg}; it must be {allowed} ({what})",
                     src.reg.pos)
            continue
        if src.modifier != "none":
            bx2 = info.bx2_from
            if src.modifier == "bx2" and bx2 is not None and rules.minor >= bx2 and files == ("t",):
                pass
            elif src.modifier == "bx2" and bx2 is not None and files == ("t",):
                sink.add("V242", f"'{_written(sink, src.pos, src)}': _bx2 on a {ins.opcode} source needs "
                         f"ps.1.{bx2} or later", _modifier_pos(src))
            else:
                extra = " except _bx2" if bx2 is not None and files == ("t",) else ""
                sink.add("V242", f"'{_written(sink, src.pos, src)}': {ins.opcode} takes no source "
                         f"modifier{extra} in {rules.name}", _modifier_pos(src))
        if src.swizzle != isa.IDENTITY:
            sink.add("V266", f"'{_written(sink, src.pos, src)}': a texture instruction reads a whole register; "
                     f"remove the selector", src.selector_pos or src.pos)
        if dest_t and src.reg.file == "t" and src.reg.index >= dest.reg.index:
            sink.add("V265", f"{ins.opcode} {dest.reg} reads {src.reg}; a texture instruction reads the result "
                     f"of an earlier stage, so the source is a lower register than t{dest.reg.index}",
                     src.reg.pos)


def _matrix_sequences(tex: list[Instruction], sink: DiagnosticSink) -> None:
    """texm3x2pad then texm3x2tex/depth; texm3x3pad twice then texm3x3tex/spec/vspec/texm3x3: one after the
    other, on consecutive t registers, all reading the same t(n) (docs/reference.md)."""
    k = 0
    while k < len(tex):
        ins = tex[k]
        matrix = ins.info.matrix
        if matrix is None:
            k += 1
            continue
        rows, final = matrix
        pad = f"texm3x{rows}pad"
        if final:
            sink.add("V267", f"{ins.opcode} is the last row of a 3x{rows} matrix; it follows "
                     + ("a texm3x2pad" if rows == 2 else "two texm3x3pad") + " on the registers just below "
                     f"its own, e.g. {_sequence_example(rows, ins.opcode)}", ins.pos)
            k += 1
            continue
        seq = [ins]
        j = k + 1
        while len(seq) < rows and j < len(tex) and tex[j].info.matrix == (rows, len(seq) == rows - 1):
            seq.append(tex[j])
            j += 1
        if len(seq) < rows:
            at = tex[j] if j < len(tex) else seq[-1]
            sink.add("V267", f"the {pad} on line {ins.pos.line} begins a 3x{rows} matrix, which takes "
                     f"{rows} texture instructions one after the other: {_sequence_example(rows)}", at.pos)
            k = j
            continue
        base, src = seq[0].dest, seq[0].sources[0].reg
        assert base is not None
        for step, x in enumerate(seq[1:], start=1):
            assert x.dest is not None
            if x.dest.reg.index != base.reg.index + step:
                sink.add("V268", f"{x.opcode} writes {x.dest.reg}; row {step + 1} of the matrix begun on "
                         f"line {seq[0].pos.line} writes t{base.reg.index + step} (consecutive registers)",
                         x.dest.reg.pos)
            if x.sources[0].reg != src:
                sink.add("V268", f"{x.opcode} reads {x.sources[0].reg}; every row of the matrix begun on "
                         f"line {seq[0].pos.line} reads the same vector, {src}", x.sources[0].reg.pos)
        k = j


def _sequence_example(rows: int, last: str | None = None) -> str:
    if rows == 2:
        return f"'texm3x2pad t1, t0' then '{last or 'texm3x2tex'} t2, t0'"
    return f"'texm3x3pad t1, t0', 'texm3x3pad t2, t0', then '{last or 'texm3x3tex'} t3, t0'"


#: Why a ps.1.1-1.3 register holds no value when read: never written, or the destination of an
#: instruction that leaves it without one (a pad row, texm3x2depth).
_NO_RESULT = "V269"


def _dataflow_1x(layout: _Layout, program: ParsedListing, rules: isa.VersionRules, sink: DiagnosticSink) -> None:
    """Read before write per component of r# and t# in ps.1.1-1.3 (t# take their value from a texture
    instruction, or from arithmetic), and r0 as the output."""
    state: dict[tuple[str, int], list[str | None]] = {
        (f, i): [_NEVER] * 4 for f in ("r", "t") for i in range(rules.registers[f].count)}
    leaver: dict[int, Instruction] = {}
    claimed: dict[int, Instruction] = {}  # t(n) read by a texbem/texbeml: only their kind reads it again
    r0_written = False
    for issue in layout.issues:
        first_writes: set[tuple[str, int, int]] = set()
        writes: list[tuple[Register, tuple[int, ...], str | None]] = []
        for half, ins in enumerate(issue.instrs):
            tex = ins.info.kind == "tex"
            for src in ins.sources:
                reg = src.reg
                key = (reg.file, reg.index)
                if key not in state:
                    continue
                if reg.file == "t" and reg.index in claimed and not ins.info.claims_source:
                    by = claimed[reg.index]
                    sink.add("V277", f"{reg} was read by '{by.opcode}' on line {by.pos.line}; after that only "
                             "texbem and texbeml may read it: read another register here", src.pos)
                if reg.file == "t" and ins.info.claims_source:
                    claimed.setdefault(reg.index, ins)
                comps = (0, 1, 2) if tex else _components_read(ins, src)
                missing: dict[str, list[int]] = {}
                for c in comps:
                    why = state[key][c]
                    if why is not None:
                        missing.setdefault(why, []).append(c)
                for code, lanes in missing.items():
                    if code == _NO_RESULT:
                        by = leaver[reg.index]
                        sink.add("V269", f"{reg} holds no value: '{by.opcode}' on line {by.pos.line} computes a "
                                 "row of a matrix (or the depth) and writes no colour to it", src.pos)
                        continue
                    msg = _unwritten_message(code, reg, lanes, half == 1 and any(
                        (reg.file, reg.index, c) in first_writes for c in lanes))
                    if reg.file == "t":
                        msg += (f"; a t# takes its value from its stage's texture instruction (e.g. 'tex "
                                f"{reg}') or from arithmetic")
                    sink.add(code, msg, src.pos)
            dest = ins.dest
            if dest is None or not _in_range(dest.reg, rules) or dest.reg.file not in ("r", "t"):
                continue
            if tex:
                if ins.opcode == "texkill" or dest.reg.file != "t":
                    continue
                if not ins.info.writes:
                    leaver[dest.reg.index] = ins
                    writes.append((dest.reg, (0, 1, 2, 3), _NO_RESULT))
                    continue
                writes.append((dest.reg, (0, 1, 2, 3), None))
            else:
                writes.append((dest.reg, dest.components, None))
            first_writes |= {(dest.reg.file, dest.reg.index, c) for c in dest.components}
        # both halves of a pair read before either writes
        for reg, written, why in writes:
            for c in written:
                state[(reg.file, reg.index)][c] = why
            r0_written = r0_written or (reg.file == "r" and reg.index == 0 and why is None)
    if not r0_written:
        last = program.statements[-1].pos if program.statements else (
            program.version.pos if program.version else Pos(1, 1, 1))
        sink.add("V275", "r0 is never written; the value of r0 at the end of the shader is the pixel "
                 "colour, so write it (e.g. 'mov r0, t0' after 'tex t0')", last)


# ---------------------------------------------------------------------------------------------------
# entry points


def validate_program(program: ParsedListing, options: LanguageOptions = DEFAULT_OPTIONS) -> list[Diagnostic]:
    """Check a parsed program against every rule of its version (ps.1.1, 1.2, 1.3 or 1.4).

    Parameters
    ----------
    program: the parsed (or decoded) program.
    options: the choices for the UNCONFIRMED rules (``ps14.options``).

    Returns
    -------
    list[Diagnostic]: every problem found, sorted by line, column and code; empty for a valid
    program. Never raises for a bad program.

    References
    ----------
    docs/reference.md.
    """
    sink = DiagnosticSink(program.source, program.filename)
    # The passes make objects in proportion to the listing (issues, diagnostics), none in a cycle,
    # while the program's statements are all alive: each of the collector's passes would walk them
    # all (parse pauses it while it builds them, for the same reason).
    with _collector_paused():
        layout = _structure(program, sink, options)
        version = program.version
        if version is not None and unsupported_version(version) is not None:
            pass  # one diagnostic for the version (V202): its instructions are another language's
        elif program.minor == 4:
            _operands(layout, sink, options)
            _slots(layout, sink, options)
            _dataflow(layout, program, sink, options)
        else:
            rules = program.rules
            _operands_1x(layout, rules, sink, options)
            _slots(layout, sink, options, rules)
            _dataflow_1x(layout, program, rules, sink)
        found = sink.sorted()
    if program.origin is not None:
        # Positions in a preprocessed listing's text -> the files and lines the user wrote.
        return program.origin.remap(found)
    return found


#: The rules Microsoft's assembler enforces even with validation skipped (D3DCOMPILE_SKIP_VALIDATION):
#: a register number outside the version's register file (r5 or t5 in ps_1_3) is an assembler
#: error, not a validation error, as Wine's ``dlls/d3dcompiler_43/tests/asm.c`` ``failure_test``
#: (shaders 22 and 32) expects of D3DAssemble. A version ps14 does not run (V202) has no encoding
#: here at all, so it is refused with its position rather than as a bytecode error.
ASSEMBLER_CODES: frozenset[str] = frozenset({"V202", "V210"})


def assembler_errors(diagnostics: Sequence[Diagnostic]) -> list[Diagnostic]:
    """Those of a program's ``diagnostics`` (:func:`validate_program`) that stop an encoding even
    with validation skipped (:data:`ASSEMBLER_CODES`); empty when the program can be encoded."""
    return [d for d in diagnostics if d.code in ASSEMBLER_CODES]


def validate(text: str, filename: str = "<string>",
             options: LanguageOptions = DEFAULT_OPTIONS, *,
             defines: Mapping[str, str | int | float | None] | None = None,
             include_dirs: Sequence[str | os.PathLike[str]] = ()) -> list[Diagnostic]:
    """Parse and validate a listing: syntax errors if it does not parse, else validation problems.

    ``defines`` and ``include_dirs`` go to the preprocessor (:func:`ps14.parse.parse`).

    Returns
    -------
    list[Diagnostic]: sorted; empty for a valid listing. Never raises for bad text.
    """
    try:
        program = parse(text, filename, options, defines=defines, include_dirs=include_dirs)
    except ShaderError as err:
        return list(err.diagnostics)
    return validate_program(program, options)
