"""raybench's Python side, the only reader of `raybench bench` results
(Google Benchmark JSON, read through `model`): draws the plots, writes the
HTML report, compares two runs, keeps the nightly history, recommends a
configuration and joins a sweep's shards (see DESIGN.md, "Results")."""

import matplotlib

# Reports are written on machines without a display (cron, CI).
matplotlib.use("Agg")
