"""Texturing (photogram.dense.texture) and the z-buffer rasteriser (photogram.dense.raster) on a
synthetic scene: a wall with a cube in front of it, a smooth procedural colour field on the surface,
rendered exactly (through the rasteriser's barycentrics) into four posed cameras."""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass

import cv2
import numpy as np
import pytest

from photogram.camera import Camera
from photogram.dense.raster import project_vertices, rasterize
from photogram.dense.texture import (
    TexturedMesh,
    TextureOptions,
    float_atlas,
    render_textured,
    select_views,
    texture_mesh,
    write_float_texture,
    write_glb,
    write_textured_obj,
)
from photogram.geometry.rigid import Rigid3
from photogram.scene.synthetic import look_at

WIDTH, HEIGHT, FOCAL = 160, 120, 110.0
CUBE_LO, CUBE_HI = np.array([-0.7, -0.7, 3.3]), np.array([0.7, 0.7, 4.7])


def grid_patch(origin, du, dv, n, outward):
    """(V, 3), (F, 3) of an n x n grid of the parallelogram origin + s du + t dv, faces wound so
    that their normal points along ``outward``."""
    s, t = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    verts = origin + s.reshape(-1, 1) * du + t.reshape(-1, 1) * dv
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel(), idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    tri = verts[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    flip = normal @ outward < 0
    faces[flip] = faces[flip][:, ::-1]
    return verts, faces


def merge(parts):
    verts, faces, offset = [], [], 0
    for v, f in parts:
        verts.append(v)
        faces.append(f + offset)
        offset += len(v)
    return np.concatenate(verts), np.concatenate(faces)


def wall_and_cube():
    """A 6 x 6 wall at z = 6 facing -z (16 x 16 grid) and a cube [-0.7, 0.7]^2 x [3.3, 4.7] in
    front of it (4 x 4 grid per side), outward normals; returns vertices, faces, #wall faces."""
    wall = grid_patch(np.array([-3.0, -3.0, 6.0]), np.array([6.0, 0, 0]), np.array([0, 6.0, 0]), 16,
                      np.array([0, 0, -1.0]))
    parts = [wall]
    lo, hi = CUBE_LO, CUBE_HI
    size = hi - lo
    for axis in range(3):
        u, w = [k for k in range(3) if k != axis]
        for side in (0, 1):
            origin = lo.copy()
            origin[axis] = lo[axis] if side == 0 else hi[axis]
            du, dv = np.zeros(3), np.zeros(3)
            du[u], dv[w] = size[u], size[w]
            outward = np.zeros(3)
            outward[axis] = -1.0 if side == 0 else 1.0
            parts.append(grid_patch(origin, du, dv, 4, outward))
    v, f = merge(parts)
    return v, f, len(wall[1])


def surface_colour(points):
    """Smooth BGR colour field of world points, (N, 3) -> (N, 3) float in [35, 220]."""
    p = np.asarray(points)
    b = 128 + 90 * np.sin(2 * np.pi * (p[:, 0] + 0.3 * p[:, 2]) / 1.1)
    g = 128 + 90 * np.sin(2 * np.pi * (p[:, 1] - 0.2 * p[:, 0]) / 0.9 + 1.0)
    r = 128 + 60 * np.cos(2 * np.pi * (p[:, 0] + p[:, 1] + p[:, 2]) / 1.7)
    return np.stack([b, g, r], axis=1)


def render_scene(vertices, faces, camera, pose, gain=1.0, offset=0.0):
    raster = rasterize(vertices, faces, camera, pose)
    image = np.zeros((camera.height, camera.width, 3), dtype=np.uint8)
    rows, cols = np.nonzero(raster.mask)
    b = raster.barycentrics[rows, cols].astype(np.float64)
    points = np.einsum("nk,nkj->nj", b, vertices[faces[raster.face_ids[rows, cols]]])
    image[rows, cols] = np.clip(np.rint(gain * surface_colour(points) + offset), 0, 255).astype(np.uint8)
    return image, raster


@dataclass
class Scene:
    vertices: np.ndarray
    faces: np.ndarray
    num_wall: int
    cameras: dict
    poses: dict
    images: dict
    rasters: dict


CENTRES = {1: [0.0, 0.0, 0.0], 2: [-2.2, 0.4, 0.8], 3: [2.2, -0.3, 0.6], 4: [0.3, 2.0, 1.0]}


@pytest.fixture(scope="module")
def scene() -> Scene:
    vertices, faces, num_wall = wall_and_cube()
    camera = Camera("PINHOLE", WIDTH, HEIGHT, [FOCAL, FOCAL, WIDTH / 2, HEIGHT / 2])
    cameras, poses, images, rasters = {}, {}, {}, {}
    for iid, centre in CENTRES.items():
        pose = look_at(np.array(centre), np.array([0.0, 0.0, 5.0]))
        cameras[iid], poses[iid] = camera, pose
        images[iid], rasters[iid] = render_scene(vertices, faces, camera, pose)
    return Scene(vertices, faces, num_wall, cameras, poses, images, rasters)


@pytest.fixture(scope="module")
def textured(scene) -> TexturedMesh:
    return texture_mesh(scene.vertices, scene.faces, scene.cameras, scene.poses,
                        {k: (lambda img=img: img) for k, img in scene.images.items()}, TextureOptions())


def segment_hits_box(start, ends, lo, hi):
    """(N,) bool: does the segment from ``start`` (3,) to each of ``ends`` (N, 3) (excluding the last
    0.1 %) pass through the axis-aligned box [lo, hi]? Slab test."""
    d = ends - start
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - start) / d, (hi - start) / d
    tmin = np.max(np.minimum(t1, t2), axis=1)
    tmax = np.min(np.maximum(t1, t2), axis=1)
    return (tmax >= np.maximum(tmin, 0.0)) & (tmin <= 0.999)


