"""A study's CSVs read back into the records the charts draw, and the charts redrawn from them.

``ps14 study`` writes every number it measures into CSVs (:func:`ps14.study.runner.run_study`):
``study.csv`` (one :class:`~ps14.study.common.MethodResult` a row), ``lights_cost.csv`` (one
:class:`~ps14.study.common.CostPoint` a row), ``sweeps.csv`` (one row per sweep point and per extra
value of each :class:`~ps14.study.sweeps.SweepResult`) and ``boundaries.csv`` (the measured
boundaries). This module reads those four back (:func:`read_study`) and draws every chart again
from them with the study's own chart code (:func:`redraw`, ``ps14 study --redraw DIR``), so a
chart can be redrawn after a change to the chart code without the half-hour run. ``claims.csv``
and ``ps11.csv`` hold no chart's data and are not read.

The CSVs hold six significant digits (:func:`ps14.study.runner.write_csv`); what is read back is
those values, so a redrawn chart can differ from the run's own only where two values tie within
that rounding (the Pareto front's near-ties).

Every problem with a file is an :class:`~ps14.diagnostics.InputError` naming the file (and the
line, for a bad row) and what is wrong.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ps14.diagnostics import InputError
from ps14.render import ErrorStats
from ps14.study.common import FILTERS, TERMS, CostPoint, MethodResult
from ps14.study.sweeps import LOG_GRID, SWEEPS, SweepResult

#: The CSVs :func:`read_study` reads, in the order it reads them.
CHART_CSVS: tuple[str, ...] = ("study.csv", "lights_cost.csv", "sweeps.csv", "boundaries.csv")

#: The scenes and engines a row of ``study.csv`` can name (what :func:`ps14.study.runner.run_study` runs).
SCENES: tuple[str, ...] = ("lights", "probe")


ENGINES: tuple[str, ...] = ("numpy", "reference")


@dataclass
class StudyRecord:
    """What the charts of one study draw, as its CSVs hold it.

    Attributes
    ----------
    methods: the rows of ``study.csv``, in file order.
    cost: the rows of ``lights_cost.csv``, in file order (increasing light count).
    sweeps: ``{sweep name: result}`` from ``sweeps.csv`` and ``boundaries.csv``, in file order.
    """

    methods: list[MethodResult]
    cost: list[CostPoint]
    sweeps: dict[str, SweepResult]


class _Table:
    """The rows of one CSV with their line numbers, and typed access that names file, line and column."""

    def __init__(self, path: Path, columns: Sequence[str]) -> None:
        self.path = path
        try:
            with path.open(newline="", encoding="utf-8") as fh:
                reader = csv.reader(fh)
                header = next(reader, None)
                if not header:
                    raise InputError(f"{path}: empty (a study CSV starts with a header line)")
                missing = [c for c in columns if c not in header]
                if missing:
                    raise InputError(f"{path}: no column {', '.join(repr(c) for c in missing)} in the header "
                                     f"(is this a CSV of ps14 study?)")
                self.rows: list[tuple[int, dict[str, str]]] = []
                for fields in reader:
                    if not fields:
                        continue  # a blank line, as csv.DictReader skips it
                    if len(fields) != len(header):
                        raise InputError(f"{path}:{reader.line_num}: {len(fields)} fields where the header has "
                                         f"{len(header)}")
                    self.rows.append((reader.line_num, dict(zip(header, fields, strict=True))))
        except FileNotFoundError:
            raise InputError(f"{path}: no such file (--redraw reads {', '.join(CHART_CSVS)} of a study's "
                             f"folder)") from None
        except IsADirectoryError:
            raise InputError(f"{path}: is a folder, not a CSV file") from None
        except UnicodeDecodeError:
            raise InputError(f"{path}: not UTF-8 text") from None
        except csv.Error as err:
            raise InputError(f"{path}: not a valid CSV file ({err})") from None
        except OSError as err:
            raise InputError(f"{path}: cannot read: {err.strerror or err}") from None
        if not self.rows:
            raise InputError(f"{path}: no rows after the header")

    def where(self, line: int, column: str) -> str:
        return f"{self.path}:{line}: column {column!r}"

    def number(self, line: int, row: dict[str, str], column: str, minimum: float | None = None,
               finite: bool = True) -> float:
        """The float in ``column`` (``nan``/``inf`` allowed unless ``finite``), at least ``minimum``."""
        text = row[column].strip()
        try:
            value = float(text)
        except ValueError:
            raise InputError(f"{self.where(line, column)}: {text!r} is not a number") from None
        if finite and not math.isfinite(value):
            raise InputError(f"{self.where(line, column)}: {text!r} is not a finite number")
        if minimum is not None and not value >= minimum:
            raise InputError(f"{self.where(line, column)}: {text!r} is below {minimum:g}")
        return value

    def integer(self, line: int, row: dict[str, str], column: str, minimum: int = 0) -> int:
        """The whole number in ``column``, at least ``minimum``."""
        text = row[column].strip()
        try:
            value = int(text)
        except ValueError:
            raise InputError(f"{self.where(line, column)}: {text!r} is not a whole number") from None
        if value < minimum:
            raise InputError(f"{self.where(line, column)}: {text!r} is below {minimum}")
        return value

    def word(self, line: int, row: dict[str, str], column: str, allowed: Sequence[str] | None = None) -> str:
        """The text in ``column``, one of ``allowed`` when given."""
        text = row[column]
        if allowed is not None and text not in allowed:
            raise InputError(f"{self.where(line, column)}: {text!r} is not one of {', '.join(allowed)}")
        return text


#: The columns of ``study.csv`` a :class:`MethodResult` is read from (``total_s`` is derived).
_METHOD_COLUMNS = ("scene", "source", "model", "engine", "size", "filter", "build_s", "reflection_s", "frame_s",
                   "pixels", "note")


_STATS = ("mean", "p99", "max", "pixels")


def read_methods(path: str | os.PathLike[str]) -> list[MethodResult]:
    """The rows of a ``study.csv`` (:meth:`MethodResult.row`) as :class:`MethodResult` s.

    Raises
    ------
    InputError: the file is missing or unreadable, a column is missing, or a value is not what
        the study writes (``path:line: column ...``).
    """
    table = _Table(Path(path), (*_METHOD_COLUMNS, *(f"{t}_{s}" for t in TERMS for s in _STATS)))
    out: list[MethodResult] = []
    for line, row in table.rows:
        errors: dict[str, ErrorStats] = {
            t: ErrorStats(mean=table.number(line, row, f"{t}_mean", 0.0), p99=table.number(line, row, f"{t}_p99", 0.0),
                          max=table.number(line, row, f"{t}_max", 0.0), pixels=table.integer(line, row, f"{t}_pixels"))
            for t in TERMS}
        out.append(MethodResult(
            scene=table.word(line, row, "scene", SCENES), source=table.word(line, row, "source"),
            model=table.word(line, row, "model"), engine=table.word(line, row, "engine", ENGINES),
            size=table.integer(line, row, "size", 1), filter=table.word(line, row, "filter", FILTERS),
            build_s=table.number(line, row, "build_s", 0.0), reflection_s=table.number(line, row, "reflection_s", 0.0),
            frame_s=table.number(line, row, "frame_s", 0.0), pixels=table.integer(line, row, "pixels", 1),
            errors=errors, note=row["note"]))
        if out[-1].total_s <= 0.0:  # the Pareto chart's axis is logarithmic
            raise InputError(f"{table.path}:{line}: build_s + frame_s is 0; a method takes some time")
    return out


def read_cost(path: str | os.PathLike[str]) -> list[CostPoint]:
    """The rows of a ``lights_cost.csv`` as :class:`CostPoint` s (``cube_s`` is derived).

    Raises
    ------
    InputError: as :func:`read_methods`; also light counts that do not increase, and times of 0
        (the chart's axes and the crossover's interpolation are logarithmic).
    """
    table = _Table(Path(path), ("lights", "cube_build_s", "cube_frame_s", "multipass_s", "passes_measured",
                                "cube_p99", "multipass_p99"))
    out: list[CostPoint] = []
    for line, row in table.rows:
        p = CostPoint(lights=table.integer(line, row, "lights", 1),
                      cube_build_s=table.number(line, row, "cube_build_s", 0.0),
                      cube_frame_s=table.number(line, row, "cube_frame_s", 0.0),
                      multipass_s=table.number(line, row, "multipass_s", 0.0),
                      passes_measured=table.integer(line, row, "passes_measured", 1),
                      cube_p99=table.number(line, row, "cube_p99", 0.0),
                      multipass_p99=table.number(line, row, "multipass_p99", 0.0))
        if p.cube_s <= 0.0 or p.multipass_s <= 0.0:
            raise InputError(f"{table.path}:{line}: a time of 0; both methods take some time")
        if out and p.lights <= out[-1].lights:
            raise InputError(f"{table.where(line, 'lights')}: {p.lights} after {out[-1].lights}; the counts "
                             f"increase down the file")
        out.append(p)
    return out


def read_sweeps(sweeps_path: str | os.PathLike[str], boundaries_path: str | os.PathLike[str],
                ) -> dict[str, SweepResult]:
    """The sweeps of a ``sweeps.csv`` (:meth:`SweepResult.rows`) with their measured boundaries
    from a ``boundaries.csv`` (``inf`` there is a boundary never reached: None).

    Raises
    ------
    InputError: as :func:`read_methods`; also an unknown sweep name, a series whose grid differs
        from the other series of its sweep, a boundary of a sweep ``sweeps.csv`` does not hold.
    """
    table = _Table(Path(sweeps_path), ("sweep", "series", "parameter", "x", "metric", "y", "threshold"))
    found: dict[str, dict[str, Any]] = {}
    for line, row in table.rows:
        name = table.word(line, row, "sweep", tuple(SWEEPS))
        sweep = found.setdefault(name, {"parameter": None, "metric": None, "xs": {}, "series": {},
                                        "thresholds": {}, "extra": {}, "line": line})
        series = row["series"]
        if series == "extra":
            sweep["extra"][row["parameter"]] = table.number(line, row, "y", finite=False)
            continue
        sweep["parameter"] = sweep["parameter"] or row["parameter"]
        sweep["metric"] = sweep["metric"] or row["metric"]
        sweep["xs"].setdefault(series, []).append(table.number(line, row, "x"))
        sweep["series"].setdefault(series, []).append(table.number(line, row, "y", finite=False))
        threshold = table.number(line, row, "threshold", finite=False) if row["threshold"].strip() else math.nan
        if not math.isnan(threshold):
            sweep["thresholds"][series] = threshold
    results: dict[str, SweepResult] = {}
    for name, sweep in found.items():
        grids = list(sweep["xs"].values())
        if not grids:
            raise InputError(f"{table.path}:{sweep['line']}: sweep {name!r} has extra values but no series")
        for series, xs in sweep["xs"].items():
            if xs != grids[0]:
                raise InputError(f"{table.path}: sweep {name!r}, series {series!r}: its x values differ from "
                                 f"those of the sweep's first series")
        results[name] = SweepResult(name, sweep["parameter"], sweep["metric"], grids[0], sweep["series"],
                                    sweep["thresholds"], {}, log_x=LOG_GRID[name], extra=sweep["extra"])
    bounds = _Table(Path(boundaries_path), ("sweep", "boundary", "measured"))
    for line, row in bounds.rows:
        name = bounds.word(line, row, "sweep")
        if name not in results:
            raise InputError(f"{bounds.where(line, 'sweep')}: {name!r} is not a sweep of {table.path}")
        value = bounds.number(line, row, "measured", finite=False)
        if math.isnan(value):
            raise InputError(f"{bounds.where(line, 'measured')}: 'nan' is not a boundary (inf: never reached)")
        results[name].boundaries[row["boundary"]] = None if math.isinf(value) else value
    return results


def read_study(folder: str | os.PathLike[str]) -> StudyRecord:
    """The chart data of the study whose CSVs are in ``folder`` (:data:`CHART_CSVS`)."""
    d = Path(folder)
    if not d.is_dir():
        raise InputError(f"{d}: no such folder" if not d.exists() else f"{d}: is a file; give the study's folder")
    return StudyRecord(read_methods(d / "study.csv"), read_cost(d / "lights_cost.csv"),
                       read_sweeps(d / "sweeps.csv", d / "boundaries.csv"))


def redraw(folder: str | os.PathLike[str], out_dir: str | os.PathLike[str] | None = None) -> list[Path]:
    """Every chart of the study in ``folder`` drawn again from its CSVs into ``out_dir`` (default
    ``folder``), all or none (:class:`ps14.outputs.OutputSet`); returns the files written.

    Raises
    ------
    Unavailable: matplotlib is not installed (checked before anything is read).
    InputError: a CSV is missing or malformed (:func:`read_study`), or the output folder cannot take
        the files.
    """
    from ps14.outputs import OutputSet, check_folder
    from ps14.study import charts
    from ps14.study.runner import crossover

    charts.require_chart_library()
    record = read_study(folder)
    out = Path(folder if out_dir is None else out_dir)
    check_folder(out)
    with OutputSet() as outs:
        charts.write_all(out, record.methods, record.cost, record.sweeps, crossover(record.cost))
    return outs.targets


__all__ = ["CHART_CSVS", "StudyRecord", "read_cost", "read_methods", "read_study", "read_sweeps", "redraw"]
