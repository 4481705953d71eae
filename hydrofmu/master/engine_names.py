"""The master's stepping engines by name, and the environment variable that picks one: apart
from the engines themselves, so that the command line knows them without loading either."""

ENGINES = ("auto", "native", "fmpy")
ENGINE_VARIABLE = "HYDROFMU_ENGINE"
"""the environment variable that sets the default engine (the commands' ``--engine`` sets it, so
the processes of a local dask cluster follow it too)"""
