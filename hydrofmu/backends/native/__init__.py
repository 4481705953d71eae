"""Native FMUs: the models in C behind one generic FMI layer, built from the variable table:
``include/`` and ``src/`` (the generic layer), ``models/`` (one file of equations per model),
``headers`` (the generated ``config.h`` and ``variables.h``), ``build`` (compile and pack)."""
