"""raybench's Python side: reads `raybench bench` results (Google Benchmark
JSON), draws the plots, writes the HTML report, compares two runs and keeps
the nightly history (see DESIGN.md, "Results")."""

import matplotlib

# Reports are written on machines without a display (cron, CI).
matplotlib.use("Agg")
