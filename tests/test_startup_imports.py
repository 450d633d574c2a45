"""What a plain ``sla-check`` loads: the gate's start-up costs what its work needs.

A CI gate starts a process per check, so every module on the checker path is
paid at every start (``docs/performance.md``, "Start-up"). The modules a check
of R-ROSACE loads are pinned here, beyond those the floor of any such tool
loads (``import yaml, argparse, dataclasses, typing``, in the same
interpreter, with the same ``site`` hooks): a new module on this path is a
decision, made by changing this list and measuring the start-up again with
``benchmarks/bench_startup.py``. No timing is asserted.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RROSACE = ROOT / "examples" / "rrosace"

#: Every ``sla_sea`` module a check of R-ROSACE loads when every constraint holds.
CHECK_MODULES = frozenset(
    {
        "sla_sea",
        "sla_sea.analysis",
        "sla_sea.analysis.chains",
        "sla_sea.analysis.checker",
        "sla_sea.analysis.coincidence",
        "sla_sea.analysis.contract",
        "sla_sea.analysis.exchange",
        "sla_sea.analysis.future",
        "sla_sea.analysis.latency",
        "sla_sea.analysis.report",
        "sla_sea.analysis.verdicts",
        "sla_sea.analysis.wiring",
        "sla_sea.app",
        "sla_sea.cli",
        "sla_sea.cli.chains",
        "sla_sea.cli.check",
        "sla_sea.cli.errors",
        "sla_sea.cli.options",
        "sla_sea.cli.parser",
        "sla_sea.diagnostics",
        "sla_sea.loader",
        "sla_sea.loading",
        "sla_sea.loading.endpoints",
        "sla_sea.loading.fields",
        "sla_sea.loading.files",
        "sla_sea.loading.paths",
        "sla_sea.loading.reporter",
        "sla_sea.loading.sea_file",
        "sla_sea.loading.sla_coincidence",
        "sla_sea.loading.sla_constraints",
        "sla_sea.loading.sla_dataflows",
        "sla_sea.loading.sla_file",
        "sla_sea.loading.sla_models",
        "sla_sea.loading.sla_reader",
        "sla_sea.loading.suggest",
        "sla_sea.loading.yamlbuild",
        "sla_sea.loading.yamlnodes",
        "sla_sea.loading.yamlread",
        "sla_sea.model",
        "sla_sea.names",
        "sla_sea.optional",
        "sla_sea.outcome",
        "sla_sea.render",
        "sla_sea.render.chains",
        "sla_sea.render.protocol",
        "sla_sea.render.text",
        "sla_sea.semantics",
        "sla_sea.semantics.chain",
        "sla_sea.semantics.clock",
        "sla_sea.semantics.readrule",
        "sla_sea.semantics.valuetime",
        "sla_sea.source",
    }
)

#: What a violated constraint adds: its explanation and the moves a `help:` proposes.
EXPLANATION_MODULES = frozenset({"sla_sea.analysis.explain", "sla_sea.analysis.hints"})

#: The standard-library modules a check may load beyond the floor's: `__future__`
#: (the `from __future__ import annotations` statements), `gc` (paused while a
#: document is turned into objects), and `locale`, which argparse's messages
#: load through `gettext` when a parser is built (the floor only imports argparse).
#: Not `json`, `difflib` or `traceback`: they load only with the output (`--format
#: json`), the input error (a misspelt name) or the internal error that needs them.
#: Not `shutil` (with `bz2`, `lzma`, `zlib`), which argparse's formatter imports for
#: the terminal's width: `cli/parser.py` reads the width itself. Not `pathlib`.
STDLIB_EXTRA = frozenset({"__future__", "gc", "locale", "_locale", "errno"})  # errno: built in

_LIST = "import sys; print('\\n'.join(sorted(sys.modules)), file=sys.stderr)"


def _modules(code: str) -> set[str]:
    # Under GitHub Actions `sla-check` picks the github format: the text gate is pinned here.
    env = {k: v for k, v in os.environ.items() if k != "GITHUB_ACTIONS"}
    done = subprocess.run(
        [sys.executable, "-c", f"{code}\n{_LIST}"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    lines = done.stderr.splitlines()
    assert lines, done.stdout
    return set(lines)


def _check_modules(mapping: str, *options: str) -> tuple[set[str], set[str]]:
    """The ``sla_sea`` modules and the other modules beyond the floor of ``sla-check``."""
    argv = ["sla-check", str(RROSACE / "model.yaml"), str(RROSACE / "mappings" / mapping)]
    argv += options
    check = _modules(
        f"import sys; sys.argv = {argv!r}\nfrom sla_sea.cli import check_main\ncode = check_main()"
    )
    floor = _modules("import yaml, argparse, dataclasses, typing")
    own = {m for m in check if m.partition(".")[0] == "sla_sea"}
    return own, check - own - floor


def test_a_check_that_holds_loads_the_pinned_modules() -> None:
    own, extra = _check_modules("centralized.yaml", "-q")
    assert own == CHECK_MODULES, (
        f"new on the checker path: {sorted(own - CHECK_MODULES)}; "
        f"no longer loaded: {sorted(CHECK_MODULES - own)}"
    )
    assert extra <= STDLIB_EXTRA, f"beyond the floor: {sorted(extra - STDLIB_EXTRA)}"


def test_a_quiet_violated_check_loads_the_same() -> None:
    """`-q` prints the verdicts alone: no explanation is built, none is loaded."""
    own, extra = _check_modules("distributed.yaml", "-q")
    assert own == CHECK_MODULES, f"new: {sorted(own - CHECK_MODULES)}"
    assert extra <= STDLIB_EXTRA, f"beyond the floor: {sorted(extra - STDLIB_EXTRA)}"


def test_a_violated_check_adds_only_the_explanations() -> None:
    own, extra = _check_modules("distributed.yaml")
    assert own == CHECK_MODULES | EXPLANATION_MODULES, (
        f"new: {sorted(own - CHECK_MODULES - EXPLANATION_MODULES)}; "
        f"missing: {sorted((CHECK_MODULES | EXPLANATION_MODULES) - own)}"
    )
    assert extra <= STDLIB_EXTRA, f"beyond the floor: {sorted(extra - STDLIB_EXTRA)}"
