"""A host written with nothing but ctypes, for any Python 3 (no fmpy, no numpy): run by
tests/test_python_in_c_hosts.py with Pythons other than the one running the tests.

Usage: python ctypes_host.py UNZIPPED_FMU IDENTIFIER GUID. It instantiates the FMU as
co-simulation, initialises it and takes one step, printing every logged message as
``LOG <status> <category> <message>`` and the outcome as ``INSTANTIATED``, ``STEPPED`` or
``FAILED <call>``.
"""
import ctypes
import sys

LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                          ctypes.c_char_p, ctypes.c_char_p)


class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", ctypes.c_void_p),
                ("freeMemory", ctypes.c_void_p), ("stepFinished", ctypes.c_void_p),
                ("componentEnvironment", ctypes.c_void_p)]


def log(environment, name, status, category, message, argument):
    # hydrofmu passes every message as data: "%s" with the text as the one argument
    text = argument if message == b"%s" else message
    print("LOG", status, (category or b"(null)").decode(), text.decode(errors="replace"),
          flush=True)


def main(folder, identifier, guid):
    library = ctypes.CDLL("%s/binaries/linux64/%s.so" % (folder, identifier))
    library.fmi2Instantiate.restype = ctypes.c_void_p
    library.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                        ctypes.c_char_p, ctypes.POINTER(Callbacks),
                                        ctypes.c_int, ctypes.c_int]
    for name in ("fmi2SetupExperiment", "fmi2EnterInitializationMode",
                 "fmi2ExitInitializationMode", "fmi2DoStep"):
        getattr(library, name).restype = ctypes.c_int
    callbacks = Callbacks(LOGGER(log), None, None, None, None)
    instance = library.fmi2Instantiate(b"ctypes_host", 1, guid.encode(),
                                       ("file://%s/resources" % folder).encode(),
                                       ctypes.byref(callbacks), 0, 0)
    if not instance:
        print("FAILED fmi2Instantiate", flush=True)
        return
    print("INSTANTIATED", flush=True)
    calls = [("fmi2SetupExperiment", (0, ctypes.c_double(0.0), ctypes.c_double(0.0), 0,
                                      ctypes.c_double(0.0))),
             ("fmi2EnterInitializationMode", ()), ("fmi2ExitInitializationMode", ()),
             ("fmi2DoStep", (ctypes.c_double(0.0), ctypes.c_double(0.01), 1))]
    for name, arguments in calls:
        if getattr(library, name)(ctypes.c_void_p(instance), *arguments) != 0:
            print("FAILED", name, flush=True)
            return
    print("STEPPED", flush=True)


if __name__ == "__main__":
    main(*sys.argv[1:])
