"""photogram.products: georeferenced aerial products of a workspace (as OpenDroneMap makes them).

- :mod:`.source`: what a product is made from — the georeferenced model of a workspace
  (:func:`~.source.load_georeferenced`: its local ENU frame, the UTM zone, the registered views, the
  image folder) and its point cloud (:func:`~.source.load_points`: dense ``fused.ply``, else the sparse
  points, with colours and per-point temperatures of thermal workspaces).
- :mod:`.grid`: the north-up ground grid of the rasters (UTM metres, a GSD, the affine transform) and a
  fast exact map from its cells to the model's ENU frame.
- :mod:`.dsm`: the digital surface model: per-cell robust heights of the points, spikes removed, small
  holes filled.
- :mod:`.orthophoto`: the true orthophoto: every DSM cell coloured from the best view that sees it
  (occlusion by ray casting through the DSM), seams blended by :func:`photogram.mosaic.blend`.
- :mod:`.geotiff`: tiled, compressed GeoTIFFs with internal overviews, written atomically.
- :mod:`.las`: LAS/LAZ point clouds in UTM with the CRS, RGB and extra dimensions.
- :mod:`.pictures`: PNG previews (colour-mapped hillshade of the DSM, orthophoto with the cameras).
- :mod:`.aerial`: the workflow of ``photogram orthophoto WS --dsm`` and ``photogram export WS --las``.
"""

from photogram.products.source import GeoreferencedModel, NotGeoreferencedError, PointCloud

__all__ = ["GeoreferencedModel", "NotGeoreferencedError", "PointCloud"]
