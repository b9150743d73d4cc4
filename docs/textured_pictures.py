"""The README's pictures of the textured meshes of fountain-P11 and Herz-Jesu-P8 (ground-truth cameras).

    python docs/textured_pictures.py WORK [--method patchmatch] [--size 1600]

Reuses ``WORK/<scene>/<method>/textured.obj`` where ``benchmarks/dense.py --work WORK`` left one (its
real part textures fountain), otherwise runs the dense stage and the texturing there first (the
benchmark's ``run_dense`` and ``_texture``). Each mesh is rendered (:func:`render_textured`) from a
view no camera took: the middle camera turned 20° about the scene's up direction around the point
its axis meets the scene, at 1200 px, and written as ``docs/<scene>-textured.jpg``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import dense as bench  # noqa: E402
from photogram.datasets.strecha import shared_data_dir  # noqa: E402
from photogram.dense.texture import read_textured_obj, render_textured  # noqa: E402
from photogram.radiance.rays import look_at, scene_up  # noqa: E402


def novel_pose(poses: list, target: np.ndarray, degrees: float):
    """The middle pose's centre turned by ``degrees`` about the cameras' up direction around ``target``,
    looking at it."""
    up = scene_up(poses)
    centre = poses[len(poses) // 2].projection_center() - target
    a = np.radians(degrees)
    k = up / np.linalg.norm(up)
    turned = (centre * np.cos(a) + np.cross(k, centre) * np.sin(a) + k * (k @ centre) * (1 - np.cos(a)))
    return look_at(target + turned, target, up)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("work", type=Path)
    parser.add_argument("--method", default="patchmatch", choices=("patchmatch", "sweep"))
    parser.add_argument("--size", type=int, default=1600)
    parser.add_argument("--width", type=int, default=1200, help="width of the pictures (px)")
    parser.add_argument("--degrees", type=float, default=20.0, help="turn from the middle camera (default 20)")
    args = parser.parse_args()
    for key in ("fountain", "herzjesu"):
        scene = bench.DATASETS[key]
        folder = args.work / key / args.method
        image_dir = shared_data_dir() / scene / "images"
        rec = bench.strecha_reconstruction(bench.strecha_views(scene, 1600, args.work / "features"))
        if not (folder / "textured.obj").is_file():
            run = bench.run_dense(rec, image_dir, folder, args.method, args.size, 0, True)
            bench._texture(rec, image_dir, run, folder)
        textured = read_textured_obj(folder / "textured.obj")
        ids = sorted(rec.images, key=lambda i: rec.images[i].name)
        middle = rec.images[ids[len(ids) // 2]].cam_from_world
        # the turn's centre: where the middle camera's axis meets the scene (the sparse points' median depth)
        points = np.stack([p.xyz for p in rec.points3d.values()])
        depth = float(np.median(middle.apply(points)[:, 2]))
        target = middle.projection_center() + depth * middle.rotation.T @ np.array([0.0, 0.0, 1.0])
        pose = novel_pose([rec.images[i].cam_from_world for i in ids], target, args.degrees)
        camera = rec.cameras[rec.images[ids[0]].camera_id]
        camera = camera.rescaled(args.width / camera.width)
        image, mask = render_textured(textured, camera, pose)
        image[~mask] = 255
        path = ROOT / "docs" / f"{scene}-textured.jpg"
        cv2.imwrite(str(path), image, [cv2.IMWRITE_JPEG_QUALITY, 85])
        print(f"{path}: {len(textured.faces)} faces, {mask.mean():.0%} of the picture covered")


if __name__ == "__main__":
    main()
