"""Image retrieval for pair selection: a bag of visual words over SIFT with an inverted index and
spatial re-ranking (``--pairs retrieval:K``).

Sivic & Zisserman, "Video Google: a text retrieval approach to object matching in videos", ICCV 2003
(visual words, tf-idf, inverted file); Philbin et al., "Object retrieval with large vocabularies and
fast spatial matching", CVPR 2007 (spatial re-ranking of the short list); Arandjelović & Zisserman,
CVPR 2012 (RootSIFT, which the features already are).

1. Vocabulary: k-means (OpenCV, k-means++ seeding, seeded) of a sample of the database's descriptors.
2. Each image: its descriptors' nearest words; a tf-idf vector, L2-normalised, one row of a sparse
   (images × words) matrix. Its columns (CSC) are the inverted index: the posting list of a word is
   the images that contain it, so a query's scores ``D q`` touch only the posting lists of its words.
3. For each image the ``short_list`` best-scoring others are re-ranked by the number of inliers of a
   4-dof similarity (RANSAC) fitted to their word correspondences (keypoints sharing a word that
   occurs once in each image); the top K with at least ``min_inliers`` become pairs.
All of it is linear in the number of images except the sparse score products, which are chunked.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import cv2
import numpy as np
import scipy.sparse

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class RetrievalOptions:
    """Options of :func:`retrieval_pairs`.

    Attributes:
        num_words: vocabulary size.
        sample_per_image, max_sample: descriptors per image, and in all, to train the vocabulary.
        kmeans_iterations: k-means iterations.
        short_list: candidates per image re-ranked spatially (at least K).
        min_inliers: a pair needs this many similarity inliers after re-ranking.
        ransac_threshold: similarity RANSAC threshold, as a fraction of the image diagonal.
        seed: vocabulary seed.
    """

    num_words: int = 1024
    sample_per_image: int = 300
    max_sample: int = 100_000
    kmeans_iterations: int = 12
    short_list: int = 30
    min_inliers: int = 12
    ransac_threshold: float = 0.01
    seed: int = 0


def train_vocabulary(sample: np.ndarray, num_words: int, iterations: int = 12, seed: int = 0) -> np.ndarray:
    """(W, D) float32 visual words: k-means centres of the (M, D) descriptor ``sample``."""
    data = np.ascontiguousarray(sample, dtype=np.float32)
    words = int(min(num_words, len(data)))
    if words < 2:
        raise ValueError(f"a vocabulary needs at least 2 descriptors, got {len(data)}")
    cv2.setRNGSeed(int(seed))
    criteria = (cv2.TERM_CRITERIA_MAX_ITER | cv2.TERM_CRITERIA_EPS, int(iterations), 1e-4)
    _, _, centres = cv2.kmeans(data, words, None, criteria, 1, cv2.KMEANS_PP_CENTERS)
    return centres.astype(np.float32)


def assign_words(descriptors: np.ndarray, vocabulary: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """(N,) index of the nearest word (L2) of each of the (N, D) descriptors."""
    d = np.asarray(descriptors, dtype=np.float32)
    sq = np.einsum("wd,wd->w", vocabulary, vocabulary)
    out = np.empty(len(d), dtype=np.int64)
    for s in range(0, len(d), chunk):
        out[s:s + chunk] = np.argmin(sq[None, :] - 2.0 * (d[s:s + chunk] @ vocabulary.T), axis=1)
    return out


def bow_matrix(words: list[np.ndarray], num_words: int) -> tuple[scipy.sparse.csr_matrix, np.ndarray]:
    """(images × words tf-idf matrix, L2-normalised rows; (W,) idf) from each image's word list."""
    rows = np.repeat(np.arange(len(words)), [len(w) for w in words])
    cols = np.concatenate(words) if words else np.zeros(0, dtype=np.int64)
    tf = scipy.sparse.csr_matrix((np.ones(len(cols)), (rows, cols)), shape=(len(words), num_words))
    tf.sum_duplicates()
    df = np.bincount(tf.indices, minlength=num_words)
    idf = np.log(len(words) / np.maximum(df, 1)).astype(np.float64)
    bow = tf.multiply(idf[None, :]).tocsr()
    norms = np.sqrt(np.asarray(bow.multiply(bow).sum(axis=1)).ravel())
    bow = scipy.sparse.diags(1.0 / np.maximum(norms, 1e-12)) @ bow
    return bow.tocsr(), idf


