"""Small-signal analysis: linearisation, transfer functions, margins (sec. 3, sec. 4.1)."""
