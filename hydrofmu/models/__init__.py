"""The models of the report, as plain numerical code (no FMI)."""
