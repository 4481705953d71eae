"""The ``hydrofmu`` command: build FMUs, list models, run scenarios."""
from __future__ import annotations

import argparse
import os
import sys

# Light on purpose: the arguments are parsed first, and each command imports what it needs
# (numpy, fmpy, the models it names, matplotlib only to plot); tests/test_cli_startup.py
# holds --help and the parser to these.
from .federation.options import CORE_TYPES, INIT_ITERATIONS
from .master.engine_names import ENGINE_VARIABLE, ENGINES
from .registry import REGISTRY, entry


def _build(args: argparse.Namespace) -> int:
    from contextlib import closing

    from .backends.build import build_each, require_backends
    from .fmu.contents import fmu_contents

    if args.dest is None:  # FMI 3.0 FMUs beside, not over, the FMI 2.0 ones the harness runs
        args.dest = "fmus/fmi3" if args.fmi == 3 else "fmus"
        if args.params:  # baked-in values never replace the default FMUs the scenarios run
            args.dest = str(_baked_folder(args.dest, args.params))
    for key in args.models:
        entry(key)  # an unknown key fails here, listing the known ones
    if args.params:
        jobs = [(key, params.as_dict(), f" with {args.params}")
                for key, params in _parameter_sets(args.params).items()
                if not args.models or key in args.models]
    else:
        jobs = [(key, None, "") for key in args.models or REGISTRY]
    require_backends([key for key, _, _ in jobs], args.backend)
    built = 0
    try:
        with closing(build_each([(key, values) for key, values, _ in jobs], args.dest,
                                args.backend, args.fmi)) as paths:
            for path, (_, _, source) in zip(paths, jobs):
                built += 1
                print(f"built {path} ({fmu_contents(path).line()}){source}", flush=True)
    except KeyboardInterrupt:  # each FMU is written whole: those built are complete
        raise KeyboardInterrupt(f"{built} of {len(jobs)} FMUs built in {args.dest}") from None
    _say_if_windows_left_out(args)
    return 0


def _baked_folder(folder: str, parameter_file: str):
    """The folder of FMUs built with a parameter or plant file's values: ``folder`` named
    after the file (``fmus/my_plant``), so the default FMUs in ``folder`` stay as they are."""
    from pathlib import Path

    return Path(folder) / Path(parameter_file).stem


def _say_if_windows_left_out(args: argparse.Namespace) -> None:
    """One line when native FMUs were built without their Windows binaries."""
    from .backends.build import backend_of
    from .fmu.toolchain import WINDOWS_MISSING, windows_compiler

    keys = args.models or list(REGISTRY)
    if windows_compiler() is None and any(backend_of(k, args.backend) == "native" for k in keys):
        print(WINDOWS_MISSING)


def _parameter_sets(path: str) -> dict:
    """Model key -> parameters, from a parameter set file or a plant file."""
    from .exchange.parameter_files import find_plant, load_parameter_set, load_plant_file
    from .exchange.toml import read_toml

    path = find_plant(path)  # a shipped plant by name (appendix), or a file
    if "data_sheet" in read_toml(path, "parameter file"):
        plant = load_plant_file(path)
        return {s.model: s.parameters for s in plant.components().values()}
    parameter_set = load_parameter_set(path)
    return {parameter_set.model: parameter_set.parameters}


def _aligned(rows: list[list[str]]) -> list[str]:
    """Rows of text cells as lines, each column as wide as its widest cell (the last column,
    a description, is not padded)."""
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]) - 1)]
    return [" ".join([*(cell.ljust(w) for cell, w in zip(row, widths)), row[-1]]).rstrip()
            for row in rows]


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _list(args: argparse.Namespace) -> int:
    if args.fmus:
        return _list_fmus(args.fmus)
    for line in _aligned(LISTINGS[args.what]()):
        print(line)
    return 0


def _models() -> list[list[str]]:
    return [["model", "FMU", "what it is"]] + [
        [key, e.identifier + ".fmu", e.summary] for key, e in REGISTRY.items()]


def _scenarios() -> list[list[str]]:
    from .master.scenario import SCENARIO_DIR, load_scenario

    rows = [["scenario", "stop time", "what it runs"]]
    for path in sorted(SCENARIO_DIR.glob("*.toml")):
        scenario = load_scenario(path)
        rows.append([path.stem, f"{scenario.stop_time:g} s", _one_line(scenario.description)])
    return rows


