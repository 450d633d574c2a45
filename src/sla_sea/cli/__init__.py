"""Command-line interface: ``sla-check`` and ``sla <command>``.

The only package that prints, reads the environment or picks exit codes.
Each command is a module with ``add_parser(subparsers)`` and ``run(args) -> int``;
commands that need heavy dependencies (cvxpy, matplotlib, mosaik) import them
inside ``run`` so that ``sla-check`` stays light.
"""

from __future__ import annotations

import gc
import os
import sys
from collections.abc import Callable, Sequence
from importlib import import_module
from typing import NoReturn

from sla_sea import __version__
from sla_sea.cli.errors import add_debug_option, guarded
from sla_sea.cli.parser import ArgumentParser

#: Subcommand name -> module under ``sla_sea.cli`` (imported on demand).
COMMANDS: dict[str, str] = {
    "check": "sla_sea.cli.check",
    "allocate": "sla_sea.cli.allocate",
    "simulate": "sla_sea.cli.simulate",
    "plot": "sla_sea.cli.plot",
    "import": "sla_sea.cli.import_",
    "example": "sla_sea.cli.example",
}


def _available(name: str) -> bool:
    try:
        import_module(COMMANDS[name])
    except ModuleNotFoundError as exc:
        # Only a missing command module hides the command; a missing
        # dependency of a present module must surface when it runs.
        return exc.name != COMMANDS[name]
    return True


def main(argv: Sequence[str] | None = None, *, check_prog: str | None = None) -> int:
    """``sla <command> ...``; returns the exit code.

    ``check_prog`` names the check command in its usage and errors (``sla-check``).
    """
    args_list = list(sys.argv[1:] if argv is None else argv)
    return guarded(lambda: _main(args_list, check_prog), args_list)


def _main(args_list: list[str], check_prog: str | None) -> int:
    parser = ArgumentParser(
        prog="sla",
        description="Check, allocate, simulate and draw SLA/SEA co-simulation architectures.",
    )
    parser.add_argument("--version", action="version", version=f"sla_sea {__version__}")
    add_debug_option(parser)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=ArgumentParser)
    sub.required = True
    # Build only the parser of the requested command: importing every command
    # module would cost start-up time that `sla check` must not pay, and so would
    # parsers for the others (about 1 ms): with a command named, no message lists them.
    wanted = args_list[0] if args_list and args_list[0] in COMMANDS else None
    for name, module_name in COMMANDS.items():
        if wanted is not None and name != wanted:
            continue
        if not _available(name):
            continue
        module = import_module(module_name)
        if name == "check" and check_prog:
            module.add_parser(sub, prog=check_prog)
        else:
            module.add_parser(sub)
        add_debug_option(sub.choices[name])
        if name == "check" and check_prog:
            sub.choices[name].add_argument(
                "--version", action="version", version=f"sla_sea {__version__}"
            )
    if wanted == "check" and "--chains" in args_list:
        from sla_sea.cli.chains import prepare_argv  # noqa: PLC0415

        args_list = prepare_argv(args_list)
    args = parser.parse_args(args_list)
    module = import_module(COMMANDS[args.command])
    if not gc.isenabled():
        _collector_after_startup()
    code: int = module.run(args)
    return code


def _collector_after_startup() -> None:
    # Everything allocated so far (modules, classes, functions, the parser) lives
    # until the process ends: freeze it out of the collector's sight, then let the
    # collector run as usual on what the command allocates.
    gc.freeze()
    gc.enable()


def check_main(argv: Sequence[str] | None = None) -> int:
    """``sla-check MODEL MAPPING...``: the same as ``sla check``."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    return main(["check", *args_list], check_prog="sla-check")


def _run_entry(func: Callable[[], int]) -> NoReturn:
    # Start-up allocates only objects that live as long as the process: the cyclic
    # collector would scan them again and again while the command's modules are
    # imported (about 10 ms of a check). It is off until the command runs (see
    # `_collector_after_startup`); `main()` called as a library leaves it alone.
    gc.disable()
    try:
        code = func()
        sys.stdout.flush()
    except BrokenPipeError:
        # The reader went away (`sla-check ... | head`): nothing more to say.
        # Point stdout at devnull so the interpreter's final flush stays quiet.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        # 128 + SIGPIPE, as a shell reports it; never 1, which means "violated".
        raise SystemExit(141) from None
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        raise SystemExit(130) from None
    raise SystemExit(code)


def entry_sla() -> None:
    _run_entry(main)


def entry_check() -> None:
    _run_entry(check_main)
