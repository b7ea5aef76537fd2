"""Random valid ps.1.1-1.3 listings for property tests (hypothesis).

:func:`ps1x_programs` draws a version and spelling, an optional ``def``, 1-4 texture instructions on
t0, t1 ... in stage order (tex, texcoord, texbem, texreg2ar/gb, from ps.1.2 texdp3tex and texreg2rgb,
the texm3x2 and texm3x3 sequences with texm3x2depth in ps.1.3), then arithmetic on r1 with source and
instruction modifiers and a co-issued pair, and ``mov r0``: every listing passes the validator.
"""

from __future__ import annotations

from hypothesis import strategies as st

from ps14 import isa

_ARITH_1X = {1: ["mov", "add", "sub", "mul", "mad", "lrp", "dp3"], 2: ["mov", "add", "mul", "mad", "dp4", "cmp"]}


@st.composite
def ps1x_programs(draw: st.DrawFn) -> str:
    """A valid ps.1.1-1.3 listing: texture instructions on t0.. in order, then arithmetic on r0/r1/t#."""
    minor = draw(st.sampled_from([1, 2, 3]))
    lines = [draw(st.sampled_from([f"ps.1.{minor}", f"ps_1_{minor}"]))]
    if draw(st.booleans()):
        vals = draw(st.lists(st.sampled_from(["0", "0.5", "-1", "1", "0.25"]), min_size=4, max_size=4))
        lines.append("def c1, " + ", ".join(vals))
    written = ["v0", "v1", "c0", "c1"]
    n_tex = draw(st.integers(1, 4))
    lines.append(draw(st.sampled_from(["tex t0", "texcoord t0"])))
    written.append("t0")
    m = 1
    while m < n_tex:
        kinds = ["tex", "texcoord", "texkill", "texbem", "texbeml", "texreg2ar", "texreg2gb"] + (
            ["texdp3tex", "texdp3", "texreg2rgb"] if minor >= 2 else [])
        if m + 1 < n_tex:
            kinds.append("m3x2")
        if m + 2 < n_tex:
            kinds.append("m3x3")
        kind = draw(st.sampled_from(kinds))
        vec = draw(st.sampled_from([w for w in written if w.startswith("t")]))  # a matrix's vector
        if kind == "texkill":
            lines.append(f"texkill t{m}")  # tests coordinates m; t(m) takes no value
            m += 1
            continue
        if kind in ("tex", "texcoord"):
            lines.append(f"{kind} t{m}")
        elif kind == "m3x2":
            last = draw(st.sampled_from(["texm3x2tex"] + (["texm3x2depth"] if minor == 3 else [])))
            lines += [f"texm3x2pad t{m}, {vec}", f"{last} t{m + 1}, {vec}"]
            if last == "texm3x2tex":
                written.append(f"t{m + 1}")
            m += 2
            continue
        elif kind == "m3x3":
            last = draw(st.sampled_from(["texm3x3tex", "texm3x3vspec", "texm3x3spec c0"]
                                        + (["texm3x3"] if minor >= 2 else [])))
            mod = draw(st.sampled_from(["", "_bx2"]))
            final = (f"texm3x3spec t{m + 2}, {vec}{mod}, c0" if last.endswith("c0")
                     else f"{last} t{m + 2}, {vec}{mod}")
            lines += [f"texm3x3pad t{m}, {vec}{mod}", f"texm3x3pad t{m + 1}, {vec}{mod}", final]
            written.append(f"t{m + 2}")
            m += 3
            continue
        else:
            src = draw(st.sampled_from([w for w in written if w.startswith("t")]))
            lines.append(f"{kind} t{m}, {src}")
            if kind in ("texbem", "texbeml"):
                written.remove(src)  # only texbem/texbeml read it again (V277)
        written.append(f"t{m}")
        m += 1
    sources = list(written)  # the pads' and texm3x2depth's registers hold no value
    ops = _ARITH_1X[1] + (_ARITH_1X[2] if minor >= 2 else [])
    for _ in range(draw(st.integers(0, 3))):  # three dp4 (two slots each) and the movs still fit in 8
        op = draw(st.sampled_from(ops))
        n = isa.ALL_OPCODES[op].n_src
        first = [s for s in sources if s != "r1"] if op == "cmp" else sources  # cmp may not read its dest
        picked = [draw(st.sampled_from(["c0", "c1", "v0"])) if k else draw(st.sampled_from(first))
                  for k in range(n)]
        mod = draw(st.sampled_from(["", "_bx2", "_bias"]))
        shift = draw(st.sampled_from(["", "_x2", "_x4", "_d2", "_sat", "_x2_sat"]))
        lines.append(f"{op}{shift} r1, {picked[0]}{mod}" + "".join(f", {p}" for p in picked[1:]))
        sources.append("r1")
        if draw(st.booleans()):
            lines.append("nop")
    lines.append(f"mov r0, {draw(st.sampled_from(sources))}")
    if draw(st.booleans()):
        lines.append(f"mov r0.rgb, {draw(st.sampled_from(sources))}")
        lines.append(f"+mul r0.a, {draw(st.sampled_from(sources))}, c1.a")
    return "\n".join(lines) + "\n"
