"""Benchmarks: run by command (``make bench``), printing figures; never timed assertions."""
