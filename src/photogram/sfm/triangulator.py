"""Triangulation of tracks into a growing model, track completion and point filtering.

The incremental mapper's triangulator (COLMAP's ``IncrementalTriangulator``, Schönberger & Frahm 2016
§4.4), as pure functions over a :class:`~photogram.scene.reconstruction.Reconstruction` and the
union-find :class:`~photogram.sfm.tracks.Tracks`:

- :func:`triangulate_tracks`: new points from tracks seen in two or more registered images (batched DLT,
  then LM refinement through the cameras; Hartley & Zisserman §12.2), kept when in front of every view,
  within the reprojection threshold in at least two views and with enough triangulation angle.
- :func:`complete_tracks`: observations of existing points in registered images whose keypoints belong
  to the point's track but are not linked yet (a registration links only its PnP inliers, a
  triangulation only the views within the threshold then) and now reproject within the threshold
  (COLMAP's ``CompleteAllTracks``). COLMAP also merges points whose tracks the new observations join
  (``MergeAllTracks``); with union-find tracks two keypoints that a match joins are in one track from
  the start, so one track is one point and there is nothing to merge.
- :func:`filter_points`: drop observations above the threshold, then points with fewer than two
  observations or too small a triangulation angle.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numba import njit

from photogram.geometry.triangulation import refine_points, triangulate_dlt
from photogram.scene.reconstruction import INVALID_POINT3D_ID, Reconstruction
from photogram.sfm.tracks import Tracks

__all__ = ["NewPoints", "complete_tracks", "filter_points", "max_track_angles", "triangulate_tracks"]

_TRIANGULATION_CHUNK = 64  # at most this many tracks of one batch triangulated together without chunking
# tracks triangulated together: the dense observation arrays are (N, V) and the angle test (N, V, V), so a
# batch is cut into chunks of tracks that share few views (sorted by their first image) with N V² bounded
_MAX_CHUNK_TRACKS = 4096
_CHUNK_BUDGET = 2_000_000


@dataclass
class NewPoints:
    """Points triangulated from tracks: track t gets ``xyz[k]`` observed by the keypoints
    ``keypoints[ptr[k]:ptr[k+1]]`` of the images ``image_ids[ptr[k]:ptr[k+1]]``."""

    track_ids: np.ndarray
    xyz: np.ndarray
    ptr: np.ndarray
    image_ids: np.ndarray
    keypoints: np.ndarray

    def __len__(self) -> int:
        return len(self.track_ids)


def _empty_points() -> NewPoints:
    return NewPoints(np.zeros(0, np.int64), np.zeros((0, 3)), np.zeros(1, np.int64), np.zeros(0, np.int64),
                     np.zeros(0, np.int64))


def triangulate_tracks(rec: Reconstruction, tracks: Tracks, track_ids: np.ndarray, max_reproj_error_px: float,
                       min_angle_deg: float) -> NewPoints:
    """Triangulate tracks from their observations in the registered images of ``rec``.

    Args:
        rec: the model (registered images: those with a pose).
        tracks: the tracks over all images.
        track_ids: (T,) tracks to triangulate (the caller passes tracks without a point).
        max_reproj_error_px: an observation further than this from the projection is left out; a point
            needs two observations within it.
        min_angle_deg: a point needs this largest angle between two of its kept viewing rays.
    Returns:
        the points that passed, with their kept observations.
    """
    track_ids = np.asarray(track_ids, dtype=np.int64)
    if track_ids.size > _TRIANGULATION_CHUNK:  # bounded memory, few views per chunk
        parts = [_triangulate_chunk(rec, tracks, chunk, max_reproj_error_px, min_angle_deg)
                 for chunk in _view_local_chunks(rec, tracks, track_ids)]
        parts = [p for p in parts if len(p)]
        if not parts:
            return _empty_points()
        offsets = np.cumsum([0] + [len(p.image_ids) for p in parts])
        return NewPoints(np.concatenate([p.track_ids for p in parts]), np.concatenate([p.xyz for p in parts]),
                         np.concatenate([[0]] + [p.ptr[1:] + o for p, o in zip(parts, offsets[:-1], strict=True)]),
                         np.concatenate([p.image_ids for p in parts]), np.concatenate([p.keypoints for p in parts]))
    return _triangulate_chunk(rec, tracks, track_ids, max_reproj_error_px, min_angle_deg)


def _triangulate_chunk(rec: Reconstruction, tracks: Tracks, track_ids: np.ndarray, max_reproj_error_px: float,
                       min_angle_deg: float) -> NewPoints:
    """:func:`triangulate_tracks` on one chunk, with dense (N, V) observation arrays."""
    if track_ids.size == 0:
        return _empty_points()
    registered = np.array(rec.registered_image_ids(), dtype=np.int64)
    reg_index = np.full(int(tracks.image_ids.max(initial=0)) + 1 if len(tracks.image_ids) else 1, -1, np.int64)
    reg_index[registered[registered < len(reg_index)]] = np.arange(np.count_nonzero(registered < len(reg_index)))
    N, V = len(track_ids), len(registered)
    pixels = np.full((N, V, 2), np.nan)
    keypoint_of = np.full((N, V), -1, dtype=np.int64)
    starts, stops = tracks.track_ptr[track_ids], tracks.track_ptr[track_ids + 1]
    lengths = stops - starts
    nodes = tracks.track_nodes[np.repeat(starts, lengths) + _ranges(lengths)]
    row = np.repeat(np.arange(N), lengths)
    img_idx, kps = tracks.split(nodes)
    image_ids = tracks.image_ids[img_idx]
    view = reg_index[image_ids]
    sel = view >= 0
    row, view, image_ids, kps = row[sel], view[sel], image_ids[sel], kps[sel]
    for image_id in np.unique(image_ids):  # a loop over images, not observations
        here = image_ids == image_id
        pixels[row[here], view[here]] = rec.images[int(image_id)].keypoints[kps[here]]
        keypoint_of[row[here], view[here]] = kps[here]
    seen = np.isfinite(pixels[:, :, 0])
    keep = seen.sum(axis=1) >= 2
    if not keep.any():
        return _empty_points()
    track_ids, pixels, keypoint_of, seen = track_ids[keep], pixels[keep], keypoint_of[keep], seen[keep]
    used = np.flatnonzero(seen.any(axis=0))  # only the views that observe these tracks
    pixels, keypoint_of, seen, registered = pixels[:, used], keypoint_of[:, used], seen[:, used], registered[used]
    poses = [rec.images[int(i)].cam_from_world for i in registered]
    cams = [rec.cameras[rec.images[int(i)].camera_id] for i in registered]
    rays = np.full(pixels.shape, np.nan)
    for v, cam in enumerate(cams):
        s = seen[:, v]
        if s.any():
            rays[s, v] = cam.cam_from_img(pixels[s, v])
    P = np.stack([p.matrix() for p in poses])
    X = triangulate_dlt(P, rays)
    X = refine_points(P, pixels, X, cameras=cams if len({id(c) for c in cams}) > 1 else cams[0])
    centers = np.stack([p.projection_center() for p in poses])
    ok = np.all(np.isfinite(X), axis=1)
    errors = np.full(seen.shape, np.inf)
    depth_ok = np.ones(len(X), dtype=bool)
    for v, (pose, cam) in enumerate(zip(poses, cams, strict=True)):
        s = seen[:, v] & ok
        if not s.any():
            continue
        pc = pose.apply(X[s])
        depth_ok[np.flatnonzero(s)[pc[:, 2] <= 0]] = False
        errors[s, v] = np.linalg.norm(cam.img_from_cam(pc) - pixels[s, v], axis=1)
    good_obs = seen & (errors <= max_reproj_error_px)
    ok &= depth_ok & (good_obs.sum(axis=1) >= 2)
    directions = centers[None, :, :] - np.where(ok[:, None], X, 0.0)[:, None, :]
    norms = np.linalg.norm(directions, axis=2, keepdims=True)
    directions /= np.where(norms > 0, norms, 1.0)
    cosines = np.einsum("nvk,nwk->nvw", directions, directions)
    both = good_obs[:, :, None] & good_obs[:, None, :]
    max_angle = np.degrees(np.arccos(np.clip(np.where(both, cosines, 1.0), -1.0, 1.0))).max(axis=(1, 2))
    ok &= max_angle >= min_angle_deg
    rows = np.flatnonzero(ok)
    obs = good_obs[rows]
    counts = obs.sum(axis=1)
    r, v = np.nonzero(obs)
    return NewPoints(track_ids[rows], X[rows], np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
                     registered[v], keypoint_of[rows][r, v])


def _view_local_chunks(rec: Reconstruction, tracks: Tracks, track_ids: np.ndarray) -> list[np.ndarray]:
    """The tracks in chunks for :func:`triangulate_tracks`: sorted by the first registered image that sees
    them (neighbouring tracks then share their views), then cut so that each chunk's N tracks and V
    registered views keep N V² within ``_CHUNK_BUDGET`` (and N ≤ ``_MAX_CHUNK_TRACKS``; at least
    ``_TRIANGULATION_CHUNK`` unless one chunk is what is left). On a survey of hundreds of images this
    makes a few hundred chunks of about a hundred views instead of thousands of 64-track chunks that each
    span the whole model."""
    registered = np.zeros(len(tracks.image_ids), dtype=bool)
    index = {int(i): k for k, i in enumerate(tracks.image_ids)}
    for image_id in rec.registered_image_ids():
        if int(image_id) in index:
            registered[index[int(image_id)]] = True
    starts, stops = tracks.track_ptr[track_ids], tracks.track_ptr[track_ids + 1]
    lengths = stops - starts
    image_index, _ = tracks.split(tracks.track_nodes[np.repeat(starts, lengths) + _ranges(lengths)])
    views = np.where(registered[image_index], image_index, len(registered))
    first = np.full(len(track_ids), len(registered), dtype=np.int64)
    np.minimum.at(first, np.repeat(np.arange(len(track_ids)), lengths), views)
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    # the observations in the tracks' order, so that a chunk's views are one slice
    sorted_views = views[np.argsort(np.repeat(rank, lengths), kind="stable")]
    offsets = np.concatenate([[0], np.cumsum(lengths[order])])
    chunks, start = [], 0
    while start < len(order):
        size = min(_MAX_CHUNK_TRACKS, len(order) - start)
        while True:
            rows = order[start:start + size]
            seen = sorted_views[offsets[start]:offsets[start + size]]
            num_views = len(np.unique(seen[seen < len(registered)]))
            if size <= _TRIANGULATION_CHUNK or size * num_views**2 <= _CHUNK_BUDGET:
                break
            size = max(_TRIANGULATION_CHUNK, size // 2)
        chunks.append(track_ids[np.sort(rows)])
        start += size
    return chunks


def _ranges(lengths: np.ndarray) -> np.ndarray:
    """[0..l0-1, 0..l1-1, ...] for the given lengths."""
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, dtype=np.int64)
    starts = np.repeat(np.cumsum(lengths) - lengths, lengths)
    return np.arange(total, dtype=np.int64) - starts


def complete_tracks(rec: Reconstruction, tracks: Tracks, track_point: np.ndarray, max_reproj_error_px: float,
                    image_ids: np.ndarray | None = None) -> int:
    """Link the unlinked keypoints of triangulated tracks that reproject within the threshold.

    Args:
        rec: the model; its points and images are updated in place.
        tracks: the tracks; ``track_point[t]`` is the point id of track t (``INVALID_POINT3D_ID`` if none).
        max_reproj_error_px: a keypoint is linked when its point projects within this many pixels of it,
            in front of the camera.
        image_ids: only complete observations in these images (default: every registered image).
    Returns:
        the number of observations added.
    """
    with_point = np.flatnonzero(track_point != INVALID_POINT3D_ID)
    if image_ids is not None:  # only the tracks through these images (after a registration: one image's)
        index = {int(i): k for k, i in enumerate(tracks.image_ids)}
        own = [tracks.track_of[tracks.keypoint_offset[index[int(i)]]:tracks.keypoint_offset[index[int(i)] + 1]]
               for i in image_ids if int(i) in index]
        own = np.unique(np.concatenate(own)) if own else np.zeros(0, np.int64)
        with_point = np.intersect1d(with_point, own[own >= 0], assume_unique=True)
    if with_point.size == 0:
        return 0
    starts, stops = tracks.track_ptr[with_point], tracks.track_ptr[with_point + 1]
    lengths = stops - starts
    nodes = tracks.track_nodes[np.repeat(starts, lengths) + _ranges(lengths)]
    pids = np.repeat(track_point[with_point], lengths)
    img_idx, kps = tracks.split(nodes)
    ids = tracks.image_ids[img_idx]
    wanted = set(map(int, rec.registered_image_ids() if image_ids is None else image_ids))
    added_pid, added_image, added_kp = [], [], []
    for image_id in np.unique(ids):
        image = rec.images.get(int(image_id))
        if int(image_id) not in wanted or image is None or not image.registered:
            continue
        here = np.flatnonzero(ids == image_id)
        free = image.point3d_ids[kps[here]] == INVALID_POINT3D_ID
        here = here[free]
        if here.size == 0:
            continue
        # a point that already observes this image keeps its observation
        observed = set(map(int, image.point3d_ids[image.point3d_ids != INVALID_POINT3D_ID]))
        here = here[~np.isin(pids[here], np.fromiter(observed, np.int64, len(observed)))]
        if here.size == 0:
            continue
        xyz = np.array([rec.points3d[int(p)].xyz for p in pids[here]])
        pc = image.cam_from_world.apply(xyz)
        cam = rec.cameras[image.camera_id]
        with np.errstate(invalid="ignore", divide="ignore"):
            error = np.linalg.norm(cam.img_from_cam(pc) - image.keypoints[kps[here]], axis=1)
        good = (pc[:, 2] > 0) & (error <= max_reproj_error_px)
        here, error = here[good], error[good]
        if here.size == 0:
            continue
        # one keypoint per point in an image (a track holds one keypoint per image, but stay safe)
        order = np.lexsort((error, pids[here]))
        here = here[order]
        first = np.concatenate([[True], pids[here][1:] != pids[here][:-1]])
        here = here[first]
        image.point3d_ids[kps[here]] = pids[here]
        added_pid.append(pids[here])
        added_image.append(np.full(here.size, int(image_id), dtype=np.int64))
        added_kp.append(kps[here])
    if not added_pid:
        return 0
    pid, image, kp = np.concatenate(added_pid), np.concatenate(added_image), np.concatenate(added_kp)
    order = np.argsort(pid, kind="stable")
    pid, image, kp = pid[order], image[order], kp[order]
    bounds = np.flatnonzero(np.diff(np.concatenate([[-1], pid, [-1]])))
    for a, b in itertools.pairwise(bounds):  # a loop over the completed points
        point = rec.points3d[int(pid[a])]
        point.image_ids = np.concatenate([point.image_ids, image[a:b]])
        point.point2d_idxs = np.concatenate([point.point2d_idxs, kp[a:b]])
    return int(pid.size)


@njit(cache=True)
def max_track_angles(track_ptr: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """Largest angle (degrees) between any two viewing rays of each track; rays are unit (M, 3) rows,
    grouped by track as track_ptr (CSR) says."""
    out = np.zeros(track_ptr.shape[0] - 1)
    for t in range(track_ptr.shape[0] - 1):
        min_cos = 1.0
        for a in range(track_ptr[t], track_ptr[t + 1]):
            for b in range(a + 1, track_ptr[t + 1]):
                c = directions[a, 0] * directions[b, 0] + directions[a, 1] * directions[b, 1] \
                    + directions[a, 2] * directions[b, 2]
                min_cos = min(min_cos, c)
        out[t] = np.degrees(np.arccos(max(-1.0, min(1.0, min_cos))))
    return out


def filter_points(rec: Reconstruction, max_reproj_error_px: float, min_angle_deg: float) -> np.ndarray:
    """Drop observations with a reprojection error above the threshold, then the points left with fewer
    than two observations or a largest triangulation angle below ``min_angle_deg``.

    Returns:
        (K,) ids of the deleted points (the caller unlinks them from their tracks).
    """
    if not rec.points3d:
        return np.zeros(0, dtype=np.int64)
    a = rec.to_arrays()
    errors = rec.reprojection_errors()
    bad = ~(errors <= max_reproj_error_px)
    for k in np.unique(a.obs_point[bad]):  # a loop over the points with a bad observation
        point = rec.points3d[int(a.point3d_ids[k])]
        drop_images = a.image_ids[a.obs_image[bad & (a.obs_point == k)]]
        keep = ~np.isin(point.image_ids, drop_images)
        for image_id, idx in zip(point.image_ids[~keep], point.point2d_idxs[~keep], strict=True):
            rec.images[int(image_id)].point3d_ids[idx] = INVALID_POINT3D_ID
        point.image_ids, point.point2d_idxs = point.image_ids[keep], point.point2d_idxs[keep]
    good = ~bad
    centers = np.stack([rec.images[int(i)].cam_from_world.projection_center() for i in a.image_ids])
    rays = centers[a.obs_image[good]] - a.points[a.obs_point[good]]
    rays /= np.maximum(np.linalg.norm(rays, axis=1, keepdims=True), 1e-300)
    counts = np.bincount(a.obs_point[good], minlength=len(a.point3d_ids))
    ptr = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    angles = max_track_angles(ptr, rays)  # observations are grouped by point in to_arrays
    doomed = a.point3d_ids[(counts < 2) | (angles < min_angle_deg)]
    for pid in doomed:
        rec.delete_point3d(int(pid))
    return doomed.astype(np.int64)
