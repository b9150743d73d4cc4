"""Dense reconstruction on the CPU: two-view stereo, multi-view depth maps, fusion, meshing.

* :mod:`~photogram.dense.stereo`: rectification from poses, SGBM / BM, left–right check, depth.
* :mod:`~photogram.dense.neighbours`: source views and depth ranges from the sparse model.
* :mod:`~photogram.dense.planesweep`: multi-view depth + normal maps (plane sweep, windowed NCC).
* :mod:`~photogram.dense.fusion`: geometric consistency across views, fused points with colours,
  normals, visibility (and temperatures).
* :mod:`~photogram.dense.mesh`: screened Poisson (Open3D, ``photogram[mesh]``) or a signed-distance
  surface with marching cubes; PLY and OBJ.
* :mod:`~photogram.dense.pipeline`: ``run_dense(workspace)`` and ``dense_reconstruct(model, images, out)``.
"""
