"""Co-simulate hydrofmu FMUs with plain fmpy, in a process where hydrofmu cannot be imported.

Run by tests/test_fmu.py in a fresh interpreter: it proves that the FMUs run from the code
they carry (inside the harness's own process, the installed package would mask a broken or
incomplete embedded copy). Usage: python standalone_cosim.py OUT.json FMU...
Wires FMUs by port name, applies a 0.1 pu load increase at t = 1 s, runs 20 s at 10 ms.
"""
import importlib.abc
import json
import sys


class BlockHydrofmu(importlib.abc.MetaPathFinder):
    attempts = []

    def find_spec(self, name, path=None, target=None):
        if name == "hydrofmu" or name.startswith("hydrofmu."):
            self.attempts.append(name)
            raise ImportError(f"{name} must not be imported in this process")
        return None


sys.meta_path.insert(0, BlockHydrofmu())

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402


def main(out, paths):
    components = []
    for path in paths:
        md = read_model_description(path)
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path),
                        modelIdentifier=md.coSimulation.modelIdentifier,
                        instanceName=md.coSimulation.modelIdentifier)
        variables = {v.name: v for v in md.modelVariables}
        inputs = {n: v.valueReference for n, v in variables.items() if v.causality == "input"}
        outputs = {n: v.valueReference for n, v in variables.items() if v.causality == "output"}
        components.append((fmu, inputs, outputs))
    links = [(src, name, dst) for dst in components for name in dst[1]
             for src in components if src is not dst and name in src[2]]
    for fmu, _, _ in components:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    for _ in range(10):
        for (s, _, outs), name, (d, ins, _) in links:
            d.setReal([ins[name]], s.getReal([outs[name]]))
    for fmu, _, _ in components:
        fmu.exitInitializationMode()
    rotor = next(c for c in components if "load_change" in c[1])
    h, speeds = 0.01, []
    for n in range(2000):
        t = n * h
        if n == 100:
            rotor[0].setReal([rotor[1]["load_change"]], [0.1])
        values = [(d, ins[name], s.getReal([outs[name]])[0]) for (s, _, outs), name, (d, ins, _)
                  in links]
        for d, vr, value in values:
            d.setReal([vr], [value])
        for fmu, _, _ in components:
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        speeds.append(rotor[0].getReal([rotor[2]["speed"]])[0])
    for fmu, _, _ in components:
        fmu.terminate()
        fmu.freeInstance()
    loaded = sorted(m for m in sys.modules if m.startswith("_hydrofmu_"))
    json.dump({"speed": speeds, "blocked_imports": BlockHydrofmu.attempts,
               "hydrofmu_imported": "hydrofmu" in sys.modules,
               "embedded_modules": loaded,
               "embedded_files": sorted({getattr(sys.modules[m], "__file__", "") or ""
                                         for m in loaded})}, open(out, "w"))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
