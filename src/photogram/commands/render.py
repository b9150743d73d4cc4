"""``photogram render WORKSPACE``: pictures of the workspace's textured mesh from chosen cameras, on the CPU.

The mesh stage's textured mesh ``WORKSPACE/dense/<k>/textured.obj`` (+ ``.mtl``, ``.png`` atlas; read by
:func:`photogram.dense.texture.read_textured_obj`) is drawn with a z-buffer through the camera model
(:func:`photogram.dense.texture.render_textured`) into

* ``--camera-from IMAGE[,IMAGE...]``: the cameras of registered images of the undistorted model
  ``dense/<k>/sparse`` (image names as in the model, or their stems), or
* ``--orbit N``: N cameras on a circle around the mesh's centre (its area-weighted surface centroid), at
  the registered cameras' mean distance and height, around their up direction
  (:func:`photogram.radiance.rays.orbit_poses`, NumPy only), with the first registered camera's intrinsics,

at the depth maps' size (the workspace config's ``dense.options.max_image_size``, as the texture was made)
or ``--size`` pixels on the longest side. Written to ``-o DIR`` (default ``WORKSPACE/renders/``):

* ``<stem>.png``: the colours (BGR); pixels that show no textured face are black (the background, and
  faces that no image saw, which the atlas paints in a flat grey);
* ``<stem>_mask.png``: 255 where a textured face is seen;
* for thermal workspaces (``dense/<k>/textured_thermal.npy`` and ``.json``, the float atlas of the same
  charts): ``<stem>_thermal.tif`` (float32 in the JSON's ``unit``, with or without the per-image offsets
  as its ``offsets_applied`` says; NaN where nothing) and ``<stem>_thermal_preview.png`` (the colour scale
  ``min``..``max`` and ``colormap`` of the JSON; black where nothing);
* ``renders.json``: per view the files, the share of covered pixels and, for ``--camera-from`` views
  whose undistorted image ``dense/<k>/images/<name>`` exists, the PSNR in dB (8-bit levels, peak 255) of
  the render against that image on the covered pixels (null where there is none, or where they are equal).

Views of a trained radiance field are ``photogram radiance render``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from photogram.commands._common import int_range, nonnegative_int, positive_int

__all__ = ["register"]

#: the float atlas of thermal workspaces and its scale (:func:`photogram.dense.texture.write_float_texture`)
THERMAL_ATLAS, THERMAL_META = "textured_thermal.npy", "textured_thermal.json"


def register(commands) -> None:
    """Add the ``render`` sub-command to the ``argparse`` sub-parsers ``commands``."""
    p = commands.add_parser("render", help="render views of a workspace's textured mesh (colour, mask, thermal)",
                            description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("workspace", metavar="WORKSPACE", help="a workspace whose mesh stage wrote dense/<k>/textured.obj")
    views = p.add_mutually_exclusive_group(required=True)
    views.add_argument("--camera-from", metavar="IMAGE[,IMAGE...]", default=None,
                       help="render from the cameras of these registered images (names or stems, comma-separated)")
    views.add_argument("--orbit", type=positive_int, metavar="N", default=None,
                       help="render N views on a circle around the mesh (orbit_000.png ...)")
    p.add_argument("-o", "--output", metavar="DIR", default=None, help="output folder (default WORKSPACE/renders)")
    p.add_argument("--model", type=nonnegative_int, default=0, metavar="K", help="dense model index (default 0)")
    p.add_argument("--size", type=int_range(8), default=None, metavar="PX",
                   help="longest side of the renders in pixels (default: the depth maps' size, "
                        "dense.options.max_image_size of the workspace config)")
    p.set_defaults(func=_cmd_render)


def _cmd_render(args: argparse.Namespace) -> int:
    import time

    import numpy as np

    from photogram.config import PipelineConfig, read_workspace_config
    from photogram.dense.texture import read_textured_obj
    from photogram.io.atomic import atomic_write_json
    from photogram.io.colmap_model import read_model
    from photogram.io.workspace import Workspace

    root = Path(args.workspace)
    Workspace(root, readonly=True).close()  # a clear error when it is no workspace
    dense_dir = root / "dense" / str(args.model)
    obj = dense_dir / "textured.obj"
    if not obj.is_file():
        raise FileNotFoundError(_no_mesh_message(root, args.model))
    if not (dense_dir / "sparse").is_dir():
        raise FileNotFoundError(f"{dense_dir / 'sparse'}: no undistorted model beside the textured mesh; run "
                                f"'photogram dense {root}' again")
    start = time.perf_counter()
    rec = read_model(dense_dir / "sparse")
    registered = rec.registered_image_ids()
    if not registered:
        raise ValueError(f"{dense_dir / 'sparse'}: the model has no registered image")
    config = read_workspace_config(root) or PipelineConfig()
    cameras = _render_cameras(rec, registered, args.size, config.dense.options.max_image_size)
    textured = read_textured_obj(obj)
    if not len(textured.faces):
        raise ValueError(f"{obj}: the textured mesh has no faces")
    thermal = _read_thermal(dense_dir, textured.atlas.shape[:2])
    views = _views(args, rec, registered, cameras, textured, dense_dir)
    out = Path(args.output) if args.output else root / "renders"
    out.mkdir(parents=True, exist_ok=True)
    flagged = _flagged_atlas(textured)
    size = max(views[0][2].width, views[0][2].height)
    print(f"photogram render: {len(views)} views of {obj} ({len(textured.faces)} faces, atlas "
          f"{textured.atlas.shape[1]}x{textured.atlas.shape[0]}"
          + (f", thermal in {thermal['unit']}" if thermal else "") + f") at {size} px -> {out}", flush=True)
    entries = []
    for k, (stem, name, camera, pose) in enumerate(views):
        entry = _render_one(out, stem, name, camera, pose, textured, flagged, thermal, dense_dir)
        entries.append(entry)
        psnr = entry.get("psnr")
        print(f"  [{k + 1}/{len(views)}] {stem}: {100 * entry['covered']:.1f} % covered"
              + (f", PSNR {psnr:.2f} dB" if psnr is not None else "") + f" -> {out / entry['files']['colour']}",
              flush=True)
    document = {"workspace": str(root), "model": args.model, "mesh": str(obj), "size": size,
                "views": entries, "thermal": None if thermal is None else
                {key: thermal[key] for key in ("unit", "offsets_applied", "min", "max", "colormap")}}
    atomic_write_json(out / "renders.json", document)
    scored = [e["psnr"] for e in entries if e.get("psnr") is not None]
    print(f"photogram render: {len(entries)} views in {time.perf_counter() - start:.1f} s"
          + (f", mean PSNR {np.mean(scored):.2f} dB on the covered pixels" if scored else "")
          + f" -> {out / 'renders.json'}")
    return 0


def _no_mesh_message(root: Path, model: int) -> str:
    dense_root = root / "dense"
    if not (dense_root / str(model)).is_dir():
        models = sorted(p.name for p in dense_root.iterdir() if p.is_dir()) if dense_root.is_dir() else []
        have = f" (dense models here: {', '.join(models)})" if models else ""
        return (f"{root}: no dense model {model}{have}; run 'photogram dense {root}"
                + (f" --model {model}" if model else "") + "' (texturing is on by default) first")
    return (f"{dense_root / str(model) / 'textured.obj'}: no textured mesh; run 'photogram dense {root}"
            + (f" --model {model}" if model else "") + "' with texturing on (without --no-texture)")


def _render_cameras(rec, registered: list[int], size: int | None, max_image_size: int) -> dict:
    """{image id: camera} of the renders: the depth maps' cameras (:func:`depth_map_cameras`, as the
    texture was made) or, with ``size``, each undistorted camera scaled to ``size`` on its longest side."""
    from photogram.dense.pipeline import depth_map_cameras

    if size is None:
        return depth_map_cameras(rec, max_image_size)
    out = {}
    for iid in registered:
        camera = rec.cameras[rec.images[iid].camera_id]
        scale = size / max(camera.width, camera.height)
        out[iid] = camera.copy() if scale == 1.0 else camera.rescaled(scale)
    return out


def _views(args, rec, registered: list[int], cameras: dict, textured, dense_dir: Path) -> list[tuple]:
    """(output stem, image name or None, camera, cam_from_world) of every view to render."""
    if args.orbit is not None:
        import numpy as np

        from photogram.radiance.rays import orbit_poses

        tri = textured.vertices[textured.faces]  # (F, 3, 3)
        area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        centroids = tri.mean(axis=1)
        centre = (area @ centroids / area.sum() if area.sum() > 0 else centroids.mean(axis=0))
        camera = cameras[registered[0]]
        poses = orbit_poses([rec.images[i].cam_from_world for i in registered], centre, args.orbit)
        return [(f"orbit_{k:03d}", None, camera, pose) for k, pose in enumerate(poses)]
    wanted = [w.strip() for w in args.camera_from.split(",") if w.strip()]
    if not wanted:
        raise ValueError("--camera-from: give one image name or more, comma-separated")
    by_name = {rec.images[i].name: i for i in registered}
    by_stem: dict[str, list[int]] = {}
    for name, iid in by_name.items():
        by_stem.setdefault(Path(name).stem, []).append(iid)
        by_stem.setdefault(str(Path(name).with_suffix("")), []).append(iid)
    chosen, unknown = [], []
    for w in dict.fromkeys(wanted):
        if w in by_name:
            chosen.append(by_name[w])
        elif len(set(by_stem.get(w, []))) == 1:
            chosen.append(by_stem[w][0])
        elif by_stem.get(w):
            raise ValueError(f"--camera-from {w}: several images have that stem: "
                             + ", ".join(sorted(rec.images[i].name for i in set(by_stem[w]))) + "; give the full name")
        else:
            unknown.append(w)
    if unknown:
        names = sorted(by_name)
        raise ValueError(f"--camera-from: no registered image {', '.join(unknown)} in {dense_dir / 'sparse'}; its "
                         f"{len(names)} images are e.g. {', '.join(names[:5])}" + (" ..." if len(names) > 5 else ""))
    out = []
    for iid in dict.fromkeys(chosen):
        name = rec.images[iid].name
        out.append((str(Path(name).with_suffix("")).replace("/", "_").replace("\\", "_"), name, cameras[iid],
                    rec.images[iid].cam_from_world))
    return out


def _read_thermal(dense_dir: Path, atlas_shape: tuple[int, int]) -> dict | None:
    """The float atlas of a thermal workspace (``textured_thermal.npy``, (H, W) float32, NaN = no data)
    and its scale from ``textured_thermal.json``; None when there is none (colour only)."""
    import json

    import cv2
    import numpy as np

    path = dense_dir / THERMAL_ATLAS
    if not path.is_file():
        return None
    try:
        values = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as err:
        raise ValueError(f"{path}: not a readable float atlas ({err}); run the mesh stage again") from None
    if values.shape != tuple(atlas_shape):
        raise ValueError(f"{path}: the float atlas is {values.shape[1::-1]} (w x h), the colour atlas "
                         f"{tuple(atlas_shape)[::-1]}: they are not of the same texturing; run the mesh stage again")
    meta_path = dense_dir / THERMAL_META
    meta = {}
    if meta_path.is_file():
        try:
            meta = json.loads(meta_path.read_text(encoding="utf-8"))
        except ValueError as err:
            raise ValueError(f"{meta_path}: not valid JSON ({err})") from None
    finite = values[np.isfinite(values)]
    lo, hi = meta.get("min"), meta.get("max")
    lo = lo if lo is not None else float(finite.min()) if finite.size else 0.0
    hi = hi if hi is not None else float(finite.max()) if finite.size else 1.0
    return {"values": values.astype(np.float32, copy=False), "min": float(lo), "max": float(hi),
            "colormap": int(meta.get("colormap", cv2.COLORMAP_INFERNO)), "unit": str(meta.get("unit", "unknown")),
            "offsets_applied": bool(meta.get("offsets_applied", False))}


def _flagged_atlas(textured):
    """(H, W, 4) uint8: the atlas (BGR) and a fourth channel that is 255 on the charts and 0 on the 2 x 2
    pixels that the bilinear lookup reads for faces no image saw (their three texture coordinates
    coincide at the centre of a flat patch, :func:`photogram.dense.texture.texture_mesh`)."""
    import numpy as np

    atlas = textured.atlas
    h, w = atlas.shape[:2]
    flag = np.full((h, w), 255, dtype=np.uint8)
    corners = textured.uvs[textured.face_uvs]  # (F, 3, 2)
    flat = np.all(corners == corners[:, :1], axis=(1, 2))
    if flat.any():
        points = np.unique(textured.atlas_pixels()[textured.face_uvs[flat, 0]], axis=0)
        x0 = np.clip(np.floor(points[:, 0] - 0.5).astype(np.int64), 0, max(w - 2, 0))  # as sample_bilinear
        y0 = np.clip(np.floor(points[:, 1] - 0.5).astype(np.int64), 0, max(h - 2, 0))
        for dy in (0, 1):
            for dx in (0, 1):
                flag[np.minimum(y0 + dy, h - 1), np.minimum(x0 + dx, w - 1)] = 0
    return np.dstack([atlas, flag])


def _psnr_8bit(image, reference, mask) -> float | None:
    """PSNR in dB (peak 255) of two (H, W, 3) uint8 images on the (H, W) ``mask`` pixels
    (:func:`photogram.dense.evaluation.masked_psnr`); None without pixels or when they are equal."""
    import math

    from photogram.dense.evaluation import masked_psnr

    value = masked_psnr(image, reference, mask)
    return value if math.isfinite(value) else None


def _reference(path: Path, camera):
    """The undistorted image as the texture read it, (H, W, 3) BGR uint8 at the camera's size."""
    from photogram.dense.pipeline import load_view_image

    return load_view_image(path, camera)