# ---------------------------------------------------------------------------------------------- raster


def test_raster_depth_of_a_plane_is_analytic():
    verts, faces = grid_patch(np.array([-4.0, -3.0, 5.0]), np.array([8.0, 0, 2.0]), np.array([0, 6.0, 1.0]), 7,
                              np.array([0, 0, -1.0]))
    camera = Camera("PINHOLE", WIDTH, HEIGHT, [FOCAL, 0.9 * FOCAL, 77.3, 61.9])
    pose = Rigid3.from_rotvec(np.array([0.05, -0.1, 0.02]), np.array([0.1, -0.2, 0.3]))
    raster = rasterize(verts, faces, camera, pose)
    assert raster.face_ids.shape == (HEIGHT, WIDTH) and raster.face_ids.dtype == np.int32
    assert raster.depth.dtype == np.float64 and raster.barycentrics.shape == (HEIGHT, WIDTH, 3)
    assert raster.mask.mean() > 0.5 and np.all(np.isnan(raster.depth[~raster.mask]))
    # analytic depth: the plane n . x = d in the camera frame, ray (u, v, 1) through the pixel centre
    vc = pose.apply(verts[[0, 1, 8]])  # three corners of the first grid cell
    n = np.cross(vc[1] - vc[0], vc[2] - vc[0])
    d = n @ vc[0]
    rows, cols = np.nonzero(raster.mask)
    rays = camera.unproject(np.stack([cols + 0.5, rows + 0.5], axis=1))
    z = d / (rays @ n)
    np.testing.assert_allclose(raster.depth[rows, cols], z, rtol=1e-6)
    # barycentrics give the surface point that projects to the pixel centre
    b = raster.barycentrics[rows, cols].astype(np.float64)
    np.testing.assert_allclose(b.sum(axis=1), 1.0, atol=1e-6)
    points = np.einsum("nk,nkj->nj", b, verts[faces[raster.face_ids[rows, cols]]])
    px, _ = project_vertices(points, camera, pose)
    np.testing.assert_allclose(px, np.stack([cols + 0.5, rows + 0.5], axis=1), atol=2e-3)


def test_raster_uses_the_camera_distortion():
    verts, faces = grid_patch(np.array([-4.0, -3.0, 4.0]), np.array([8.0, 0, 0]), np.array([0, 6.0, 0]), 40,
                              np.array([0, 0, -1.0]))
    camera = Camera("OPENCV", WIDTH, HEIGHT, [FOCAL, FOCAL, WIDTH / 2, HEIGHT / 2, -0.25, 0.05, 0.0, 0.0])
    raster = rasterize(verts, faces, camera, Rigid3())
    rows, cols = np.nonzero(raster.mask)
    points = np.einsum("nk,nkj->nj", raster.barycentrics[rows, cols].astype(np.float64),
                       verts[faces[raster.face_ids[rows, cols]]])
    err = np.linalg.norm(project_vertices(points, camera, Rigid3())[0]
                         - np.stack([cols + 0.5, rows + 0.5], axis=1), axis=1)
    assert np.max(err) < 0.1
    # a pinhole rasteriser would be off by pixels in the corners
    pin = Camera("PINHOLE", WIDTH, HEIGHT, camera.params[:4])
    assert np.max(np.linalg.norm(project_vertices(points, pin, Rigid3())[0] - np.stack([cols + 0.5, rows + 0.5], 1),
                                 axis=1)) > 2.0


