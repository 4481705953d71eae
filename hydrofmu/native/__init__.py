"""Native FMUs: the models in C behind one generic FMI layer, built from the variable table."""
