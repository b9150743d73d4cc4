"""Thermal consistency of a model: do the views of each 3D point agree on its temperature?

The data of the report's thermal section (``reports/thermal.json``, with PNG plots drawn by OpenCV):

- the per-point spread across views (std and MAD of the samples of points seen at least twice), with
  its histogram;
- view against view: for the image pair sharing the most points, the value of each shared point in
  one view against the other, with Pearson's correlation coefficient (and the pooled coefficient over
  the ``num_pairs`` best-connected pairs);
- the points whose views disagree most (largest std), with their samples per image;
- the drift of the values (:class:`photogram.thermal.temperatures.ValueDrift`: per-image offsets, raw
  counts drift between images, and the camera's radial fall-off) and the spread left after removing it;
- the sanity check that the samples track the surface: the median per-point spread must be below the
  median spread of the same points' values at random other pixels of the same images (a mis-registered
  model or a sampling at wrong positions would not tell the two apart).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from photogram.thermal.temperatures import (
    PointTemperatures,
    falloff_radius2,
    falloff_value,
    robust_point_statistics,
    sample_bilinear,
)

__all__ = [
    "RandomPixelSpread",
    "consistency_report",
    "draw_histogram",
    "draw_scatter",
    "random_pixel_spread",
    "shared_point_pairs",
    "write_consistency_plots",
]


@dataclass
class RandomPixelSpread:
    """Per-point spread when each observation is replaced by a random pixel of its image.

    Attributes:
        std: (P,) std of the random samples of each point (NaN with fewer than 2 samples).
        samples: (M,) the random-pixel value of each observation.
        xy: (M, 2) the random pixel of each observation (NaN for images not given).
    """

    std: np.ndarray
    samples: np.ndarray
    xy: np.ndarray


def random_pixel_spread(temperatures: PointTemperatures, images: dict[int, np.ndarray],
                        rng: np.random.Generator) -> RandomPixelSpread:
    """The spread of each point's values taken at random other pixels of the same images.

    Every observation (image i, position x) is replaced by a uniformly random position of image i,
    sampled bilinearly; the per-point std of those values is what the spread would be if the samples
    did not follow the surface.

    Args:
        temperatures: from :func:`photogram.thermal.temperatures.point_temperatures`.
        images: image id -> (H, W) radiometric values (the images the temperatures were sampled from).
        rng: random generator (seeded by the caller).
    Returns:
        :class:`RandomPixelSpread`.
    """
    t = temperatures
    samples = np.full(len(t.samples), np.nan)
    positions = np.full((len(t.samples), 2), np.nan)
    for image_id, values in images.items():
        sel = np.flatnonzero(t.obs_image == image_id)
        if sel.size == 0:
            continue
        h, w = values.shape
        xy = np.column_stack([rng.uniform(0.5, w - 0.5, sel.size), rng.uniform(0.5, h - 0.5, sel.size)])
        samples[sel] = sample_bilinear(values, xy)
        positions[sel] = xy
    stats = robust_point_statistics(samples, t.obs_point, len(t.point3d_ids))
    std = np.where(stats["count"] >= 2, stats["std"], np.nan)
    return RandomPixelSpread(std, samples, positions)


def shared_point_pairs(temperatures: PointTemperatures) -> list[tuple[int, int, np.ndarray, np.ndarray]]:
    """Image pairs with the points they share, most shared first.

    Returns:
        [(image_a, image_b, values in a (K,), values in b (K,))] for every pair of images sharing at
        least 3 points with finite samples (a point observed twice in one image uses its first sample).
    """
    t = temperatures
    keep = np.isfinite(t.samples)
    point, image, value = t.obs_point[keep], t.obs_image[keep], t.samples[keep]
    if point.size == 0:
        return []
    images = np.unique(image)
    col = np.searchsorted(images, image)
    table = np.full((len(t.point3d_ids), len(images)), np.nan)
    table[point[::-1], col[::-1]] = value[::-1]  # the first sample wins
    seen = np.isfinite(table)
    shared = seen.T.astype(np.int64) @ seen.astype(np.int64)
    a_idx, b_idx = np.triu_indices(len(images), 1)
    counts = shared[a_idx, b_idx]
    order = np.argsort(-counts, kind="stable")
    out = []
    for k in order:
        if counts[k] < 3:
            break
        a, b = a_idx[k], b_idx[k]
        both = seen[:, a] & seen[:, b]
        out.append((int(images[a]), int(images[b]), table[both, a], table[both, b]))
    return out


def _pearson(x: np.ndarray, y: np.ndarray) -> float | None:
    if len(x) < 3 or np.std(x) == 0 or np.std(y) == 0:
        return None
    return float(np.corrcoef(x, y)[0, 1])


def _summary(values: np.ndarray) -> dict:
    v = values[np.isfinite(values)]
    if v.size == 0:
        return {"count": 0}
    return {"count": int(v.size), "median": float(np.median(v)), "mean": float(v.mean()),
            "p90": float(np.percentile(v, 90)), "max": float(v.max())}


def consistency_report(temperatures: PointTemperatures, random_spread: RandomPixelSpread | None = None,
                       bins: int = 40, num_worst: int = 20, num_pairs: int = 10, max_scatter: int = 5000) -> dict:
    """The thermal consistency data (see the module docstring) as a JSON-ready dict.

    Args:
        temperatures: per-point temperatures of one model.
        random_spread: the random-pixel spread of the same points (:func:`random_pixel_spread`), for
            the sanity check; None leaves it out.
        bins: histogram bins of the per-point std.
        num_worst: how many most-disagreeing points to list.
        num_pairs: pairs pooled into the overall view-vs-view correlation.
        max_scatter: at most this many (evenly chosen) points of the best pair in the scatter data.
    Returns:
        dict with "unit", "points", "spread" (summaries of std and MAD, histogram), "view_vs_view",
        "worst_points" and "sanity".
    """
    t = temperatures
    multi = t.count >= 2
    std = np.where(multi, t.std, np.nan)
    mad = np.where(multi, t.mad, np.nan)
    finite_std = std[np.isfinite(std)]
    hist: dict = {"edges": [], "counts": []}
    if finite_std.size:
        top = float(np.percentile(finite_std, 99)) if finite_std.size > 10 else float(finite_std.max())
        edges = np.linspace(0.0, max(top, 1e-9), bins + 1)
        counts, _ = np.histogram(np.clip(finite_std, 0.0, edges[-1]), edges)
        hist = {"edges": edges.tolist(), "counts": counts.astype(int).tolist(),
                "note": "values above the last edge are counted in the last bin"}
    pairs = shared_point_pairs(t)
    view: dict = {"pairs": len(pairs)}
    if pairs:
        a, b, va, vb = pairs[0]
        pick = np.linspace(0, len(va) - 1, min(len(va), max_scatter)).round().astype(int)
        pooled_a = np.concatenate([p[2] for p in pairs[:num_pairs]])
        pooled_b = np.concatenate([p[3] for p in pairs[:num_pairs]])
        view.update({
            "image_a": t.images.get(a, str(a)), "image_b": t.images.get(b, str(b)), "shared_points": len(va),
            "correlation": _pearson(va, vb), "mean_difference": float(np.mean(vb - va)),
            "values_a": va[pick].tolist(), "values_b": vb[pick].tolist(),
            "pooled_pairs": min(num_pairs, len(pairs)), "pooled_correlation": _pearson(pooled_a, pooled_b),
            "pairs_correlation": [{"image_a": t.images.get(p[0], str(p[0])), "image_b": t.images.get(p[1], str(p[1])),
                                   "shared_points": len(p[2]), "correlation": _pearson(p[2], p[3])}
                                  for p in pairs[:num_pairs]],
        })
    worst = []
    order = np.argsort(-np.nan_to_num(std, nan=-np.inf), kind="stable")[:num_worst]
    for k in order:
        if not np.isfinite(std[k]):
            break
        sel = np.flatnonzero(t.obs_point == k)
        worst.append({"point3d_id": int(t.point3d_ids[k]), "xyz": t.xyz[k].tolist(), "median": float(t.median[k]),
                      "std": float(std[k]), "mad": float(mad[k]), "count": int(t.count[k]),
                      "samples": [{"image": t.images.get(int(t.obs_image[j]), str(t.obs_image[j])),
                                   "xy": t.obs_xy[j].tolist(), "value": float(t.samples[j])} for j in sel]})
    drift: dict = {}
    if t.image_offsets:
        off = np.array(list(t.image_offsets.values()))
        std_c = np.where(multi, t.std_corrected, np.nan) if t.std_corrected is not None else np.full_like(std, np.nan)
        drift = {"what": "the drift of the values, least squares over the shared points: v = point value + image "
                         "offset + a1 r² + a2 r⁴ (r: distance from the image centre / half its diagonal); the "
                         "offsets are the drift of raw counts between images, the r terms the camera's radial "
                         "fall-off; the spread after removing both",
                 "offset_range": [float(off.min()), float(off.max())], "offset_std": float(off.std()),
                 "offsets": {t.images.get(i, str(i)): float(o) for i, o in t.image_offsets.items()},
                 "spread_std_after": _summary(std_c)}
        if t.drift is not None:
            drift["falloff"] = _falloff_section(t)
    sanity: dict = {}
    if random_spread is not None:
        both = np.isfinite(std) & np.isfinite(random_spread.std)
        med_point = float(np.median(std[both])) if both.any() else None
        med_random = float(np.median(random_spread.std[both])) if both.any() else None
        sanity = {"median_point_spread": med_point, "median_random_pixel_spread": med_random,
                  "ratio": (med_point / med_random) if med_point is not None and med_random else None,
                  "passed": bool(med_point is not None and med_random is not None and med_point < med_random),
                  "what": "median over points seen >= 2 times of the std of their samples, against the std of the "
                          "same observations moved to random pixels of the same images"}
        if t.image_offsets and t.std_corrected is not None:  # the same comparison without the drift
            rnd = robust_point_statistics(random_spread.samples - t.drift_of(random_spread.xy), t.obs_point,
                                          len(t.point3d_ids))
            rnd_std = np.where(rnd["count"] >= 2, rnd["std"], np.nan)
            pt_std = np.where(multi, t.std_corrected, np.nan)
            ok = np.isfinite(pt_std) & np.isfinite(rnd_std)
            if ok.any():
                a, b = float(np.median(pt_std[ok])), float(np.median(rnd_std[ok]))
                sanity["offset_corrected"] = {"median_point_spread": a, "median_random_pixel_spread": b,
                                              "ratio": a / b if b else None, "passed": a < b}
    return {
        "unit": t.unit,
        "points": len(t.point3d_ids),
        "points_with_samples": int(np.count_nonzero(t.count > 0)),
        "points_seen_twice": int(np.count_nonzero(multi)),
        "observations": len(t.samples),
        "value_range": _summary(t.median),
        "spread": {"std": _summary(std), "mad": _summary(mad), "histogram_of_std": hist},
        "view_vs_view": view,
        "worst_points": worst,
        "sanity": sanity,
        "image_offsets": drift,
    }


def _falloff_section(t: PointTemperatures) -> dict:
    """The report's fall-off entry: per camera (a1, a2), the value it adds at the middle of the left and
    right edges and at a corner, and whether the observations constrained it."""
    d = t.drift
    cameras = {}
    for cid, (a1, a2), fitted in zip(d.camera_ids.tolist(), d.falloff.tolist(), d.falloff_fitted.tolist(),
                                     strict=True):
        sizes = {t.image_sizes[i] for i, c in t.image_cameras.items() if c == cid and i in t.image_sizes}
        width, height = max(sizes) if sizes else (1, 1)
        edge = float(falloff_radius2(np.array([[width, 0.5 * height]]), width, height)[0])
        at_edge, at_corner = falloff_value(np.array([a1, a2]), np.array([edge, 1.0])).tolist()
        cameras[str(cid)] = {"a1": a1, "a2": a2, "fitted": fitted, "at_edge": at_edge, "at_corner": at_corner}
    return {"cameras": cameras,
            "image_camera": {t.images.get(i, str(i)): c for i, c in sorted(t.image_cameras.items())},
            "what": "value added at radius r by the camera: a1 r² + a2 r⁴ (0 at the image centre); at_edge: at "
                    "the middle of the left and right edges, at_corner: at r = 1"}


# --------------------------------------------------------------------------------- OpenCV plots

_W, _H, _MARGIN = 720, 440, 60
_AXIS, _BAR, _DOT, _TEXT = (40, 40, 40), (180, 110, 40), (40, 90, 200), (20, 20, 20)


def _canvas() -> np.ndarray:
    return np.full((_H, _W, 3), 255, dtype=np.uint8)


def _put(img: np.ndarray, text: str, org: tuple[int, int], scale: float = 0.45) -> None:
    cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, _TEXT, 1, cv2.LINE_AA)


def _axes(img: np.ndarray, title: str, xlabel: str, ylabel: str, xr: tuple[float, float],
          yr: tuple[float, float]) -> None:
    x0, y0, x1, y1 = _MARGIN, _H - _MARGIN, _W - 20, 40
    cv2.line(img, (x0, y0), (x1, y0), _AXIS, 1, cv2.LINE_AA)
    cv2.line(img, (x0, y0), (x0, y1), _AXIS, 1, cv2.LINE_AA)
    _put(img, title, (x0, 24), 0.55)
    _put(img, xlabel, (x0 + (x1 - x0) // 2 - 4 * len(xlabel), _H - 14))
    _put(img, ylabel, (x0 + 8, 54), 0.42)  # inside the top-left corner of the axes
    for k in range(5):
        fx = x0 + (x1 - x0) * k / 4
        fy = y0 - (y0 - y1) * k / 4
        cv2.line(img, (int(fx), y0), (int(fx), y0 + 4), _AXIS, 1)
        cv2.line(img, (x0 - 4, int(fy)), (x0, int(fy)), _AXIS, 1)
        _put(img, f"{xr[0] + (xr[1] - xr[0]) * k / 4:.4g}", (int(fx) - 14, y0 + 18), 0.38)
        _put(img, f"{yr[0] + (yr[1] - yr[0]) * k / 4:.4g}", (4, int(fy) + 4), 0.38)


def _to_px(x: np.ndarray, y: np.ndarray, xr: tuple[float, float], yr: tuple[float, float]) -> np.ndarray:
    x0, y0, x1, y1 = _MARGIN, _H - _MARGIN, _W - 20, 40
    px = x0 + (np.asarray(x) - xr[0]) / max(xr[1] - xr[0], 1e-12) * (x1 - x0)
    py = y0 - (np.asarray(y) - yr[0]) / max(yr[1] - yr[0], 1e-12) * (y0 - y1)
    return np.round(np.column_stack([px, py])).astype(np.int32)


def draw_histogram(edges: np.ndarray, counts: np.ndarray, title: str, xlabel: str,
                   marker: float | None = None, marker_label: str = "") -> np.ndarray:
    """(H, W, 3) BGR picture of a histogram (bars over ``edges``), with an optional vertical marker."""
    img = _canvas()
    edges, counts = np.asarray(edges, dtype=float), np.asarray(counts, dtype=float)
    if len(edges) < 2:
        _put(img, title + ": no data", (_MARGIN, 24), 0.55)
        return img
    xr, yr = (float(edges[0]), float(edges[-1])), (0.0, float(max(counts.max(), 1)))
    _axes(img, title, xlabel, "points", xr, yr)
    for k, c in enumerate(counts):
        (ax, ay), (bx, _by) = _to_px(np.array([edges[k], edges[k + 1]]), np.array([c, 0.0]), xr, yr)
        cv2.rectangle(img, (int(ax) + 1, int(ay)), (int(bx) - 1, _H - _MARGIN), _BAR, -1)
    if marker is not None and np.isfinite(marker):
        (mx, _), = _to_px(np.array([min(marker, xr[1])]), np.array([0.0]), xr, yr)
        cv2.line(img, (int(mx), _H - _MARGIN), (int(mx), 40), (40, 40, 220), 2, cv2.LINE_AA)
        _put(img, marker_label, (min(int(mx) + 6, _W - 220), 56), 0.42)
    return img


def draw_scatter(x: np.ndarray, y: np.ndarray, title: str, xlabel: str, ylabel: str) -> np.ndarray:
    """(H, W, 3) BGR scatter picture of y against x with the identity line (same range on both axes)."""
    img = _canvas()
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size == 0:
        _put(img, title + ": no data", (_MARGIN, 24), 0.55)
        return img
    lo, hi = float(min(x.min(), y.min())), float(max(x.max(), y.max()))
    pad = 0.03 * (hi - lo) if hi > lo else 1.0
    r = (lo - pad, hi + pad)
    _axes(img, title, xlabel, ylabel, r, r)
    ends = _to_px(np.array(r), np.array(r), r, r)
    cv2.line(img, tuple(int(v) for v in ends[0]), tuple(int(v) for v in ends[1]), (160, 160, 160), 1, cv2.LINE_AA)
    for px, py in _to_px(x, y, r, r):
        cv2.circle(img, (int(px), int(py)), 2, _DOT, -1, cv2.LINE_AA)
    return img


def write_consistency_plots(report: dict, folder: str | os.PathLike, prefix: str = "thermal") -> dict[str, str]:
    """Write the spread histogram and the view-vs-view scatter of a :func:`consistency_report` as PNG.

    Returns:
        {"spread_histogram": path, "view_vs_view": path} of the files written (absent when no data).
    """
    from photogram.calibration.plots import write_png

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    unit = report.get("unit", "")
    out = {}
    hist = report["spread"]["histogram_of_std"]
    if hist.get("edges"):
        sanity = report.get("sanity") or {}
        marker = sanity.get("median_random_pixel_spread")
        img = draw_histogram(np.array(hist["edges"]), np.array(hist["counts"]),
                             f"per-point spread across views ({report['points_seen_twice']} points)",
                             f"std of the samples [{unit}]", marker,
                             f"random-pixel median {marker:.3g}" if marker is not None else "")
        out["spread_histogram"] = str(write_png(folder / f"{prefix}_spread.png", img))
    view = report.get("view_vs_view") or {}
    if view.get("values_a"):
        r = view.get("correlation")
        img = draw_scatter(np.array(view["values_a"]), np.array(view["values_b"]),
                           f"{view['shared_points']} shared points, r = {r:.3f}" if r is not None else "shared points",
                           f"{view['image_a']} [{unit}]", f"{view['image_b']}")
        out["view_vs_view"] = str(write_png(folder / f"{prefix}_view_vs_view.png", img))
    return out
