"""Peak memory of `photogram reconstruct` as the number of images grows (issue 13, resource bounds).

fountain-P11 at full resolution (3072x2048, features on the full image), then the same set repeated
2x and 4x under new names (each copy one grey level brighter, so it is not skipped as a byte-identical
duplicate). Sequential matching (window 10) keeps the pair count linear in N. Features
are streamed to the database one image at a time and each matching process caches at most 64 images'
features, so memory grows with N only through the mapper's tracks and model.

    python benchmarks/memory.py [--copies 1 2 4] [--max-image-size 0]

Last line: ``RESULT peak_rss_mb_n11=… peak_rss_mb_n22=… peak_rss_mb_n44=… growth_exponent=…``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from photogram.datasets.strecha import shared_data_dir  # noqa: E402


def _copies(source: Path, out: Path, copies: int) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for path in sorted(source.glob("*.jpg")):
        image = cv2.imread(str(path))
        for c in range(copies):
            if c:  # a different file (not skipped as a byte-identical copy), the same picture
                image = cv2.add(image, 1)
            cv2.imwrite(str(out / f"{path.stem}_c{c}.jpg"), image, [cv2.IMWRITE_JPEG_QUALITY, 95])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, nargs="+", default=[1, 2, 4])
    parser.add_argument("--max-image-size", type=int, default=0, help="0: full resolution")
    args = parser.parse_args()
    scene = shared_data_dir() / "strecha-fountain-P11"
    if not scene.is_dir():
        raise SystemExit(f"{scene} not found")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for copies in args.copies:
            images = Path(tmp) / f"x{copies}"
            _copies(scene / "images", images, copies)
            workspace = Path(tmp) / f"ws{copies}"
            start = time.perf_counter()
            run = subprocess.run([sys.executable, "-m", "photogram.cli", "reconstruct", str(images), "-o",
                                  str(workspace), "--camera", str(scene / "gt_dense_cameras" / "0000.jpg.camera"),
                                  "--max-image-size", str(args.max_image_size), "--pairs", "sequential",
                                  "--window", "10", "--quiet", "--no-report"], capture_output=True, text=True)
            seconds = time.perf_counter() - start
            if run.returncode != 0:
                raise SystemExit(run.stderr)
            report = json.loads((workspace / "reports" / "mapping.json").read_text())
            # photogram's own record: the larger of its process and its largest worker process, per stage
            peak = max(v for v in report["peak_rss_mb"].values() if v)
            n = len(list(images.glob("*.jpg")))
            registered = report["models"][0]["images"] if report["models"] else 0
            rows.append((n, peak, seconds, registered))
            print(f"N = {n:3d}: registered {registered}, peak RSS {peak:7.0f} MB, {seconds:6.1f} s; "
                  f"per stage {report['peak_rss_mb']}")
    n, peak = np.array([r[0] for r in rows], float), np.array([r[1] for r in rows])
    exponent = float(np.polyfit(np.log(n), np.log(peak), 1)[0]) if len(rows) > 1 else float("nan")
    print(f"peak memory grows as N^{exponent:.2f}")
    keys = " ".join(f"peak_rss_mb_n{int(r[0])}={r[1]:.0f}" for r in rows)
    print(f"RESULT {keys} growth_exponent={exponent:.2f}")


if __name__ == "__main__":
    main()
