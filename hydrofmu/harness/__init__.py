"""Co-simulation of FMUs with fmpy, and the monolithic reference of the same closed loop."""
