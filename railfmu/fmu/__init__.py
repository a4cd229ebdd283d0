"""FMI 2.0 co-simulation export of the railfmu models.

:mod:`~railfmu.fmu.adapter` holds the one generic pythonfmu slave,
:mod:`~railfmu.fmu.spec` the variable list derived from a model,
:mod:`~railfmu.fmu.xml` the modelDescription post-processing,
:mod:`~railfmu.fmu.build` the build and validation, :mod:`~railfmu.fmu.docs`
the variable reference. Importing this package imports no pythonfmu.
"""

#: The FMUs railfmu ships, each built from ``fmu_src/<name>.py`` (here, so that naming them imports nothing).
FMU_NAMES: tuple[str, ...] = ("Bogie12", "RollerRig", "TrackCurvature", "Earthquake", "TrackIrregularity", "CarBody")
