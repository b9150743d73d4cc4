"""photogram.ba: bundle adjustment (Levenberg–Marquardt with the Schur complement on the points).

Owns the joint refinement of cameras, poses and points from their observations: the problem (parameter
blocks, what is held fixed, the gauge: :mod:`.problem`), the reprojection residuals with analytic
Jacobians (:mod:`.residuals`), prior residuals on camera positions and poses (:mod:`.priors`), ground
control points as extra points with position priors, and check points (:mod:`.control_points`), the
reduced camera system (:mod:`.schur`) and its solver (:mod:`.solver`), the adjustment of a
:class:`~photogram.scene.reconstruction.Reconstruction` in place (:mod:`.reconstruction`) and
projective bundle adjustment (:mod:`.projective`). It builds on camera, geometry, robust and scene and
sits below sfm: it adjusts with the priors it is given and decides nothing about georeferencing
(whether GPS priors apply and the Sim3 onto them are the mapper's, through :mod:`photogram.georef`).
"""

from photogram.ba.problem import BundleProblem
from photogram.ba.solver import BundleOptions, BundleSummary, bundle_adjust

__all__ = ["BundleOptions", "BundleProblem", "BundleSummary", "bundle_adjust"]
