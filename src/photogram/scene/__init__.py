"""photogram.scene: the reconstruction data model and synthetic scenes with ground truth.

Owns :class:`~photogram.scene.reconstruction.Reconstruction` (cameras, images with their
``cam_from_world`` poses and keypoints, 3D points with tracks, and ``to_arrays`` / ``from_arrays`` for
vectorised work), the verified :class:`~photogram.scene.two_view_geometry.TwoViewGeometry` of an image
pair, and the scene generators of tests, benchmarks and the demo (random multi-view scenes, rendered
textured planes, a rendered aerial survey, scenes that are hard for SfM). It builds on camera and
geometry; only the aerial survey generator reaches, lazily, up to geo, io and evaluation, to write
its EXIF, pose priors and truth.
"""
