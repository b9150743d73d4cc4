"""The embedded demos run and reach their truth (they are the README's main command)."""

from __future__ import annotations

from photogram.demo import run_demo, run_reconstruction_demo


def test_two_view_demo() -> None:
    report = run_demo(seed=1, num_points=300)
    assert report.configuration == "CALIBRATED"
    assert report.rotation_error_deg < 0.2 and report.inlier_precision > 0.95


def test_reconstruction_demo(tmp_path) -> None:
    evaluation, rec, seconds, root = run_reconstruction_demo(str(tmp_path / "demo"), num_views=6, seed=2)
    assert evaluation.num_registered == 6
    assert evaluation.relative_rotation_error_median_deg < 0.1
    assert rec.mean_reprojection_error() < 0.5
    assert (root / "workspace" / "sparse" / "0" / "points3D.ply").is_file()
    assert set(seconds) == {"metadata", "features", "matching", "mapping"}
