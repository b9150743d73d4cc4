"""Retrieval pairs (bag of visual words, inverted index, spatial re-ranking) on a synthetic survey:
the pairs found are overlapping views, and every image gets some."""

from __future__ import annotations

import numpy as np

from photogram.features.retrieval import RetrievalOptions, bow_matrix, retrieval_pairs
from photogram.io.colmap_db import ColmapDatabase
from photogram.scene.aerial import SurveyOptions, write_synthetic_features


def test_bow_rows_are_unit_and_idf_weighted():
    bow, idf = bow_matrix([np.array([0, 1, 1]), np.array([1, 2]), np.array([3])], 4)
    np.testing.assert_allclose(np.sqrt(bow.multiply(bow).sum(axis=1)).A.ravel(), 1.0)
    assert idf[1] < idf[0] and idf[3] == idf[0]


def test_retrieval_pairs_overlap(tmp_path):
    db = ColmapDatabase(tmp_path / "database.db")
    survey = write_synthetic_features(db, SurveyOptions(num_images=20, seed=4), points_per_image=200)
    pairs = retrieval_pairs(db, 4, options=RetrievalOptions(num_words=256, short_list=10, min_inliers=8))
    ids = {db.image_id(n): k for k, n in enumerate(survey.names)}
    centres = survey.true_centres
    footprint = survey.options.height / survey.options.focal_px * survey.options.altitude_m  # shorter side, m
    dist = np.array([np.linalg.norm(centres[ids[a], :2] - centres[ids[b], :2]) for a, b in pairs])
    assert len(pairs) >= 20 * 2
    assert np.mean(dist < footprint) > 0.9, np.sort(dist)[-10:]  # overlapping views
    assert {i for p in pairs for i in p} == set(ids)
    db.close()
