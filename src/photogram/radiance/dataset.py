"""Posed views for a radiance field: from a photogram workspace (a COLMAP model) or a ``transforms.json``.

A :class:`ViewSet` holds, per view, the camera at the working size, the pose, the colours (premultiplied
by alpha when the image has one, so that any background can be composited later), the alpha and an
optional per-pixel temperature; and the scene box (from the sparse points of a model, else from the
cameras). :func:`ray_table` turns views into one table of unit-frame rays for training.

A view may have no image (``View.has_image`` False: ``colour`` is None), a pose to render only: the
loaders give such views when asked with ``require_images=False`` (rendering a camera path, or frames
whose image file is absent). Their camera is scaled to the working size exactly as an image's would be
(:func:`working_camera`). What needs pixels refuses them, naming the view: ``View.rgb`` (scoring) and
:func:`ray_table` (training); training loads with ``require_images=True`` (the default), which refuses a
missing image file naming it.

Errors name the file and the problem: a workspace without a model, images whose size is not their
camera's (or, in a ``transforms.json`` without ``w``/``h``, images of mixed sizes), a frame without a
focal length, a missing image (where images are required) or temperature file.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.io.images import IMAGE_EXTENSIONS, downscale_for_features, read_image
from photogram.radiance import require_torch
from photogram.radiance.rays import (
    SceneBox,
    bounds_from_cameras,
    bounds_from_points,
    camera_rays,
    canonical_world_from_world,
    read_transforms,
    to_float_rgba,
)

torch = require_torch()

__all__ = ["View", "ViewSet", "load_transforms_views", "load_views", "load_workspace_views", "parse_names",
           "ray_table", "working_camera"]


@dataclass
class View:
    """One posed image (or a pose without an image, to render only) at the working size.

    Attributes:
        name: image file name; camera: its camera (rescaled to the working size); cam_from_world: pose.
        colour: (H, W, 3) float32 RGB, premultiplied by ``alpha`` when there is one; None for a view
            without an image (H, W are then the camera's).
        alpha: (H, W) float32 or None (opaque, or no image).
        temperature: (H, W) float32 per-pixel temperature (in ``ViewSet.temperature_unit``) or None.
    """

    name: str
    camera: Camera
    cam_from_world: Rigid3
    colour: np.ndarray | None = None
    alpha: np.ndarray | None = None
    temperature: np.ndarray | None = None

    @property
    def has_image(self) -> bool:
        """Whether the view has pixels (to train on or to score a render against)."""
        return self.colour is not None

    def rgb(self, background) -> np.ndarray:
        """(H, W, 3) the image over a constant background colour (or grey level).

        Raises:
            ValueError: the view has no image (a pose to render only), naming it.
        """
        if self.colour is None:
            raise ValueError(f"view {self.name}: no image (a pose to render only), nothing to compare a render with")
        if self.alpha is None:
            return self.colour
        bg = np.broadcast_to(np.asarray(background, dtype=np.float32), (3,))
        return (self.colour + bg * (1.0 - self.alpha[..., None])).astype(np.float32)


@dataclass
class ViewSet:
    """Views and the scene box they share."""

    views: list[View]
    box: SceneBox
    source: str = ""
    temperature_unit: str | None = None
    box_from: str = ""
    notes: list[str] = field(default_factory=list)

    def names(self) -> list[str]:
        return [v.name for v in self.views]

    def names_without_image(self) -> list[str]:
        """The views that have no image (poses to render only), in order."""
        return [v.name for v in self.views if not v.has_image]

    def subset(self, names: list[str]) -> ViewSet:
        """The views named (in that order). Raises KeyError naming the missing ones."""
        by_name = {v.name: v for v in self.views}
        missing = [n for n in names if n not in by_name]
        if missing:
            raise KeyError(f"{self.source}: no view named {', '.join(missing)} (have {', '.join(sorted(by_name))})")
        return ViewSet([by_name[n] for n in names], self.box, self.source, self.temperature_unit, self.box_from,
                       list(self.notes))


def parse_names(spec: str | list[str] | None) -> list[str] | None:
    """Frame names from ``"r_0,r_1"``, ``"r_0..r_19"`` (a numbered range) or a list; ``.png`` added where a
    name has no extension. None stays None."""
    if spec is None:
        return None
    parts = spec if isinstance(spec, list) else [p for p in spec.replace(" ", ",").split(",") if p]
    out: list[str] = []
    for part in parts:
        if ".." in part:
            a, b = part.split("..", 1)
            stem_a, stem_b = Path(a).stem, Path(b).stem
            prefix = stem_a.rstrip("0123456789")
            if not prefix or stem_b.rstrip("0123456789") != prefix:
                raise ValueError(f"frame range {part!r}: use PREFIX<start>..PREFIX<end>, e.g. r_0..r_19")
            ext = Path(a).suffix or ".png"
            out += [f"{prefix}{i}{ext}" for i in range(int(stem_a[len(prefix):]), int(stem_b[len(prefix):]) + 1)]
        else:
            out.append(part if Path(part).suffix else part + ".png")
    return out


def working_camera(camera: Camera, max_size: int | None) -> Camera:
    """The camera at the working size: rescaled by ``max_size / max(W, H)`` when its longest side is
    larger than ``max_size`` pixels (None or 0: as it is). The same rounding as the images'
    (:func:`~photogram.io.images.downscale_for_features`), so a view without an image gets the size its
    image would have had."""
    if max_size and max(camera.width, camera.height) > max_size:
        return camera.rescaled(max_size / max(camera.width, camera.height))
    return camera


def _load_image(path: Path, camera: Camera, max_size: int | None) -> tuple[Camera, np.ndarray, np.ndarray | None]:
    image = read_image(path)
    h, w = image.shape[:2]
    if (w, h) != (camera.width, camera.height):
        raise ValueError(f"{path}: the image is {w}x{h} but its camera is {camera.width}x{camera.height} "
                         "(images of mixed sizes: give each size its own camera, or resize the images)")
    rgb, alpha = to_float_rgba(image)
    colour = rgb * alpha[..., None] if alpha is not None else rgb
    if max_size and max(w, h) > max_size:
        colour, _scale_xy = downscale_for_features(colour, max_size)
        if alpha is not None:
            alpha, _ = downscale_for_features(alpha, max_size)
        camera = working_camera(camera, max_size)
        if (colour.shape[1], colour.shape[0]) != (camera.width, camera.height):  # pragma: no cover - defensive
            raise ValueError(f"{path}: resized image {colour.shape[1]}x{colour.shape[0]} does not match the camera")
    return camera, np.ascontiguousarray(colour, dtype=np.float32), (None if alpha is None else
                                                                    np.ascontiguousarray(alpha, dtype=np.float32))


def _load_temperature(folder: Path, name: str, size: tuple[int, int]) -> np.ndarray:
    """The per-pixel temperature image of ``name`` in ``folder`` (same stem, any image extension), as
    stored (float TIFF / PFM / 16-bit), first channel, resized to ``size`` (W, H)."""
    stem = Path(name).stem
    candidates = [p for p in sorted(folder.glob(stem + ".*")) if p.suffix.lower() in IMAGE_EXTENSIONS]
    if not candidates:
        raise FileNotFoundError(f"{folder}: no temperature image for {name} (expected {stem}.<tif|pfm|png>)")
    values = read_image(candidates[0])
    values = (values[..., 0] if values.ndim == 3 else values).astype(np.float32)
    if (values.shape[1], values.shape[0]) != tuple(size):
        values = cv2.resize(values, tuple(size), interpolation=cv2.INTER_AREA)
    return values


def _largest_model(ws) -> int:
    from photogram.io.colmap_model import read_model

    best, best_count = None, -1
    for k in ws.model_indices():
        try:
            count = len(read_model(ws.sparse_dir(k, create=False)).registered_image_ids())
        except (ValueError, FileNotFoundError):
            continue
        if count > best_count:
            best, best_count = k, count
    if best is None:
        raise FileNotFoundError(f"{ws.root}: the workspace has no sparse model (no sparse/<k>/ with cameras, "
                                "images and points); run 'photogram reconstruct' first")
    return best


def load_workspace_views(workspace: str | os.PathLike, names: list[str] | None = None, max_size: int | None = None,
                         model: int | None = None, image_dir: str | os.PathLike | None = None,
                         temperature_dir: str | os.PathLike | None = None, require_images: bool = True) -> ViewSet:
    """The registered images of a workspace model (default: the one with the most registered images).

    With ``require_images`` False, a registered image whose file is missing (or every image, when no
    image folder is known: a note says so) becomes a view without an image (its camera at the working
    size, no temperature), to render only.

    Cameras of any model are used as they are (rays undistort through ``Camera.cam_from_img``). The
    world is first rotated into a canonical frame (:func:`~photogram.radiance.rays.canonical_world_from_world`,
    from all registered images, so every subset shares it): the views' ``cam_from_world`` are in that
    frame. The scene box comes from the model's sparse points
    (:func:`~photogram.radiance.rays.bounds_from_points`) within the cameras' common view.

    Raises:
        FileNotFoundError: not a workspace, no model; with ``require_images``: no image folder known, a
            registered image whose file does not exist.
        KeyError: a name that is not a registered image.
        ValueError: an image whose size is not its camera's.
    """
    from photogram.io.colmap_model import read_model
    from photogram.io.workspace import Workspace

    root = Path(workspace)
    ws = Workspace(root, readonly=True)  # raises FileNotFoundError naming the folder when it is no workspace
    k = _largest_model(ws) if model is None else int(model)
    folder = ws.sparse_dir(k, create=False)
    if not folder.is_dir():
        raise FileNotFoundError(f"{root}: no model {k} (no {folder}); run 'photogram reconstruct' first")
    rec = read_model(folder)
    notes = []
    if image_dir is None:
        record = ws.stage_record("features") or {}
        image_dir = (record.get("info") or {}).get("image_dir")
        if image_dir is None and require_images:
            raise FileNotFoundError(f"{root}: the workspace does not record its image folder; pass --images")
        if image_dir is None:
            notes.append(f"{root}: the workspace does not record its image folder (pass --images to score "
                         "the renders): no view has an image")
    registered = {rec.images[i].name: i for i in rec.registered_image_ids()}
    wanted = sorted(registered) if names is None else names
    missing = [n for n in wanted if n not in registered]
    if missing:
        raise KeyError(f"{folder}: images not registered in model {k}: {', '.join(missing)}")
    xyz = np.array([p.xyz for p in rec.points3d.values()]).reshape(-1, 3)
    # the same rotation whichever views are asked for: from all registered images and all points
    canonical = canonical_world_from_world([rec.images[i].cam_from_world for i in registered.values()], xyz)
    world_from_canonical = canonical.inverse()
    xyz = xyz @ canonical.rotation.T
    views = []
    for name in wanted:
        im = rec.images[registered[name]]
        image_path = Path(image_dir) / name if image_dir is not None else None
        if image_path is not None and image_path.is_file():
            camera, colour, alpha = _load_image(image_path, rec.cameras[im.camera_id], max_size)
            temp = (_load_temperature(Path(temperature_dir), name, (camera.width, camera.height))
                    if temperature_dir else None)
        elif require_images:
            raise FileNotFoundError(f"{folder}: image {image_path} of registered image {name} does not exist")
        else:  # a pose to render only
            camera, colour, alpha, temp = working_camera(rec.cameras[im.camera_id], max_size), None, None, None
        views.append(View(name, camera, im.cam_from_world * world_from_canonical, colour, alpha, temp))
    if len(xyz) >= 10:
        box, box_from = bounds_from_points(xyz), f"{len(xyz)} sparse points of model {k}"
        try:  # cameras looking inwards (an object) bound it tighter than stray sparse points do
            cams = bounds_from_cameras([v.camera for v in views], [v.cam_from_world for v in views])
            lo, hi = np.maximum(box.lo, cams.lo), np.minimum(box.hi, cams.hi)
            if np.all(hi > lo):
                box, box_from = SceneBox(lo, hi), box_from + " within the cameras' common view"
        except ValueError:  # axes nearly parallel (aerial, forward-facing): the points alone
            pass
    else:
        box = bounds_from_cameras([v.camera for v in views], [v.cam_from_world for v in views])
        box_from = "the cameras"
    box_from += " (world rotated: +z up, +x the points' principal horizontal axis)"
    return ViewSet(views, box, f"{root} model {k}", "as stored" if temperature_dir else None, box_from, notes)


def load_transforms_views(path: str | os.PathLike, names: list[str] | None = None, max_size: int | None = None,
                          temperature_dir: str | os.PathLike | None = None, box: SceneBox | None = None,
                          require_images: bool = True) -> ViewSet:
    """The frames of a ``transforms.json`` (all, or those named), box from the cameras of all frames.

    With ``require_images`` (training), ``names`` None means the frames whose image exists and a named
    frame without its image is an error. Without it (rendering a camera path), ``names`` None means every
    frame, and a frame whose image file does not exist becomes a view without an image: its camera (size
    from the frame's or the file's ``w``/``h``, else the other frames' images, see
    :func:`~photogram.radiance.rays.read_transforms`) scaled by ``max_size`` as an image would be, no
    temperature.

    Raises:
        FileNotFoundError / ValueError: see :func:`~photogram.radiance.rays.read_transforms`; images of
        mixed sizes where the file gives no ``w``/``h``; an image whose size is not its frame's; with
        ``require_images``, a named frame whose image does not exist.
        KeyError: a name that is no frame of the file.
    """
    frames = read_transforms(path)
    by_name = {f.name: f for f in frames}
    if names is None:
        wanted = [f.name for f in frames if f.image_path.is_file() or not require_images]
    else:
        wanted = names
    missing = [n for n in wanted if n not in by_name]
    if missing:
        raise KeyError(f"{path}: no frame named {', '.join(missing)}")
    sizes = {(by_name[n].camera.width, by_name[n].camera.height) for n in wanted}
    if len(sizes) > 1:
        raise ValueError(f"{path}: images of mixed sizes ({', '.join(f'{w}x{h}' for w, h in sorted(sizes))}); "
                         "one transforms.json camera needs one image size")
    views = []
    for name in wanted:
        fr = by_name[name]
        if fr.image_path.is_file():
            camera, colour, alpha = _load_image(fr.image_path, fr.camera, max_size)
            temp = (_load_temperature(Path(temperature_dir), name, (camera.width, camera.height))
                    if temperature_dir else None)
        elif require_images:
            raise FileNotFoundError(f"{path}: image {fr.image_path} of frame {name} does not exist")
        else:  # a pose to render only
            camera, colour, alpha, temp = working_camera(fr.camera, max_size), None, None, None
        views.append(View(name, camera, fr.cam_from_world, colour, alpha, temp))
    if box is None:
        box = bounds_from_cameras([f.camera for f in frames], [f.cam_from_world for f in frames])
        box_from = f"the {len(frames)} cameras of {Path(path).name}"
    else:
        box_from = "given"
    return ViewSet(views, box, str(path), "as stored" if temperature_dir else None, box_from)


def load_views(source: str | os.PathLike, names: list[str] | None = None, max_size: int | None = None,
               model: int | None = None, image_dir: str | os.PathLike | None = None,
               temperature_dir: str | os.PathLike | None = None, require_images: bool = True) -> ViewSet:
    """Views of a workspace folder or a ``transforms.json`` file (see the two loaders; ``model`` and
    ``image_dir`` are for a workspace). ``require_images`` True (training) refuses a missing image;
    False (rendering) gives views without an image for them."""
    p = Path(source)
    if p.is_dir():
        return load_workspace_views(p, names, max_size, model, image_dir, temperature_dir, require_images)
    if p.suffix.lower() == ".json" or p.is_file():
        return load_transforms_views(p, names, max_size, temperature_dir, require_images=require_images)
    raise FileNotFoundError(f"{p}: neither a workspace folder nor a transforms.json file")


def view_rays(view: View, box: SceneBox) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Unit-frame rays of every pixel of a view, row-major: origins (N, 3), unit directions (N, 3)
    (float32) and z_per_t (N,) (camera depth per unit of ray length)."""
    o, d, z = camera_rays(view.camera, view.cam_from_world)
    o = box.to_unit(o)  # directions keep their length: the unit frame only shifts and scales
    return (torch.from_numpy(o.astype(np.float32)), torch.from_numpy(d.astype(np.float32)),
            torch.from_numpy(z.astype(np.float32)))


def ray_table(views: ViewSet) -> dict[str, torch.Tensor]:
    """All pixels of all views as rays: "origins", "directions" (N, 3), "colour" (N, 3) (premultiplied),
    "alpha" (N,) (ones without alpha), "temperature" (N,) when every view has one, and "view" (N,) index.

    Raises:
        ValueError: a view without an image (training needs pixels), naming it.
    """
    without = views.names_without_image()
    if without:
        raise ValueError(f"{views.source}: views without an image cannot be trained on: {', '.join(without)}")
    cols = {"origins": [], "directions": [], "colour": [], "alpha": [], "temperature": [], "view": []}
    has_temp = all(v.temperature is not None for v in views.views)
    for i, v in enumerate(views.views):
        o, d, _ = view_rays(v, views.box)
        cols["origins"].append(o)
        cols["directions"].append(d)
        cols["colour"].append(torch.from_numpy(v.colour.reshape(-1, 3)))
        cols["alpha"].append(torch.from_numpy(v.alpha.reshape(-1)) if v.alpha is not None
                             else torch.ones(v.colour.shape[0] * v.colour.shape[1]))
        if has_temp:
            cols["temperature"].append(torch.from_numpy(v.temperature.reshape(-1)))
        cols["view"].append(torch.full((len(o),), i, dtype=torch.long))
    out = {k: torch.cat(c) for k, c in cols.items() if c}
    good = torch.isfinite(out["origins"]).all(1) & torch.isfinite(out["directions"]).all(1)
    return {k: t[good] for k, t in out.items()} if not bool(good.all()) else out


def visual_hull(views: ViewSet, lo: np.ndarray, hi: np.ndarray, resolution: tuple[int, int, int],
                alpha_threshold: float = 0.02) -> np.ndarray | None:
    """Cells of a grid over the unit-frame box ``lo``..``hi`` that every view with alpha sees as
    foreground or does not see (shape from silhouettes, Laurentini 1994), a safe start for the
    occupancy: a cell whose centre projects, in some view, onto pixels that are all background
    (alpha below ``alpha_threshold`` over the cell's footprint) is empty.

    Returns:
        (Rx, Ry, Rz) bool, True where the scene may be; None when no view has alpha.
    """
    with_alpha = [v for v in views.views if v.alpha is not None]
    if not with_alpha:
        return None
    res = np.asarray(resolution)
    cell = (np.asarray(hi) - np.asarray(lo)) / res
    axes = [np.asarray(lo)[i] + (np.arange(r) + 0.5) * cell[i] for i, r in enumerate(res)]
    centres_unit = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    centres = centres_unit * views.box.scale + views.box.centre
    keep = np.ones(len(centres), dtype=bool)
    radius_world = 0.5 * float(np.linalg.norm(cell)) * views.box.scale
    for v in with_alpha:
        pc = v.cam_from_world.apply(centres)
        z = pc[:, 2]
        front = z > 1e-9
        px = np.full((len(pc), 2), -1.0)
        px[front] = v.camera.img_from_cam(pc[front])
        # the cell's footprint in pixels at the median depth, for a conservative (dilated) silhouette
        r = math.ceil(v.camera.focal_length * radius_world / max(float(np.median(z[front])) if front.any() else 1.0,
                                                                     1e-9))
        fg = (v.alpha >= alpha_threshold).astype(np.uint8)
        fg = cv2.dilate(fg, np.ones((2 * r + 1, 2 * r + 1), np.uint8)) if r > 0 else fg
        inside = front & np.all(np.isfinite(px), axis=1) & (px[:, 0] >= 0) & (px[:, 1] >= 0) \
            & (px[:, 0] < v.camera.width) & (px[:, 1] < v.camera.height)
        ix = np.clip(px[inside].astype(np.int64), 0, [v.camera.width - 1, v.camera.height - 1])
        background = np.zeros(len(pc), dtype=bool)
        background[inside] = fg[ix[:, 1], ix[:, 0]] == 0
        keep &= ~background
    return keep.reshape(tuple(res))
