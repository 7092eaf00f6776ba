"""Benchmark commands: each one runs a measurement and writes its numbers to a file.

These are not the product (that is mortplan.bench: the comparison runner, suites and
reports); they are the one-off measurements behind docs/benchmarks.md, each runnable as
``python -m mortplan.benchmarks.<name>``.
"""
