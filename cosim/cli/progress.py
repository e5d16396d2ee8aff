"""A rich progress bar for the master's `on_step(n_done, n_total)` callback."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager


@contextmanager
def progress_bar(label: str, enabled: bool = True) -> Iterator[Callable[[int, int], None] | None]:
    """Yield an on_step callback drawing a rich progress bar (None when disabled)."""
    if not enabled:
        yield None
        return
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("steps"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        transient=False,
    ) as progress:
        task = progress.add_task(label, total=None)
        every = [1]

        def on_step(done: int, total: int) -> None:
            if done == 1:
                progress.update(task, total=total)
                every[0] = max(total // 500, 1)
            if done % every[0] == 0 or done == total:
                progress.update(task, completed=done)

        yield on_step
