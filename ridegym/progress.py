"""Progress of long jobs: a bar on a terminal, a line per stage in a log, and never 10 s of silence.

Two tools, for the commands, examples and tools that run longer than a few seconds:

- :class:`Progress`: the stages of a job. On a terminal, a tqdm bar; in a log (stderr not a terminal), one line
  per finished stage with the elapsed time and, once a stage is done, an estimate of the time left.
- :func:`heartbeat`: a context in which, whenever nothing has been written to stdout or stderr for
  ``every_s`` seconds, a "still running" line goes to stderr. It is the fallback for one long step (a bound's
  solve, a benchmark's evaluation batch) and for scripts with no stages; it stays quiet while a job prints.

Both write to stderr, so a command's result on stdout (``--json``) stays clean. Neither keeps state beyond
its own object: a heartbeat's clock lives in its context, and is gone when the context ends.
"""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from collections.abc import Iterator
from typing import Any, TextIO

HEARTBEAT_S = 10.0
"""The longest a job in a log stays silent (s)."""

__all__ = ["HEARTBEAT_S", "Progress", "heartbeat", "format_duration", "is_terminal"]


def format_duration(seconds: float) -> str:
    """``seconds`` as ``"42 s"``, ``"3.5 min"`` or ``"1.2 h"``."""
    s = max(0.0, float(seconds))
    if s < 90:
        return f"{s:.0f} s"
    if s < 5400:
        return f"{s / 60:.1f} min"
    return f"{s / 3600:.1f} h"


class Progress:
    """The stages of one job: ``total`` stages (None: not known), ``tick`` after each.

    ``name``: the job's name, the prefix of its lines; ``enabled``: False prints nothing. On a terminal a tqdm bar
    (if tqdm is installed), in a log a line per stage. A :func:`heartbeat` of ``heartbeat_s`` runs beside it in a
    log: a stage that runs longer still shows a line, naming the stage it is on. Use it as a context manager,
    or call :meth:`close`.
    """

    def __init__(self, name: str, total: int | None = None, enabled: bool = True, *,
                 heartbeat_s: float | None = None, stream: TextIO | None = None):
        self.name, self.total, self.enabled = name, total, enabled
        self.done = 0
        self.t0 = time.perf_counter()
        self.stream = stream
        self.bar: Any = None
        self.current = ""
        terminal = is_terminal(self._out())
        self.lines = enabled and not terminal
        if enabled and terminal:
            try:
                from tqdm.auto import tqdm
            except ImportError:  # no tqdm: lines on the terminal too
                self.lines = True
            else:
                self.bar = tqdm(total=total, desc=name, leave=False, file=self._out())
        self._beat: contextlib.ExitStack | None = None
        if self.lines:
            self._beat = contextlib.ExitStack()
            self._beat.enter_context(heartbeat(name, heartbeat_s, stream=self._out(), status=self._status))

    def _out(self) -> TextIO:
        return self.stream if self.stream is not None else sys.stderr

    def _status(self) -> str:
        count = f"[{self.done}/{self.total}] " if self.total is not None else ""
        on = f" ({self.current})" if self.current else ""
        return f"{count}still working on stage {self.done + 1}{on}"

    def elapsed_s(self) -> float:
        """Seconds since the job began."""
        return time.perf_counter() - self.t0

    def remaining_s(self) -> float | None:
        """The time left (s), from the mean stage so far; None before the first stage or with no total."""
        if self.total is None or self.done == 0:
            return None
        return self.elapsed_s() / self.done * max(0, self.total - self.done)

    def start(self, what: str) -> None:
        """Name the stage now running (shown by the heartbeat)."""
        self.current = what

    def tick(self, what: str, n: int = 1) -> None:
        """``n`` stages done, the last one ``what``."""
        self.done += n
        self.current = ""
        if self.bar is not None:
            self.bar.set_postfix_str(what)
            self.bar.update(n)
        elif self.lines:
            left = self.remaining_s()
            eta = f", about {format_duration(left)} left" if left is not None and self.done < (self.total or 0) \
                else ""
            count = f"[{self.done}/{self.total}] " if self.total is not None else ""
            print(f"{self.name}: {count}{what} done ({format_duration(self.elapsed_s())}{eta})", file=self._out(),
                  flush=True)

    def say(self, what: str) -> None:
        """A line that is not a stage (a result on the way)."""
        if self.bar is not None:
            self.bar.write(f"{self.name}: {what}", file=self._out())
        elif self.lines:
            print(f"{self.name}: {what} ({format_duration(self.elapsed_s())})", file=self._out(), flush=True)

    def close(self) -> None:
        """End the bar and the heartbeat."""
        if self._beat is not None:
            self._beat.close()
            self._beat = None
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def is_terminal(stream: Any = None) -> bool:
    """Whether ``stream`` (default stderr) is a terminal (False for a log, a pipe or a stream without isatty)."""
    stream = sys.stderr if stream is None else stream
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


