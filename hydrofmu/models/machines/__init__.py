"""The machine side of the loop: the rotor's swing equation with an isolated load."""
