"""The example notebook runs from top to bottom and shows the violation and its picture."""

from __future__ import annotations

from pathlib import Path as FsPath

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
pytest.importorskip("matplotlib")

NOTEBOOK = FsPath(__file__).resolve().parent.parent / "examples" / "rrosace" / "walkthrough.ipynb"


class TestWalkthrough:
    def test_committed_without_outputs(self) -> None:
        """The committed notebook has no outputs and no execution counts."""
        nb = nbformat.read(NOTEBOOK, as_version=4)
        code = [c for c in nb.cells if c.cell_type == "code"]
        assert code and all(not c.outputs and c.execution_count is None for c in code)

    def test_executes_and_shows_violation_and_picture(self) -> None:
        """Executed with the python3 kernel, it prints the violations and displays a PNG."""
        nb = nbformat.read(NOTEBOOK, as_version=4)
        client = nbclient.NotebookClient(
            nb,
            kernel_name="python3",
            timeout=120,
            resources={"metadata": {"path": str(NOTEBOOK.parent)}},
        )
        client.execute()
        outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
        text = "".join(o.get("text", "") for o in outputs)
        html = "".join(o.get("data", {}).get("text/html", "") for o in outputs)
        assert "fcc1-mon-h-coincident        VIOLATED" in text
        assert "r-rosace on fcc-reverse-order" in html and "violated" in html
        assert any("image/png" in o.get("data", {}) for o in outputs)
