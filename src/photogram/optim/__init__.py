"""photogram.optim: small dense nonlinear least squares (the sparse bundle adjuster lives in ba/).

Owns the generic Levenberg–Marquardt machinery: dense LM on a manifold for small problems (a pose, a
homography, a relative pose: :mod:`.dense_lm`) and the trust-region driver shared by the bundle
adjusters (:mod:`.trust_region`). It builds on :mod:`photogram.robust` (the losses) only.
"""
