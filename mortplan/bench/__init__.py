"""Benchmarks: suites as data, a resumable sweep runner with one worker process per run, and the report.

The entry points are :func:`mortplan.bench.runner.compare` (what ``mortplan compare`` does) and
:func:`mortplan.bench.report.build_report` (``mortplan report``); see ``docs/compare.md``.
"""
