"""``photogram evaluate WORKSPACE --gt SPEC``: compare a model with ground-truth cameras; the result goes
to ``reports/evaluation.json`` too, where the report shows it."""

from __future__ import annotations

import argparse
import sys

from photogram.commands._common import nonnegative_int

__all__ = ["register"]


def register(commands) -> None:
    """Add ``evaluate`` to the ``argparse`` sub-parsers ``commands``."""
    ev = commands.add_parser("evaluate", help="compare a model with ground-truth cameras")
    ev.add_argument("workspace", metavar="WORKSPACE", help="workspace (or a model folder)")
    ev.add_argument("--gt", required=True,
                    help="strecha:DIR | middlebury:PAR | nerf:JSON | colmap:DIR | metashape:CAMERAS.xml")
    ev.add_argument("--model", type=nonnegative_int, default=0, help="model index in the workspace (default 0)")
    ev.add_argument("--json", action="store_true", help="print JSON")
    ev.set_defaults(func=_cmd_evaluate)


def _cmd_evaluate(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    from photogram.evaluation import evaluate, read_ground_truth
    from photogram.io.atomic import atomic_write_text
    from photogram.io.colmap_model import read_model

    root = Path(args.workspace)
    in_workspace = (root / "sparse").is_dir()
    model = root / "sparse" / str(args.model) if in_workspace else root
    result = evaluate(read_model(model), read_ground_truth(args.gt))
    print(result.to_json() if args.json else f"photogram evaluate {model} against {args.gt}\n{result.table()}")
    if in_workspace and (root / "reports").is_dir():  # the report shows it
        doc = {"title": f"Evaluation against {args.gt} (model {args.model})", **json.loads(result.to_json()),
               "table": result.table().splitlines()}
        try:
            atomic_write_text(root / "reports" / "evaluation.json", json.dumps(doc, indent=1))
        except OSError as err:
            print(f"photogram evaluate: warning: could not write {root / 'reports' / 'evaluation.json'}: {err}",
                  file=sys.stderr)
    return 0
