"""Rendered scenes that are hard for structure from motion, with their true poses (issue 18).

Two scenes, built from the primitives of :mod:`photogram.scene.render` (textured planar patches and
pinhole cameras), deterministic from the ``numpy.random.Generator`` passed in:

- :func:`low_texture_object_ring`: a plain object (a block with a smaller block on top, faces of one
  flat colour with soft shading and sparse low-contrast spots and scratches) on a dark background,
  seen by cameras on a ring around it: about 150–400 SIFT features per view at the default 640x480
  (about 250 on average), on the spots and the silhouette, over smooth, featureless surfaces.
- :func:`repeated_windows_facade`: a façade with two rows of identical windows (one texture, pasted
  at every window) and an identical sill box under each window, seen by cameras walking along it,
  with a few unique marks (a door, some weathering) as the only thing that tells the windows apart.

Both return a :class:`HardScene`: the patches, the camera, every view's ``cam_from_world`` and name,
and how to render and write the views. Occlusion is handled as in :func:`render` (painter's
algorithm) with back faces culled first, so the closed boxes here render correctly from any side.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from photogram.camera import Camera
from photogram.geometry.rigid import Rigid3
from photogram.io.images import write_png
from photogram.scene.render import TexturedPatch, random_texture, render
from photogram.scene.synthetic import look_at


@dataclass
class HardScene:
    """A rendered test scene with ground truth.

    Attributes:
        name: short scene name.
        patches: the textured quads (corners in world coordinates, y down).
        normals: (len(patches), 3) outward unit normals (for back-face culling).
        camera: the one PINHOLE camera of every view.
        cams_from_world: the true pose of each view.
        names: the image file name of each view (``view_000.png`` ...).
        background: BGR background colour.
        layers: (len(patches),) paint order of groups of patches: every patch of layer k is painted over
            those of lower layers (the painter's order of :func:`render` holds within a layer only; a
            large wall sorts by its mean depth, which can put it in front of the small boxes on it).
        layout: what the poses form, for checks: ``{"kind": "ring", "center", "radius", "height"}`` or
            ``{"kind": "facade", "wall_z", "distance", "height", "x_range"}``.
    """

    name: str
    patches: list[TexturedPatch]
    normals: np.ndarray
    camera: Camera
    cams_from_world: list[Rigid3]
    names: list[str]
    background: tuple[int, int, int] = (20, 20, 20)
    layers: np.ndarray | None = None
    layout: dict = field(default_factory=dict)

    def render_view(self, k: int) -> np.ndarray:
        """(height, width, 3) BGR uint8 image of view ``k``: back faces culled, then each layer rendered
        with :func:`render` over the layers below it."""
        pose = self.cams_from_world[k]
        center = pose.projection_center()
        visible = [float(n @ (center - p.corners.mean(axis=0))) > 1e-9
                   for p, n in zip(self.patches, self.normals, strict=True)]
        layers = np.zeros(len(self.patches), dtype=int) if self.layers is None else np.asarray(self.layers)
        image = None
        for layer in np.unique(layers):
            group = [p for p, v, k in zip(self.patches, visible, layers, strict=True) if v and k == layer]
            if image is None:
                image = render(group, self.camera, pose, background=self.background)
                continue
            # what this layer covers: the pixels that do not change with the background colour
            black = render(group, self.camera, pose, background=(0, 0, 0))
            white = render(group, self.camera, pose, background=(255, 255, 255))
            covered = np.all(black == white, axis=2)
            image[covered] = black[covered]
        return image

    def camera_line(self) -> str:
        """The camera as a COLMAP ``cameras.txt`` line (camera id 1)."""
        params = " ".join(f"{p:.10g}" for p in self.camera.params)
        return f"1 {self.camera.model} {self.camera.width} {self.camera.height} {params}\n"

    def write(self, folder: str | Path) -> tuple[Path, Path]:
        """Render every view into ``folder/images/`` and the camera into ``folder/camera.txt``.

        Returns:
            (image folder, camera file).
        """
        folder = Path(folder)
        images = folder / "images"
        images.mkdir(parents=True, exist_ok=True)
        for k, name in enumerate(self.names):
            write_png(images / name, self.render_view(k))
        camera_file = folder / "camera.txt"
        camera_file.write_text(self.camera_line())
        return images, camera_file


def plain_texture(rng: np.random.Generator, color, width: int = 256, height: int = 256, num_marks: int = 6,
                  mark_contrast: float = 35.0) -> np.ndarray:
    """A nearly uniform surface (BGR uint8): one colour, a soft linear shading, faint smooth noise and
    ``num_marks`` small low-contrast marks (dots and short scratches) — little for a detector to find.
    """
    base = np.asarray(color, dtype=np.float64)
    ys, xs = np.mgrid[0:height, 0:width]
    gx, gy = rng.uniform(-0.12, 0.12, size=2)
    shade = 1.0 + gx * (xs / width - 0.5) + gy * (ys / height - 0.5)
    image = base[None, None, :] * shade[..., None]
    noise = rng.normal(0.0, 1.5, size=(max(height // 32, 2), max(width // 32, 2), 1))
    image += cv2.resize(noise, (width, height), interpolation=cv2.INTER_CUBIC)[..., None]
    marks = np.zeros((height, width), dtype=np.float64)
    for _ in range(num_marks):
        center = (int(rng.integers(width // 10, width - width // 10)),
                  int(rng.integers(height // 10, height - height // 10)))
        value = float(rng.choice([-1.0, 1.0]) * rng.uniform(0.6, 1.0))
        if rng.random() < 0.6:
            cv2.circle(marks, center, int(rng.integers(max(2, width // 60), max(3, width // 25))), value, -1,
                       lineType=cv2.LINE_AA)
        else:
            end = (center[0] + int(rng.integers(-width // 12, width // 12)),
                   center[1] + int(rng.integers(-height // 12, height // 12)))
            cv2.line(marks, center, end, value, int(rng.integers(1, 3)), lineType=cv2.LINE_AA)
    image += mark_contrast * marks[..., None]
    return np.clip(image, 0, 255).astype(np.uint8)


def _box_faces(x0: float, x1: float, y0: float, y1: float, z0: float, z1: float,
               skip: tuple[str, ...] = ()) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The faces of an axis-aligned box (y down: ``y0`` is the top) as (name, (4, 3) corners, outward normal)."""
    faces = {
        "front": ([[x0, y1, z0], [x1, y1, z0], [x1, y0, z0], [x0, y0, z0]], [0, 0, -1]),
        "back": ([[x1, y1, z1], [x0, y1, z1], [x0, y0, z1], [x1, y0, z1]], [0, 0, 1]),
        "right": ([[x1, y1, z0], [x1, y1, z1], [x1, y0, z1], [x1, y0, z0]], [1, 0, 0]),
        "left": ([[x0, y1, z1], [x0, y1, z0], [x0, y0, z0], [x0, y0, z1]], [-1, 0, 0]),
        "top": ([[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], [0, -1, 0]),
        "bottom": ([[x0, y1, z1], [x1, y1, z1], [x1, y1, z0], [x0, y1, z0]], [0, 1, 0]),
    }
    return [(name, np.array(c, dtype=np.float64), np.array(n, dtype=np.float64))
            for name, (c, n) in faces.items() if name not in skip]


def low_texture_object_ring(rng: np.random.Generator, num_views: int = 48, camera: Camera | None = None,
                            radius: float = 4.2, height: float = -1.4, marks_per_face: int = 60) -> HardScene:
    """A plain object on a dark background seen from ``num_views`` cameras on a horizontal ring.

    The object: a 1.6 x 1.0 x 1.2 block standing on y = 0.5 (y down) with a 0.8 x 0.5 x 0.6 block
    centred on its top, every face one flat colour with a soft shading and ``marks_per_face`` sparse
    low-contrast marks; no floor. Cameras: centres at equal angles (starting at angle 0 on the -z side) on the circle
    of ``radius`` about the y axis at height ``height`` (above the object), each looking at the
    object's centre (0, 0, 0) with y down.

    Args:
        rng: texture randomness (the poses do not depend on it).
        num_views: cameras on the ring.
        camera: PINHOLE camera (default 640x480, f = 700).
        marks_per_face: marks per face; the default gives about 150–400 SIFT features per 640x480 view.
    Returns:
        :class:`HardScene` with ``layout = {"kind": "ring", "center": (0, 0, 0), "radius", "height"}``.
    """
    if num_views < 3:
        raise ValueError(f"low_texture_object_ring: need at least 3 views, got {num_views}")
    camera = camera or Camera("PINHOLE", 640, 480, [700.0, 700.0, 320.0, 240.0])
    faces = _box_faces(-0.8, 0.8, -0.5, 0.5, -0.6, 0.6, skip=("bottom",))
    faces += _box_faces(-0.4, 0.4, -1.0, -0.5, -0.3, 0.3, skip=("bottom",))
    patches, normals = [], []
    for _, corners, normal in faces:
        color = rng.uniform(120, 200) * np.array([1.0, 1.0, 1.0]) + rng.uniform(-15, 15, size=3)
        side = np.linalg.norm(corners[1] - corners[0]), np.linalg.norm(corners[3] - corners[0])
        w = 512
        h = max(64, round(w * side[1] / side[0]))
        patches.append(TexturedPatch(corners, plain_texture(rng, color, w, h, num_marks=marks_per_face)))
        normals.append(normal)
    center = np.zeros(3)
    poses, names = [], []
    for k, angle in enumerate(np.arange(num_views) * (2.0 * np.pi / num_views)):
        eye = np.array([radius * np.sin(angle), height, -radius * np.cos(angle)])
        poses.append(look_at(eye, center))
        names.append(f"view_{k:03d}.png")
    return HardScene("low-texture-ring", patches, np.array(normals), camera, poses, names, (20, 20, 20),
                     np.zeros(len(patches), dtype=int),
                     {"kind": "ring", "center": (0.0, 0.0, 0.0), "radius": radius, "height": height})


def _window_texture(rng: np.random.Generator, width: int = 160, height: int = 220) -> np.ndarray:
    """One window (BGR uint8): a frame, four panes with a reflection gradient, a sill line."""
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = (235, 235, 230)  # frame
    pane = random_texture(rng, width, height)  # a reflection, the same in every window
    pane = cv2.GaussianBlur(pane, (0, 0), 3.0)
    pane = (0.5 * pane + 0.5 * np.array([90, 60, 40])).astype(np.uint8)
    b = 12
    mx, my = width // 2, height // 2
    for x0, x1 in ((b, mx - b // 2), (mx + b // 2, width - b)):
        for y0, y1 in ((b, my - b // 2), (my + b // 2, height - b)):
            image[y0:y1, x0:x1] = pane[y0:y1, x0:x1]
    cv2.rectangle(image, (0, 0), (width - 1, height - 1), (60, 60, 60), 3)
    return image


def repeated_windows_facade(rng: np.random.Generator, num_views: int = 24, camera: Camera | None = None,
                            num_windows: int = 8, distance: float = 5.0, height: float = -1.6,
                            num_unique_marks: int = 25) -> HardScene:
    """A façade with two rows of ``num_windows`` identical windows, an identical sill box under each,
    seen by ``num_views`` cameras walking along it.

    The wall is the plane z = 0 (x from -w/2 to w/2 with w = 1.6·num_windows + 1.6, y from -4 to 0.5,
    y down), plaster of one colour with ``num_unique_marks`` faint weathering marks and one door at
    the left end, the only things that tell one window from another. Windows: one texture pasted at
    x = -w/2 + 1.6 + 1.6·i (two rows), each with the same 3D sill box (1.1 x 0.15 x 0.35) under it.
    Cameras: x evenly spaced over the middle 60 % of the wall, z = -``distance`` - 1.2·(x / x_last)²
    (a gentle arc, so that the centres are not collinear and a Sim3 alignment to them is defined),
    y = ``height`` ± 0.5 alternating, each looking at the wall straight ahead at its own height, turned
    by a small alternating yaw (± 8 degrees).

    Args:
        rng: texture randomness (the poses do not depend on it).
        num_views: cameras along the façade.
        camera: PINHOLE camera (default 640x480, f = 500).
    Returns:
        :class:`HardScene` with ``layout = {"kind": "facade", "wall_z": 0, "distance", "height",
        "x_range": (x_first, x_last), "texels_per_m", "windows": [(x_left, y_top) of each window],
        "window_size": (w, h)}`` (``distance`` and ``height`` of the arc's middle, before the ± 0.5
        height steps; the wall is ``patches[0]``, its texture ``texels_per_m`` texels a metre).
    """
    if num_views < 3:
        raise ValueError(f"repeated_windows_facade: need at least 3 views, got {num_views}")
    camera = camera or Camera("PINHOLE", 640, 480, [500.0, 500.0, 320.0, 240.0])
    spacing = 1.6
    wall_w = spacing * num_windows + spacing
    x_left, y_top, y_bottom = -0.5 * wall_w, -4.0, 0.5
    px_per_m = 160.0
    tex_w, tex_h = int(wall_w * px_per_m), int((y_bottom - y_top) * px_per_m)
    wall = plain_texture(rng, (175, 190, 205), tex_w, tex_h, num_marks=0)
    window = _window_texture(rng)
    win_w, win_h = 0.9, 1.25
    ww, wh = int(win_w * px_per_m), int(win_h * px_per_m)
    window = cv2.resize(window, (ww, wh), interpolation=cv2.INTER_AREA)
    rows_y = (-3.5, -1.7)  # top edges of the two rows
    centres_x = [x_left + spacing + spacing * i for i in range(num_windows)]
    # the door at the left end and faint weathering marks, unique; then the windows, identical
    u0, v0 = int(0.15 * px_per_m), int((y_bottom - 2.1 - y_top) * px_per_m)
    door = random_texture(rng, int(0.9 * px_per_m), int(2.1 * px_per_m))
    wall[v0:v0 + door.shape[0], u0:u0 + door.shape[1]] = door
    for _ in range(num_unique_marks):
        center = (int(rng.integers(0, tex_w)), int(rng.integers(0, tex_h)))
        color = tuple(int(c) for c in np.clip(np.array([175, 190, 205]) - rng.uniform(25, 60), 0, 255))
        cv2.circle(wall, center, int(rng.integers(3, 10)), color, -1, lineType=cv2.LINE_AA)
    for cx in centres_x:
        for ry in rows_y:
            u0, v0 = round((cx - 0.5 * win_w - x_left) * px_per_m), round((ry - y_top) * px_per_m)
            wall[v0:v0 + wh, u0:u0 + ww] = window
    # texture corners (0,0),(W,0),(W,H),(0,H): top-left, top-right, bottom-right, bottom-left
    corners = np.array([[x_left, y_top, 0.0], [-x_left, y_top, 0.0], [-x_left, y_bottom, 0.0],
                        [x_left, y_bottom, 0.0]])
    patches, normals, layers = [TexturedPatch(corners, wall)], [np.array([0.0, 0.0, -1.0])], [0]
    sill_texture = plain_texture(np.random.default_rng(0), (150, 150, 150), 128, 32, num_marks=0)
    cv2.rectangle(sill_texture, (0, 0), (127, 31), (90, 90, 90), 2)
    for cx in centres_x:
        for ry in rows_y:
            y0 = ry + win_h
            for _, c, n in _box_faces(cx - 0.55, cx + 0.55, y0, y0 + 0.15, -0.35, 0.0, skip=("back",)):
                patches.append(TexturedPatch(c, sill_texture))  # the same texture on every sill
                normals.append(n)
                layers.append(1)  # painted over the wall, which is behind every sill
    span = 0.3 * wall_w
    poses, names = [], []
    for k, x in enumerate(np.linspace(-span, span, num_views)):
        sign = 1 if k % 2 == 0 else -1
        eye = np.array([x, height + 0.5 * sign, -distance - 1.2 * (x / span) ** 2])
        yaw = np.radians(8.0) * sign
        target = np.array([x + distance * np.tan(yaw), eye[1], 0.0])
        poses.append(look_at(eye, target))
        names.append(f"view_{k:03d}.png")
    return HardScene("repeated-facade", patches, np.array(normals), camera, poses, names, (25, 25, 25),
                     np.array(layers), {"kind": "facade", "wall_z": 0.0, "distance": distance, "height": height,
                                        "x_range": (-span, span), "texels_per_m": px_per_m,
                                        "windows": [(cx - 0.5 * win_w, ry) for ry in rows_y for cx in centres_x],
                                        "window_size": (win_w, win_h)})
