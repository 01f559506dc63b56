"""Message contract (topics, QoS, conversions) of the DCT software-in-the-loop testbench."""
