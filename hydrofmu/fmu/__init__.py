"""What every FMU flavour shares, knowing nothing of either backend: the variable table, the
FMI 2.0 and 3.0 model descriptions, the documentation page, the FMU file and its packing, and
the C toolchain (compilers and the FMI headers)."""
