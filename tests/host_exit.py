"""A host that runs one hydrofmu FMU briefly and exits: run by tests/test_fmu.py under valgrind.

Usage: python host_exit.py FMU {harness|keep}. ``harness``: hydrofmu's own master loads the
FMU, runs 0.1 s and closes it (freeing the instance and unloading the FMU's binary) before
the process exits. ``keep``: plain fmpy steps the FMU and leaves the instance and the binary
to the process exit, as a host that never cleans up does.
"""
import sys


def main(path: str, mode: str) -> None:
    if mode == "harness":
        from hydrofmu.master.cosim import CoSimulation

        with CoSimulation({"component": path}) as simulation:
            simulation.run(0.1, 0.01)
        return
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="host_exit")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)


if __name__ == "__main__":
    main(*sys.argv[1:])
