"""``report.html``: one self-contained page (plots as inline SVG, the 3D viewer inlined, no network).

Layout: summary and stage costs → 3D viewer → plots → per-image table → one section per further
report document in ``reports/`` (evaluation, classical stage table, thermal, dense, radiance, ...) with
its pictures → what could not be read. A workspace without a model still gets a page saying why,
with the feature and matching plots.
"""

from __future__ import annotations

import base64
import datetime
import html
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from photogram.io.atomic import atomic_write_text
from photogram.report import plots
from photogram.report.data import ReportData, UnreadableWorkspaceError, gather_report_data
from photogram.report.viewer import (
    VIEWER_CSS,
    Layer,
    camera_entries,
    layer_from_ply,
    model_layer,
    scene_json,
    textured_layer,
    up_direction,
    viewer_script,
)

PAGE_CSS = """
body { font: 14px/1.45 system-ui, -apple-system, Segoe UI, sans-serif; margin: 0; color: #212529; background: #f8f9fa; }
main { max-width: 1180px; margin: 0 auto; padding: 18px 24px 60px; }
h1 { font-size: 22px; margin: 6px 0 2px; } h2 { font-size: 17px; margin: 28px 0 8px; border-bottom: 1px solid #dee2e6; }
.sub { color: #868e96; margin-bottom: 14px; }
.cards { display: flex; flex-wrap: wrap; gap: 10px; }
.card { background: white; border-radius: 6px; padding: 8px 14px; box-shadow: 0 1px 2px rgba(0,0,0,.08);
  min-width: 120px; }
.card b { display: block; font-size: 20px; }
.grid { display: grid; grid-template-columns: repeat(auto-fit, minmax(480px, 1fr)); gap: 12px; }
.plot { background: white; border-radius: 6px; padding: 6px; box-shadow: 0 1px 2px rgba(0,0,0,.08); overflow-x: auto; }
.plot svg { max-width: 100%; height: auto; }
table { border-collapse: collapse; background: white; font-size: 12.5px; }
th, td { padding: 3px 8px; border-bottom: 1px solid #e9ecef; text-align: right; }
th { background: #f1f3f5; position: sticky; top: 0; } td:first-child, th:first-child { text-align: left; }
.scroll { max-height: 420px; overflow: auto; border-radius: 6px; box-shadow: 0 1px 2px rgba(0,0,0,.08); }
.problems { background: #fff4e6; border-left: 4px solid #fd7e14; padding: 8px 14px; border-radius: 4px; }
.unreg { color: #c92a2a; } pre { background: white; padding: 8px; border-radius: 6px; overflow-x: auto; }
img.picture { max-width: 100%; border-radius: 6px; box-shadow: 0 1px 2px rgba(0,0,0,.08); }
"""


def _e(value: Any) -> str:
    return html.escape(str(value))


def _fmt(value: Any) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, (list, tuple)) and len(value) <= 6 and all(isinstance(v, (int, float)) for v in value):
        return ", ".join(_fmt(v) for v in value)
    return str(value)


def _table(header: list[str], rows: list[list[Any]], scroll: bool = False) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{_e(_fmt(c))}</td>" for c in row) + "</tr>" for row in rows)
    table = f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
    return f'<div class="scroll">{table}</div>' if scroll else table


def _plot(svg: str) -> str:
    return f'<div class="plot">{svg}</div>'


def _picture(path: Path) -> str:
    mime = "image/png" if path.suffix.lower() == ".png" else "image/jpeg"
    data = base64.b64encode(path.read_bytes()).decode()
    return (f'<figure><img class="picture" alt="{_e(path.name)}" src="data:{mime};base64,{data}">'
            f"<figcaption>{_e(path.name)}</figcaption></figure>")


def _summary_part(data: ReportData) -> str:
    cards = "".join(f'<div class="card">{_e(k)}<b>{_e(_fmt(v))}</b></div>' for k, v in data.summary().items())
    out = [f'<div class="cards">{cards}</div>']
    seconds = data.mapping.get("seconds") or {
        name: (record.get("info") or {}).get("seconds") for name, record in data.stages.items()}
    memory = data.mapping.get("peak_rss_mb") or {
        name: (record.get("info") or {}).get("peak_rss_mb") for name, record in data.stages.items()}
    canonical = ["video", "features", "matching", "mapping", "dense", "mesh", "radiance"]
    rank = {name: k for k, name in enumerate(canonical)}

    def ordered(values: dict) -> dict:
        return dict(sorted(values.items(), key=lambda kv: (rank.get(kv[0], len(rank)), kv[0])))

    seconds, memory = ordered(seconds), ordered(memory)
    charts = []
    if any(v is not None for v in seconds.values()):
        charts.append(_plot(plots.stage_bars(seconds, "time per stage", "s")))
    if any(v is not None for v in memory.values()):
        charts.append(_plot(plots.stage_bars(memory, "peak memory at the end of each stage", "MB")))
    if charts:
        out.append(f'<div class="grid">{"".join(charts)}</div>')
    return "\n".join(out)


