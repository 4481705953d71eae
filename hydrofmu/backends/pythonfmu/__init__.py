"""pythonfmu FMUs: the Python model itself behind one generic slave (``adapter``), a status shim
in C in front of pythonfmu's binary (``shim.c``), and the Python it starts (``python_start.c``,
``python_runtime``)."""
