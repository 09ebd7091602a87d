"""asv benchmarks of cukekin (run with `make bench` or `asv run --python=same --quick`)."""
