"""Analyses on top of the models: derailment criteria, linear stability, critical speeds.

Submodules are imported explicitly (``from railfmu.analysis.derailment import qp``) so
that importing the package stays cheap and free of model dependencies.

derailment  Q/P, Nadal's limit, RMS/maximum over a window, EN 14363 sliding mean, duration rule
"""
