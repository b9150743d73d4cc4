"""The RBE549 Unity Hall given matches (../shared/data/rbe549-unity-hall): every line of the four
matching files parsed, malformed lines rejected with file and line, and the classical pipeline's
per-step error table with all 5 images registered."""

from __future__ import annotations

import json
import re
import shutil

import numpy as np
import pytest

from photogram.datasets.strecha import shared_data_dir
from photogram.io.given_matches import read_given_matches, read_matching_file


@pytest.fixture(scope="module")
def unity_hall():
    folder = shared_data_dir() / "rbe549-unity-hall"
    if not folder.is_dir():
        pytest.skip(f"real dataset {folder} not found (set PHOTOGRAM_DATA)")
    return folder


def test_every_line_of_the_four_files_parses(unity_hall) -> None:
    total_lines = 0
    for i in range(1, 5):
        path = unity_hall / f"matching{i}.txt"
        lines = [line for line in path.read_text().splitlines() if line.strip()]
        mf = read_matching_file(path, num_images=5, image_size=(800, 600))
        assert mf.image_id == i and lines[0].startswith("nFeatures")
        assert mf.num_lines == len(lines) - 1 and mf.num_features >= mf.num_lines
        # every feature line: n, colour, (u, v), n - 1 triplets to images with higher ids
        n = np.array([int(line.split()[0]) for line in lines[1:]])
        assert len(mf.match_image) == int(np.sum(n - 1))
        assert np.all(mf.match_image > i) and np.all(mf.match_image <= 5)
        last = lines[-1].split()
        np.testing.assert_allclose(mf.points[-1], [float(last[4]), float(last[5])])
        total_lines += mf.num_lines
    assert total_lines == 964 + 870 + 1402 + 597
    given = read_given_matches(unity_hall)
    assert sorted(given.image_names) == [1, 2, 3, 4, 5] and len(given.matches) == 10
    assert given.camera.model == "PINHOLE" and (given.camera.width, given.camera.height) == (800, 600)
    np.testing.assert_allclose(given.camera.params, [531.122155322710, 531.541737503901, 407.192550839899,
                                                     313.308715048366])


@pytest.mark.parametrize("corrupt, message", [
    (lambda t: [*t[:-2], "x", *t[-1:]], "is not a number"),
    (lambda t: t[:-1], "fields"),
    (lambda t: [t[0], "300", *t[2:]], "colour"),
    (lambda t: [*t[:6], "9", *t[7:]], "outside 1..5"),
])
def test_a_malformed_line_is_rejected_with_file_and_line(unity_hall, tmp_path, corrupt, message) -> None:
    folder = tmp_path / "hall"
    shutil.copytree(unity_hall, folder)
    path = folder / "matching3.txt"
    lines = path.read_text().splitlines()
    lines[499] = " ".join(corrupt(lines[499].split()))
    path.chmod(0o644)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=f"{path}:500: .*{message}"):
        read_given_matches(folder)


@pytest.mark.slow
def test_classical_pipeline_stage_table(unity_hall, tmp_path, capsys) -> None:
    from photogram.cli import main

    workspace = tmp_path / "ws"
    rc = main(["reconstruct", "--given-matches", str(unity_hall), "--report-stages", "-o", str(workspace), "--quiet"])
    out = capsys.readouterr()
    assert rc == 0, out.err
    print("\n" + out.out)
    report = json.loads((workspace / "reports" / "classical.json").read_text())["report"]
    assert report["final"]["images"] == 5 and not report["unregistered"]
    assert len(report["registration_order"]) == 5
    means, rms = report["stage_means"], report["stage_rms"]
    # the error falls from each linear step to its nonlinear refinement, and BA ends below 1 px
    assert means["nonlinear_triangulation"] <= means["linear_triangulation"]
    assert rms["nonlinear_triangulation"] <= rms["linear_triangulation"]
    assert means["nonlinear_pnp"] < means["linear_pnp"] and rms["nonlinear_pnp"] < rms["linear_pnp"]
    for image_id in map(str, report["registration_order"][2:]):
        assert report["errors"][image_id]["nonlinear_pnp"] < report["errors"][image_id]["linear_pnp"]
    assert means["bundle_adjustment"] <= 1.0 and report["final"]["mean_reprojection_error_px"] <= 1.0
    assert means["bundle_adjustment"] < means["nonlinear_pnp"]
    assert "linear triang." in out.out and "all (mean)" in out.out
    assert sorted(c["in_front"] for c in report["pose_candidates"])[-1] > 0.9 * report["f_inliers"][
        "-".join(map(str, report["initial_pair"]))][0]
    # the model was written and a rerun resumes the import
    from photogram.io.colmap_model import read_model

    rec = read_model(workspace / "sparse" / "0")
    assert len(rec.registered_image_ids()) == 5 and rec.mean_reprojection_error() <= 1.0
    assert main(["reconstruct", "--given-matches", str(unity_hall), "--report-stages", "-o", str(workspace),
                 "--quiet"]) == 0


@pytest.mark.slow
def test_given_matches_through_the_incremental_mapper(unity_hall, tmp_path, capsys) -> None:
    from photogram.cli import main

    rc = main(["reconstruct", "--given-matches", str(unity_hall), "-o", str(tmp_path / "ws"), "--quiet"])
    out = capsys.readouterr().out
    assert rc == 0 and re.search(r"^\s+0\s+5/5\s", out, re.M), out  # model 0 of the summary table: 5/5 images
    assert main(["reconstruct", "--report-stages", "-o", str(tmp_path / "ws2")]) == 1
    assert "--report-stages needs --given-matches" in capsys.readouterr().err
