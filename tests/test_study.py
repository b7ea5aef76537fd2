"""The speed/accuracy study: term isolation, error statistics, Pareto front, cost experiment, CLI."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ps14.cubemaps import diffuse_from_lights, reflection_from_lights
from ps14.study import common, runner
from ps14.study.runner import StudyConfig


@pytest.fixture(scope="module")
def setup() -> common.Setup:
    return common.make_setup("lights", 32)


def _textures(setup: common.Setup, size: int = 32, source: str = "float") -> dict[int, object]:
    sc = setup.scene
    refl = reflection_from_lights(sc.lights, size, sc.exponent, sc.reflection_ambient, "float", sc.center)
    diff = common.lights_diffuse(source, sc.lights, sc.ambient, size, sc.center)
    return {**setup.textures, 2: common.cube_texture(refl), 4: common.cube_texture(diff)}


def test_terms_add_up_to_the_colour(setup: common.Setup) -> None:
    """Black cubes isolate the terms: diffuse-only + specular-only = the full listing (unsaturated, ideal)."""
    prog = common.chapter_plan()
    out = common.render_terms(prog, setup.inputs, _textures(setup), "ideal")  # type: ignore[arg-type]
    m = setup.truth.mask
    total = out["diffuse"][..., :3] + out["specular"][..., :3]
    unsat = m & (total.max(axis=-1) < 0.999)
    assert unsat.sum() > 100
    np.testing.assert_allclose(out["color"][..., :3][unsat], total[unsat], atol=1e-9)


def test_float_map_is_close_to_truth(setup: common.Setup) -> None:
    prog = common.chapter_plan()
    stats = common.term_stats(common.render_terms(prog, setup.inputs, _textures(setup, 64), "ideal"),  # type: ignore[arg-type]
                              setup.truth)
    assert stats["diffuse"].p99 < 1.5 and stats["diffuse"].max < 4
    assert stats["color"].mean < stats["color"].p99 <= stats["color"].max


def test_error_stats_units() -> None:
    truth = np.zeros((2, 2, 3))
    out = truth.copy()
    out[0, 0, 1] = 2 / 255
    st = common.error_stats(out, truth, np.ones((2, 2), bool))
    assert st.max == pytest.approx(2.0) and st.mean == pytest.approx(0.5)


def test_pareto_front() -> None:
    times = [1.0, 2.0, 3.0, 0.5, 2.5]
    errors = [5.0, 3.0, 4.0, 9.0, 1.0]
    assert common.pareto_front(times, errors) == [3, 0, 1, 4]


def test_lights_cost_and_crossover() -> None:
    pts = runner.lights_cost([1, 8], frame=16, max_passes=2, repeat=1)
    assert [p.passes_measured for p in pts] == [1, 2]
    assert all(p.cube_s > 0 and p.multipass_s > 0 for p in pts)
    fake = [common.CostPoint(1, 1.0, 1.0, 1.0, 1, 0, 0), common.CostPoint(10, 1.0, 1.0, 10.0, 10, 0, 0)]
    assert runner.crossover(fake) == pytest.approx(2.0)


def test_dim_lights_vanish_in_hardware_accumulation() -> None:
    """1024 lights sharing a total colour of ~0.9 are each below half an 8-bit step: the map is only ambient."""
    lights = common.random_lights(1024)
    faces = diffuse_from_lights(lights, (0.05, 0.05, 0.07), 8, "hardware")
    assert faces.max() <= round(0.07 * 255)


def test_quick_study_writes_csv_and_charts(tmp_path: Path) -> None:
    cfg = StudyConfig(frame=16, sizes=(8,), models=("r200", "ideal"), filters=("linear",),
                      light_sources=("hardware",), probe_sources=("sh9",), repeat=1, reference_patch=4,
                      light_counts=(1, 4), cost_frame=16, max_passes=2, sweep_frame=16)
    pytest.importorskip("matplotlib")
    # The sweeps run at frame 16 here: only the plumbing is checked; test_stability.py pins their boundaries.
    res = runner.run_study(cfg, tmp_path, progress=False)
    rows = list(csv.DictReader((tmp_path / "study.csv").open()))
    assert len(rows) == 2 + 2 + 2  # lights + reference + probe
    assert {"color_p99", "diffuse_max", "specular_mean", "build_s", "frame_s"} <= set(rows[0])
    for name in ("pareto", "face_size", "lights_cost", "sweep_eye_scale", "sweep_sh_ringing"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000
        assert (tmp_path / f"{name}.svg").exists()
    assert res.methods[2].engine == "reference" and "bit-identical" in res.methods[2].note
    ps11 = list(csv.DictReader((tmp_path / "ps11.csv").open()))
    assert {(r["model"], r["form"], r["term"]) for r in ps11} == {
        (m, f, t) for m in ("r200", "ideal") for f in ("ps.1.4 chapter", "ps.1.1 two passes")
        for t in ("diffuse", "specular")}


def test_cli_study_registered() -> None:
    from ps14.cli import COMMANDS, build_parser

    assert "study" in COMMANDS
    args = build_parser().parse_args(["study", "--quick", "-o", "x"])
    assert args.quick and args.output == "x"


def test_lights_cost_warms_up_before_timing(monkeypatch: pytest.MonkeyPatch) -> None:
    """Each count runs one untimed pass before the timed ones: the first run of a setup prepares its
    textures, which would be charged to the smallest count alone and move the crossover."""
    passes: list[object] = []
    real_run = runner.run

    def counting(*args: object, **kwargs: object) -> object:
        if kwargs.get("constants"):  # a multipass pass (the cube-map render sets no constants)
            passes.append(args[0])
        return real_run(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(runner, "run", counting)
    runner.lights_cost([1, 3], frame=8, repeat=1)
    assert len(passes) == (1 + 1) + (1 + 3)  # a warm-up pass, then N passes, per count


def test_chart_labels_of_close_front_points_are_merged() -> None:
    from ps14.study.charts import front_labels

    times, errs = [40.0, 41.0, 100.0, 1000.0], [7.0, 6.9, 2.0, 1.9]
    got = front_labels([0, 1, 2, 3], times, errs, ["a", "b", "c", "d"])
    assert got == [(0, ["a", "b"]), (2, ["c"]), (3, ["d"])]


def test_study_needs_matplotlib_before_it_starts(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main
    from ps14.study import charts

    monkeypatch.setattr(charts, "chart_library_installed", lambda: False)
    started: list[bool] = []
    monkeypatch.setattr(runner, "chapter_plan", lambda: started.append(True))
    assert main(["study", "--quick", "-o", str(tmp_path / "s")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "matplotlib, which is not installed" in err[0] and "ps14[charts]" in err[0]
    assert not started and not (tmp_path / "s").exists()


def test_ps11_form_of_the_chapter_matches_the_ps14_listing() -> None:
    from ps14.study.ps11 import ps11_form

    rows = {(r["model"], r["form"], r["term"]): r for r in ps11_form(frame=32, size=8, models=("r200", "float32"))}
    for model in ("r200", "float32"):
        for term in ("diffuse", "specular"):
            a, b = rows[(model, "ps.1.4 chapter", term)], rows[(model, "ps.1.1 two passes", term)]
            assert a["pixels"] == b["pixels"] > 100
            # The same cube reads at N and at the reflection, from another program: within a tenth
            # of a step on average, and no worse than the ps.1.4 listing where it is worst.
            assert abs(a["mean"] - b["mean"]) < 0.1 and b["p99"] <= a["p99"] + 1


def test_front_labels_are_placed_clear_of_each_other() -> None:
    """Labels of crowded front points (the probe panel's SH25 cluster) overprinted; declutter
    moves each to the first free offset inside its axes."""
    pytest.importorskip("matplotlib")
    from ps14.study import charts

    plt = charts._plt()
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.scatter([100, 110, 120, 1000], [2.0, 1.9, 1.85, 0.5])
    labels = [ax.annotate(f"float32 sh25 {n} linear", (x, y), xytext=(8, 0), textcoords="offset points",
                          va="center", fontsize=7)
              for n, (x, y) in enumerate([(100, 2.0), (110, 1.9), (120, 1.85), (118, 1.86), (1000, 0.5)])]
    fig.canvas.draw()
    assert charts.label_boxes_overlap(fig, labels)
    charts.declutter(fig, labels)
    assert not charts.label_boxes_overlap(fig, labels)
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    for a in labels:
        box = a.get_window_extent(renderer)
        assert frame.x0 <= box.x0 and box.x1 <= frame.x1
    plt.close(fig)


STUDY_DIR = Path(__file__).resolve().parents[1] / "docs" / "study"


def test_study_csvs_read_back_as_written(tmp_path: Path) -> None:
    """What records.read_study reads from docs/study writes back as the same CSVs (runner.write_csv,
    SweepResult.rows, sweeps.boundary_rows), derived columns aside: nothing is lost or reordered."""
    from ps14.study import records, sweeps

    rec = records.read_study(STUDY_DIR)
    runner.write_csv(tmp_path / "study.csv", [m.row() for m in rec.methods])
    runner.write_csv(tmp_path / "lights_cost.csv", [{**p.__dict__, "cube_s": p.cube_s} for p in rec.cost])
    runner.write_csv(tmp_path / "sweeps.csv", [row for res in rec.sweeps.values() for row in res.rows()])
    runner.write_csv(tmp_path / "boundaries.csv", sweeps.boundary_rows(rec.sweeps))
    for name, derived in (("study.csv", "total_s"), ("lights_cost.csv", "cube_s"), ("sweeps.csv", None),
                          ("boundaries.csv", None)):
        want = list(csv.DictReader((STUDY_DIR / name).open()))
        got = list(csv.DictReader((tmp_path / name).open()))
        for row in want + got:
            row.pop(derived or "", None)
        assert got == want, name
    assert {n: r.log_x for n, r in rec.sweeps.items()} == sweeps.LOG_GRID


@pytest.mark.parametrize("edit, message", [
    (lambda d: (d / "lights_cost.csv").unlink(), "lights_cost.csv: no such file"),
    (lambda d: (d / "study.csv").write_text(""), "study.csv: empty"),
    (lambda d: (d / "study.csv").write_text("scene,model\nlights,r200\n"), "study.csv: no column 'source'"),
    (lambda d: (d / "sweeps.csv").write_bytes(b"\xff\xfe"), "sweeps.csv: not UTF-8 text"),
    (lambda d: _edit_line(d / "lights_cost.csv", 3, lambda s: s.replace(",2,", ",x,", 1)),
     "lights_cost.csv:3: column 'passes_measured': 'x' is not a whole number"),
    (lambda d: _edit_line(d / "study.csv", 5, lambda s: s.rsplit(",", 1)[0]),
     "study.csv:5: 23 fields where the header has 24"),
    (lambda d: _edit_line(d / "study.csv", 2, lambda s: s.replace(",point,", ",cubic,", 1)),
     "study.csv:2: column 'filter': 'cubic' is not one of point, linear"),
    (lambda d: _edit_line(d / "sweeps.csv", 2, lambda s: s.replace("eye_scale", "eye_size", 1)),
     "sweeps.csv:2: column 'sweep': 'eye_size' is not one of"),
    (lambda d: _edit_line(d / "boundaries.csv", 2, lambda s: s.replace("4.06695", "nan", 1)),
     "boundaries.csv:2: column 'measured': 'nan' is not a boundary"),
])
def test_redraw_names_the_file_of_a_bad_csv(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                            monkeypatch: pytest.MonkeyPatch, edit: Any, message: str) -> None:
    """A missing or malformed CSV is one ``ps14:`` line naming the file (and line), exit 2, before
    any chart is drawn; the folder's charts are untouched."""
    import shutil

    from ps14.cli import main
    from ps14.study import charts

    monkeypatch.setattr(charts, "chart_library_installed", lambda: True)
    drawn: list[object] = []
    monkeypatch.setattr(charts, "write_all", lambda *a: drawn.append(a))
    d = tmp_path / "study"
    shutil.copytree(STUDY_DIR, d, ignore=shutil.ignore_patterns("*.svg", "sweep_*.png"))
    before = (d / "pareto.png").read_bytes()
    edit(d)
    assert main(["study", "--redraw", str(d)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"ps14: {d}") and message in err[0], err
    assert not drawn and (d / "pareto.png").read_bytes() == before


def _edit_line(path: Path, line: int, change: Any) -> None:
    lines = path.read_text().splitlines(keepends=True)
    lines[line - 1] = change(lines[line - 1].rstrip("\n")) + "\n"
    path.write_text("".join(lines))


def test_redraw_needs_matplotlib_and_an_existing_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    from ps14.cli import main
    from ps14.study import charts

    assert main(["study", "--redraw", str(tmp_path / "nowhere")]) == 2
    assert "nowhere: no such folder" in capsys.readouterr().err
    monkeypatch.setattr(charts, "chart_library_installed", lambda: False)
    assert main(["study", "--redraw", str(STUDY_DIR)]) == 2
    assert "matplotlib, which is not installed" in capsys.readouterr().err


def test_redraw_writes_into_the_output_folder_when_given(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                        capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main
    from ps14.study import charts

    monkeypatch.setattr(charts, "chart_library_installed", lambda: True)
    into: list[Path] = []
    monkeypatch.setattr(charts, "write_all", lambda out, *a: into.append(out))
    assert main(["study", "--redraw", str(STUDY_DIR), "-o", str(tmp_path / "charts")]) == 0
    assert into == [tmp_path / "charts"]
    assert main(["study", "--redraw", str(STUDY_DIR)]) == 0
    assert into[1] == STUDY_DIR