def _viewer_part(data: ReportData, image_dir: Path | None, max_points: int) -> tuple[str, str]:
    """(HTML of the viewer block, the scene JSON) — empty when there is nothing to show."""
    if not data.models:
        return "", ""
    model = data.models[0]
    layers: list[Layer] = [model_layer(model, data.root / "sparse" / "0" / "points3D.ply")]
    if len(layers[0].positions) > max_points:
        keep = np.random.default_rng(0).choice(len(layers[0].positions), max_points, replace=False)
        first = layers[0]
        layers[0] = Layer(first.name, first.positions[keep], first.colors[keep],
                          scalars={k: (v[keep], u) for k, (v, u) in first.scalars.items()})
    for path in sorted((data.root / "dense").rglob("*.ply")) if (data.root / "dense").is_dir() else []:
        try:
            layer = layer_from_ply(path, f"dense: {path.stem}")
        except (OSError, ValueError) as err:
            data.problems.append(f"{path.relative_to(data.root)}: unreadable ({err})")
            continue
        layer.visible = layer.kind == "mesh" or len(layers) == 1
        layers.append(layer)
    textured = _textured_layers(data)
    if textured:  # the textured mesh is shown; the untextured one (same surface) stays a ticked-off layer
        for layer in layers:
            if layer.kind == "mesh":
                layer.visible = False
        layers.extend(textured)
    info = {row.name: {"features": row.features, "verified pairs": row.verified_pairs,
                       "observations": row.observations, "registration order": row.order,
                       "reprojection error (px)": None if row.reprojection_error_px is None
                       else round(row.reprojection_error_px, 3)} for row in data.images.values()}
    cameras = camera_entries(model, image_dir, info=info)
    scene = scene_json(layers, cameras, up_direction(model), f"{data.root.name}: model 0")
    block = ('<div id="photogram-viewer"></div><p class="sub">Drag to rotate, right-drag to pan, wheel to zoom; '
             "click a camera centre (orange) to see its image.")
    for layer in textured:
        colour = layer.textures["colour"]
        block += (f" {_e(layer.name)}: {len(layer.faces)} faces with their {colour['source_width']}x"
                  f"{colour['source_height']} texture atlas")
        block += f" ({_e(colour['note'])})." if colour["note"] else "."
        if "thermal" in layer.textures:
            thermal = layer.textures["thermal"]
            block += (f" Its thermal texture (the texture menu) spans {thermal['min']:.4g} to {thermal['max']:.4g}"
                      f" {_e(thermal['unit'])}" + (f" ({_e(thermal['note'])})." if thermal["note"] else "."))
    return block + "</p>", scene


def _textured_layers(data: ReportData) -> list[Layer]:
    """The textured meshes of ``dense/<k>/textured.glb`` (the mesh stage's), k ascending; an unreadable one
    is recorded in ``data.problems``."""
    dense = data.root / "dense"
    if not dense.is_dir():
        return []
    folders = sorted((p for p in dense.iterdir() if p.is_dir() and (p / "textured.glb").is_file()),
                     key=lambda p: (not p.name.isdigit(), int(p.name) if p.name.isdigit() else 0, p.name))
    out = []
    for folder in folders:
        name = "dense: textured mesh" if folder.name == "0" else f"dense {folder.name}: textured mesh"
        try:
            layer = textured_layer(folder, name, data.problems)
        except (OSError, ValueError) as err:
            data.problems.append(f"{(folder / 'textured.glb').relative_to(data.root)}: not shown ({err})")
            continue
        if layer is not None:
            out.append(layer)
    return out