def _render_one(out: Path, stem: str, name: str | None, camera, pose, textured, flagged, thermal,
                dense_dir: Path) -> dict:
    """Render one view, write its files; returns its renders.json entry."""
    import numpy as np

    from photogram.dense.texture import render_textured
    from photogram.io.images import write_image, write_png
    from photogram.thermal.temperatures import colour_map

    rendered, mask = render_textured(textured, camera, pose, atlas=flagged)
    covered = mask & (rendered[..., 3] >= 128)
    colour = np.ascontiguousarray(rendered[..., :3])
    colour[~covered] = 0
    files = {"colour": f"{stem}.png", "mask": f"{stem}_mask.png"}
    write_png(out / files["colour"], colour)
    write_png(out / files["mask"], np.where(covered, 255, 0).astype(np.uint8))
    entry = {"name": stem, "image": name, "width": camera.width, "height": camera.height,
             "covered": float(covered.mean()), "files": files, "psnr": None}
    if thermal is not None:
        values, _ = render_textured(textured, camera, pose, atlas=thermal["values"])
        values = values.astype(np.float32)
        values[~covered] = np.nan
        preview = np.ascontiguousarray(colour_map(values.ravel(), thermal["min"], thermal["max"],
                                                  thermal["colormap"])[:, ::-1].reshape(*values.shape, 3))
        preview[~np.isfinite(values)] = 0
        files["thermal"], files["thermal_preview"] = f"{stem}_thermal.tif", f"{stem}_thermal_preview.png"
        write_image(out / files["thermal"], values)
        write_png(out / files["thermal_preview"], preview)
        entry["thermal_covered"] = float(np.isfinite(values).mean())
    if name is not None:
        reference = dense_dir / "images" / name
        if reference.is_file():
            entry["reference"] = str(reference)
            psnr = _psnr_8bit(colour, _reference(reference, camera), covered)
            entry["psnr"] = None if psnr is None else round(psnr, 4)
    return entry
