"""``photogram georegister WORKSPACE --gps | --gcp FILE``: map a model into geographic coordinates.

``--gps``: a robust Sim3 of the model onto its images' GPS priors (the EXIF positions in the
database), in the local ENU frame (metres) with WGS84 and UTM camera positions beside it.
``--gcp FILE``: a Sim3 onto surveyed ground control points (OpenDroneMap ``gcp_list.txt`` or a
Metashape markers XML) triangulated from their image measurements, with leave-one-out check-point
errors. The model is rewritten in place (or into ``--output``) with ``georeference.json`` and
``cameras_geo.csv``; ``reports/georeference.json`` feeds the report.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from photogram.commands._common import nonnegative_int


def _cmd_georegister(args: argparse.Namespace) -> int:
    import numpy as np

    from photogram.georef import (
        align_to_priors,
        georegister_to_gcps,
        prior_residuals,
        read_gcp_file,
        write_georeference,
    )
    from photogram.io.atomic import atomic_write_text
    from photogram.io.colmap_model import read_model, write_model
    from photogram.io.workspace import Workspace

    if bool(args.gps) == bool(args.gcp):
        raise ValueError("give --gps or --gcp FILE")
    root = Path(args.workspace)
    model_dir = root / "sparse" / str(args.model)
    rec = read_model(model_dir)
    out = Path(args.output) if args.output else model_dir
    report = {"title": f"Georegistration of model {args.model}"}
    if args.gps:
        from photogram.geo import read_position_priors

        with Workspace(root, readonly=True) as ws:
            priors = read_position_priors(ws.db)
        if priors is None:
            raise ValueError(f"{root}: no image has a GPS prior (EXIF GPS) in the database")
        sim = align_to_priors(rec, priors)
        if sim is None:
            raise ValueError(f"{root}: model {args.model}: fewer than 4 registered images with GPS, or all on a line")
        residuals = prior_residuals(rec, priors, priors.loss)
        how, frame = "Sim3 to GPS (robust)", priors.frame
        rmse = float(np.sqrt(np.mean(np.sum(residuals.residuals ** 2, axis=1))))
        print(f"photogram georegister: {len(residuals.names)} images with GPS, scale {sim.scale:.6g}, GPS residual "
              f"RMSE {rmse:.3f} m")
        for name in residuals.outliers:
            j = residuals.names.index(name)
            print(f"  GPS outlier {name}: {np.linalg.norm(residuals.residuals[j]):.1f} m "
                  f"({residuals.mahalanobis[j]:.1f} sigma), left out of the fit")
        report.update({"method": how, "images_with_gps": len(residuals.names), "gps_residual_rmse_m": rmse,
                       "gps_outliers": ", ".join(residuals.outliers) or "none"})
        extra = {}
    else:
        gcps = read_gcp_file(args.gcp)
        sim, check = georegister_to_gcps(rec, gcps)
        how, frame, residuals = f"Sim3 to ground control points ({Path(args.gcp).name})", None, None
        print(f"photogram georegister: {len(check.labels)} control points, scale {sim.scale:.6g}")
        print(check.table())
        report.update({"method": how, "control_points": len(check.labels),
                       "checkpoint_rmse_m": check.loo_rmse,
                       "table": check.table().splitlines()})
        extra = {"control_points": check.to_dict(), "crs": gcps.crs}
    write_model(rec, out)
    write_georeference(out, rec, frame, how, residuals, {"world_from_model": {
        "scale": sim.scale, "rotation": sim.rotation.tolist(), "translation": sim.translation.tolist()}, **extra})
    reports = root / "reports"
    if reports.is_dir():
        atomic_write_text(reports / "georeference.json", json.dumps(report, indent=1))
    print(f"  model written to {out} (georeference.json, cameras_geo.csv)")
    return 0


def register(commands) -> None:
    p = commands.add_parser("georegister", help="map a model onto GPS positions or ground control points (Sim3)")
    p.add_argument("workspace", help="workspace folder")
    p.add_argument("--gps", action="store_true", help="onto the images' GPS priors (EXIF), robustly")
    p.add_argument("--gcp", default=None, help="ground control file: ODM gcp_list.txt or Metashape markers XML")
    p.add_argument("--model", type=nonnegative_int, default=0, help="model index (default 0)")
    p.add_argument("-o", "--output", default=None, help="write the model here instead of in place")
    p.set_defaults(func=_cmd_georegister)
