"""Turbines and their water conduits: inelastic and elastic water columns, surge tanks, several
penstocks from one tunnel, the method of characteristics (the report's sec. 2 and 4.4)."""
