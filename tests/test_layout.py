"""The figure layout checks (reports/layout.py) that every saved figure passes: they catch what a
reader would, from matplotlib's bounding boxes, and the bench's work-precision figure passes them."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from nanoptera.reports import bench, layout  # noqa: E402


def test_overlapping_tick_labels_are_caught():
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot(np.arange(100), np.arange(100))
    ax.set_xticks(np.arange(0, 100, 5), [f"{v}000000" for v in range(0, 100, 5)])
    ax.set_ylabel("y")
    assert any("x tick labels run into each other" in p for p in layout.problems(fig))
    plt.close(fig)


def test_a_legend_over_the_data_is_caught():
    fig, ax = plt.subplots(figsize=(4, 3))
    x = np.linspace(0, 1, 200)
    for k in range(5):
        ax.plot(x, np.full_like(x, 0.9 - 0.01 * k), label=f"series {k}")
    ax.legend(loc="upper left")
    ax.set_ylabel("y")
    assert any("legend covers" in p for p in layout.problems(fig))
    plt.close(fig)


def test_an_unlabelled_row_is_caught_and_a_good_figure_passes():
    fig, axes = plt.subplots(2, 2, layout="constrained")
    for ax in axes.flat:
        ax.plot([1, 2, 3], [1, 4, 9], label="data")
    axes[0, 0].set_ylabel("y")
    found = layout.problems(fig)
    assert sum("no y label in its row" in p for p in found) == 2  # the bottom row's two panels
    axes[1, 0].set_ylabel("y")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside right upper")
    assert layout.problems(fig) == []
    plt.close(fig)


def _point(case: str, scheme: str, evals: int, err: float, kernel: str = "numpy") -> dict:
    return {"case": case, "scheme": scheme, "setting": evals, "error": err, "force_evals": evals,
            "wall_s": evals * 1e-4 * (0.1 if kernel == "compiled" else 1.0), "kernel": kernel}


@pytest.mark.slow  # ~10 s: the full figure drawn, saved and measured (the checks themselves: the tests above)
def test_the_bench_figure_passes(tmp_path, monkeypatch):
    """The work-precision figure of four cases, seven schemes at five settings each, compiled
    kernels and a batched point (the bench's own shape), drawn and checked: no LayoutError."""
    monkeypatch.setattr(bench, "BUILD", tmp_path)
    points = []
    for case in ("diatomic-easy", "diatomic-hard", "woodpile-easy", "woodpile-hard"):
        for i, scheme in enumerate(("verlet", "yoshida4", "blanes_moan4", "resonator", "resonator4", "dop853", "rk45")):
            for n in range(5):
                evals = int(3000 * 2 ** n * (1 + i))
                points.append(_point(case, scheme, evals, 1e-2 * 2.0 ** (-2 * n - i)))
                if scheme in ("verlet", "blanes_moan4"):
                    points.append(_point(case, scheme, evals, 1e-2 * 2.0 ** (-2 * n - i), "compiled"))
    points.append(_point("woodpile-easy", "blanes_moan4-batched", 6000, 3e-5) | {"one_at_a_time_wall_s": 1.0})
    paths = bench.figure({"points": points})
    assert all(p.exists() for p in paths)


@pytest.mark.parametrize("span", [(0.98, 1.05), (0.3, 40.0), (1e-6, 2.0)])
def test_a_ratio_panels_log_axis_labels_its_ticks_as_plain_decimals(span):
    """validation_figure's ratio panel: every label matplotlib puts on its log axis reads 0.98, 1,
    1.02 or 10, never 1.02x10^0; powers of ten only outside 1e-3 to 1e3."""
    from nanoptera.reports.scenes.base import PlainLogLabels
    fig, ax = layout.subplots(1, 1, figsize=(5, 3))
    ax.semilogy([0, 1, 2], [span[0], 1.0, span[1]], "o")
    ax.yaxis.set_major_formatter(PlainLogLabels())
    ax.yaxis.set_minor_formatter(PlainLogLabels())
    fig.canvas.draw()
    low, high = ax.get_ylim()
    shown = [(t.get_text(), t.get_position()[1]) for minor in (False, True) for t in ax.get_yticklabels(minor=minor)
             if t.get_text() and low <= t.get_position()[1] <= high]
    assert shown
    for text, y in shown:  # 3 digits: a tick's value to 0.5%
        if 1e-3 <= y <= 1e3:
            assert float(text) == pytest.approx(y, rel=5e-3)
        else:
            assert "10^" in text and "times" not in text
