"""Progress bars of the main job on stderr (tqdm): one bar over the stages, and one over the
frames of each time-domain run.  Quiet when stderr is not a terminal or when asked."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from contextlib import contextmanager

from tqdm import tqdm

__all__ = ["Progress"]


class Progress:
    """The stage bar of a run of ``total`` stages; ``quiet`` silences it (and every bar it
    opens), as does a stderr that is not a terminal."""

    def __init__(self, total: int, quiet: bool = False, description: str = "flexwing run"):
        self.quiet = bool(quiet) or not sys.stderr.isatty()
        self._bar = tqdm(total=total, desc=description, unit="stage", disable=self.quiet, file=sys.stderr,
                         bar_format="{desc}: {n_fmt}/{total_fmt} stages |{bar}| {elapsed}")
        self._description = description

    @contextmanager
    def stage(self, name: str) -> Iterator[None]:
        """Show ``name`` while the block runs; one stage done when it ends normally."""
        self._bar.set_description_str(f"{self._description}: {name}")
        yield
        self._bar.update(1)

    def bar(self, total: int, description: str) -> tqdm:
        """A bar of ``total`` steps under the stage bar (closed by the caller or a ``with``)."""
        return tqdm(total=total, desc=description, unit="frame", leave=False, disable=self.quiet,
                    file=sys.stderr, position=1)

    def close(self) -> None:
        self._bar.close()
