"""The models of the report, as plain numerical code (no FMI), by kind:

* ``conduits/``: turbines and their water conduits (Figs. 2-9, the method of characteristics);
* ``governors/``: the governors of sec. 3 (Figs. 10, 13, 15, 18);
* ``utility/``: the PSS/E and PSLF governor-turbine models utilities exchange;
* ``machines/``: the rotor, the other side of the loop.

Beside them, what every model shares: the model interface (``base``), the limit-flag bits
(``limits``), the parameter ranges and their reasons (``ranges``), the block diagram
(``schematic``).
"""
