"""Progress of long computations: a tqdm bar on a terminal, a line every few seconds otherwise.

Logs (CI, ``mm-dyn reproduce ... > log``) get the printed lines, an interactive
terminal gets a bar; either way a working job never goes silent for long::

    with Progress("Powell search", unit="plan") as bar:
        for k in range(200):
            ...
            bar.update(1, V_o=cost)

:func:`step` times a named step and says how long it took when it ends.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import TextIO

#: Seconds between two printed progress lines when the output is not a terminal.
LINE_INTERVAL_S = 5.0


def _is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class Progress:
    """A progress report: tqdm on a terminal, otherwise a printed line at most every ``interval`` seconds.

    Args:
        desc: What is progressing (printed at the start of every line).
        total: Number of units expected, or ``None`` when unknown.
        unit: Name of one unit (``"plan"``, ``"run"``, ``"step"``).
        enabled: ``False`` reports nothing; ``None`` (default) and ``True`` report.
        interval: Seconds between printed lines when the stream is not a terminal [s].
        stream: Where to write (default ``sys.stderr``).
        bar: ``True`` forces a tqdm bar, ``False`` printed lines, ``None`` (default) picks by
            whether ``stream`` is a terminal.
    """

    def __init__(
        self,
        desc: str,
        total: int | None = None,
        unit: str = "it",
        *,
        enabled: bool | None = None,
        interval: float = LINE_INTERVAL_S,
        stream: TextIO | None = None,
        bar: bool | None = None,
    ) -> None:
        self.desc = desc
        self.total = total
        self.unit = unit
        self.enabled = enabled is not False
        self.interval = float(interval)
        self.stream = stream if stream is not None else sys.stderr
        self.n = 0
        self.postfix = ""
        self.start = time.perf_counter()
        self._last_line = self.start
        self._bar = None
        if self.enabled and (bar if bar is not None else _is_terminal(self.stream)):
            try:
                from tqdm.auto import tqdm  # noqa: PLC0415
            except ImportError:  # pragma: no cover - tqdm is a dependency
                tqdm = None
            if tqdm is not None:
                self._bar = tqdm(desc=desc, total=total, unit=unit, file=self.stream, leave=True)

    @property
    def elapsed(self) -> float:
        """Seconds since the report started [s]."""
        return time.perf_counter() - self.start

    def update(self, n: int = 1, **postfix: float | str) -> None:
        """Count ``n`` more units done; ``postfix`` values (e.g. ``V_o=159.9``) are shown beside the count."""
        self.n += n
        if postfix:
            self.postfix = ", ".join(f"{k}={_fmt(v)}" for k, v in postfix.items())
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(n)
            if postfix:
                self._bar.set_postfix_str(self.postfix, refresh=False)
            return
        now = time.perf_counter()
        if now - self._last_line >= self.interval:
            self._last_line = now
            self._line()

    def _line(self, final: bool = False) -> None:
        count = f"{self.n}/{self.total}" if self.total is not None else f"{self.n}"
        extra = f", {self.postfix}" if self.postfix else ""
        state = "done" if final else "..."
        print(f"{self.desc}: {count} {self.unit}s{extra}, {self.elapsed:.1f} s {state}", file=self.stream, flush=True)

    def close(self) -> None:
        """End the report (a bar is closed; printed lines end with a last one)."""
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        else:
            self._line(final=True)
        self.enabled = False

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _fmt(value: float | str) -> str:
    return f"{value:.6g}" if isinstance(value, float) else str(value)


@contextmanager
def step(name: str, stream: TextIO | None = None) -> Iterator[None]:
    """Announce a named step, then say how long it took [s] when it ends (also when it raises)."""
    out = stream if stream is not None else sys.stdout
    print(f"-- {name} ...", file=out, flush=True)
    start = time.perf_counter()
    try:
        yield
    finally:
        print(f"-- {name}: {time.perf_counter() - start:.1f} s", file=out, flush=True)


__all__ = ["LINE_INTERVAL_S", "Progress", "step"]
