"""Regenerate the README's report screenshots from a workspace (needs chromium + chromedriver + selenium).

    python docs/screenshots.py WORKSPACE [PREFIX]

writes docs/<PREFIX>-report.png (the top of report.html) and docs/<PREFIX>-viewer.png (the 3D viewer).
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tests.report.browser import chromium_driver, console_errors  # noqa: E402

from photogram.report import write_report  # noqa: E402


def main() -> None:
    workspace = Path(sys.argv[1])
    prefix = sys.argv[2] if len(sys.argv) > 2 else workspace.name
    report = write_report(workspace)
    driver = chromium_driver()
    try:
        driver.set_window_size(1280, 1500)
        driver.get(report.resolve().as_uri())
        if console_errors(driver):
            raise SystemExit(f"console errors: {console_errors(driver)}")
        driver.save_screenshot(str(ROOT / "docs" / f"{prefix}-report.png"))
        driver.execute_script("window.photogramViewer.showCamera(0)")
        viewer = driver.find_element("css selector", "#photogram-viewer")
        driver.execute_script("arguments[0].scrollIntoView()", viewer)
        viewer.screenshot(str(ROOT / "docs" / f"{prefix}-viewer.png"))
    finally:
        driver.quit()
    print(f"wrote docs/{prefix}-report.png and docs/{prefix}-viewer.png")


if __name__ == "__main__":
    main()
