"""The report's plots, drawn with matplotlib (Agg) and returned as inline SVG text.

Each function takes plain arrays and returns one ``<svg>`` string (no XML header), so the report stays
one self-contained file; raster parts (the pair heat map) are embedded in the SVG by matplotlib.
"""

from __future__ import annotations

import io

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

ACCENT = "#d9480f"
MUTED = "#4c6ef5"


def _svg(fig) -> str:
    buffer = io.StringIO()
    fig.savefig(buffer, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    text = buffer.getvalue()
    return text[text.index("<svg"):]


def _figure(width: float = 6.0, height: float = 3.2):
    fig, ax = plt.subplots(figsize=(width, height), dpi=100)
    ax.spines[["top", "right"]].set_visible(False)
    ax.grid(alpha=0.25)
    return fig, ax


def histogram(values: np.ndarray, title: str, xlabel: str, bins: int | np.ndarray = 40,
              mark_median: bool = True) -> str:
    """Histogram of ``values`` with the median marked."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    fig, ax = _figure()
    if len(values):
        ax.hist(values, bins=bins, color=MUTED, alpha=0.85)
        if mark_median:
            median = float(np.median(values))
            ax.axvline(median, color=ACCENT, lw=1.5, label=f"median {median:.3g}")
            ax.legend(frameon=False)
    ax.set(title=title, xlabel=xlabel, ylabel="count")
    return _svg(fig)


def per_image_bars(names: list[str], series: dict[str, np.ndarray], title: str) -> str:
    """Grouped bars per image (e.g. features, matches, inliers, observations)."""
    n = len(names)
    fig, ax = _figure(width=max(6.0, min(0.25 * n + 2, 18)), height=3.4)
    width = 0.8 / max(len(series), 1)
    x = np.arange(n)
    colours = [MUTED, "#15aabf", ACCENT, "#37b24d"]
    for k, (label, values) in enumerate(series.items()):
        ax.bar(x + (k - (len(series) - 1) / 2) * width, values, width, label=label, color=colours[k % len(colours)])
    if n <= 60:
        ax.set_xticks(x, names, rotation=90, fontsize=7)
    else:
        ax.set_xlabel("image (in name order)")
    ax.set_title(title, pad=24)
    ax.legend(frameon=False, ncol=len(series), loc="lower center", bbox_to_anchor=(0.5, 1.0), fontsize=8)
    return _svg(fig)


def heat_map(matrix: np.ndarray, names: list[str], title: str) -> str:
    """The (I, I) pair-inlier matrix as a heat map (log scale; white for no verified pair)."""
    m = np.asarray(matrix, dtype=float)
    fig, ax = plt.subplots(figsize=(5.2, 4.6), dpi=100)
    shown = np.where(m > 0, np.log10(np.maximum(m, 1)), np.nan)
    image = ax.imshow(shown, cmap="viridis", interpolation="nearest")
    cbar = fig.colorbar(image, ax=ax, fraction=0.046)
    cbar.set_label("log10 verified inliers")
    if len(names) <= 40:
        ax.set_xticks(range(len(names)), names, rotation=90, fontsize=6)
        ax.set_yticks(range(len(names)), names, fontsize=6)
    ax.set_title(title)
    return _svg(fig)


def top_view(centres: np.ndarray, points: np.ndarray, up: np.ndarray, title: str,
             max_points: int = 20000) -> str:
    """Camera centres (numbered in registration order) and points seen from above (along ``up``)."""
    up = np.asarray(up, dtype=float)
    up = up / (np.linalg.norm(up) or 1.0)
    e1 = np.cross(up, [1.0, 0.0, 0.0] if abs(up[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(up, e1)
    fig, ax = _figure(width=5.5, height=5.0)
    if len(points):
        rng = np.random.default_rng(0)
        pts = points[rng.choice(len(points), size=min(max_points, len(points)), replace=False)]
        # rasterised: thousands of SVG circles would make the page slow to open
        ax.scatter(pts @ e1, pts @ e2, s=1.5, c="#495057", alpha=0.35, linewidths=0, rasterized=True)
    if len(centres):
        ax.plot(centres @ e1, centres @ e2, "-", color=ACCENT, lw=0.8, alpha=0.6)
        ax.scatter(centres @ e1, centres @ e2, s=14, c=ACCENT, zorder=3)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set(title=title, xlabel="model units", ylabel="model units")
    return _svg(fig)


def stage_bars(values: dict[str, float], title: str, unit: str) -> str:
    """One horizontal bar per stage (seconds or MB)."""
    items = [(k, float(v)) for k, v in values.items() if v is not None]
    fig, ax = _figure(width=5.5, height=0.45 * max(len(items), 1) + 1.0)
    if items:
        ax.barh([k for k, _ in items], [v for _, v in items], color=MUTED)
        for y, (_, v) in enumerate(items):
            ax.text(v, y, f" {v:.3g} {unit}", va="center", fontsize=8)
    ax.invert_yaxis()
    ax.set(title=title, xlabel=unit)
    return _svg(fig)


def line_plot(x: np.ndarray, series: dict[str, np.ndarray], title: str, xlabel: str, ylabel: str) -> str:
    """Curves against a shared x (e.g. PSNR against training time)."""
    fig, ax = _figure()
    for label, y in series.items():
        ax.plot(x, y, label=label)
    ax.set(title=title, xlabel=xlabel, ylabel=ylabel)
    if len(series) > 1:
        ax.legend(frameon=False)
    return _svg(fig)
