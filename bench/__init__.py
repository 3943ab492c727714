"""Benchmarks: ``python -m bench`` runs every ``bench/bench_*.py``; each also runs alone as ``python -m bench.NAME``."""