def _plots_part(data: ReportData) -> str:
    rows = [data.images[i] for i in sorted(data.images)]
    names = [r.name for r in rows]
    out = []
    if data.models and data.models[0].points3d:
        model = data.models[0]
        out.append(_plot(plots.histogram(model.reprojection_errors(), "reprojection error (model 0)", "pixels")))
        lengths = np.array([p.track_length for p in model.points3d.values()])
        out.append(_plot(plots.histogram(lengths, "track length (model 0)", "observations per point",
                                         bins=np.arange(1.5, max(lengths.max(), 3) + 1.5))))
        order = {r.name: r.order or 0 for r in rows}
        ids = sorted(model.registered_image_ids(), key=lambda i: order.get(model.images[i].name, 0))
        centres = np.array([model.images[i].cam_from_world.projection_center() for i in ids]).reshape(-1, 3)
        points = np.array([p.xyz for p in model.points3d.values()]).reshape(-1, 3)
        out.append(_plot(plots.top_view(centres, points, up_direction(model),
                                        "camera positions from above (registration order)")))
    if rows:
        series = {"features": np.array([r.features for r in rows]), "matches": np.array([r.matches for r in rows]),
                  "verified inliers": np.array([r.inliers for r in rows])}
        if data.models:
            series["observations"] = np.array([r.observations for r in rows])
        out.append(_plot(plots.per_image_bars(names, series, "features and matches per image")))
    if data.pair_inliers.size:
        out.append(_plot(plots.heat_map(data.pair_inliers, names, "verified inliers per image pair")))
    return f'<div class="grid">{"".join(out)}</div>' if out else "<p>No features yet.</p>"


def _image_table(data: ReportData) -> str:
    rows = []
    for r in sorted(data.images.values(), key=lambda r: (r.model is None, r.model or 0, r.order or 0, r.name)):
        reason = _e(r.reason or "unregistered")
        status = f"model {r.model}" if r.model is not None else f'<span class="unreg">{reason}</span>'
        rows.append([r.name, r.features, r.matches, r.inliers, r.verified_pairs, r.order, r.observations,
                     r.reprojection_error_px, status])
    header = ["image", "features", "matches", "inliers", "verified pairs", "order", "observations",
              "reproj. error (px)", "model"]
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{_e(_fmt(c))}</td>" for c in row[:-1]) + f"<td>{row[-1]}</td></tr>"
                   for row in rows)
    return f'<div class="scroll"><table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>'


def _section(name: str, doc: Any, pictures: list[Path]) -> str:
    """A generic section from a JSON report document: scalars as a table, text tables as <pre>,
    series as plots, the rest as collapsible JSON; plus the pictures whose names start with ``name``."""
    out = [f"<h2>{_e(doc.get('title', name) if isinstance(doc, dict) else name)}</h2>"]
    if isinstance(doc, dict):
        scalars = [[k, v] for k, v in doc.items() if isinstance(v, (int, float, str, bool)) or v is None]
        if scalars:
            out.append(_table(["", ""], scalars))
        for key, value in doc.items():
            if isinstance(value, list) and value and all(isinstance(v, str) for v in value):
                out.append(f"<pre>{_e(chr(10).join(value))}</pre>")
            elif isinstance(value, list) and value and all(
                    isinstance(v, dict) and all(isinstance(x, (int, float, str, bool)) or x is None for x in v.values())
                    for v in value):  # rows of scalars (e.g. the control points): a table
                header = list(dict.fromkeys(k for v in value for k in v))  # the text columns (names) first
                header.sort(key=lambda k: not any(isinstance(v.get(k), str) for v in value))
                out.append(f"<p><b>{_e(key)}</b></p>" + _table(header, [[v.get(k, "") for k in header] for v in value],
                                                              scroll=True))
            elif isinstance(value, dict) and value and all(isinstance(v, (int, float, str)) or v is None
                                                          for v in value.values()):
                out.append(f"<p><b>{_e(key)}</b></p>" + _table(["", ""], [[k, v] for k, v in value.items()]))
            elif (isinstance(value, dict) and "x" in value and isinstance(value.get("x"), list)
                  and all(isinstance(v, list) for k, v in value.items() if k not in ("xlabel", "ylabel", "title"))):
                series = {k: np.asarray(v, float) for k, v in value.items()
                          if k not in ("x", "xlabel", "ylabel", "title")}
                out.append(_plot(plots.line_plot(np.asarray(value["x"], float), series, value.get("title", key),
                                                 value.get("xlabel", "x"), value.get("ylabel", ""))))
        rest = {k: v for k, v in doc.items() if isinstance(v, (dict, list))}
        if rest:
            text = json.dumps(rest, indent=1, default=str)
            text = text if len(text) < 40000 else text[:40000] + "\n…"
            out.append(f"<details><summary>all figures (JSON)</summary><pre>{_e(text)}</pre></details>")
    mine = [p for p in pictures if p.name.lower().startswith(name.lower())]
    out.extend(_picture(p) for p in mine)
    return "\n".join(out)


