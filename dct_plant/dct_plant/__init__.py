"""Simulated dual-clutch-transmission vehicle (plant) of the DCT software-in-the-loop testbench."""