# ---------------------------------------------------------------------------------------------- views


def test_view_selection_never_picks_an_occluded_view(scene):
    face_views, info = select_views(scene.vertices, scene.faces, scene.cameras, scene.poses, scene.images,
                                    TextureOptions(), keep_rasters=True)
    wall = np.arange(scene.num_wall)
    tri = scene.vertices[scene.faces[wall]]
    centroid = tri.mean(axis=1)
    samples = np.concatenate([centroid[:, None], centroid[:, None] + 0.8 * (tri - centroid[:, None])], axis=1)
    occluded_any = np.zeros(scene.num_wall, dtype=bool)
    chosen_ok = face_views[wall] >= 0
    for iid, pose in scene.poses.items():
        hits = segment_hits_box(pose.projection_center(), samples.reshape(-1, 3), CUBE_LO, CUBE_HI)
        hits = hits.reshape(-1, 4).any(axis=1)
        occluded_any |= hits
        picked = face_views[wall] == iid
        assert not np.any(picked & hits), f"view {iid} picked for {int(np.sum(picked & hits))} occluded wall faces"
    # the scene does exercise occlusion, and the occluded faces still get a texture from other views
    frontal = segment_hits_box(scene.poses[1].projection_center(), centroid, CUBE_LO, CUBE_HI)
    assert frontal.sum() > 20
    assert np.mean(chosen_ok[frontal]) > 0.5
    # without a working occlusion test (a depth tolerance that accepts the cube's depth) the same
    # check fails: it can tell
    loose, _ = select_views(scene.vertices, scene.faces, scene.cameras, scene.poses, scene.images,
                            TextureOptions(depth_tolerance=0.99, photo_consistency=False))
    assert np.any((loose[wall] == 1) & frontal)
    # every chosen view sees the face in its z-buffer at the centroid
    for f in np.flatnonzero(face_views >= 0)[::7]:
        raster = info["rasters"][int(face_views[f])]
        pix, z = project_vertices(scene.vertices[scene.faces[f]].mean(axis=0, keepdims=True),
                                  scene.cameras[int(face_views[f])], scene.poses[int(face_views[f])])
        col, row = np.floor(pix[0]).astype(int)
        assert abs(raster.depth[row, col] - z[0]) <= 0.01 * z[0]
    assert np.all(info["candidates"][face_views >= 0] >= 1)


def test_options_are_validated():
    with pytest.raises(ValueError, match="margin"):
        TextureOptions(margin=0)
    with pytest.raises(ValueError, match="smoothness"):
        TextureOptions(smoothness=-1.0)
    with pytest.raises(ValueError, match="untextured_color"):
        TextureOptions(untextured_color=(0, 0, 300))


def test_wrong_image_size_is_an_error(scene):
    small = {k: cv2.resize(v, (80, 60)) for k, v in scene.images.items()}
    with pytest.raises(ValueError, match="image 1 is 80x60"):
        texture_mesh(scene.vertices, scene.faces, scene.cameras, scene.poses, small)


# ---------------------------------------------------------------------------------------------- atlas


def psnr(a, b):
    mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
    return 10 * np.log10(255.0 ** 2 / max(mse, 1e-12))


def test_rerendered_training_views_match(scene, textured):
    assert textured.stats["charts"] >= 2
    assert np.all((textured.uvs >= 0) & (textured.uvs <= 1))
    assert textured.atlas.dtype == np.uint8 and max(textured.atlas.shape[:2]) <= 8192
    for iid in scene.poses:
        image, mask = render_textured(textured, scene.cameras[iid], scene.poses[iid])
        np.testing.assert_array_equal(mask, scene.rasters[iid].mask)
        textured_px = mask & (textured.face_views[np.maximum(scene.rasters[iid].face_ids, 0)] >= 0)
        assert textured_px.sum() > 0.9 * mask.sum()
        value = psnr(image[textured_px], scene.images[iid][textured_px])
        assert value > 30.0, f"view {iid}: PSNR {value:.1f} dB"
    # a shifted atlas lookup would not match: the test can fail
    shifted = textured.atlas.copy()
    shifted[:] = np.roll(textured.atlas, 3, axis=1)
    image, mask = render_textured(textured, scene.cameras[2], scene.poses[2], atlas=shifted)
    assert psnr(image[mask], scene.images[2][mask]) < 30.0


