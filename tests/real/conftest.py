"""Real data from the team's shared folder (../shared/data); tests skip with the reason when absent."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from photogram.datasets.strecha import (
    STRECHA_SCENES,
    StrechaPair,
    StrechaView,
    load_strecha_views,
    shared_data_dir,
)
from photogram.features.matching import match_descriptors


@pytest.fixture(scope="session")
def strecha_views(tmp_path_factory):
    """SIFT features (1600 px) and ground truth of every view of both Strecha scenes, by scene."""
    cache = tmp_path_factory.mktemp("strecha-features")
    views = {}
    for scene in STRECHA_SCENES:
        if not (shared_data_dir() / scene).is_dir():
            pytest.skip(f"real dataset {scene} not found under {shared_data_dir()} (set PHOTOGRAM_DATA)")
        views[scene] = load_strecha_views(scene, cache_dir=cache)
    return views


class StrechaMatches:
    """``match_descriptors`` (default options) of two views of a Strecha scene, computed once per
    pair in the session: the mapping, uncalibrated and two-view tests match the same 1600 px SIFT
    features (8k x 8k descriptors, about a second a pair), and each used to match them again."""

    def __init__(self, views: dict[str, list[StrechaView]]) -> None:
        self.views = views
        self._cache: dict[tuple[str, int, int], np.ndarray] = {}

    def __call__(self, scene: str, a: int, b: int) -> np.ndarray:
        """(M, 2) matches between views ``a`` and ``b`` (0-based, ``a < b``) of ``scene``."""
        key = (scene, a, b)
        if key not in self._cache:
            views = self.views[scene]
            self._cache[key] = match_descriptors(views[a].features.descriptors, views[b].features.descriptors)
        return self._cache[key].copy()


@pytest.fixture(scope="session")
def strecha_matches(strecha_views) -> StrechaMatches:
    """The shared :class:`StrechaMatches` of both Strecha scenes."""
    return StrechaMatches(strecha_views)


@pytest.fixture(scope="session")
def strecha_pairs(strecha_views, strecha_matches):
    """SIFT matches of consecutive views of both Strecha scenes: 10 + 7 = 17 pairs (the matches of
    ``photogram.datasets.strecha.consecutive_pairs``, taken from the shared ``strecha_matches``)."""
    pairs = []
    for scene in STRECHA_SCENES:
        views = strecha_views[scene]
        for a, b in itertools.pairwise(range(len(views))):
            m = strecha_matches(scene, a, b)
            pairs.append(StrechaPair(scene, views[a], views[b], views[a].features.xy[m[:, 0]],
                                     views[b].features.xy[m[:, 1]]))
    return pairs
