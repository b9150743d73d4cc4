"""The "sdf" mesher: blocks stitched into one surface, a noisy one-sided layer meshed once and facing its
cameras, stray points deciding nothing, and the band-voxel cap."""

from __future__ import annotations

import logging
import re

import numpy as np
import pytest
from scipy.spatial import cKDTree

from photogram.dense import mesh as mesh_module
from photogram.dense.mesh import MeshOptions, mesh_from_points


def _fibonacci_sphere(n: int, radius: float = 1.0, noise: float = 0.002, seed: int = 0):
    """(N, 3) points on a sphere about the origin (an even spiral, radial noise) and their outward normals."""
    i = np.arange(n) + 0.5
    z = 1.0 - 2.0 * i / n
    phi = np.pi * (1.0 + 5 ** 0.5) * i
    normals = np.column_stack([np.sqrt(1.0 - z ** 2) * np.cos(phi), np.sqrt(1.0 - z ** 2) * np.sin(phi), z])
    rng = np.random.default_rng(seed)
    return normals * (radius + rng.normal(scale=noise, size=(n, 1))), normals


def _noisy_plane(n: int = 40000, noise: float = 0.004, tilt: float = 0.5, flipped: float = 0.1, seed: int = 0):
    """A unit square of z = 0 seen from +z, as fusion makes it from one side: positions with a normal noise
    of about the point spacing, normals tilted at random (``tilt`` per component) and ``flipped`` of them
    pointing away."""
    rng = np.random.default_rng(seed)
    points = np.column_stack([rng.uniform(0, 1, size=(n, 2)), rng.normal(scale=noise, size=n)])
    normals = np.array([0.0, 0.0, 1.0]) + rng.normal(scale=tilt, size=(n, 3))
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    normals[rng.random(n) < flipped] *= -1
    return points, normals


def _box_surface(step: float = 0.02, seed: int = 0):
    """Points on the six faces of the unit cube (a grid of ``step`` with a little noise), outward normals."""
    rng = np.random.default_rng(seed)
    u = np.arange(step / 2, 1.0, step)
    a, b = (g.ravel() for g in np.meshgrid(u, u))
    points, normals = [], []
    for axis in range(3):
        for side in (0.0, 1.0):
            p = np.zeros((len(a), 3))
            p[:, axis] = side
            p[:, (axis + 1) % 3], p[:, (axis + 2) % 3] = a, b
            n = np.zeros((len(a), 3))
            n[:, axis] = 1.0 if side else -1.0
            points.append(p + rng.normal(scale=0.1 * step, size=p.shape))
            normals.append(n)
    return np.vstack(points), np.vstack(normals)


def _face_normals(mesh) -> np.ndarray:
    v, f = mesh.vertices, mesh.faces
    return np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])


def _edge_counts(faces: np.ndarray) -> np.ndarray:
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    return np.unique(edges, axis=0, return_counts=True)[1]


def _components(mesh) -> int:
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    f, n = mesh.faces, len(mesh.vertices)
    edges = np.concatenate([f[:, [0, 1]], f[:, [1, 2]]])
    return connected_components(coo_matrix((np.ones(len(edges)), (edges[:, 0], edges[:, 1])), shape=(n, n)),
                                directed=False)[0]


def _logged(caplog, pattern: str) -> float:
    found = [re.search(pattern, r.getMessage()) for r in caplog.records if r.name == mesh_module.__name__]
    found = [m for m in found if m]
    assert found, f"no log line matches {pattern!r}"
    return float(found[-1].group(1))


def test_blocks_are_stitched_into_one_closed_surface(monkeypatch) -> None:
    """A sphere meshed in blocks of 16³ cubes (about 27 of them) is watertight — every edge shared by
    exactly two faces, one piece, Euler characteristic 2, no vertex twice — and is the mesh of a
    single block holding the whole grid."""
    points, normals = _fibonacci_sphere(8000)
    options = MeshOptions(method="sdf", min_component_faces=0)
    whole = mesh_from_points(points, normals, None, options)
    monkeypatch.setattr(mesh_module, "_BLOCK", 16)
    blocks = mesh_from_points(points, normals, None, options)
    for mesh in (whole, blocks):
        counts = _edge_counts(mesh.faces)
        assert np.all(counts == 2)
        assert len(mesh.vertices) - len(counts) + len(mesh.faces) == 2
        assert _components(mesh) == 1
        assert len(np.unique(np.round(mesh.vertices, 9), axis=0)) == len(mesh.vertices)
        assert len(np.unique(mesh.faces)) == len(mesh.vertices)
        assert np.median(np.abs(np.linalg.norm(mesh.vertices, axis=1) - 1.0)) < 0.01
        centres = mesh.vertices[mesh.faces].mean(axis=1)
        assert np.mean(np.sum(_face_normals(mesh) * centres, axis=1) > 0) > 0.99  # outward
    assert len(blocks.faces) == len(whole.faces) and len(blocks.vertices) == len(whole.vertices)
    order_b, order_w = np.lexsort(blocks.vertices.T), np.lexsort(whole.vertices.T)
    np.testing.assert_allclose(blocks.vertices[order_b], whole.vertices[order_w], atol=1e-6)


