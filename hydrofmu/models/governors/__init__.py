"""The governors of the report's sec. 3: proportional (Fig. 10), mechanical-hydraulic (Fig. 13),
PI/PID (Fig. 15) and enhanced (Fig. 18)."""
