"""Safety: input files are data, never code, and never lead to other files.

- no YAML tag constructs a Python object (``!!python/...`` is E110, nothing runs);
- ``sla-check`` imports and evaluates nothing named by an input file (the
  model implementations in ``models.py`` are only for ``sla simulate``);
- the format has no include mechanism: a path-like string in a file is only
  text, and the only files opened are the ones named on the command line.
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path as FsPath
from typing import Any

import pytest

from sla_sea.cli import main
from sla_sea.diagnostics import LoadError
from sla_sea.loader import load_sla_text

ROOT = FsPath(__file__).resolve().parents[1]
FIG9 = (ROOT / "examples/fig9/model.yaml").read_text(encoding="utf-8")
FIG9_MAP = (ROOT / "examples/fig9/partition-1.yaml").read_text(encoding="utf-8")


def _payloads(marker: FsPath) -> list[str]:
    cmd = f"touch {marker}"
    return [
        f"sla: !!python/object/apply:os.system [{cmd!r}]\n",
        f"sla: !!python/object/apply:subprocess.call [[touch, {marker}]]\n",
        "sla: !!python/name:os.system\n",
        "sla: !!python/module:os\n",
        f"sla: !!python/object/new:os.system [{cmd!r}]\n",
        f"models: !!python/object/apply:os.system {{args: [{cmd!r}]}}\nsla: x\n",
        f"? !!python/object/apply:os.system [{cmd!r}]\n: 1\nsla: x\n",
        "sla: !!binary aGVsbG8=\n",
        "sla: !custom value\n",
    ]


class TestTags:
    @pytest.mark.parametrize("index", range(9))
    def test_python_tags_are_refused_and_never_run(self, index: int, tmp_path: FsPath) -> None:
        """Every ``!!python/...`` or unknown tag is E110; the shell command never runs."""
        marker = tmp_path / "pwned"
        text = _payloads(marker)[index]
        with pytest.raises(LoadError) as exc:
            load_sla_text(text, "m.yaml")
        e110 = [d for d in exc.value.diagnostics if d.code == "E110"]
        assert e110, exc.value.diagnostics
        assert "is not allowed" in e110[0].message
        assert not marker.exists()

    def test_cli_refuses_the_tag_and_runs_nothing(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str]
    ) -> None:
        """``sla check`` on a model with ``!!python/object/apply:os.system`` exits 2 (E110)."""
        marker = tmp_path / "pwned"
        model = tmp_path / "model.yaml"
        model.write_text(FIG9.replace("sla: fig9", _payloads(marker)[0].strip()), encoding="utf-8")
        mapping = tmp_path / "mapping.yaml"
        mapping.write_text(FIG9_MAP, encoding="utf-8")
        code = main(["check", str(model), str(mapping), "--format", "json"])
        doc = json.loads(capsys.readouterr().out)
        assert code == 2
        # The tag is refused (E110); the tagged list is then not a name (E104).
        assert [(d["code"], d["line"]) for d in doc["diagnostics"]] == [("E104", 4), ("E110", 4)]
        assert not marker.exists()


class TestNothingImported:
    def test_models_module_next_to_the_inputs_is_never_imported(self, tmp_path: FsPath) -> None:
        """With ``models.py`` (which would write a marker) beside the inputs and in the cwd,
        ``python -m sla_sea check`` and ``python -X importtime`` show it is never imported."""
        marker = tmp_path / "imported"
        for name in ("models.py", "fig9.py", "A.py", "C.py"):
            (tmp_path / name).write_text(
                f"open({str(marker)!r}, 'a').write({name!r})\n", encoding="utf-8"
            )
        (tmp_path / "model.yaml").write_text(
            FIG9.replace("description: smallest", "description: import models; smallest"),
            encoding="utf-8",
        )
        (tmp_path / "mapping.yaml").write_text(FIG9_MAP, encoding="utf-8")
        proc = subprocess.run(
            [
                sys.executable,
                "-X",
                "importtime",
                "-m",
                "sla_sea",
                "check",
                "model.yaml",
                "mapping.yaml",
            ],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
        assert proc.returncode == 0, proc.stdout + proc.stderr
        imported = {
            line.rsplit("|", 1)[-1].strip()
            for line in proc.stderr.splitlines()
            if line.startswith("import time:")
        }
        assert "sla_sea.analysis.checker" in imported
        assert not imported & {"models", "fig9", "A", "C", "sla_sea.engines.implementation"}
        assert not marker.exists()

    def test_rrosace_check_leaves_its_models_module_unloaded(self) -> None:
        """Checking R-ROSACE in-process adds no module from ``examples/`` to ``sys.modules``."""
        script = (
            "import sys\n"
            "from sla_sea.cli import main\n"
            "code = main(['check', 'examples/rrosace/model.yaml',"
            " 'examples/rrosace/mappings/distributed.yaml', '-q'])\n"
            "from_examples = [n for n, m in list(sys.modules.items())"
            " if 'examples' in str(getattr(m, '__file__', '') or '')]\n"
            "print(code, from_examples)\n"
        )
        proc = subprocess.run(
            [sys.executable, "-c", script],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=60,
            check=False,
        )
        code, rest = proc.stdout.strip().splitlines()[-1].split(" ", 1)
        assert code in ("0", "1")
        assert rest == "[]"


@pytest.fixture
def opened() -> Iterator[list[str]]:
    """Paths opened while the fixture is active (via the ``open`` audit event)."""
    seen: list[str] = []
    active = [True]

    def hook(event: str, args: tuple[Any, ...]) -> None:
        if event == "open" and active[0] and isinstance(args[0], str | bytes | FsPath):
            seen.append(str(args[0]))

    # Audit hooks cannot be removed; the flag turns this one off after the test.
    sys.addaudithook(hook)
    yield seen
    active[0] = False


class TestNoIncludes:
    def test_path_like_strings_are_text_and_never_opened(
        self, tmp_path: FsPath, capsys: pytest.CaptureFixture[str], opened: list[str]
    ) -> None:
        """Paths in names, descriptions and entries are never opened; only the two inputs are."""
        secret = tmp_path / "secret.yaml"
        secret.write_text("sla: secret\n", encoding="utf-8")
        model = tmp_path / "model.yaml"
        model.write_text(
            FIG9.replace(
                "description: smallest coincidence example (paper, Fig. 9)",
                f"description: {secret}\ninclude: {secret}",
            ),
            encoding="utf-8",
        )
        mapping = tmp_path / "mapping.yaml"
        mapping.write_text(
            f"sea: {secret}\ndescription: ../secret.yaml\nprocessors:\n  lp1: [A, B]\n  lp2: [C]\n",
            encoding="utf-8",
        )
        main(["check", str(model), str(mapping), "--format", "json"])  # warm the lazy imports
        capsys.readouterr()
        opened.clear()
        code = main(["check", str(model), str(mapping), "--format", "json"])
        doc = json.loads(capsys.readouterr().out)
        # `include:` is not a key of the format: an unknown key, not an instruction.
        assert code == 2
        assert [(d["code"], d["line"]) for d in doc["diagnostics"]] == [("E103", 7)]
        data_files = [p for p in opened if not p.endswith((".py", ".pyc", ".so"))]
        assert str(secret) not in opened
        assert set(data_files) <= {str(model), str(mapping)}
        assert str(model) in data_files

    def test_model_file_naming_a_path_loads_as_plain_text(self) -> None:
        """A description that is a path stays a string of the SLA; the loader opens nothing."""
        sla = load_sla_text(FIG9.replace("(paper, Fig. 9)", "/etc/passwd"), "m.yaml")
        assert sla.description == "smallest coincidence example /etc/passwd"