def _unique_word_keypoints(words: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sorted words that occur once, index of their keypoint)."""
    values, first, counts = np.unique(words, return_index=True, return_counts=True)
    once = counts == 1
    return values[once], first[once]


def spatial_inliers(unique1: tuple[np.ndarray, np.ndarray], xy1: np.ndarray, unique2: tuple[np.ndarray, np.ndarray],
                    xy2: np.ndarray, threshold_px: float) -> int:
    """Inliers of a RANSAC similarity between the keypoints (N, 2) of two images that share a word
    occurring once in each (``unique*``: :func:`_unique_word_keypoints`; 0 below 4 correspondences)."""
    (w1, k1), (w2, k2) = unique1, unique2
    common, i1, i2 = np.intersect1d(w1, w2, assume_unique=True, return_indices=True)
    if len(common) < 4:
        return 0
    p1 = xy1[k1[i1]].astype(np.float32)
    p2 = xy2[k2[i2]].astype(np.float32)
    _, mask = cv2.estimateAffinePartial2D(p1, p2, method=cv2.RANSAC, ransacReprojThreshold=float(threshold_px),
                                          maxIters=500, confidence=0.99, refineIters=0)
    return int(mask.sum()) if mask is not None else 0


def retrieval_pairs(db, k: int, image_ids: list[int] | None = None,
                    options: RetrievalOptions | None = None) -> set[tuple[int, int]]:
    """Each image paired with its ``k`` best retrieved images (see the module docstring).

    Args:
        db: a :class:`photogram.io.colmap_db.ColmapDatabase` with keypoints and descriptors.
        k: pairs per image (the union over images is returned, so an image can have more).
        image_ids: the images to consider (default: all with descriptors).
    Returns:
        Pairs (id1 < id2).
    """
    options = options or RetrievalOptions()
    ids = [int(i) for i in (image_ids if image_ids is not None else db.image_ids()) if db.has_descriptors(int(i))]
    if len(ids) < 2:
        return set()
    rng = np.random.default_rng(options.seed)
    per_image = max(1, min(options.sample_per_image, options.max_sample // len(ids)))
    sample = []
    for image_id in ids:  # a loop over images; each reads its descriptors once
        d = db.read_descriptors(image_id)
        sample.append(d[rng.choice(len(d), min(per_image, len(d)), replace=False)] if len(d) else d)
    vocabulary = train_vocabulary(np.vstack(sample), options.num_words, options.kmeans_iterations, options.seed)
    del sample
    words, xy, diag = [], [], []
    for image_id in ids:
        words.append(assign_words(db.read_descriptors(image_id), vocabulary))
        kp = db.read_keypoints(image_id)[:, :2].astype(np.float64)
        xy.append(kp)
        span = np.ptp(kp, axis=0) if len(kp) else np.ones(2)
        diag.append(float(np.hypot(*span)))
    bow, _ = bow_matrix(words, len(vocabulary))
    unique = [_unique_word_keypoints(w) for w in words]
    inverted = bow.T.tocsr()  # words × images: the posting lists
    n = len(ids)
    short = min(max(options.short_list, k), n - 1)
    pairs: set[tuple[int, int]] = set()
    for start in range(0, n, 256):
        block = (bow[start:start + 256] @ inverted).toarray()  # scores through the posting lists
        for row, q in enumerate(range(start, min(start + 256, n))):
            block[row, q] = -np.inf
            candidates = np.argpartition(-block[row], short - 1)[:short] if short < n else np.arange(n)
            candidates = candidates[np.argsort(-block[row, candidates])]
            threshold = options.ransac_threshold * diag[q]
            inliers = np.array([spatial_inliers(unique[q], xy[q], unique[c], xy[c], threshold) for c in candidates])
            order = np.lexsort((-block[row, candidates], -inliers))
            chosen = [int(candidates[j]) for j in order[:k] if inliers[j] >= options.min_inliers]
            for c in chosen:
                a, b = ids[q], ids[c]
                pairs.add((min(a, b), max(a, b)))
    logger.info("retrieval: %d images, %d words, %d pairs (K=%d, short list %d)", n, len(vocabulary), len(pairs),
                k, short)
    return pairs
