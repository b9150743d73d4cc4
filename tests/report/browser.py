"""Headless Chromium for the report tests (Debian's chromium + chromedriver, driven by selenium)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest


def chromium_driver():
    """A headless Chromium WebDriver with the browser console captured; skips when absent."""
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
                 "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"):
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
