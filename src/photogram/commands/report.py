"""``photogram report WORKSPACE`` (one self-contained report.html) and ``photogram view WORKSPACE``
(the same page served on localhost)."""

from __future__ import annotations

import argparse


def _cmd_report(args: argparse.Namespace) -> int:
    import time

    from photogram.report import write_report

    start = time.perf_counter()
    path = write_report(args.workspace, args.output, args.images, args.max_points)
    print(f"photogram report: {path} ({path.stat().st_size / 1e6:.1f} MB, {time.perf_counter() - start:.1f} s)")
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    import functools
    import http.server
    import webbrowser
    from pathlib import Path

    from photogram.report import write_report

    path = write_report(args.workspace, Path(args.workspace) / "report.html", args.images, args.max_points)
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(path.parent))
    with http.server.ThreadingHTTPServer(("127.0.0.1", args.port), handler) as server:
        url = f"http://127.0.0.1:{server.server_address[1]}/{path.name}"
        print(f"photogram view: serving {path} at {url} (Ctrl-C to stop)")
        if not args.no_browser:
            webbrowser.open(url)
        try:
            server.serve_forever()
        except KeyboardInterrupt:
            pass
    return 0


def register(commands) -> None:
    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("workspace", help="workspace folder")
        p.add_argument("--images", default=None, help="image folder for thumbnails (default: the one features read)")
        p.add_argument("--max-points", type=int, default=1_000_000, help="points shown in the viewer at most")

    report = commands.add_parser("report", help="write WORKSPACE/report.html: summary, plots, 3D viewer")
    common(report)
    report.add_argument("-o", "--output", default=None, help="the page to write (default WORKSPACE/report.html)")
    report.set_defaults(func=_cmd_report)
    view = commands.add_parser("view", help="serve the report with its 3D viewer on localhost")
    common(view)
    view.add_argument("--port", type=int, default=8765, help="port (0: any free one)")
    view.add_argument("--no-browser", action="store_true", help="do not open a browser")
    view.set_defaults(func=_cmd_view)
