"""Reports people would rather look at than read: ``report.html`` with plots and a 3D viewer."""

from photogram.report.data import ReportData, UnreadableWorkspaceError, gather_report_data
from photogram.report.html import render_report, write_report

__all__ = ["ReportData", "UnreadableWorkspaceError", "gather_report_data", "render_report", "write_report"]
