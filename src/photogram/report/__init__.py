"""Reports people would rather look at than read: ``report.html`` with plots and a 3D viewer.

Owns the presentation of a workspace: what a report shows, gathered from the database, the models,
the stage records and ``reports/*.json`` (:mod:`.data`), the plots (matplotlib, inline SVG), the 3D
viewer's scene (points, mesh, camera frusta) and the one self-contained page (:mod:`.html`). It reads
what the stages wrote, through io and scene, and computes no reconstruction itself.
"""

from photogram.report.data import ReportData, UnreadableWorkspaceError, gather_report_data
from photogram.report.html import render_report, write_report

__all__ = ["ReportData", "UnreadableWorkspaceError", "gather_report_data", "render_report", "write_report"]
