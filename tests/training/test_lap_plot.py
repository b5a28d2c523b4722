"""The run's lap_curve.png: one curve per test, each under the label of the test it belongs to
(the in-style test and the held-out styles are not swapped)."""

from __future__ import annotations

from types import SimpleNamespace

from dotloc.training import media
from dotloc.training.media import LapPlot, lap_curve_labels

IN_STYLE = {1: 40.0, 2: 60.0}   # L-mAP 50
HELD_OUT = {1: 55.0, 2: 65.0}   # L-mAP 60


def test_labels_follow_the_stage():
    assert lap_curve_labels({"test": IN_STYLE}) == {"test": IN_STYLE}
    labelled = lap_curve_labels({"test": IN_STYLE, "test_held_out": HELD_OUT})
    assert labelled == {"test, in-style": IN_STYLE, "test_held_out, held-out styles": HELD_OUT}


def test_the_plot_after_both_tests_labels_each_curve_by_its_test(tmp_path, monkeypatch):
    drawn = []
    monkeypatch.setattr(media, "plot_lap_curves", lambda curves, path: drawn.append(dict(curves)))
    plot = LapPlot(tmp_path)
    trainer = SimpleNamespace(is_global_zero=True, loggers=[])
    for stage, curve in (("test", IN_STYLE), ("test_held_out", HELD_OUT)):
        plot.on_test_end(trainer, SimpleNamespace(test_stage=stage, test_results={"ap": curve}))
    assert drawn[0] == {"test": IN_STYLE}
    assert drawn[-1] == {"test, in-style": IN_STYLE, "test_held_out, held-out styles": HELD_OUT}


def test_the_png_legend_names_each_curve_with_its_own_lmap(tmp_path):
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    media.plot_lap_curves(lap_curve_labels({"test": IN_STYLE, "test_held_out": HELD_OUT}), ax=ax)
    legend = [text.get_text() for text in ax.get_legend().get_texts()]
    assert legend == ["test, in-style (L-mAP 50.00)", "test_held_out, held-out styles (L-mAP 60.00)"]
    written = LapPlot(tmp_path)
    written.on_test_end(SimpleNamespace(is_global_zero=True, loggers=[]),
                        SimpleNamespace(test_stage="test", test_results={"ap": IN_STYLE}))
    assert (tmp_path / "lap_curve.png").stat().st_size > 1000
