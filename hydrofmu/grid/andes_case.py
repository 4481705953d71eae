"""An ANDES case prepared for hydrofmu plants: their generators' governors left out, the
study's events added, power flow solved, time-domain simulation initialised and advanced in
communication steps. Only ANDES's public API is used (``andes.load``, ``System.add``,
``setup``, ``PFlow.run``, ``TDS.init``/``run``, ``Model.get``/``set``)."""
from __future__ import annotations

from typing import Any, Callable, Iterable, Mapping

import numpy as np

from ..params import ParameterError
from .andes_files import import_andes, shipped_file
from .study import GridStudy
from .units import Machine, parse_machine


class GridError(RuntimeError):
    """ANDES failed while running (power flow, initialisation, a time step)."""


def _read_case(andes, study: GridStudy, where: str):
    """The case as ANDES reads it (not set up), its path, and a note per model of the .dyr
    whose records ANDES leaves out (it reads only the models it has)."""
    from ..exchange.dyr import read_dyr_file, skipped_text

    key = "raw" if study.dyr else "case"
    path = shipped_file(study.case, f"{where}: {key}")
    dyr = shipped_file(study.dyr, f"{where}: dyr") if study.dyr else None
    try:
        source = andes.load(path, addfile=dyr, setup=False, no_output=True,
                            default_config=True)
    except Exception as error:  # ANDES's readers raise what their parsers meet
        raise ParameterError(f"{where}: {key} {path}: ANDES could not read it ({error})") \
            from None
    if source is None:
        raise ParameterError(f"{where}: {key} {path}: ANDES could not read it")
    notes = []
    if dyr:
        file = read_dyr_file(dyr)
        by_model: dict[str, list] = {m: list(w) for m, w in file.skipped.items()}
        for record in file.records:
            by_model.setdefault(record.model, []).append((record.line, record.bus,
                                                          record.machine))
        for model, where_ in by_model.items():
            read = source.models[model].n if model in source.models else 0
            if read < len(where_):
                notes.append(f"{dyr}: ANDES does not read {model}, {skipped_text(where_)}: "
                             "left out of the grid" + (" (hydrofmu's units take the place of "
                                                       "those they name)"
                                                       if model in {r.model for r in
                                                                    file.records} else ""))
    return source, path, notes


