"""Why a run stopped before its end: a model that raised, a processor that died or went silent.

Both engines stop at the first failure; none of them finishes a run with a
processor missing, since every later value would be read from a stale
producer. What stopped the run is one of two exceptions, each with what the
user needs to act on it:

- :class:`ModelError`: the user's code raised (a model's ``step``, or the
  models module's ``build``): the exception, the model, its processor, the
  logical instant and the place (file, function, line) in the user's code.
  The command line says it as bad input (exit 2), as for any error in a file
  the user wrote.
- :class:`ProcessorLostError`: a processor process (mosaik engine) was killed,
  exited, closed its connection, or did not answer a request within the
  timeout: its name, how it failed and the logical instant (exit 4).

A :class:`ModelError` raised in a processor process crosses to the
orchestrator as data (:meth:`ModelError.to_wire`), since its traceback
cannot.
"""

from __future__ import annotations

import signal
import sysconfig
from dataclasses import dataclass
from pathlib import Path as FsPath
from types import TracebackType
from typing import Any

from sla_sea.model import TICKS_PER_SECOND

#: How long a processor may take to answer one request (a step, its set-up)
#: before it counts as stopped, in seconds: a step of R-ROSACE takes about
#: 0.1 ms and a set-up (files, models, FMUs) well under 5 s on a busy machine
#: (``docs/distributed.md``, *Processes, and what stops a run*).
DEFAULT_TIMEOUT = 30.0

_PACKAGE = FsPath(__file__).resolve().parents[1]
_LIBRARIES = tuple(
    FsPath(p).resolve()
    for key in ("stdlib", "platstdlib", "purelib", "platlib")
    if (p := sysconfig.get_paths().get(key))
)


def instant(time: int, time_unit: str) -> str:
    """``t = 5 s``: a logical instant in seconds, as traces show it."""
    per = TICKS_PER_SECOND.get(time_unit, 1)
    return f"t = {time / per:g} s"


@dataclass(frozen=True, slots=True)
class Place:
    """Where in the user's code an exception was raised."""

    file: str
    function: str
    line: int


def _inside(path: FsPath, root: FsPath) -> bool:
    return path == root or root in path.parents


def user_place(tb: TracebackType | None, *, libraries: bool = True) -> Place | None:
    """The innermost frame of ``tb`` in the user's code, or None.

    The user's code is what is neither ``sla_sea`` nor an installed library;
    a frame in a library (``statistics.mean([])``, an FMU's runtime) is shown
    only when no frame of the user's own is on the way, and only with
    ``libraries``.
    """
    ours: list[Place] = []
    elsewhere: list[Place] = []
    while tb is not None:
        code = tb.tb_frame.f_code
        path = FsPath(code.co_filename)
        resolved = path.resolve() if path.is_absolute() or path.exists() else path
        name = getattr(code, "co_qualname", code.co_name)
        place = Place(code.co_filename, name, tb.tb_lineno)
        if not _inside(resolved, _PACKAGE) and not code.co_filename.startswith("<"):
            if any(_inside(resolved, lib) for lib in _LIBRARIES):
                elsewhere.append(place)
            else:
                ours.append(place)
        tb = tb.tb_next
    if ours:
        return ours[-1]
    return elsewhere[-1] if elsewhere and libraries else None


