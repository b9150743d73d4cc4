"""``photogram georegister WORKSPACE --gps`` and ``--gcp gcp_list.txt`` on a model in an arbitrary frame:
the written model is in metres in the GPS / control frame, with georeference.json and cameras_geo.csv,
and the control points' leave-one-out errors are printed."""

from __future__ import annotations

import json

import numpy as np

from photogram.cli import main
from photogram.geo import LocalFrame
from photogram.georef import camera_centres
from photogram.io.colmap_model import read_model

from .conftest import gps_workspace, nadir_block, scrambled


def test_georegister_gps_and_gcp(tmp_path, capsys):
    truth, centres = nadir_block(np.random.default_rng(8))
    frame = LocalFrame(46.5, 7.0, 600.0)
    ws = gps_workspace(tmp_path, scrambled(truth), centres, frame)
    assert main(["georegister", str(ws), "--gps", "-o", str(tmp_path / "geo")]) == 0
    out = read_model(tmp_path / "geo")
    geo = json.loads((tmp_path / "geo" / "georeference.json").read_text())
    local = LocalFrame(**{k: geo["origin_wgs84"][k] for k in ("latitude", "longitude", "height")})
    est = frame.enu_from_wgs84(local.wgs84_from_enu(camera_centres(out, sorted(out.images))))
    np.testing.assert_allclose(est, centres, atol=0.2)
    assert geo["utm_epsg"] == 32632 and (tmp_path / "geo" / "cameras_geo.csv").is_file()
    assert json.loads((ws / "reports" / "georeference.json").read_text())["gps_outliers"] == "none"

    # control points: ground points of the truth measured in the images they project into
    points = [p for p in truth.points3d.values() if len(p.image_ids) >= 4][:6]
    lines = ["EPSG:32632"]
    for k, p in enumerate(points):
        for image_id in p.image_ids[:3]:
            im = truth.images[int(image_id)]
            uv = truth.cameras[1].img_from_cam(im.cam_from_world.apply(p.xyz[None]))[0]
            lines.append(f"{p.xyz[0]:.4f} {p.xyz[1]:.4f} {p.xyz[2]:.4f} {uv[0]:.3f} {uv[1]:.3f} {im.name} GCP{k}")
    (tmp_path / "gcp_list.txt").write_text("\n".join(lines) + "\n")
    assert main(["georegister", str(ws), "--gcp", str(tmp_path / "gcp_list.txt")]) == 0
    printed = capsys.readouterr().out
    assert "check-point RMSE (leave-one-out)" in printed and "GCP5" in printed
    placed = read_model(ws / "sparse" / "0")
    np.testing.assert_allclose(camera_centres(placed, sorted(placed.images)), centres, atol=0.2)
    doc = json.loads((ws / "sparse" / "0" / "georeference.json").read_text())
    assert doc["control_points"]["checkpoint_rmse"] < 0.1 and doc["crs"] == "EPSG:32632"
    assert main(["georegister", str(ws)]) == 1  # neither --gps nor --gcp: a clear error