class _Clock:
    """When a heartbeat's streams were last written to, and how many heartbeats inside it speak for it."""

    def __init__(self) -> None:
        self.last = time.perf_counter()
        self.inner = 0
        self.lock = threading.Lock()  # guards ``inner``: heartbeats may start and end on several threads


class _Stamped:
    """A text stream that notes the time of its last write (everything else passes to the stream)."""

    def __init__(self, stream: Any, clock: _Clock):
        self._stream, self._clock = stream, clock

    def write(self, text: str) -> int:
        if text:
            self._clock.last = time.perf_counter()
        return self._stream.write(text)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


@contextlib.contextmanager
def heartbeat(name: str, every_s: float | None = None, *, stream: TextIO | None = None,
              status: Any = None, in_terminal: bool = True) -> Iterator[None]:
    """Inside the context, a line ``"NAME: still running (T s)"`` on stderr (or ``stream``) whenever nothing has
    been written to stdout or stderr for ``every_s`` s (default :data:`HEARTBEAT_S`). ``status``: a callable giving the line's text instead of
    "still running" (a :class:`Progress` names its stage). ``in_terminal=False``: nothing at all when stderr is a
    terminal (where the job draws a bar that a line would break).

    Python-level writes count (print, logging, tqdm); a C library writing to the file descriptor does not. A
    heartbeat inside another (a report's stages inside the command's) speaks for both while it runs.
    The streams are restored when the context ends, also on an error."""
    every_s = HEARTBEAT_S if every_s is None else every_s
    if not every_s > 0:
        raise ValueError(f"every_s={every_s!r} must be > 0 (seconds)")
    if not in_terminal and is_terminal(stream if stream is not None else sys.stderr):
        yield
        return
    t0 = time.perf_counter()
    clock = _Clock()
    old_out, old_err = sys.stdout, sys.stderr
    outer = old_err._clock if isinstance(old_err, _Stamped) else None  # an enclosing heartbeat: this one speaks
    if outer is not None:
        with outer.lock:
            outer.inner += 1
    mine = _Stamped(old_out, clock), _Stamped(old_err, clock)
    sys.stdout, sys.stderr = mine
    target = stream if stream is not None else old_err
    stop = threading.Event()

    def beat() -> None:
        while not stop.wait(min(1.0, every_s / 4)):
            now = time.perf_counter()
            last = clock.last if outer is None else max(clock.last, outer.last)  # writes that bypass this one count
            if clock.inner == 0 and now - last >= every_s:
                clock.last = now
                text = status() if status is not None else "still running"
                try:  # one write: lines of two threads do not interleave
                    target.write(f"{name}: {text} ({format_duration(now - t0)})\n")
                    target.flush()
                except (ValueError, OSError):  # the stream was closed under us
                    return

    thread = threading.Thread(target=beat, name=f"heartbeat {name}", daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join(timeout=2.0)
        if sys.stdout is mine[0]:  # only this heartbeat's own wrappers: another's stay as they are
            sys.stdout = old_out
        if sys.stderr is mine[1]:
            sys.stderr = old_err
        if outer is not None:
            with outer.lock:
                outer.inner -= 1
            outer.last = time.perf_counter()
