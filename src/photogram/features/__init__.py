"""photogram.features: feature detection, description, matching and the choice of pairs to match.

Owns keypoints and descriptors (SIFT / RootSIFT through OpenCV, Harris corners with SIFT descriptors,
LIOP, affine-simulated SIFT for strong viewpoint changes), descriptor matching (mutual nearest
neighbours with Lowe's ratio test; guided matching inside the epipolar band of a verified pair),
matching quality against a known homography (:mod:`.recall`) and pair selection that scales with the
number of images (exhaustive, sequential, from a file, GPS neighbours, visual-word retrieval:
:mod:`.pairs`, :mod:`.retrieval`), all in photogram's (COLMAP) pixel convention. It builds on camera
and io (and geo for GPS pairs); the geometric verification of matches is
:mod:`photogram.geometry.two_view`'s.
"""