def seam_jump(tm: TexturedMesh) -> float:
    """Mean absolute colour difference across seams: at each seam edge's midpoint, moved 5 % into
    each of the two faces (barycentric UV interpolation), looked up in the atlas."""
    from photogram.dense.texture import face_adjacency

    ptr, adj = face_adjacency(tm.faces, len(tm.vertices))
    fa = np.repeat(np.arange(len(tm.faces)), np.diff(ptr))
    tex = tm.face_views >= 0
    keep = (fa < adj) & (tm.face_charts[fa] != tm.face_charts[adj]) & tex[fa] & tex[adj]
    fa, fb = fa[keep], adj[keep]
    apx = tm.atlas_pixels()
    atlas = tm.atlas.astype(np.float32)
    colours = []
    for f, g in ((fa, fb), (fb, fa)):
        on_edge = (tm.faces[f][:, :, None] == tm.faces[g][:, None, :]).any(axis=2)  # the shared corners
        b = 0.95 * on_edge / 2.0 + 0.05 / 3.0
        p = np.einsum("nk,nkj->nj", b, apx[tm.face_uvs[f]]).astype(np.float32) - 0.5
        colours.append(cv2.remap(atlas, p[:, None, 0], p[:, None, 1], cv2.INTER_LINEAR).reshape(len(f), 3))
    assert len(fa) > 20
    return float(np.mean(np.abs(colours[0] - colours[1])))


def test_seam_levelling_reduces_seam_jumps(scene):
    gains = {1: (1.0, 0.0), 2: (1.0, 20.0), 3: (1.0, -15.0), 4: (1.0, 30.0)}  # Waechter's additive model
    images = {k: render_scene(scene.vertices, scene.faces, scene.cameras[k], scene.poses[k], *gains[k])[0]
              for k in scene.poses}
    jumps = {level: seam_jump(texture_mesh(scene.vertices, scene.faces, scene.cameras, scene.poses, images,
                                           TextureOptions(level_seams=level, photo_consistency=False)))
             for level in (False, True)}
    assert jumps[True] < 0.5 * jumps[False], jumps


def test_float_atlas_reproduces_the_float_images(scene, textured):
    rng = np.random.default_rng(7)
    floats = {k: (20.0 + 15.0 * rng.random((HEIGHT, WIDTH))).astype(np.float32) for k in scene.poses}
    atlas = float_atlas(textured, floats)
    assert atlas.dtype == np.float32 and atlas.shape == textured.atlas.shape[:2]
    apx = textured.atlas_pixels()
    checked = 0
    for f in np.flatnonzero(textured.face_views >= 0):
        iid = int(textured.face_views[f])
        corners = textured.face_uvs[f]
        src, _ = project_vertices(scene.vertices[scene.faces[f]], scene.cameras[iid], scene.poses[iid])
        offset = apx[corners] - src  # atlas pixel - view pixel: the same integer shift at all corners
        np.testing.assert_allclose(offset, np.rint(offset[:1]).repeat(3, 0), atol=1e-6)
        centre = apx[corners].mean(axis=0)
        col, row = np.floor(centre).astype(int)
        scol, srow = np.array([col, row]) - np.rint(offset[0]).astype(int)
        assert atlas[row, col] == floats[iid][srow, scol]
        checked += 1
    assert checked > 0.9 * len(textured.faces) * np.mean(textured.face_views >= 0)
    # the untextured patch and empty atlas space hold NaN; levelling is off by default and changes values
    assert np.isnan(atlas).any()
    levelled = float_atlas(textured, floats, level_seams=True)
    assert not np.allclose(np.nan_to_num(levelled), np.nan_to_num(atlas))


# ---------------------------------------------------------------------------------------------- writers


def test_obj_mtl_png_round_trip(tmp_path, textured):
    obj, mtl, png = write_textured_obj(tmp_path / "model.obj", textured)
    lines = obj.read_text().splitlines()
    v = [ln for ln in lines if ln.startswith("v ")]
    vt = [ln for ln in lines if ln.startswith("vt ")]
    f = [ln for ln in lines if ln.startswith("f ")]
    assert (len(v), len(vt), len(f)) == (len(textured.vertices), len(textured.uvs), len(textured.faces))
    assert "mtllib model.mtl" in lines and "usemtl photogram_texture" in lines
    idx = np.array([[int(x) for c in ln.split()[1:] for x in c.split("/")] for ln in f])
    np.testing.assert_array_equal(idx[:, 0::2] - 1, textured.faces)
    np.testing.assert_array_equal(idx[:, 1::2] - 1, textured.face_uvs)
    np.testing.assert_allclose(np.array([ln.split()[1:] for ln in v], dtype=float), textured.vertices, atol=1e-6)
    np.testing.assert_allclose(np.array([ln.split()[1:] for ln in vt], dtype=float), textured.uvs, atol=1e-7)
    assert "map_Kd model.png" in mtl.read_text()
    np.testing.assert_array_equal(cv2.imread(str(png)), textured.atlas)


