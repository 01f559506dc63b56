"""Log analysis of DCT recordings: a streaming MCAP reader (:mod:`.reader`), shift detection and
shift-quality metrics (:mod:`.metrics`) and the per-step CSV export (:mod:`.export`).

Plain Python with numpy, scipy and the ``mcap`` library; no rclpy.
"""
