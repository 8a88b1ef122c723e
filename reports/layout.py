"""Checks of a drawn figure that a reader would otherwise have to catch by eye, from matplotlib's own
bounding boxes: tick labels that run into each other, a legend over plotted data, an axis without a
label. Every figure the report and the bench save goes through :func:`problems`
(``scenes.base.save``, ``bench.figure``); a figure with a problem is not saved silently. Figures are
made by :func:`subplots`, drawn by Agg and held by no pyplot state, so that drawing one chooses no
matplotlib backend for the process."""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import rcParams
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


TICK_GAP = 0.5  # neighbouring tick labels at least half a label's height apart


class LayoutError(Exception):
    """A figure a reader cannot read at a glance: one line per problem (the scene's fault, not the
    user's: no NanopteraError)."""


def subplots(*grid: int, figsize: tuple[float, float], layout: str | None = None, **kwargs):
    """``(figure, axes)`` as ``pyplot.subplots`` gives them, on a figure of its own drawn by Agg."""
    fig = Figure(figsize=figsize, layout=layout)
    FigureCanvasAgg(fig)
    return fig, fig.subplots(*grid, **kwargs)


def _tick_overlaps(ax, renderer) -> list[str]:
    """Tick labels closer than ``TICK_GAP`` of their height (x axis: side by side; y axis: stacked):
    labels that touch read as one number."""
    out = []
    box = ax.get_window_extent(renderer)
    for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
        labels = [t.get_window_extent(renderer) for t in axis.get_ticklabels() if t.get_visible() and t.get_text()]
        if name == "x":  # only those under the axes: matplotlib does not draw the others
            labels = sorted((b for b in labels if box.x0 - 1 <= (b.x0 + b.x1) / 2 <= box.x1 + 1), key=lambda b: b.x0)
            gaps = [(b.x0 - a.x1) / a.height for a, b in zip(labels, labels[1:])]
        else:
            labels = sorted((b for b in labels if box.y0 - 1 <= (b.y0 + b.y1) / 2 <= box.y1 + 1), key=lambda b: b.y0)
            gaps = [(b.y0 - a.y1) / a.height for a, b in zip(labels, labels[1:])]
        if any(g < TICK_GAP for g in gaps):
            out.append(f"{name} tick labels run into each other")
    return out


def _points(ax) -> np.ndarray:
    """Display coordinates of every plotted data point of ``ax`` inside its axes box."""
    pts = [ax.transData.transform(np.column_stack(line.get_data()).astype(float))
           for line in ax.get_lines() if line.get_visible() and len(line.get_xdata())]
    pts += [ax.transData.transform(c.get_offsets()) for c in ax.collections if len(c.get_offsets())]
    if not pts:
        return np.zeros((0, 2))
    p = np.concatenate(pts)
    p = p[np.all(np.isfinite(p), axis=1)]
    box = ax.get_window_extent()
    inside = (p[:, 0] >= box.x0) & (p[:, 0] <= box.x1) & (p[:, 1] >= box.y0) & (p[:, 1] <= box.y1)
    return p[inside]


def _covered(box, points: np.ndarray) -> int:
    return int(np.count_nonzero((points[:, 0] > box.x0) & (points[:, 0] < box.x1)
                                & (points[:, 1] > box.y0) & (points[:, 1] < box.y1)))


def problems(fig: Figure) -> list[str]:
    """What a reader would trip over in ``fig``, one line each (none: it reads)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    out = []
    axes = [ax for ax in fig.axes if ax.get_visible() and ax.has_data()]
    legends = [(ax.get_legend(), ax) for ax in axes if ax.get_legend() is not None] + [(lg, None) for lg in fig.legends]
    for i, ax in enumerate(axes):
        where = ax.get_title() or f"panel {i + 1}"
        out += [f"{where}: {p}" for p in _tick_overlaps(ax, renderer)]
        if not ax.get_ylabel() and not any(other.get_ylabel() for other in axes if other.get_subplotspec()
                                           and ax.get_subplotspec() and other.get_subplotspec().rowspan == ax.get_subplotspec().rowspan):
            out.append(f"{where}: no y label in its row")
        for legend, owner in legends:
            covered = _covered(legend.get_window_extent(renderer), _points(ax))
            if covered and (owner is None or owner is ax):
                out.append(f"{where}: the legend covers {covered} plotted points")
    return out


def check(fig: Figure, name: str) -> None:
    """Raise :class:`LayoutError` naming ``name`` and every problem of ``fig``."""
    found = problems(fig)
    if found:
        raise LayoutError(f"figure {name}: " + "; ".join(found))


def save(fig: Figure, name: str, paths: list[Path], dpi: int = 150) -> None:
    """Write ``fig`` to each of ``paths`` (its format by suffix) once it passes :func:`check`, cropped
    to its tight bounding box as matplotlib's ``bbox_inches="tight"`` crops it. The check's draw
    fixes the layout and the box, so that each file is drawn once, with the layout that was checked."""
    check(fig, name)
    box = fig.get_tightbbox(fig.canvas.get_renderer()).padded(rcParams["savefig.pad_inches"])
    fig.set_layout_engine("none")
    for path in paths:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=dpi, bbox_inches=box)


def figure_legend(fig, axes) -> None:
    """One legend for the figure, outside its panels (right, top), each label once though its series
    repeats across panels."""
    handles: dict[str, object] = {}
    for ax in axes:
        for h, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, h)
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="outside right upper", fontsize=7)
