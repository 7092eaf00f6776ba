"""The sweep's progress bar: rich on stderr when it is a terminal, silent otherwise."""

from __future__ import annotations

from .results import Row


class Progress:
    """A rich progress bar on stderr when it is a terminal; silent otherwise."""

    def __init__(self, total: int, done: int, enabled: bool | None) -> None:
        from rich.console import Console

        console = Console(stderr=True)
        self.enabled = console.is_terminal if enabled is None else enabled
        self.failed = 0
        self._bar = None
        if self.enabled:
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self._bar = Progress(
                TextColumn("compare"),
                BarColumn(),
                MofNCompleteColumn(),
                TextColumn("[red]{task.fields[failed]} failed"),
                TextColumn("{task.fields[last]}"),
                TimeElapsedColumn(),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                console=console,
            )
            self._bar.start()
            self._id = self._bar.add_task("compare", total=total, completed=done, failed=0, last="")

    def advance(self, row: Row) -> None:
        if row.status not in ("optimal", "feasible", "infeasible"):
            self.failed += 1
        if self._bar is not None:
            self._bar.update(self._id, advance=1, failed=self.failed, last=f"{row.backend}: {row.status}")

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
