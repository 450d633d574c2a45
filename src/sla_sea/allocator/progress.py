"""A live progress line for long allocations: elapsed time, best verified value, bound, gap.

The search reports events (an incumbent verified, a solve finished) to a
:class:`Progress`; on a terminal, a ticker thread redraws one line on stderr
twice a second so that the elapsed time moves while the solver runs (its bound
is known between solves: the solver gives no callback through cvxpy). On a
non-terminal, or with ``--quiet``, nothing is drawn.
"""

from __future__ import annotations

import shutil
import threading
import time
from typing import TextIO


class Progress:
    """Shared, thread-safe state of one run, and the line that shows it."""

    def __init__(self, stream: TextIO, *, live: bool) -> None:
        self.stream = stream
        self.live = live
        self.start = time.perf_counter()
        self.best: float | None = None
        self.bound: float | None = None
        #: The semidefinite bound, shown beside the best bound when it ran.
        self.sdp: float | None = None
        self.phase = "starting"
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._width = 0

    def update(self, phase: str, best: float | None = None, bound: float | None = None) -> None:
        with self._lock:
            self.phase = phase
            if best is not None:
                self.best = best
            if bound is not None:
                self.bound = bound

    def set_sdp(self, value: float) -> None:
        with self._lock:
            self.sdp = value
            self.bound = value if self.bound is None else max(self.bound, value)

    def line(self) -> str:
        with self._lock:
            best, bound, phase, sdp = self.best, self.bound, self.phase, self.sdp
        elapsed = time.perf_counter() - self.start
        shown = "-" if best is None else f"{best:g}"
        low = "-" if bound is None else f"{bound:.4g}"
        gap = "-"
        if best is not None and bound is not None:
            gap = f"{max(0.0, best - bound) / max(abs(best), 1e-9):.1%}"
        extra = "" if sdp is None else f" (sdp {sdp:.4g})"
        # The figures first and the phase last: a narrow terminal cuts the phase,
        # never the gap.
        return (
            f"{elapsed:6.1f} s  best {shown:>7}  bound {low:>7}{extra}  gap {gap:>6}  {phase}"
        )

    def __enter__(self) -> Progress:
        if self.live:
            self._thread = threading.Thread(target=self._tick, daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *_: object) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()

    def _tick(self) -> None:
        while not self._stop.wait(0.5):
            # A line longer than the terminal wraps, and "\r" then redraws only
            # its last row: cut it to the width, read again at each tick (resizes).
            cols = shutil.get_terminal_size(fallback=(120, 24)).columns
            text = self.line()[: max(cols - 1, 20)]
            self._width = min(max(self._width, len(text)), max(cols - 1, 20))
            self.stream.write("\r" + text.ljust(self._width))
            self.stream.flush()
