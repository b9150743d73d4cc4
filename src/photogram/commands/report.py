"""``photogram report WORKSPACE`` (one self-contained report.html) and ``photogram view WORKSPACE``
(the same page served on localhost).

A workspace whose database or models cannot be read gets no page: the command says which file is
unreadable and how to recover, exits non-zero, and an existing report.html is left as it was.
"""

from __future__ import annotations

import argparse
import errno

from photogram.commands._common import existing_folder, output_file, port_number, positive_int

REPORT_DESCRIPTION = """\
Write one self-contained HTML page for a workspace: summary, stage costs, plots, the per-image table and
a 3D viewer of model 0. A workspace without a model still gets a page saying why. A workspace whose
database or models cannot be read gets none: the command names the file and exits with code 1."""

VIEW_DESCRIPTION = """\
Write the report of a workspace (WORKSPACE/report.html) and serve it on http://127.0.0.1:PORT with its
3D viewer, until Ctrl-C."""


def _cmd_report(args: argparse.Namespace) -> int:
    import time

    from photogram.report import write_report

    start = time.perf_counter()
    path = write_report(args.workspace, args.output, args.images, args.max_points)
    print(f"photogram report: {path} ({path.stat().st_size / 1e6:.1f} MB, {time.perf_counter() - start:.1f} s)")
    return 0


def _listen(port: int, directory: str):
    """An HTTP server of ``directory`` bound to 127.0.0.1:``port``; OSError naming the port when it is taken."""
    import functools
    import http.server

    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=directory)
    try:
        return http.server.ThreadingHTTPServer(("127.0.0.1", port), handler)
    except OSError as err:
        hint = "choose another with --port N, or --port 0 for any free one"
        if err.errno == errno.EADDRINUSE:
            message = f"port {port} is in use; {hint}"
        elif err.errno == errno.EACCES:
            message = f"port {port} needs privileges to listen on; {hint}"
        else:
            message = f"cannot listen on 127.0.0.1:{port}: {err.strerror or err}; {hint}"
        problem = OSError(message)  # one argument: str() is the message alone, without "[Errno 98]"
        problem.errno = err.errno
        raise problem from None


def _cmd_view(args: argparse.Namespace) -> int:
    import webbrowser
    from pathlib import Path

    from photogram.report import write_report

    page = Path(args.workspace) / "report.html"
    # the port first: a taken port costs nothing, and a failed report leaves no listening socket behind
    server = _listen(args.port, str(page.parent))
    with server:
        path = write_report(args.workspace, page, args.images, args.max_points)
        url = f"http://127.0.0.1:{server.server_address[1]}/{path.name}"
        print(f"photogram view: serving {path} at {url} (Ctrl-C to stop)", flush=True)
        if not args.no_browser:
            webbrowser.open(url)
        try:
            server.serve_forever()
        except KeyboardInterrupt:
            pass
    return 0


def register(commands) -> None:
    """Add the ``report`` and ``view`` sub-commands to the ``argparse`` sub-parsers ``commands``."""
    def common(p: argparse.ArgumentParser) -> None:
        p.add_argument("workspace", type=existing_folder, help="workspace folder")
        p.add_argument("--images", type=existing_folder, default=None,
                       help="image folder for the viewer's thumbnails (default: the folder the features stage read)")
        p.add_argument("--max-points", type=positive_int, default=1_000_000,
                       help="points shown in the viewer at most, subsampled beyond (default: %(default)s)")

    report = commands.add_parser("report", help="write WORKSPACE/report.html: summary, plots, 3D viewer",
                                 description=REPORT_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    common(report)
    report.add_argument("-o", "--output", type=output_file, default=None,
                        help="the page to write (default: WORKSPACE/report.html)")
    report.set_defaults(func=_cmd_report)
    view = commands.add_parser("view", help="serve the report with its 3D viewer on localhost",
                               description=VIEW_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    common(view)
    view.add_argument("--port", type=port_number, default=8765,
                      help="port on 127.0.0.1, 0..65535; 0: any free one (default: %(default)s)")
    view.add_argument("--no-browser", action="store_true", help="do not open a browser")
    view.set_defaults(func=_cmd_view)
