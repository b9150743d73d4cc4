"""The demo end to end: the rendered room reconstructed by photogram's own SfM, then the dense stage;
the fused points, brought into the true frame by the Sim3 of the camera centres, against the
renderer's true depth at the depth maps' resolution (issue 9: median relative depth error <= 1 %,
completeness >= 80 %)."""

from __future__ import annotations

import numpy as np
import pytest

from photogram.camera import Camera
from photogram.demo import run_reconstruction_demo
from photogram.dense.evaluation import depth_accuracy
from photogram.dense.mesh import MeshOptions
from photogram.dense.pipeline import DenseConfig, densify_workspace
from photogram.geometry.rigid import umeyama
from photogram.scene.render import box_room_scene, render_depth
from photogram.scene.synthetic import look_at

pytestmark = pytest.mark.slow


def test_demo_scene_dense_against_true_depth(tmp_path) -> None:
    views, seed = 5, 2
    _, rec, _, root = run_reconstruction_demo(str(tmp_path / "demo"), num_views=views, seed=seed)
    # the sweep (PatchMatch, the default, is checked against true depth in tests/dense/test_patchmatch.py and
    # end to end in test_dense_pipeline.py; here it would cost 20 s more)
    report = densify_workspace(root / "workspace", DenseConfig(max_image_size=320, num_workers=2, method="sweep",
                                                       mesh=MeshOptions(method="sdf")), 0, root / "images")
    # the demo's truth (as run_reconstruction_demo draws it)
    patches = box_room_scene(np.random.default_rng(seed))
    camera = Camera("PINHOLE", 800, 600, [650.0, 650.0, 400.0, 300.0]).rescaled(0.4)  # the depth maps' size
    truth = {}
    for k, angle in enumerate(np.linspace(-0.55, 0.55, views)):
        center = np.array([3.5 * np.sin(angle) + 0.4, -0.6 - 0.3 * np.cos(3 * angle), 1.6 - 4.5 * np.cos(angle)])
        truth[f"view_{k:02d}.png"] = look_at(center, np.array([0.2, 0.6, 2.0]))
    names = {im.name: iid for iid, im in rec.images.items() if im.registered}
    common = sorted(set(names) & set(truth))
    sim = umeyama(np.stack([rec.images[names[n]].cam_from_world.projection_center() for n in common]),
                  np.stack([truth[n].projection_center() for n in common]))
    points = sim.apply(report.fused.points)
    ids = range(len(common))
    error, completeness = depth_accuracy(points, dict.fromkeys(ids, camera), {i: truth[common[i]] for i in ids},
                                         {i: render_depth(patches, camera, truth[common[i]]) for i in ids})
    print(f"\n  demo ({len(common)} views, reconstructed cameras, depth maps at 320 px): {report.num_points} fused "
          f"points, median relative depth error {100 * error:.3f} %, completeness {100 * completeness:.1f} %")
    assert error <= 0.01
    assert completeness >= 0.80
    assert (root / "workspace" / "reports" / "dense_fused.png").is_file()
