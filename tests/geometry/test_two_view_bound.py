"""TwoViewGeometryOptions.bound_by_min_inliers: the RANSAC stopping bound at the minimum inlier count."""

from __future__ import annotations

import numpy as np

from photogram.camera import Camera
from photogram.geometry.relative_pose import estimate_fundamental
from photogram.geometry.two_view import TwoViewGeometryOptions, estimate_two_view_geometry
from photogram.scene.two_view_geometry import TwoViewConfiguration


def test_bound_is_on_by_default_and_passes_the_minimum_to_ransac() -> None:
    assert TwoViewGeometryOptions().ransac().min_num_inliers == TwoViewGeometryOptions().min_num_inliers
    assert TwoViewGeometryOptions(bound_by_min_inliers=False).ransac().min_num_inliers == 0
    bounded = TwoViewGeometryOptions(min_num_inliers=20)
    assert bounded.ransac().min_num_inliers == 20


def test_bound_shortens_the_search_on_a_hopeless_pair() -> None:
    rng = np.random.default_rng(0)
    x1, x2 = rng.uniform(0, 800, (30, 2)), rng.uniform(0, 800, (30, 2))  # unrelated points: no geometry
    free_options = TwoViewGeometryOptions(max_error=4.0, bound_by_min_inliers=False).ransac()
    free = estimate_fundamental(x1, x2, free_options, np.random.default_rng(1),
                                check_degeneracy=False)
    bounded_options = TwoViewGeometryOptions(max_error=4.0, bound_by_min_inliers=True).ransac()
    bounded = estimate_fundamental(x1, x2, bounded_options, np.random.default_rng(1), check_degeneracy=False)
    assert bounded.num_iterations < free.num_iterations
    camera = Camera("PINHOLE", 800, 800, [700.0, 700.0, 400.0, 400.0])
    matches = np.column_stack([np.arange(30), np.arange(30)])
    for flag in (False, True):
        geometry = estimate_two_view_geometry(x1, x2, matches, camera, camera,
                                              TwoViewGeometryOptions(max_error=4.0, bound_by_min_inliers=flag),
                                              np.random.default_rng(2))
        assert geometry.config == TwoViewConfiguration.DEGENERATE
