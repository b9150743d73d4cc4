"""Headless Chromium for the report tests (Debian's chromium + chromedriver, driven by selenium)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest


def chromium_driver(extra_flags: tuple[str, ...] = ()):
    """A headless Chromium WebDriver with the browser console captured; skips when absent.
    ``extra_flags``: more command-line switches (e.g. ``--disable-3d-apis`` for a browser without WebGL)."""
    selenium = pytest.importorskip("selenium", reason="selenium not installed (pip install -e .[dev])")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    binary = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    if not binary or not driver_path:
        pytest.skip("Debian chromium and chromium-driver are not installed (make test installs them: "
                    "apt-get install chromium chromium-driver)")
    options = webdriver.ChromeOptions()
    options.binary_location = binary
    for flag in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1280,2000",
                 "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", *extra_flags):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    del selenium
    return webdriver.Chrome(service=Service(driver_path), options=options)


def console_errors(driver) -> list[str]:
    """Browser console messages at level SEVERE (JavaScript errors, failed loads)."""
    return [entry["message"] for entry in driver.get_log("browser") if entry.get("level") == "SEVERE"]


def canvas_foreground_fraction(driver, path: Path) -> float:
    """Screenshot the viewer's canvas into ``path``; the fraction of its pixels that differ from the
    background colour (the points and frusta drawn)."""
    import cv2

    canvas = driver.find_element("css selector", "#photogram-viewer canvas")
    canvas.screenshot(str(path))
    image = cv2.imread(str(path))
    background = np.array([0x18, 0x14, 0x10])  # BGR of #101418
    return float(np.mean(np.abs(image.astype(int) - background).sum(axis=2) > 30))


VIEWER_STATE = """
const v = window.photogramViewer;
return {ready: !!(v && v.ready), error: v ? v.error || null : null, document: document.readyState,
        scene_block: !!document.getElementById("photogram-scene"),
        viewer_box: !!document.getElementById("photogram-viewer"),
        canvas: !!document.querySelector("#photogram-viewer canvas")};
"""


def wait_for_viewer(driver, timeout_s: float = 60.0) -> dict:
    """Poll the page until the viewer says it is ready or why it is not (``window.photogramViewer``),
    or ``timeout_s`` passes; returns the last state seen (ready, error, the document's readyState and
    which of the viewer's elements exist), for the assertion message. A loaded CI machine may answer
    the first query before the page's scripts have run."""
    import time

    deadline = time.monotonic() + timeout_s
    while True:
        state = driver.execute_script(VIEWER_STATE)
        if state["ready"] or state["error"] or time.monotonic() > deadline:
            return state
        time.sleep(0.2)
