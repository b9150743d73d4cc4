"""photogram.geometry: multiple-view geometry as pure maths, no I/O.

Owns rotations (SO(3) exponential and logarithm, quaternions), rigid and similarity transforms with
Umeyama alignment, Hartley normalisation, epipolar geometry (F by 7 and 8 points, E by 5 points, their
decomposition, Sampson errors), homographies (DLT, robust, nonlinear, decomposition), absolute pose
(P3P, DLT PnP), triangulation, two-view verification (choosing E, F or H for a pair), projective
reconstruction and auto-calibration to metric. Estimators run through :mod:`photogram.robust` and
refine with :mod:`photogram.optim`; the numba kernels shared inside the package (``_five_point``,
``_so3_kernels``) are private to it. Its one import from a higher package is the
:class:`~photogram.scene.two_view_geometry.TwoViewGeometry` record that two-view verification returns.
"""