class GridCase:
    """The ANDES system of a study, advanced by :meth:`advance`.

    ``replaced`` are the generators whose turbine-governors are left out (their mechanical
    power is then set with :meth:`set_mechanical_power`, or by a governor of ``governors``:
    ANDES devices added before setup, ``(model, fields)``, as the reference run adds ANDES's
    own HYGOV; ``governors`` is called with a function giving a generator's Sn / Sb and Sn).
    """

    def __init__(self, study: GridStudy, replaced: Iterable[int | str | Machine],
                 governors: Callable[[Callable], Iterable[tuple[str, Mapping[str, Any]]]]
                 = lambda machine_of: (), step: float = None):
        andes = import_andes()
        where = study.source or study.name
        source, path, self.notes = _read_case(andes, study, where)
        generators = self._generators(source)
        self._machines = self._machines_of(source)
        self.replaced = [self._resolve(idx, generators, path, where) for idx in replaced]
        """the ANDES idx of each replaced generator, in the order given"""
        left_out = set(study.remove)
        for model, idx in study.remove:
            if model not in source.models or idx not in list(source.models[model].idx.v):
                raise ParameterError(f"{where}: remove {{ device = {model!r}, idx = {idx!r} }}:"
                                     f" no such device in {path}")
        for model in study.remove_models:
            if model not in source.models or not source.models[model].n:
                present = sorted(m for m, d in source.models.items() if d.n)
                raise ParameterError(f"{where}: remove_models: {model!r}: no device of that "
                                     f"model in {path}; its models: {', '.join(present)}")
            left_out.update((model, idx) for idx in source.models[model].idx.v)
        self.removed_governors = []
        for model in source.groups["TurbineGov"].models.values():
            for idx, syn in zip(model.idx.v, model.syn.v):
                if syn in self.replaced:
                    left_out.add((model.class_name, idx))
                    self.removed_governors.append((model.class_name, idx, syn))
        system = andes.System(no_output=True, default_config=True)
        system.config.mva, system.config.freq = source.config.mva, source.config.freq
        for name, model in source.models.items():
            if not model.n:
                continue
            for row in model.as_df(vin=True).to_dict(orient="records"):
                if (name, row["idx"]) not in left_out:
                    system.add(name, row)
        for i, event in enumerate(study.events):
            fields = {k: v for k, v in event.items() if k != "device"}
            if study.dyr and isinstance(fields.get("dev"), str) and " " in fields["dev"]:
                # a generator of a PSS/E case by "BUS ID"
                fields["dev"] = self._resolve(parse_machine(f"{where}: events[{i}]: dev",
                                                       fields["dev"]), generators, path, where)
            self._add(system, event["device"], fields, f"{where}: events[{i}]")
        def machine_of(generator) -> tuple[float, float]:  # (Sn / Sb, Sn), before setup
            idx = self.idx(generator)
            for model in source.groups["SynGen"].models.values():
                if idx in model.idx.v:
                    rating = float(model.Sn.v[model.idx.v.index(idx)])
                    return rating / float(source.config.mva), rating
            raise KeyError(idx)

        for model, fields in governors(machine_of):
            self._add(system, model, {**fields, "syn": self.idx(fields["syn"])}, where)
        if not system.setup():
            raise ParameterError(f"{where}: ANDES could not set up the case {path} with the "
                                 "study's changes (see the devices named above)")
        self.system = system
        self.step = study.step if step is None else step
        if not system.PFlow.run() or not system.PFlow.converged:
            raise GridError(f"{where}: the power flow of {path} did not converge")
        tds = system.TDS.config
        tds.fixt, tds.shrinkt, tds.tstep, tds.no_tqdm = 1, 0, self.step, 1
        tds.criteria = 0  # a tripped generator's frozen angle is no loss of synchronism
        tds.save_every = 0  # hydrofmu records what it needs; ANDES's own record would be
        # unpacked whole at every step's return (a cost growing with the time simulated)
        system.TDS.init()
        if not system.TDS.initialized:
            raise GridError(f"{where}: ANDES could not initialise the time-domain simulation")
        self.generators = self._generators(system)  # those left in the case, in its order
        self._models = {idx: system.SynGen.idx2model(idx) for idx in self.generators}

    @staticmethod
    def _machines_of(source) -> dict[Machine, int | str]:
        """Each synchronous generator of a PSS/E case by (bus, machine id): its static
        generator's (the power flow's) bus and id."""
        static = {}
        for model in source.groups["StaticGen"].models.values():
            ids = getattr(model, "subidx", None)
            if ids is None:
                continue
            for idx, bus, machine in zip(model.idx.v, model.bus.v, ids.v):
                static[idx] = Machine(int(bus), str(machine).strip())
        return {static[gen]: idx for model in source.groups["SynGen"].models.values()
                for idx, gen in zip(model.idx.v, model.gen.v) if gen in static}

    def _resolve(self, generator, generators, path, where) -> int | str:
        if isinstance(generator, Machine):
            if generator not in self._machines:
                raise ParameterError(f"{where}: generator {str(generator)!r}: no synchronous "
                                     f"generator of that bus and machine id in {path}")
            return self._machines[generator]
        if generator not in generators:
            raise ParameterError(f"{where}: generator {generator!r}: no synchronous generator "
                                 f"of that idx in {path}; generators: "
                                 f"{', '.join(map(repr, generators))}")
        return generator

    def idx(self, generator: int | str | Machine) -> int | str:
        """The ANDES idx of a unit's generator (a machine of a PSS/E case, or an idx)."""
        return self._machines[generator] if isinstance(generator, Machine) else generator

    @staticmethod
    def _generators(system) -> list[int | str]:
        return [idx for model in system.groups["SynGen"].models.values()
                for idx in model.idx.v]

    @staticmethod
    def _add(system, model: str, fields: Mapping[str, Any], where: str) -> None:
        if model not in system.models:
            raise ParameterError(f"{where}: device {model!r}: not an ANDES model")
        known = set(system.models[model].params)
        unknown = set(fields) - known
        if unknown:
            raise ParameterError(f"{where}: {model} has no field(s) {', '.join(sorted(unknown))};"
                                 f" its fields: {', '.join(sorted(known - {'uid'}))}")
        system.add(model, dict(fields))

    # ------------------------------------------------------------------ values
    def speed(self, generator) -> float:
        """The generator's rotor speed [pu]."""
        return float(self._models[generator].get("omega", generator, "v"))

    def speeds(self) -> np.ndarray:
        """Every generator's speed [pu], in the order of :attr:`generators` (which lists them
        model by model, in each model's order): each model's speeds in one read."""
        return np.concatenate([np.asarray(model.omega.v, dtype=float) for model in
                               self.system.groups["SynGen"].models.values() if model.n])

    def rating(self, generator) -> float:
        """The generator's rating Sn [MVA] (PSS/E's MBASE)."""
        return float(self._models[generator].get("Sn", generator, "v"))

    def machine_to_system(self, generator) -> float:
        """k = Sn / Sb: a power on the machine base times k is on the system base."""
        rating = float(self._models[generator].get("Sn", generator, "v"))
        return rating / float(self.system.config.mva)

    def mechanical_power(self, generator) -> float:
        """The generator's mechanical power (torque) now, system base [pu]."""
        return float(self._models[generator].get("tm", generator, "v"))

    def set_mechanical_power(self, generator, value: float) -> None:
        """Hold the generator's mechanical power (system base) over the next step: its power
        reference tm0 (the setpoint ANDES's ``set_pref`` writes when no governor is
        connected, without that call's warning at every step)."""
        self._models[generator].set("tm0", generator, value)

    # ------------------------------------------------------------------ running
    def advance(self, steps: int = 1) -> float:
        """Advance the time-domain simulation by ``steps`` of its fixed step; the new time [s].

        The end time is the sum ANDES itself forms (``t += h`` per step), so that ANDES stops
        exactly there instead of adding a step of a few ulps to reach a rounded target; or an
        event's switch time within those ulps of it (ANDES steps onto switch times, and a step
        of 1e-16 s after one does not converge)."""
        tds, until = self.system.TDS, self.system.dae.t
        for _ in range(steps):
            until = until + self.step
        near = [t for t in self.system.switch_times if abs(t - until) < 1e-9]
        if near:
            until = near[0]
        tds.config.tf = until
        if tds.run(no_summary=True) is False or abs(self.system.dae.t - until) > 1e-9:
            raise GridError(f"ANDES stopped at t = {self.system.dae.t:.9g} s before "
                            f"{until:.9g} s (its Newton iterations did not converge)")
        return float(until)

    @property
    def time(self) -> float:
        return float(self.system.dae.t)
