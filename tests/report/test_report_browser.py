"""report.html in headless Chromium: no console errors, the viewer draws points, the plots are there."""

from __future__ import annotations

import time

import pytest
from tests.report.browser import canvas_foreground_fraction, chromium_driver, console_errors, wait_for_viewer

from photogram.report import write_report

pytestmark = pytest.mark.slow


def check_report_in_browser(report, screenshot) -> dict:
    """Open ``report`` in headless Chromium; assert the page works; return what was measured."""
    driver = chromium_driver()
    try:
        start = time.perf_counter()
        driver.get(report.resolve().as_uri())
        state = wait_for_viewer(driver)
        seconds = time.perf_counter() - start
        errors = console_errors(driver)
        assert not errors, errors
        assert state.get("ready"), f"the viewer did not start: {state}"
        foreground = canvas_foreground_fraction(driver, screenshot)
        assert foreground > 0.003, f"the viewer's canvas is empty ({foreground:.4f} of its pixels drawn)"
        plots = driver.execute_script("return document.querySelectorAll('.plot svg').length")
        assert plots >= 5
        driver.execute_script("window.photogramViewer.showCamera(0)")
        shown = driver.execute_script("return document.querySelector('.pg-info img') !== null")
        return {"seconds": seconds, "foreground": foreground, "plots": plots, "thumbnail_shown": shown,
                "points": driver.execute_script("return window.photogramViewer.points")}
    finally:
        driver.quit()


def test_room_report_in_chromium(room_workspace, tmp_path) -> None:
    report = write_report(room_workspace, tmp_path / "report.html")
    measured = check_report_in_browser(report, tmp_path / "viewer.png")
    print(measured)
    assert measured["thumbnail_shown"]


def test_viewer_without_webgl_says_so_in_the_page(room_workspace, tmp_path) -> None:
    """A browser without WebGL gets a message in the viewer's box and window.photogramViewer.error,
    not an empty dark rectangle; the rest of the page (plots) still works."""
    report = write_report(room_workspace, tmp_path / "report.html")
    driver = chromium_driver(extra_flags=("--disable-3d-apis",))
    try:
        driver.get(report.resolve().as_uri())
        state = wait_for_viewer(driver)
        assert not state["ready"] and "could not start" in (state["error"] or ""), state
        shown = driver.execute_script("return document.querySelector('#photogram-viewer .pg-error').textContent")
        assert "WebGL" in shown, shown
        assert driver.execute_script("return document.querySelectorAll('.plot svg').length") >= 5
    finally:
        driver.quit()


def test_fountain_report_in_chromium(fountain_workspace, tmp_path) -> None:
    """fountain-P11 reconstructed, evaluated, reported and opened in Chromium. The reconstruction is the
    session's shared one (tests/conftest.py: 700 px, no intrinsics given, a copy here); this test used to
    reconstruct at 700 px with the ground-truth camera itself. Measured: 11/11 views, ~7k points."""
    from photogram.cli import main

    scene = fountain_workspace.images.parent
    ws = fountain_workspace.copy(tmp_path / "fountain")
    assert main(["evaluate", str(ws), "--gt", f"strecha:{scene / 'gt_dense_cameras'}"]) == 0
    report = write_report(ws)
    page = report.read_text()
    assert "Evaluation against strecha" in page and "camera centre RMSE" in page
    measured = check_report_in_browser(report, tmp_path / "fountain-viewer.png")
    print(measured)
    assert measured["points"] > 5000 and measured["thumbnail_shown"]


def test_textured_mesh_in_chromium(room_workspace, tmp_path) -> None:
    """A workspace with a textured mesh and a thermal atlas (tests/report/textured.py): the page loads
    without console errors, both textures decode, the mesh is drawn with the atlas (the red/green
    checkerboard), the texture menu switches to the thermal atlas, and the untextured mesh is still a layer."""
    import shutil

    import cv2
    import numpy as np
    from tests.report.textured import add_textured_mesh

    ws = tmp_path / "ws"
    shutil.copytree(room_workspace, ws)
    add_textured_mesh(ws, thermal=True)
    report = write_report(ws, tmp_path / "report.html")
    driver = chromium_driver()
    try:
        driver.get(report.resolve().as_uri())
        state = wait_for_viewer(driver)
        assert state.get("ready"), f"the viewer did not start: {state}"
        deadline = time.monotonic() + 30
        while True:
            textures = driver.execute_script("return window.photogramViewer.textures")
            if textures["loaded"] + textures["failed"] >= textures["total"] or time.monotonic() > deadline:
                break
            time.sleep(0.2)
        assert textures == {"total": 2, "loaded": 2, "failed": 0}, textures
        errors = console_errors(driver)
        assert not errors, errors
        options = driver.execute_script(
            "return Array.from(document.querySelectorAll('#pg-texture option')).map((o) => o.value)")
        assert options == ["colour", "thermal"]
        layers = driver.execute_script("return Array.from(document.querySelectorAll('input[data-layer]'))"
                                       ".map((b) => [b.dataset.layer, b.checked])")
        assert ["dense: textured mesh", True] in layers and ["dense: meshed", False] in layers

        def colours(name: str) -> tuple[float, float]:
            """Fractions of the canvas that are the atlas's red and green (BGR screenshot)."""
            path = tmp_path / name
            driver.find_element("css selector", "#photogram-viewer canvas").screenshot(str(path))
            image = cv2.imread(str(path)).astype(int)
            b, g, r = image[..., 0], image[..., 1], image[..., 2]
            return float(np.mean((r > 150) & (g < 80) & (b < 80))), float(np.mean((g > 130) & (r < 80) & (b < 80)))

        red, green = colours("textured.png")
        assert red > 0.01 and green > 0.01, (red, green)
        driver.execute_script("document.getElementById('pg-texture').value = 'thermal';"
                              "document.getElementById('pg-texture').dispatchEvent(new Event('change'))")
        assert driver.execute_script("return window.photogramViewer.texture") == "thermal"
        legend = driver.execute_script("return document.querySelector('.pg-texture-legend').textContent")
        assert "20.0 °C" in legend and "35.0 °C" in legend and "per-image drift offsets applied" in legend, legend
        _, green_t = colours("thermal.png")
        assert green_t < 0.2 * green, (green_t, green)  # the inferno map has no green
        assert not console_errors(driver)
    finally:
        driver.quit()
