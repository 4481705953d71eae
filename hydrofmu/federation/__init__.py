"""hydrofmu across processes and machines, on HELICS: a scenario's components as a value
federate (``hydrofmu federate``, :mod:`.federate`), a grid study as a federation of ANDES's
grid and its units (``hydrofmu grid --federation``, :mod:`.grid`), both exchanging values by
one protocol (:mod:`.link`)."""