def _route_part(data: ReportData) -> str:
    route = data.mapping.get("route")
    if not route:
        return ""
    return _section("uncalibrated route", {"title": "Uncalibrated route (projective → metric)", **route}
                    if isinstance(route, dict) else {"summary": route}, [])


def render_report(data: ReportData, image_dir: Path | None = None, max_points: int = 1_000_000) -> str:
    """The whole page as a string (see the module docstring)."""
    from photogram import __version__

    viewer_html, scene = _viewer_part(data, image_dir, max_points)
    parts = [f"<h1>photogram report: {_e(data.root.name)}</h1>",
             f'<div class="sub">{_e(data.root.resolve())} · photogram {__version__} · '
             f"{datetime.datetime.now().astimezone():%Y-%m-%d %H:%M %Z}</div>"]
    if data.problems or data.unreadable:
        items = "".join(f"<li>{_e(p)}</li>" for p in [*data.unreadable, *data.problems])
        parts.append(f'<div class="problems"><b>What is missing or failed</b><ul>{items}</ul></div>')
    parts += ["<h2>Summary</h2>", _summary_part(data)]
    if viewer_html:
        parts += ["<h2>3D view</h2>", viewer_html]
    parts += ["<h2>Plots</h2>", _plots_part(data)]
    if data.images:
        parts += ["<h2>Images</h2>", _image_table(data)]
    route = _route_part(data)
    if route:
        parts.append(route)
    used = set()
    for name in ("evaluation", "classical", "thermal", "dense", "radiance"):
        if name in data.sections:
            parts.append(_section(name, data.sections[name], data.pictures))
            used.add(name)
    for name, doc in data.sections.items():
        if name not in used:
            parts.append(_section(name, doc, data.pictures))
    if len(data.models) > 1:
        rows = [[k, len(m.registered_image_ids()), len(m.points3d), m.mean_reprojection_error()]
                for k, m in enumerate(data.models)]
        parts += ["<h2>All models</h2>", _table(["model", "images", "points", "mean reproj. error (px)"], rows)]
    body = "\n".join(parts)
    viewer = ""
    if scene:
        viewer = (f'<script type="application/json" id="photogram-scene">{scene}</script>\n'
                  f"<script>{viewer_script()}</script>")
    return (f'<!doctype html>\n<html lang="en"><head><meta charset="utf-8">'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>photogram report: {_e(data.root.name)}</title>"
            f"<style>{PAGE_CSS}{VIEWER_CSS}</style></head>\n<body><main>\n{body}\n</main>\n{viewer}\n</body></html>\n")


def _image_dir(data: ReportData) -> Path | None:
    recorded = ((data.stages.get("features") or {}).get("info") or {}).get("image_dir")
    for candidate in (recorded, data.root / "images"):
        if candidate and Path(candidate).is_dir():
            return Path(candidate)
    return None


def write_report(workspace: str | os.PathLike, output: str | os.PathLike | None = None,
                 image_dir: str | os.PathLike | None = None, max_points: int = 1_000_000) -> Path:
    """Write ``report.html`` for a workspace (default ``WORKSPACE/report.html``); returns its path.

    The page is written atomically (a temporary file renamed over it), and only when the workspace can
    be read: a corrupt database or model leaves an existing page as it was.

    Args:
        workspace: the workspace folder.
        output: where to write the page.
        image_dir: the images (for the viewer's thumbnails); default: the folder the features stage read.
        max_points: the sparse cloud is subsampled to this many points in the viewer (at least 1).
    Raises:
        FileNotFoundError: ``workspace`` is not a folder.
        UnreadableWorkspaceError (a ValueError): the database or a model exists but cannot be read; the
            message names the file, the problem and how to recover.
        ValueError: ``max_points`` < 1.
        OSError: the page cannot be written.
    """
    if isinstance(max_points, bool) or not isinstance(max_points, (int, np.integer)) or max_points < 1:
        raise ValueError(f"write_report: max_points must be an integer >= 1, got {max_points!r}")
    data = gather_report_data(workspace)
    path = Path(output) if output is not None else Path(workspace) / "report.html"
    if data.unreadable:
        kept = f"; {path} is left as it was" if path.exists() else ""
        raise UnreadableWorkspaceError(f"{Path(workspace)}: {'; also '.join(data.unreadable)}{kept}")
    folder = Path(image_dir) if image_dir is not None else _image_dir(data)
    page = render_report(data, folder, max_points)
    atomic_write_text(path, page)
    return path
