"""Dense reconstruction on the CPU: two-view stereo, multi-view depth maps, fusion, meshing.

Owns everything between the sparse model and the surface: undistorted views, depth and normal maps,
fused points and the mesh, resumable per image. It builds on camera, geometry, io, scene and
undistort (and features for the two-view stereo matcher); the pipeline's dense and mesh stages call
:func:`~photogram.dense.pipeline.densify_workspace` and :func:`~photogram.dense.pipeline.mesh_workspace`.

* :mod:`~photogram.dense.stereo`: rectification from poses, SGBM / BM, left–right check, depth.
* :mod:`~photogram.dense.neighbours`: source views and depth ranges from the sparse model.
* :mod:`~photogram.dense.planesweep`: multi-view depth + normal maps (plane sweep, windowed NCC).
* :mod:`~photogram.dense.patchmatch`: multi-view depth + normal maps by PatchMatch (slanted planes,
  bilateral NCC, per-pixel view selection, red-black propagation), started from the sweep.
* :mod:`~photogram.dense.fusion`: geometric consistency across views, fused points with colours,
  normals, visibility (and temperatures).
* :mod:`~photogram.dense.mesh`: screened Poisson (Open3D, ``photogram[mesh]``) or a signed-distance
  surface with marching cubes; PLY and OBJ.
* :mod:`~photogram.dense.raster`: a z-buffer rasteriser of a mesh into a posed camera (face ids, depth,
  barycentrics), through the camera model with its distortion.
* :mod:`~photogram.dense.texture`: texture atlases after Waechter et al. 2014 (per-face view selection
  with occlusion and photo-consistency, charts, seam levelling), float atlases of radiometric images,
  OBJ + MTL + PNG and binary glTF; not yet a pipeline stage.
* :mod:`~photogram.dense.pipeline`: ``densify_workspace(workspace)``, ``mesh_workspace(workspace)`` and
  ``dense_reconstruct(model, images, out)``.
"""