def test_a_noisy_plane_seen_from_one_side_is_one_sheet_facing_its_cameras() -> None:
    """Noise of about the point spacing across the layer, noisy normals, a tenth of them flipped: one
    sheet of about the true area, its faces agreeing with the points' normals."""
    points, normals = _noisy_plane()
    mesh = mesh_from_points(points, normals, None, MeshOptions(method="sdf"))
    fn = _face_normals(mesh)
    area = 0.5 * np.linalg.norm(fn, axis=1)
    assert len(mesh.faces) > 20000
    assert 0.95 < area.sum() < 1.1  # a foam of small sheets would have far more area
    assert np.mean(fn[:, 2] > 0) > 0.99  # facing the +z side the surface was seen from
    assert np.sqrt(np.mean(mesh.vertices[:, 2] ** 2)) < 0.002  # half the points' noise
    # the measure used on real clouds: a face agrees with the mean normal of its 8 nearest points
    _, nn = cKDTree(points).query(mesh.vertices[mesh.faces].mean(axis=1), k=8)
    assert np.mean(np.einsum("fj,fj->f", fn, normals[nn].mean(axis=1)) > 0) > 0.9


def test_the_back_of_a_layer_is_not_meshed() -> None:
    """A second layer 0.02 (about 6 voxels) in front of part of a plane: both layers are surfaces, but
    the signed distance also crosses zero between them, decreasing along the normals — that sheet
    faces away from the cameras and is left out."""
    rng = np.random.default_rng(1)
    plane = np.column_stack([rng.uniform(0, 1, size=(40000, 2)), rng.normal(scale=0.002, size=40000)])
    front = np.column_stack([rng.uniform(0.3, 0.7, size=(8000, 2)), 0.02 + rng.normal(scale=0.002, size=8000)])
    points = np.vstack([plane, front])
    normals = np.array([0.0, 0.0, 1.0]) + rng.normal(scale=0.3, size=points.shape)
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    mesh = mesh_from_points(points, normals, None, MeshOptions(method="sdf"))
    fn = _face_normals(mesh)
    area = 0.5 * np.linalg.norm(fn, axis=1)
    assert 1.1 < area.sum() < 1.3  # the plane (1) and the front layer (0.16)
    assert area[fn[:, 2] <= 0].sum() < 0.01 * area.sum()


def test_stray_points_decide_neither_the_voxel_nor_the_mesh(caplog) -> None:
    """Points far from everything used to stretch the one dense grid over their box, and the voxel with
    it; now they seed nothing: the mesh of a box's surface is the same with them."""
    points, normals = _box_surface()
    rng = np.random.default_rng(2)
    stray = np.vstack([rng.uniform(-50, 50, size=(6, 3)), [[1e7, -1e7, 1e7]]])  # the last: a grid of 1e27 cells
    stray_normals = rng.normal(size=(7, 3))
    with caplog.at_level(logging.INFO, logger=mesh_module.__name__):
        clean = mesh_from_points(points, normals, None, MeshOptions(method="sdf"))
        voxel_clean = _logged(caplog, r"voxel ([0-9.e-]+) ")
        dirty = mesh_from_points(np.vstack([points, stray]), np.vstack([normals, stray_normals]), None,
                                 MeshOptions(method="sdf"))
        voxel_dirty = _logged(caplog, r"voxel ([0-9.e-]+) ")
    assert voxel_dirty == pytest.approx(voxel_clean, rel=0.01)
    spacing = np.median(cKDTree(points).query(points, k=2)[0][:, 1])
    assert voxel_clean == pytest.approx(1.5 * spacing, rel=0.05)  # voxel_factor x the spacing, not grown
    assert abs(len(dirty.faces) - len(clean.faces)) <= 0.01 * len(clean.faces)
    assert np.all((dirty.vertices > -3 * voxel_dirty) & (dirty.vertices < 1 + 3 * voxel_dirty))
    assert len(clean.faces) > 10000


def test_max_voxels_caps_the_band_voxels(caplog) -> None:
    points, normals = _noisy_plane(noise=0.002, tilt=0.2, flipped=0.0)
    with caplog.at_level(logging.INFO, logger=mesh_module.__name__):
        full = mesh_from_points(points, normals, None, MeshOptions(method="sdf"))
        band = _logged(caplog, r"(\d+) band voxels")
        voxel = _logged(caplog, r"voxel ([0-9.e-]+) ")
        cap = int(band // 4)
        capped = mesh_from_points(points, normals, None, MeshOptions(method="sdf", max_voxels=cap))
        capped_band = _logged(caplog, r"(\d+) band voxels")
        capped_voxel = _logged(caplog, r"voxel ([0-9.e-]+) ")
    assert capped_band <= cap
    assert capped_band > 0.5 * cap  # the voxel grew no more than needed
    assert 1.5 < capped_voxel / voxel < 2.5  # a band goes as 1 / voxel²
    assert len(capped.faces) < 0.4 * len(full.faces)
    assert np.mean(_face_normals(capped)[:, 2] > 0) > 0.99


@pytest.mark.parametrize("bad", [{"max_voxels": 0}, {"band": -1}, {"k": 0}, {"min_neighbours": -1},
                                 {"voxel_factor": 0.0}, {"max_voxels": 2.5}])
def test_sdf_options_are_checked(bad) -> None:
    with pytest.raises(ValueError, match="mesh option"):
        MeshOptions(**bad)


def test_too_sparse_points_are_refused() -> None:
    rng = np.random.default_rng(3)
    points = rng.uniform(0, 1000, size=(30, 3))  # 30 points, each far from every other
    with pytest.raises(ValueError, match="neighbours"):
        mesh_from_points(points, rng.normal(size=(30, 3)), None, MeshOptions(method="sdf", voxel_factor=0.01))
