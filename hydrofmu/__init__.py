"""hydrofmu: the hydro turbine, conduit and governor models of the IEEE Working Group report
"Hydraulic Turbine and Turbine Control Models for System Dynamic Studies" (IEEE Trans. Power
Systems 7(1), 1992) as plain numerical models and as FMI 2.0 co-simulation FMUs.

This package is copied, under a build-specific name, into every FMU it builds: modules import
each other relatively, and importing the package imports nothing else.
"""
__version__ = "0.1.0"
