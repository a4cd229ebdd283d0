"""railfmu: railway bogie dynamics models (Cheng et al. 2012, Anyakwo et al. 2012)
packaged as FMI 2.0 co-simulation FMUs.

The physics lives in :mod:`railfmu.models` and :mod:`railfmu.contact` and knows
nothing of FMI; :mod:`railfmu.fmu` turns a model into an FMU and
:mod:`railfmu.cosim` orchestrates FMUs with fmpy.
"""
__version__ = "0.1.0"
