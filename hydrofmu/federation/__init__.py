"""hydrofmu across processes and machines: a scenario's components as a HELICS value federate
(``hydrofmu federate``), stepping with hydrofmu's master."""
