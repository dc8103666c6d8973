"""Plots of a finished (or running) output folder, read from its ``history.csv``."""

from sphfsi.report.plots import make_report

__all__ = ["make_report"]
