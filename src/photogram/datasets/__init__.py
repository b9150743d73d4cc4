"""photogram.datasets: locating and loading the team's shared real datasets (../shared/data).

Owns where the shared real data lives (:func:`~photogram.datasets.strecha.shared_data_dir`:
``$PHOTOGRAM_DATA``, else ``../shared/data`` beside the repository) and how a benchmark scene is read
into image pairs with ground truth (Strecha's fountain-P11 and Herz-Jesu-P8). Tests, benchmarks and
evaluations use it; no pipeline stage does.
"""