def _studies() -> list[list[str]]:
    from .grid.sweep import is_grid_sweep, load_grid_sweep
    from .sweep.study import STUDY_DIR, load_study

    rows = [["study", "runs", "scenario", "what it varies"]]
    for path in sorted(STUDY_DIR.glob("*.toml")):
        if is_grid_sweep(path):
            sweep = load_grid_sweep(path)
            rows.append([path.stem, str(len(sweep.cases)), f"grid {sweep.study.name}",
                         _one_line(sweep.description)])
            continue
        study = load_study(path)
        rows.append([path.stem, str(len(study.cases)), study.scenario.name,
                     _one_line(study.description)])
    return rows


def _grids() -> list[list[str]]:
    from .grid.study import GRID_STUDY_DIR, load_grid_study

    rows = [["grid study", "stop time", "units", "what it runs"]]
    for path in sorted(GRID_STUDY_DIR.glob("*.toml")):
        study = load_grid_study(path)
        rows.append([path.stem, f"{study.stop_time:g} s", str(len(study.units)),
                     _one_line(study.description)])
    return rows


def _plants() -> list[list[str]]:
    from .exchange.parameter_files import PLANT_DIR, load_plant_file

    rows = [["plant", "conduit", "governor", "rotor"]]
    for path in sorted(PLANT_DIR.glob("*.toml")):
        plant = load_plant_file(path)
        rows.append([path.stem, plant.conduit.model, plant.governor.model, plant.rotor.model])
    return rows


def _figures_list() -> list[list[str]]:
    from .master.figures import FIGURES

    return [["figure", "what it shows"]] + [[name, figure.title]
                                             for name, figure in FIGURES.items()]


LISTINGS = {"models": _models, "scenarios": _scenarios, "studies": _studies,
            "grids": _grids, "plants": _plants, "figures": _figures_list}


def _list_fmus(folder: str) -> int:
    """The FMUs in a folder: FMI version, interfaces, platforms, flavour."""
    from pathlib import Path

    from .fmu.contents import fmu_contents

    if not Path(folder).is_dir():
        print(f"hydrofmu list: {folder}: no such folder", file=sys.stderr)
        return 2
    paths = sorted(Path(folder).glob("*.fmu"))
    if not paths:
        print(f"(no FMUs in {folder}; build them: hydrofmu build --dest {folder})")
        return 0
    rows = [["FMU", "FMI", "interfaces", "platforms", "flavour"]]
    for path in paths:
        try:
            c = fmu_contents(path)
        except ValueError as error:
            rows.append([path.name, "", "", "", str(error)])
            continue
        rows.append([path.name, c.fmi_version, "+".join(c.interfaces), " ".join(c.platforms),
                     c.flavour + (", sources" if c.sources else "")])
    print("\n".join(_aligned(rows)))
    return 0


def _doc(args: argparse.Namespace) -> int:
    from .params import parameter_table

    e = entry(args.model)
    model = e.model
    print(f"{e.key}: {e.summary}\nreference: {model.figure}; FMU: {e.identifier}.fmu\n")
    rows = [["parameter", "unit", "default", "range", "description"]]
    rows += [[r["name"], r["unit"], r["default"], r["range"], r["description"]]
             for r in parameter_table(model.Parameters)]
    print("\n".join(_aligned(rows)))
    ports = [["port", "unit", "start", "meaning"]]
    ports += [[f"in  {p.name}", p.unit, f"{p.start:g}", p.description] for p in model.inputs]
    ports += [[f"out {p.name}", p.unit, "", p.description] for p in model.outputs]
    print("\n" + "\n".join(_aligned(ports)))
    if model.states:
        states = [["state", "unit", "meaning"]]
        states += [[s.name, s.unit, s.description] for s in model.states]
        print("\n" + "\n".join(_aligned(states)))
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from .master.run import run_scenario
    from .master.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    if args.step is not None:
        scenario = scenario.with_step(args.step)
    output = run_scenario(scenario, args.fmu_dir, args.out, plot=not args.no_plot)
    print(f"wrote {output.csv}" + (f" and {output.png}" if output.png else "")
          + f" ({output.result.engine} engine)")
    return 0


def _figures(args: argparse.Namespace) -> int:
    from .master.figures import FIGURES, run_figure

    for name in args.names or FIGURES:
        if name not in FIGURES:
            raise KeyError(f"unknown figure {name!r}; figures: {', '.join(FIGURES)}")
    names, written = list(args.names or FIGURES), []
    try:
        for name in names:
            csv, png = run_figure(name, args.fmu_dir, args.out)
            written.append(name)
            print(f"wrote {csv} and {png}", flush=True)
    except KeyboardInterrupt:  # each figure is written whole: those done are kept
        raise KeyboardInterrupt(f"{len(written)} of {len(names)} figures written in "
                                f"{args.out}" + (f" ({', '.join(written)})" if written
                                                 else "")) from None
    return 0