class ModelError(Exception):
    """The user's code raised while the run was being built or stepped."""

    def __init__(
        self,
        *,
        error: str,
        message: str,
        place: Place | None,
        model: str | None = None,
        processor: str | None = None,
        time: int | None = None,
        time_unit: str = "s",
    ) -> None:
        super().__init__(error, message, model, processor, time)
        self.error = error
        self.message = message
        self.place = place
        self.model = model
        self.processor = processor
        self.time = time
        self.time_unit = time_unit

    @classmethod
    def of(
        cls,
        exc: BaseException,
        *,
        model: str | None = None,
        processor: str | None = None,
        time: int | None = None,
        time_unit: str = "s",
    ) -> ModelError:
        """The failure of ``exc``, raised by the user's code (its traceback gives the place)."""
        return cls(
            error=type(exc).__name__,
            message=" ".join(str(exc).split()),
            place=user_place(exc.__traceback__),
            model=model,
            processor=processor,
            time=time,
            time_unit=time_unit,
        )

    def describe(self, shown: Any = str) -> str:
        """One line; ``shown`` turns the file's path into what the reader sees."""
        if self.model is None:
            who = "the models module"
        else:
            where = f" on processor `{self.processor}`" if self.processor else ""
            who = f"model `{self.model}`{where}"
        when = "" if self.time is None else f" at {instant(self.time, self.time_unit)}"
        what = self.error + (f": {self.message}" if self.message else "")
        text = f"{who} raised {what}{when}"
        if self.place is not None:
            p = self.place
            text += f" (in `{p.function}`, {shown(p.file)}, line {p.line})"
        return text

    def __str__(self) -> str:
        return self.describe()

    def to_wire(self) -> dict[str, Any]:
        """JSON-able fields, for the orchestrator of a processor process."""
        place = self.place
        return {
            "kind": "model",
            "error": self.error,
            "message": self.message,
            "place": None if place is None else [place.file, place.function, place.line],
            "model": self.model,
            "processor": self.processor,
            "time": self.time,
            "time_unit": self.time_unit,
        }

    @classmethod
    def from_wire(cls, data: dict[str, Any]) -> ModelError:
        raw = data.get("place")
        place = None if raw is None else Place(str(raw[0]), str(raw[1]), int(raw[2]))
        time = data.get("time")
        return cls(
            error=str(data["error"]),
            message=str(data.get("message", "")),
            place=place,
            model=data.get("model"),
            processor=data.get("processor"),
            time=None if time is None else int(time),
            time_unit=str(data.get("time_unit", "s")),
        )


def exit_cause(returncode: int) -> str:
    """How a process ended, from its return code: ``killed by signal SIGKILL``..."""
    if returncode < 0:
        try:
            name = signal.Signals(-returncode).name
        except ValueError:
            name = f"signal {-returncode}"
        return f"was killed by {name}"
    return f"exited with code {returncode}"


class ProcessorLostError(Exception):
    """A processor process died, closed its connection or did not answer in time."""

    def __init__(
        self,
        processor: str,
        cause: str,
        *,
        time: int | None,
        during: bool,
        time_unit: str = "s",
        complete_until: int | None = None,
        model: str | None = None,
        place: Place | None = None,
    ) -> None:
        super().__init__(processor, cause, time)
        self.processor = processor
        #: ``was killed by SIGKILL``, ``exited with code 1``, ``did not answer
        #: within 30 s``, ``closed its connection``.
        self.cause = cause
        #: The logical instant of the step it was running (``during``), or of
        #: the last one it finished; None before its first step.
        self.time = time
        self.during = during
        self.time_unit = time_unit
        #: Every processor had completed the instants before this one.
        self.complete_until = complete_until
        #: In process, a step that hangs is seen where it hangs: the model, and
        #: the place in the user's code.
        self.model = model
        self.place = place

    def describe(self, shown: Any = str) -> str:
        """One line; ``shown`` turns a file's path into what the reader sees."""
        if self.time is None:
            when = " before its first step"
        elif self.during:
            when = f" during its step at {instant(self.time, self.time_unit)}"
        else:
            when = f" after its step at {instant(self.time, self.time_unit)}"
        text = f"processor `{self.processor}` {self.cause}{when}"
        if self.complete_until:
            text += "; every processor had completed the instants before "
            text += instant(self.complete_until, self.time_unit)
        if self.model is not None:
            text += f"; model `{self.model}` was running"
            if self.place is not None:
                p = self.place
                text += f", in `{p.function}` ({shown(p.file)}, line {p.line})"
        return text

    def __str__(self) -> str:
        return self.describe()
