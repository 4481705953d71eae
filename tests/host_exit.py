"""A host that runs one hydrofmu FMU briefly and exits: run by tests/test_fmu.py under valgrind.

Usage: python host_exit.py FMU {unload|keep}. ``unload`` frees the instance and unloads the
FMU's binary before the process exits (as fmpy's FMU2Slave.freeInstance does); ``keep``
leaves both to the process exit, as a host that crashes out or never cleans up does.
"""
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def main(path: str, mode: str) -> None:
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="host_exit")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    if mode == "unload":
        fmu.terminate()
        fmu.freeInstance()


if __name__ == "__main__":
    main(*sys.argv[1:])
