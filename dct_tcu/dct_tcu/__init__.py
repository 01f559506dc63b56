"""Transmission control unit (shift logic) of the DCT software-in-the-loop testbench."""
