"""A small progress indicator on stderr for steps that take more than a second.

On a terminal it draws one line that it redraws (a bar, or a step's elapsed time); when
stderr is not a terminal (a pipe, a CI log) it writes a plain line per step instead, when the
step starts and when it ends, so a log shows what ran and for how long. It stays silent when
``quiet`` is set and for work that finishes within ``delay`` seconds, so fast commands print
nothing.

>>> with Progress(total=len(items), label="simulating") as bar:   # doctest: +SKIP
...     for item in items:
...         run(item)
...         bar.update()
>>> with step("computing mesh stiffness"):                          # doctest: +SKIP
...     summary = stiffness_summary(...)                            # one blocking call
"""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from collections.abc import Iterator
from typing import TextIO

__all__ = ["Progress", "step"]


def _mode(stream: TextIO, quiet: bool) -> str | None:
    """``'redraw'`` on a terminal, ``'lines'`` on any other stream, None when quiet."""
    if quiet:
        return None
    isatty = getattr(stream, "isatty", None)
    try:
        return "redraw" if isatty and isatty() else "lines"
    except ValueError:  # closed stream
        return None


def _clock(seconds: float) -> str:
    minutes, secs = divmod(int(seconds), 60)
    return f"{minutes:d}:{secs:02d}"


class Progress:
    """A counted progress bar, ``label [#####-----] 12/40 0:03``, drawn after ``delay``.

    Off a terminal, a line ``label 12/40 0:03`` each time the count changes, and a last one
    with ``done``.

    Parameters
    ----------
    total : int or None
        Number of steps; ``None`` shows a count without a bar.
    label : str
        What is being done.
    quiet : bool
        Never draw.
    stream : text stream, optional
        Where to draw (default ``sys.stderr``): redrawn on a TTY, line by line elsewhere.
    delay : float
        Seconds of silence before the first draw [s].
    width : int
        Bar width in characters.
    """

    def __init__(
        self,
        total: int | None,
        label: str,
        *,
        quiet: bool = False,
        stream: TextIO | None = None,
        delay: float = 1.0,
        width: int = 30,
    ):
        self.total = total
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.mode = _mode(self.stream, quiet)
        self.delay = delay
        self.width = width
        self.count = 0
        self.start = time.monotonic()
        self._last_draw = -1.0
        self._drawn = False
        self._written_count: int | None = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close(ok=exc[0] is None)

    def update(self, n: int = 1) -> None:
        """Advance by ``n`` steps (redraws at most ten times a second)."""
        self.count += n
        if self.mode is None:
            return
        now = time.monotonic()
        if now - self.start < self.delay:
            return
        if self.mode == "lines":
            if self.count != self._written_count:
                self._line(now)
        elif now - self._last_draw >= 0.1:
            self._draw(now)

    def _counted(self, now: float) -> str:
        count = f"{self.count}/{self.total}" if self.total else f"{self.count}"
        return f"{self.label} {count} {_clock(now - self.start)}"

    def _line(self, now: float, end: str = "") -> None:
        self.stream.write(self._counted(now) + end + "\n")
        self.stream.flush()
        self._written_count = self.count
        self._drawn = True

    def _draw(self, now: float) -> None:
        elapsed = _clock(now - self.start)
        if self.total:
            done = min(self.count / self.total, 1.0)
            filled = round(done * self.width)
            bar = "#" * filled + "-" * (self.width - filled)
            line = f"{self.label} [{bar}] {self.count}/{self.total} {elapsed}"
        else:
            line = f"{self.label} {self.count} {elapsed}"
        self.stream.write("\r" + line + "\x1b[K")
        self.stream.flush()
        self._last_draw = now
        self._drawn = True

    def close(self, ok: bool = True) -> None:
        """Finish the line (only if something was drawn)."""
        if self._drawn and self.mode == "lines":
            self._line(time.monotonic(), " done" if ok else " interrupted")
            self._drawn = False
        if self._drawn:
            self._draw(time.monotonic())
            self.stream.write(" done\n" if ok else " interrupted\n")
            self.stream.flush()
            self._drawn = False


@contextlib.contextmanager
def step(
    label: str,
    *,
    quiet: bool = False,
    stream: TextIO | None = None,
    delay: float = 1.0,
) -> Iterator[None]:
    """Show ``label ... 0:04`` while one blocking step runs longer than ``delay`` seconds.

    On a TTY a daemon thread redraws the elapsed time and the line is finished with ``done``
    (or ``interrupted``) when the block ends; on another stream (default ``sys.stderr``) the
    step gets a line ``label ...`` once it has run ``delay`` seconds and ``label ... 0:04
    done`` when it ends. Nothing is written if the step is quick or ``quiet`` is set.
    """
    out = sys.stderr if stream is None else stream
    mode = _mode(out, quiet)
    if mode is None:
        yield
        return
    if mode == "lines":
        with _step_lines(label, out, delay):
            yield
        return
    stop = threading.Event()
    start = time.monotonic()
    drawn = threading.Event()

    def tick() -> None:
        if stop.wait(delay):
            return
        while True:
            out.write(f"\r{label} ... {_clock(time.monotonic() - start)}\x1b[K")
            out.flush()
            drawn.set()
            if stop.wait(0.25):
                return

    thread = threading.Thread(target=tick, name="planetias-progress", daemon=True)
    thread.start()
    ok = False
    try:
        yield
        ok = True
    finally:
        stop.set()
        thread.join()
        if drawn.is_set():
            elapsed = _clock(time.monotonic() - start)
            out.write(f"\r{label} ... {elapsed} {'done' if ok else 'interrupted'}\x1b[K\n")
            out.flush()


@contextlib.contextmanager
def _step_lines(label: str, out: TextIO, delay: float) -> Iterator[None]:
    """:func:`step` off a terminal: a line when the step has run ``delay``, one at its end."""
    start = time.monotonic()
    written = threading.Event()
    lock = threading.Lock()

    def announce() -> None:
        with lock:
            if not finished:
                out.write(f"{label} ...\n")
                out.flush()
                written.set()

    finished = False
    timer = threading.Timer(delay, announce)
    timer.daemon = True
    timer.start()
    ok = False
    try:
        yield
        ok = True
    finally:
        with lock:
            finished = True
        timer.cancel()
        if written.is_set():
            elapsed = _clock(time.monotonic() - start)
            out.write(f"{label} ... {elapsed} {'done' if ok else 'interrupted'}\n")
            out.flush()
