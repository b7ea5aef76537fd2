"""The tree's frozen dataclasses (and diagnostics) keep what their declarations say with the
``__init__`` that ``ps14.tree.slot_init`` writes: parameters, defaults, default factories,
immutability, equality, ``dataclasses.replace`` and pickling."""

from __future__ import annotations

import dataclasses
import inspect
import pickle

import pytest

from ps14 import tree
from ps14.diagnostics import Diagnostic
from ps14.tree import Dest, Instruction, Pos, Register, Source, slot_init

CLASSES = [tree.Pos, tree.Register, tree.Source, tree.Dest, tree.Instruction, tree.Define, tree.PhaseMarker,
           tree.Version, tree.ParsedListing, Diagnostic]


def _reference(cls: type) -> type:
    """The class as plain ``dataclass(frozen=True)`` declares it, with the generated ``__init__``."""
    fields = [(f.name, f.type, dataclasses.field(default=f.default, default_factory=f.default_factory,
                                                 compare=f.compare, repr=f.repr))
              for f in dataclasses.fields(cls)]
    return dataclasses.make_dataclass(cls.__name__, fields, frozen=True)


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_the_parameters_are_the_dataclass_ones(cls: type) -> None:
    ours = inspect.signature(cls.__init__).parameters  # type: ignore[misc]
    theirs = inspect.signature(_reference(cls).__init__).parameters  # type: ignore[misc]
    assert list(ours) == list(theirs)
    for name, p in ours.items():
        q = theirs[name]
        assert p.kind == q.kind
        if q.default is inspect.Parameter.empty or repr(q.default) == "<factory>":
            assert repr(p.default) == repr(q.default), name
        else:
            assert p.default == q.default, name


def test_defaults_and_factories() -> None:
    r = Register("r", 1)
    assert r.pos == Pos(0, 0, 0)
    src = Source(r)
    assert (src.modifier, src.swizzle, src.selector_pos) == ("none", (0, 1, 2, 3), None)
    assert src.pos is not Source(r).pos  # a default factory makes a new one each time
    ins = Instruction("mov", Dest(r), (src,))
    assert (ins.shift, ins.saturate, ins.coissue, ins.text) == (0, False, False, "")
    d = Diagnostic("V270", "message", line=3)
    assert (d.col, d.filename, d.severity, d.included_from) == (0, "<string>", "error", ())
    assert Pos(line=1, end_col=3, col=2) == Pos(1, 2, 3)


def test_frozen_and_compared_as_declared() -> None:
    p = Pos(1, 2, 3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.col = 5  # type: ignore[misc]
    assert Register("r", 1, Pos(1, 1, 3)) == Register("r", 1, Pos(9, 9, 9))  # pos is compare=False
    assert hash(Register("r", 1, p)) == hash(Register("r", 1))
    assert dataclasses.replace(p, col=5) == Pos(1, 5, 3)
    with pytest.raises(TypeError):
        Pos(1, 2)  # type: ignore[call-arg]
    with pytest.raises(TypeError):
        Pos(1, 2, 3, 4)  # type: ignore[call-arg]


@pytest.mark.parametrize("obj", [Source(Register("t", 2, Pos(4, 5, 7)), "dw", (0, 1, 3, 3)),
                                 Diagnostic("P100", "unexpected", 2, 3, 4, "line", "f.psh")])
def test_pickled_and_back(obj: object) -> None:
    back = pickle.loads(pickle.dumps(obj))
    assert back == obj and repr(back) == repr(obj)


def test_slot_init_takes_only_what_it_can_write() -> None:
    @slot_init
    @dataclasses.dataclass(frozen=True, slots=True)
    class Pair:
        a: int
        b: list[int] = dataclasses.field(default_factory=list)

    x, y = Pair(1), Pair(1)
    assert x.b == [] and x.b is not y.b and Pair(2, [3]).b == [3]

    @dataclasses.dataclass(frozen=True, slots=True)
    class Checked:
        a: int

        def __post_init__(self) -> None:
            pass

    @dataclasses.dataclass(frozen=True)
    class Plain:
        a: int

    @dataclasses.dataclass(frozen=True, slots=True, kw_only=True)
    class Keywords:
        a: int

    @dataclasses.dataclass(frozen=True, slots=True)
    class InitOnly:
        a: int
        b: dataclasses.InitVar[int] = 0

    for cls in (Checked, Plain, Keywords, InitOnly):
        with pytest.raises(TypeError, match="slot_init takes"):
            slot_init(cls)
