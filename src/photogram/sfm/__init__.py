"""photogram.sfm: structure from motion, from verified pairs to sparse models.

Owns feature tracks (union-find), view-graph cleaning by rotation cycle consistency, the incremental
mapper (initial pair, registration, triangulation, track completion and merging, local and global
bundle adjustment, filtering, de-registration: :mod:`.mapper`) driven by
:func:`~photogram.sfm.incremental.incremental_mapping`, planar scenes, the uncalibrated route
(projective reconstruction, auto-calibration, metric upgrade) and the classical textbook pipeline. It
decides when GPS priors take part in a global adjustment (after a robust Sim3 onto them, through
:mod:`photogram.georef`) and calls :mod:`photogram.ba` for every adjustment.
"""