def _rejections(args: argparse.Namespace) -> int:
    from .master.figures import run_rejections

    print(f"wrote {run_rejections(args.fmu_dir, args.out)} (and fig25-28 CSV and PNG)")
    return 0


def _paper(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .analysis.paper import reproduce
    from .backends.build import build_missing

    fmu_dir = None
    if not args.no_fmus:
        fmu_dir = Path(args.fmu_dir)
        build_missing(REGISTRY, fmu_dir)
    report = reproduce(args.out, fmu_dir,
                       written=lambda path: print(f"wrote {path}", flush=True))
    print(f"wrote {report}")
    return 0


def _ssp(args: argparse.Namespace) -> int:
    from .exchange.parameter_files import load_plant_file
    from .backends.build import build_fmu
    from .master.ssp import check_system_inputs, write_ssp

    components = {role: (s.model, s.parameters)
                  for role, s in load_plant_file(args.plant).components().items()}
    if args.fmu_dir is None:  # the plant's FMUs, not over the default ones
        args.fmu_dir = str(_baked_folder("fmus", args.plant))
    check_system_inputs(components, args.system_input)
    for key, params in components.values():
        build_fmu(key, args.fmu_dir, params.as_dict())
    path = write_ssp(args.out, components, args.fmu_dir, system_inputs=args.system_input)
    print(f"wrote {path}")
    return 0


def _positive_whole_number(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a whole number >= 1")
    return int(text)


def _sweep(args: argparse.Namespace) -> int:
    from .exchange.toml import find_shipped
    from .grid.sweep import grid_sweep, is_grid_sweep
    from .sweep import sweep
    from .sweep.study import STUDY_DIR

    path = find_shipped(args.study, STUDY_DIR, "study", "studies")
    run = grid_sweep if is_grid_sweep(path) else sweep  # a grid study over many cases
    output = run(path, args.fmu_dir, args.out, scheduler=args.scheduler, workers=args.workers,
                 serial=args.serial)
    runs, failed = len(output.rows), sum(bool(row["error"]) for row in output.rows)
    engines = sorted({row["engine"] for row in output.rows if row.get("engine")})
    print(f"wrote {output.table} ({runs} run{'s' if runs != 1 else ''}, {failed} failed) and "
          f"{output.png}" + (f" ({' and '.join(engines)} engine)" if engines else ""))
    return 0


def _federate(args: argparse.Namespace) -> int:
    from .federation.federate import federate_from, parse_subscriptions, run_federate
    from .federation.link import import_helics

    if args.unit:
        return _unit_federate(args)
    from .master.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    federate = federate_from(scenario, args.name, args.components,
                             parse_subscriptions(args.subscribe), broker=args.broker,
                             core_type=args.core_type, stop_time=args.stop_time,
                             step=args.step, init_iterations=args.init_iterations)
    import_helics()  # before anything runs: without HELICS, one line saying what to install
    written = run_federate(scenario, federate, args.fmu_dir, args.out)
    print(f"wrote {written} (federate {federate.name})")
    return 0


def _unit_federate(args: argparse.Namespace) -> int:
    from .federation.grid import run_unit_federate
    from .federation.link import import_helics
    from .grid.study import load_grid_study
    from .params import ParameterError

    if args.components or args.subscribe or args.name:
        raise ParameterError("--unit: a grid study's unit is named, connected and subscribed "
                             "by the study (no --name, --components or --subscribe)")
    study = load_grid_study(args.scenario)
    if args.stop_time is not None or args.step is not None:
        raise ParameterError("--unit: the grid study sets the stop time and the step")
    import_helics()
    written = run_unit_federate(study, args.unit, args.broker or "", args.core_type or "zmq",
                                args.init_iterations or INIT_ITERATIONS, args.fmu_dir,
                                args.out)
    print(f"wrote {written} (federate {args.unit})")
    return 0


def _grid(args: argparse.Namespace) -> int:
    from .grid.andes_files import import_andes
    from .grid.coupling import run_grid
    from .grid.output import run_grid_study
    from .grid.study import load_grid_study
    from .params import ParameterError

    study = load_grid_study(args.study)
    import_andes()  # before building anything: without ANDES, one line saying what to install
    run = run_grid
    if args.federation:
        from functools import partial

        from .federation.grid import FederationOptions, run_grid_federation
        from .federation.link import LOOPBACK, import_helics

        import_helics()
        options = FederationOptions(
            broker=args.broker or "", broker_port=args.broker_port,
            broker_host=args.broker_host or LOOPBACK,
            remote_units=tuple(n.strip() for n in args.remote_units.split(","))
            if args.remote_units else (), core_type=args.core_type,
            init_iterations=args.init_iterations)
        run = partial(run_grid_federation, options=options, out_dir=args.out)
    elif args.broker or args.broker_port or args.broker_host or args.remote_units:
        raise ParameterError("--broker, --broker-port, --broker-host, --remote-units: with "
                             "--federation")
    if not args.andes_models:
        from .backends.build import build_missing

        build_missing([key for unit in study.units for key in unit.components.values()],
                      args.fmu_dir)
    output = run_grid_study(study, args.fmu_dir, args.out, andes_models=args.andes_models,
                            plot=not args.no_plot, run=run)
    print(f"wrote {output.csv}" + (f" and {output.png}" if output.png else ""))
    return 0


def _dyr(args: argparse.Namespace) -> int:
    """``hydrofmu dyr``, and ``hydrofmu import`` of a .dyr, a records .toml or a PSLF .dyd."""
    from pathlib import Path

    from .backends.build import build_named
    from .exchange import dyd
    from .exchange.dyr import (fmu_names, read_dyr_file, read_records, skipped_text)

    source = Path(args.file)
    suffix = source.suffix.lower()
    if suffix == ".toml":  # records written by --write
        records, skipped, where_stands = read_records(source), {}, {}
    else:
        read = dyd.read_dyd_file(source) if suffix == ".dyd" else read_dyr_file(source)
        records, skipped = read.records, read.skipped
        where_stands = {**dyd.NOT_COVERED, **read.reasons} if suffix == ".dyd" \
            else read.reasons
    if args.write:
        return _write_records(records, Path(args.write), source,
                              getattr(args, "mwbase", None))
    dest = Path(args.dest) if args.dest else Path("fmus") / source.stem
    rows = [["record", "line", "model", "FMU"]]
    for record in records:
        rows.append([f"{record.model} {record.bus} {record.machine}", str(record.line),
                     "+".join(s.model for s in record.parameter_sets),
                     ", ".join(fmu_names(record))])
    for model, where in skipped.items():
        rows.append([model, ", ".join(str(line) for line, _, _ in where), "skipped",
                     f"{skipped_text(where)}: "
                     + where_stands.get(model, "not a hydro model hydrofmu covers")])
    print("\n".join(_aligned(rows)), flush=True)
    built = build_named([(name, parameter_set.model, parameter_set.parameters.as_dict())
                         for record in records
                         for parameter_set, name in zip(record.parameter_sets,
                                                        fmu_names(record))], dest)
    print(f"built {len(built)} FMU{'s' * (len(built) != 1)} of {len(records)} hydro "
          f"record{'s' * (len(records) != 1)} in {dest}")
    return 0


def _write_records(records, target, source, mwbase: float | None) -> int:
    """``--write``: the records as .toml, .dyr, PSLF .dyd (HYGOV, HYGOV4, IEEEG3 records) or
    a CGMES DY .xml (HYGOV, IEEEG2, IEEEG3, PIDGOV, WEHGOV, HYGOV4 records)."""
    from .exchange.dyr import write_dyr, write_records
    from .params import ParameterError

    from dataclasses import replace

    suffix = target.suffix.lower()
    if mwbase is not None:  # the base of the records that carry none
        if not 0 < mwbase < float("inf"):
            raise ParameterError(f"--mwbase {mwbase:g}: expected a number of MW above 0")
        records = [replace(r, mwbase=mwbase) if r.mwbase is None and r.model != "HYGOV4"
                   else r for r in records]
    if suffix not in (".toml", ".dyr", ".dyd", ".xml"):
        raise ParameterError(f"--write {target}: expected a .toml, .dyr, .dyd (PSLF) or .xml "
                             "(CGMES) file")
    if suffix in (".dyr", ".dyd") and any(record.bus == 0 for record in records):
        raise ParameterError(f"--write {target}: a {suffix} record needs a bus number; "
                             "machines named other than \"BUS ID\" have none")
    if suffix == ".xml":
        from .exchange.cgmes import write_dy

        written = write_dy(records, target)
    elif suffix == ".dyd":
        from .exchange.dyd import write_dyd

        written = write_dyd(records, target)
    elif suffix == ".dyr":
        bases = sorted({r.mwbase for r in records if r.mwbase is not None})
        if bases:  # said, not refused: a .dyr record's base is its machine's, in the .raw
            print(f"a .dyr does not hold the governors' power base: the machines' MBASE must be "
                  f"{', '.join(f'{b:g}' for b in bases)} MW as in the file read", file=sys.stderr)
        from .exchange.wecc import psse_form

        for record in records:
            why = psse_form(record)[2]
            if why:
                print(f"{record.model} {record.bus} {record.machine}: written as hydrofmu's "
                      f"{record.model} user-model record (PSLF's order): {why}", file=sys.stderr)
        written = write_dyr(records, target)
    else:
        written = write_records(records, target, source.name)
    print(f"wrote {written} ({len(records)} hydro record{'s' * (len(records) != 1)})")
    return 0


def _import(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .params import ParameterError

    source = Path(args.file)
    suffix = source.suffix.lower()
    if suffix in (".dyr", ".dyd", ".toml"):
        return _dyr(args)  # the reader of hydrofmu dyr (or of PSLF), its table
    if suffix not in (".xml", ".zip"):
        raise ParameterError(f"{source}: expected a PSS/E .dyr, a PSLF .dyd or a CGMES DY .xml "
                             "or .zip")
    from .backends.build import build_named
    from .exchange.cgmes import NOT_COVERED, fmu_name, read_dy

    governors = read_dy(source).governors
    built_from = [g for g in governors if g.record is not None]
    if args.write:
        left = len(governors) - len(built_from)
        if left:  # said before writing: the file will not hold them
            print(f"left out {left} governor{'s' * (left != 1)} hydrofmu does not build "
                  "(disabled, or of a class it does not cover)", file=sys.stderr)
        return _write_records([g.record for g in built_from], Path(args.write), source,
                              args.mwbase)
    dest = Path(args.dest) if args.dest else Path("fmus") / source.stem
    rows = [["governor", "machine", "model", "FMU"]]
    for g in governors:
        where = (fmu_name(g) if g.record is not None else
                 "enabled = false: read, not built" if not g.enabled else
                 f"read, not built: {g.reason}" if g.reason else NOT_COVERED[g.cls])
        base = f"on mwbase {g.values['mwbase']:g} MW" if "mwbase" in g.values else ""
        rated = f", machine {g.rated_s:g} MVA" if g.rated_s else ""
        rows.append([f"{g.cls} {g.name or g.mrid}", g.machine,
                     g.record.model.lower() if g.record else "-",
                     where + (f" ({base}{rated})" if g.record is not None and base else "")])
    print("\n".join(_aligned(rows)), flush=True)
    built = build_named([(fmu_name(g), s.model, s.parameters.as_dict())
                         for g in built_from for s in g.record.parameter_sets], dest)
    print(f"built {len(built)} FMU{'s' * (len(built) != 1)} of {len(governors)} hydro "
          f"governor{'s' * (len(governors) != 1)} in {dest}")
    return 0


EXIT_CODES = """exit codes:
  0    success
  1    a failure while running: an FMU failed during a co-simulation, a build failed
  2    an input or environment error: a file, key, value or path that is wrong or missing,
       a folder that cannot be written, an optional dependency that is not installed (one
       line on standard error names it)
  130  interrupted (Ctrl-C); what was finished is kept (a sweep's completed runs in
       <name>.partial.csv, a simulation's rows up to the interrupt in <name>.partial.csv)"""


def _environment_error(error: OSError) -> str:
    """One line for an OSError: the path and what went wrong, no errno."""
    if error.filename is None:
        return error.strerror or str(error)
    paths = f"{error.filename}" + (f" -> {error.filename2}" if error.filename2 else "")
    return f"{paths}: {error.strerror or error}"


def _version() -> str:
    """``hydrofmu 0.1.0 (Python 3.11.7)``: this package's version and the Python running it."""
    import platform

    from . import __version__

    return f"hydrofmu {__version__} (Python {platform.python_version()})"


def _interrupt_handled() -> None:
    """Tell CPython the Ctrl-C is handled, so that ``python -m hydrofmu`` exits with 130.
    CPython marks a KeyboardInterrupt "unhandled" whenever one leaves an exec or eval of a
    string, even if caught later, and ``python -m`` then ends the process by SIGINT after our
    exit code; ANDES reaches its lazily imported modules through eval of their names, so a
    Ctrl-C during a grid run sets the mark. Every exec of a string clears it first."""
    exec("pass")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="hydrofmu", description=__doc__, epilog=EXIT_CODES,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=_version())
    commands = parser.add_subparsers(dest="command", required=True)

    build = commands.add_parser("build", help="build FMUs (all registered models by default)")
    build.add_argument("models", nargs="*", metavar="MODEL",
                       help=f"model keys: {', '.join(REGISTRY)}")
    build.add_argument("--dest", help="folder to write the FMUs to (default: fmus, and "
                                      "fmus/fmi3 with --fmi 3; with --params FILE a folder "
                                      "named after FILE in it, fmus/FILE-STEM, so the default "
                                      "FMUs are not replaced)")
    build.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                       help="FMI version: 2 (default; what hydrofmu's own master runs) or 3 "
                            "(native FMUs only)")
    build.add_argument("--params", metavar="FILE",
                       help="a parameter set or plant file (TOML), or a shipped plant by "
                            "name (appendix), whose values become the FMUs' start values")
    build.add_argument("--backend", choices=("auto", "native", "python"), default="auto",
                       help="native: the model compiled into the FMU (C, loads in any FMI "
                            "host, nothing else needed); python: a pythonfmu FMU running the "
                            "Python model (needs Python with numpy and scipy where it runs); "
                            "auto (default): native for every model with a C implementation")
    build.set_defaults(run=_build)

    listing = commands.add_parser("list", help="list the models, the shipped scenarios, "
                                                "studies or figures, or the FMUs in a folder")
    listing.add_argument("what", nargs="?", choices=list(LISTINGS), default="models",
                         help="models (default: model key, FMU, what it is), scenarios (for "
                              "simulate), studies (for sweep), grids (for grid), plants (for "
                              "ssp and build --params) or figures (for figures)")
    listing.add_argument("--fmus", metavar="FOLDER",
                         help="list the FMUs in FOLDER: FMI version, interfaces (CS, ME), "
                              "platforms, flavour")
    listing.set_defaults(run=_list)

    doc = commands.add_parser(
        "doc", help="print a model's parameters (unit, default, valid range, meaning), ports "
                    "and states", description="Print a model's parameters (unit, default, "
                    "valid range, meaning),\nits ports (unit, start value, meaning) and "
                    "states.")
    doc.add_argument("model", choices=list(REGISTRY), metavar="MODEL",
                     help=f"a model key (hydrofmu list shows them): {', '.join(REGISTRY)}")
    doc.set_defaults(run=_doc)

    simulate = commands.add_parser("simulate", help="co-simulate a scenario: CSV and PNG")
    simulate.add_argument("scenario", help="a shipped scenario name or a scenario .toml file")
    simulate.add_argument("--fmu-dir", default="fmus", help="where the built FMUs are")
    simulate.add_argument("--out", default="out", help="folder for the CSV and PNG")
    simulate.add_argument("--step", type=float, help="override the communication step [s]")
    simulate.add_argument("--no-plot", action="store_true", help="write the CSV only")
    simulate.set_defaults(run=_simulate)

    figures = commands.add_parser("figures", help="the paper's time-domain figures: CSV, PNG")
    figures.add_argument("names", nargs="*", metavar="FIGURE", help="fig20, fig21, ...")
    figures.add_argument("--fmu-dir", default="fmus", help="where the built FMUs are")
    figures.add_argument("--out", default="out/figures", help="folder for the CSV and PNG")
    figures.set_defaults(run=_figures)

    rejections = commands.add_parser(
        "rejections", help="total load rejections of Figs. 25-28: CSV, PNG and one table")
    rejections.add_argument("--fmu-dir", default="fmus", help="where the built FMUs are")
    rejections.add_argument("--out", default="out/rejections", help="output folder")
    rejections.set_defaults(run=_rejections)

    paper = commands.add_parser("paper", help="reproduce the report: PNGs, report.md with "
                                              "the paper's numbers beside ours, figures.json")
    paper.add_argument("--out", default="out/paper", help="output folder")
    paper.add_argument("--fmu-dir", default="fmus", help="built FMUs (missing ones are built)")
    paper.add_argument("--no-fmus", action="store_true",
                       help="frequency-domain figures only (no co-simulation)")
    paper.set_defaults(run=_paper)

    ssp = commands.add_parser("ssp", help="write an SSP 1.0 package of a plant file")
    ssp.add_argument("plant", help="a plant file (TOML with a [data_sheet]), or a shipped "
                                   "plant by name (hydrofmu list plants): appendix")
    ssp.add_argument("--out", default="out/plant.ssp", help="the .ssp file to write")
    ssp.add_argument("--fmu-dir", help="where to build the plant's FMUs (default: "
                     "fmus/PLANT-STEM, named after the plant file, so the default FMUs in "
                     "fmus are not replaced)")
    ssp.add_argument("--system-input", action="append", default=[], metavar="COMPONENT.INPUT",
                     help="make a component's input an input connector of the system, for "
                          "masters that drive those (fmpy's simulate_ssp), e.g. "
                          "rotor.load_change; repeatable. Without it the package has no "
                          "system connectors, as libcosim requires")
    ssp.set_defaults(run=_ssp)

    sweep = commands.add_parser("sweep", help="a parameter study on dask: one table row per "
                                "run, and a plot")
    sweep.add_argument("study", help="a study .toml file (scenario, [grid] or [random])")
    sweep.add_argument("--scheduler", help="address of a running dask scheduler "
                       "(default: a local cluster)")
    sweep.add_argument("--workers", type=_positive_whole_number, default=2,
                       help="processes of the local cluster (default 2)")
    sweep.add_argument("--serial", action="store_true",
                       help="run the cases one by one in this process, without dask")
    sweep.add_argument("--fmu-dir", default="fmus", help="where the FMUs are (missing ones "
                       "are built)")
    sweep.add_argument("--out", default="out", help="folder for the CSV and PNG")
    sweep.set_defaults(run=_sweep)

    federate = commands.add_parser(
        "federate", help="a scenario's components, or a grid study's unit, as a HELICS "
                         "federate: CSV",
        description="Run a scenario's components (all, or --components) as one HELICS value "
                    "federate:\neach output published as FEDERATE/COMPONENT.OUTPUT, each "
                    "subscribed input\ntaking another federate's publication. The scenario's "
                    "[federate] table gives\nthe defaults of the options below. With --unit: a "
                    "unit of a grid study run by\nhydrofmu grid STUDY --federation. Needs "
                    "HELICS: pip install \"hydrofmu[helics]\".")
    federate.add_argument("scenario", help="a shipped scenario name or a scenario .toml file "
                          "(with --unit: a grid study)")
    federate.add_argument("--unit", help="run this unit of the grid study as a federate of "
                          "hydrofmu grid STUDY --federation")
    federate.add_argument("--name", help="the federate's name (default: the scenario's)")
    federate.add_argument("--components", metavar="A,B",
                          help="the scenario's components this federate runs (default: all)")
    federate.add_argument("--subscribe", action="append", default=[],
                          metavar="COMPONENT.INPUT=FEDERATE/COMPONENT.OUTPUT",
                          help="an input driven by another federate's publication; repeatable")
    federate.add_argument("--broker", metavar="HOST[:PORT]",
                          help="the broker's address (default: HELICS's, on this machine)")
    federate.add_argument("--core-type", choices=CORE_TYPES,
                          help="HELICS core type (default zmq)")
    federate.add_argument("--init-iterations", type=_positive_whole_number,
                          help="initial-value exchanges, the same for every federate "
                          f"(default {INIT_ITERATIONS})")
    federate.add_argument("--stop-time", type=float, help="override the scenario's [s]")
    federate.add_argument("--step", type=float, help="the communication step (the "
                          "[federate] period; default: the scenario's step) [s]")
    federate.add_argument("--fmu-dir", default="fmus", help="where the built FMUs are")
    federate.add_argument("--out", default="out", help="folder for the CSV")
    federate.set_defaults(run=_federate)

    grid = commands.add_parser(
        "grid", help="hydrofmu plants as turbine-governors in an ANDES grid: CSV and PNG",
        description="Run a grid study: an ANDES case whose named generators get hydrofmu "
                    "plants\n(FMUs) as turbine-governors, ANDES's disturbances, a coupled "
                    "run. Needs ANDES:\npip install \"hydrofmu[grid]\".")
    grid.add_argument("study", help="a shipped grid study (hydrofmu list grids) or a grid "
                                    "study .toml file")
    grid.add_argument("--fmu-dir", default="fmus", help="where the FMUs are (missing ones "
                                                        "are built)")
    grid.add_argument("--out", default="out", help="folder for the CSV and PNG")
    grid.add_argument("--andes-models", action="store_true",
                      help="run the units given as andes_hygov as ANDES's own HYGOV, inside "
                           "ANDES (the reference the FMUs are validated against)")
    grid.add_argument("--no-plot", action="store_true", help="write the CSV only")
    grid.add_argument("--federation", action="store_true",
                      help="run as a HELICS federation: ANDES in this process, each unit in "
                      "its own (hydrofmu federate STUDY --unit NAME); needs HELICS")
    grid.add_argument("--broker", metavar="HOST[:PORT]",
                      help="with --federation: join this running broker (default: start one "
                      "on 127.0.0.1)")
    grid.add_argument("--broker-port", type=_positive_whole_number,
                      help="with --federation: the port of the broker started (default: a "
                      "free one from 23404)")
    grid.add_argument("--broker-host", metavar="ADDRESS",
                      help="with --federation: the address of this machine the broker started "
                      "listens on, for units on other machines (default: 127.0.0.1)")
    grid.add_argument("--remote-units", metavar="A,B",
                      help="with --federation: units started elsewhere (hydrofmu federate "
                      "STUDY --unit NAME --broker ...), not by this command")
    grid.add_argument("--core-type", choices=CORE_TYPES, default="zmq",
                      help="with --federation: HELICS core type (default zmq)")
    grid.add_argument("--init-iterations", type=_positive_whole_number,
                      default=INIT_ITERATIONS, help="with --federation: initial-value "
                      f"exchanges (default {INIT_ITERATIONS})")
    grid.set_defaults(run=_grid)

    dyr = commands.add_parser(
        "dyr", help="a PSS/E .dyr file: build an FMU for every hydro record, or write the "
                    "records as TOML or .dyr",
        description="Read every record of a PSS/E .dyr file; build the FMUs of each hydro "
                    "record hydrofmu covers\n(named after model, bus and machine id), list "
                    "the other records, once per model.")
    dyr.add_argument("file", help="a .dyr file, or a records .toml written by --write")
    dyr.add_argument("--dest", help="folder for the FMUs (default: fmus/FILE-STEM)")
    dyr.add_argument("--write", metavar="FILE",
                     help="instead of building, write the hydro records to FILE: .toml (one "
                          "table per record, CONs by PSS/E's names) or .dyr; values exactly "
                          "as read")
    dyr.set_defaults(run=_dyr)

    imported = commands.add_parser(
        "import", help="a PSS/E .dyr, PSLF .dyd or CGMES DY file: build an FMU for every "
                       "hydro governor, or write them as another format",
        description="Read the hydro turbine-governors of a PSS/E .dyr file, a PSLF .dyd file or "
                    "a CGMES\ndynamics (DY) profile (.xml, or a .zip of a model's profiles; "
                    "CGMES 2.4.15 or 3.0);\nbuild the FMU of each one hydrofmu covers, list the "
                    "others with where they stand.")
    imported.add_argument("file", help="a .dyr, a .dyd, a records .toml, or a CGMES .xml or "
                          ".zip")
    imported.add_argument("--dest", help="folder for the FMUs (default: fmus/FILE-STEM)")
    imported.add_argument("--write", metavar="FILE",
                          help="instead of building, write the records read as FILE: .toml, "
                          ".dyr, .dyd (PSLF) or .xml (CGMES DY), values exactly as read")
    imported.add_argument("--mwbase", type=float, metavar="MW",
                          help="with --write: the power base (CGMES mwbase, PSLF mwcap) of "
                          "each record that carries none (a .dyr record does not)")
    imported.set_defaults(run=_import)

    for name in ("simulate", "figures", "rejections", "paper", "sweep", "federate"):
        commands.choices[name].add_argument(
            "--engine", choices=ENGINES, help="the master's stepping engine: native (C, for "
            "hydrofmu's native FMUs), fmpy (any FMU; the reference) or auto (the default: native "
            "where every FMU is native)")
    for command in commands.choices.values():
        command.epilog = EXIT_CODES
        command.formatter_class = argparse.RawDescriptionHelpFormatter
    args = parser.parse_args(argv)
    from .fmu.toolchain import BackendMissing
    from .master.wiring import WiringError
    from .params import ParameterError

    if getattr(args, "engine", None):
        os.environ[ENGINE_VARIABLE] = args.engine  # the local dask workers follow it too
    try:
        return args.run(args)
    except KeyboardInterrupt as interrupt:
        kept = f"; {interrupt.args[0]}" if interrupt.args else ""
        print(f"hydrofmu: interrupted{kept}", file=sys.stderr)
        _interrupt_handled()
        return 130
    except (ParameterError, WiringError, KeyError, BackendMissing) as error:
        print(f"hydrofmu: error: {error.args[0] if error.args else error}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader of our output went away (| head): nothing to say
        sys.stdout = open(os.devnull, "w")  # Python's flush at exit must not fail again
        return 0
    except OSError as error:  # a folder that cannot be written, a file that cannot be read
        print(f"hydrofmu: error: {_environment_error(error)}", file=sys.stderr)
        return 2
    except RuntimeError as error:  # SimulationError, BuildError
        print(f"hydrofmu: error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
