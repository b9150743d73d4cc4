"""photogram.robust: robust estimation, the base every estimator and least-squares problem builds on.

Owns the one generic RANSAC engine (MSAC scoring, local optimisation, an adaptive iteration count,
seeded by the ``numpy.random.Generator`` it is given) over an estimator protocol (sample size, fit,
residuals, optional scoring and refinement: :mod:`.ransac`), and the robust loss functions ρ(s) of
the squared residual norm with their numba kernels (:mod:`.losses`). It imports no other photogram
package, so geometry, optim and ba all use it.
"""