def test_glb_is_valid(tmp_path, textured):
    path = write_glb(tmp_path / "model.glb", textured)
    data = path.read_bytes()
    magic, version, length = struct.unpack_from("<III", data, 0)
    assert magic == 0x46546C67 and data[:4] == b"glTF" and version == 2 and length == len(data)
    json_len, json_type = struct.unpack_from("<II", data, 12)
    assert json_type == 0x4E4F534A and json_len % 4 == 0
    gltf = json.loads(data[20:20 + json_len])
    bin_len, bin_type = struct.unpack_from("<II", data, 20 + json_len)
    assert bin_type == 0x004E4942 and bin_len % 4 == 0 and 28 + json_len + bin_len == len(data)
    binary = data[28 + json_len:]
    assert gltf["asset"]["version"] == "2.0" and gltf["buffers"][0]["byteLength"] == bin_len
    for view in gltf["bufferViews"]:
        assert view["byteOffset"] % 4 == 0 and view["byteOffset"] + view["byteLength"] <= bin_len
    prim = gltf["meshes"][0]["primitives"][0]
    acc = gltf["accessors"]

    def read(i, dtype, width):
        view = gltf["bufferViews"][acc[i]["bufferView"]]
        raw = binary[view["byteOffset"]:view["byteOffset"] + view["byteLength"]]
        return np.frombuffer(raw, dtype=dtype).reshape(acc[i]["count"], width)

    pos = read(prim["attributes"]["POSITION"], np.float32, 3)
    uv = read(prim["attributes"]["TEXCOORD_0"], np.float32, 2)
    ind = read(prim["indices"], np.uint32, 1).reshape(-1, 3)
    assert len(ind) == len(textured.faces) and len(pos) == len(uv) == len(textured.uvs)
    np.testing.assert_allclose(acc[prim["attributes"]["POSITION"]]["min"], pos.min(axis=0))
    np.testing.assert_allclose(acc[prim["attributes"]["POSITION"]]["max"], pos.max(axis=0))
    # same triangles in space, and glTF's top-left UV origin
    np.testing.assert_allclose(pos[ind], textured.vertices[textured.faces], atol=1e-5)
    np.testing.assert_allclose(uv[:, 1], 1.0 - textured.uvs[:, 1], atol=1e-6)
    image_view = gltf["bufferViews"][gltf["images"][0]["bufferView"]]
    png = np.frombuffer(binary[image_view["byteOffset"]:image_view["byteOffset"] + image_view["byteLength"]], np.uint8)
    np.testing.assert_array_equal(cv2.imdecode(png, cv2.IMREAD_COLOR), textured.atlas)
    assert gltf["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["index"] == 0


def test_open3d_reads_the_obj(tmp_path, textured):
    o3d = pytest.importorskip("open3d", reason="open3d not installed: the OBJ is checked by the parser test")
    obj, _, _ = write_textured_obj(tmp_path / "m.obj", textured)
    mesh = o3d.io.read_triangle_mesh(str(obj), enable_post_processing=False)
    assert len(mesh.triangles) == len(textured.faces)
    assert mesh.has_triangle_uvs()


def test_float_texture_files(tmp_path):
    rng = np.random.default_rng(3)
    atlas = (rng.random((20, 28)) * 50 - 10).astype(np.float32)
    atlas[2:5, 3:9] = np.nan
    paths = write_float_texture(tmp_path / "thermal", atlas, vmin=-5.0, vmax=30.0)
    np.testing.assert_array_equal(np.load(paths["npy"]), atlas)
    tif = cv2.imread(str(paths["tif"]), cv2.IMREAD_UNCHANGED)
    assert tif.dtype == np.float32
    np.testing.assert_array_equal(tif, atlas)
    meta = json.loads(paths["json"].read_text())
    assert meta["min"] == -5.0 and meta["max"] == 30.0
    preview = cv2.imread(str(paths["png"]))
    assert preview.shape == (20, 28, 3) and np.all(preview[3, 4] == 0)
    hot = np.unravel_index(np.nanargmax(atlas), atlas.shape)
    expected = cv2.applyColorMap(np.array([[255]], np.uint8), cv2.COLORMAP_INFERNO)[0, 0]
    np.testing.assert_array_equal(preview[hot], expected)
