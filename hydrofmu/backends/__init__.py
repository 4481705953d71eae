"""The two FMU flavours over the shared description (:mod:`hydrofmu.fmu`): ``native`` (the
models in C) and ``pythonfmu`` (the Python models inside pythonfmu, an optional dependency),
and ``build``, the one entry that dispatches over them."""
