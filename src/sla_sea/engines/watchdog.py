"""A step that never ends, in process: told after a timeout, where it hangs.

On mosaik, a processor that stops answering is seen by the orchestrator
(:mod:`.mosaik_guard`). In process, the hanging step is the caller's own
thread: a periodic ``SIGALRM`` checks that steps go on, and when none has
finished for the timeout the handler raises :class:`StepTimeout` in the step,
so the traceback says where it hangs (a sleep, a loop). A signal needs the main
thread, and ``SIGALRM`` must be free: elsewhere (a worker thread, a notebook
kernel's own handler, pytest-timeout's) the run has no deadline. The handler
is installed with ``SA_RESTART``: a read or a write in a model's C code goes on
after it, while a sleep or a wait in Python is cut short.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType


class StepTimeout(BaseException):
    """Raised in a step that has not finished within the timeout.

    A ``BaseException``, so that neither a model's ``except Exception`` nor the
    step's own handler takes it for the model's failure.
    """


class Progress:
    """What the engine bumps after every processor step."""

    __slots__ = ("steps",)

    def __init__(self) -> None:
        self.steps = 0


def available() -> bool:
    """Whether a deadline can be set here: main thread, ``SIGALRM`` free."""
    return (
        hasattr(signal, "setitimer")
        and threading.current_thread() is threading.main_thread()
        and signal.getsignal(signal.SIGALRM) in (signal.SIG_DFL, None)
    )


@contextmanager
def deadline(timeout: float | None, progress: Progress) -> Iterator[bool]:
    """While the block runs, a step that lasts over ``timeout`` s raises :class:`StepTimeout`.

    Yields whether the deadline is armed (see :func:`available`).
    """
    if timeout is None or not available():
        yield False
        return
    seen = [progress.steps, time.monotonic()]

    def on_alarm(signum: int, frame: FrameType | None) -> None:
        now = time.monotonic()
        if progress.steps != seen[0]:
            seen[:] = [progress.steps, now]
        elif now - seen[1] > timeout:
            raise StepTimeout

    tick = timeout / 4
    signal.signal(signal.SIGALRM, on_alarm)
    signal.siginterrupt(signal.SIGALRM, False)
    signal.setitimer(signal.ITIMER_REAL, tick, tick)
    try:
        yield True
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
