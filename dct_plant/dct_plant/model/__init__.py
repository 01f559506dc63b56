"""The plant's physics core: plain Python, no rclpy. One component per file (see each docstring)."""
