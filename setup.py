"""Build step: the wheel carries the repository's ``examples/`` as package data.

The repository keeps one copy of the examples, ``examples/`` at its root, where
the README and the docs use them. Building a wheel copies the files selected by
``example_files`` into the package as ``sla_sea/examples/``, where ``sla example``
reads them through ``importlib.resources``. The sdist carries ``examples/``
(``MANIFEST.in``), so a wheel built from it gets the same files. An editable
install gets no copy: its examples are the repository's folder.
"""

from __future__ import annotations

from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
EXAMPLES = ROOT / "examples"
#: What an example is made of; anything else there (built FMUs, traces) is the user's.
SUFFIXES = {".yaml", ".py", ".xml", ".ssd", ".md", ".ipynb"}
#: Folders that running the examples creates (FMUs built beside a configuration).
SKIPPED = {"__pycache__", ".ipynb_checkpoints", "fmus", "build"}


def example_files() -> list[Path]:
    """The example files the wheel carries, relative to ``examples/``."""
    return sorted(
        p.relative_to(EXAMPLES)
        for p in EXAMPLES.rglob("*")
        if p.is_file()
        and p.suffix in SUFFIXES
        and not SKIPPED.intersection(p.relative_to(EXAMPLES).parts)
    )


class BuildPyWithExamples(build_py):
    """``build_py``, then the examples into ``sla_sea/examples/`` of the build."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        target = Path(self.build_lib) / "sla_sea" / "examples"
        for rel in example_files():
            dest = target / rel
            self.mkpath(str(dest.parent))
            self.copy_file(str(EXAMPLES / rel), str(dest))


if __name__ == "__main__":  # setuptools' build backend runs this file as __main__
    setup(cmdclass={"build_py": BuildPyWithExamples})
