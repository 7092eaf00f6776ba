"""Benchmark commands: each one runs a measurement and writes its numbers to a file.

These are not the product (that is mortplan.bench: the comparison runner, suites and
reports); they are the one-off measurements behind docs/benchmarks.md, each runnable as
``python -m mortplan.benchmarks.<name>``.
"""


def parse_points(text: str) -> list[tuple[str, int]]:
    """``pyramid2d:11,pyramid3d:5`` as [(scenario, size), ...], the --points flag of the SIPP benchmarks."""
    out = []
    for part in text.split(","):
        scenario, _, size = part.strip().partition(":")
        out.append((scenario, int(size)))
    return out
