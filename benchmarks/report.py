"""How fast report.html opens: a synthetic 100k-point model, its report, loaded in headless Chromium.

The load time is the page's own clock from navigation start to the viewer having drawn its first frame
(``window.photogramViewer.readyMs``), so it excludes starting the browser. Needs Debian's chromium and
chromium-driver and selenium (``pip install -e .[dev]``).

    python benchmarks/report.py [--points 100000] [--images 60]

Last line: ``RESULT load_seconds=… points=… page_mb=…``.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from photogram.camera import Camera
from photogram.io.colmap_model import write_model
from photogram.io.workspace import Workspace
from photogram.report import write_report
from photogram.scene.reconstruction import Image, Reconstruction
from photogram.scene.synthetic import look_at


def synthetic_model(num_points: int, num_images: int, rng: np.random.Generator) -> Reconstruction:
    """Points on a noisy sphere seen by cameras on a ring around it, each point in 3 images."""
    rec = Reconstruction()
    camera_id = rec.add_camera(Camera("PINHOLE", 1600, 1200, [1400.0, 1400.0, 800.0, 600.0]))
    per_image = 4 * num_points // num_images + 16  # room for the random imbalance
    for k in range(num_images):
        angle = 2 * np.pi * k / num_images
        pose = look_at(np.array([6 * np.cos(angle), 1.0, 6 * np.sin(angle)]), np.zeros(3))
        rec.add_image(Image(k + 1, f"img_{k:04d}.jpg", camera_id, pose, rng.uniform(0, 1200, (per_image, 2))))
    xyz = rng.normal(size=(num_points, 3))
    xyz *= (2.0 + 0.05 * rng.normal(size=(num_points, 1))) / np.linalg.norm(xyz, axis=1, keepdims=True)
    used = np.zeros(num_images + 1, dtype=np.int64)  # next free keypoint of each image
    for n, p in enumerate(xyz):
        images = rng.choice(num_images, size=3, replace=False) + 1
        rec.add_point3d(p, images, used[images])
        used[images] += 1
        rec.points3d[n + 1].color = (np.clip(p * 60 + 128, 0, 255)).astype(np.uint8)
    return rec


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100_000)
    parser.add_argument("--images", type=int, default=60)
    args = parser.parse_args()
    from tests.report.browser import chromium_driver, console_errors

    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp) / "ws"
        Workspace(root).close()
        write_model(synthetic_model(args.points, args.images, np.random.default_rng(0)), root / "sparse" / "0")
        start = time.perf_counter()
        report = write_report(root)
        write_seconds = time.perf_counter() - start
        size_mb = report.stat().st_size / 1e6
        driver = chromium_driver()
        try:
            loads = []
            for _ in range(3):
                driver.get(report.resolve().as_uri())
                ready = driver.execute_script("return window.photogramViewer && window.photogramViewer.readyMs")
                if not ready:
                    raise RuntimeError(f"the viewer did not start: {console_errors(driver)}")
                loads.append(ready / 1000.0)
                drawn = driver.execute_script("return window.photogramViewer.points")
            errors = console_errors(driver)
        finally:
            driver.quit()
    load = float(np.median(loads))
    print(f"report of {args.points} points, {args.images} cameras: written in {write_seconds:.2f} s, "
          f"{size_mb:.1f} MB; opened in {', '.join(f'{s:.2f}' for s in loads)} s (median {load:.2f} s); "
          f"{drawn} points drawn; console errors: {len(errors)}")
    print(f"RESULT load_seconds={load:.3f} points={drawn} page_mb={size_mb:.2f} write_seconds={write_seconds:.2f}")


if __name__ == "__main__":
    main()
