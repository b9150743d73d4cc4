"""photogram.thermal: thermal images, from radiometric files to temperatures on the 3D model.

Owns the radiometric readers (FLIR radiometric JPEGs without third-party code, 16-bit TIFFs, the
conversion of raw counts to degrees and the unit of every value), the contrast preprocessing of thermal
images for feature detection only (the files and the values sampled are never changed), the
temperatures of a model's points sampled in the original radiometric images, the thermal consistency
statistics and plots, and the thermal stage :func:`~photogram.thermal.stage.compute_thermal_products` that writes
them into a workspace. It builds on io and scene (and calibration's PNG writer).
"""
