"""Scenarios and the dct-sim command-line tool of the DCT software-in-the-loop testbench."""
