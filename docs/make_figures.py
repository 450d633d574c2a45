"""Draw every timeline picture of the documentation: ``python docs/make_figures.py``.

Each picture is what ``sla plot`` draws for the command listed with it. The
script writes the PNGs into ``docs/img/`` and, beside them, ``figures.json``:
for each picture, its command, the SHA-256 of the PNG, its size and the text
it draws (title, legends, lane and time labels, box names).
``tests/test_figures.py`` fails when a committed picture no longer matches what this script makes: the drawn text
differs from the manifest, or the PNG is not the one the manifest was written
with. ``--check`` does the same comparison without writing anything.

The pictures that are not timelines come from their own scripts, which this
one runs too (:data:`OTHER_PICTURES`), so that one command remakes every
picture of ``docs/img/``.
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
IMG = ROOT / "docs" / "img"
MANIFEST = IMG / "figures.json"


@dataclass(frozen=True)
class Figure:
    """One picture: its file in ``docs/img/`` and the ``sla plot`` arguments."""

    name: str
    model: str
    mapping: str
    options: dict[str, Any] = field(default_factory=dict)

    @property
    def command(self) -> str:
        parts = ["sla plot", self.model, self.mapping]
        for key, value in self.options.items():
            flag = "--" + key.replace("_", "-")
            if value is True:
                parts.append(flag)
            elif isinstance(value, list):
                parts.extend(f"{flag} {v}" for v in value)
            else:
                parts.append(f"{flag} {value}")
        return " ".join([*parts, "-o", f"docs/img/{self.name}"])


FIGURES = (
    Figure("fig9-partition-2.png", "examples/fig9/model.yaml", "examples/fig9/partition-2.yaml"),
    Figure(
        "rrosace-fcc-reverse-order.png",
        "examples/rrosace/model.yaml",
        "examples/rrosace/mappings/fcc-reverse-order.yaml",
        {"constraint": ["fcc1-mon-h-coincident", "fcc2-mon-h-coincident"]},
    ),
    Figure(
        "rrosace-fcc-reverse-order-all.png",
        "examples/rrosace/model.yaml",
        "examples/rrosace/mappings/fcc-reverse-order.yaml",
    ),
    Figure(
        "rrosace-distributed-fcc1-vz.png",
        "examples/rrosace/model.yaml",
        "examples/rrosace/mappings/distributed.yaml",
        {"constraint": ["fcc1-mon-vz-coincident"], "involved_only": True},
    ),
)


#: Pictures drawn by other scripts (a chain diagram, browser screenshots) -> the script.
OTHER_PICTURES: dict[str, str] = {
    "chain-figures.png": "docs/make_chain_figure.py",
    "report-rrosace.png": "docs/make_report_screenshots.py",
    "report-rrosace-violation.png": "docs/make_report_screenshots.py",
    "report-fig9.png": "docs/make_report_screenshots.py",
}


def draw(fig_spec: Figure) -> Any:
    """The matplotlib figure of ``fig_spec``, as ``sla plot`` draws it."""
    import sla_sea  # noqa: PLC0415 - after sys.path is set up

    sla = sla_sea.load_sla(ROOT / fig_spec.model)
    sea = sla_sea.load_sea(ROOT / fig_spec.mapping, sla)
    options = dict(fig_spec.options)
    if "constraint" in options:
        options["constraints"] = options.pop("constraint")
    report = sla_sea.check(sla, sea)
    return sla_sea.plot_timeline(sla_sea.Timeline(sla, sea, report=report), **options)


def drawn_text(fig: Any) -> dict[str, Any]:
    """The text a figure draws, and its size: what a reader sees, independent of the renderer.

    Lanes and time labels are listed per panel; the legend lines are each panel's,
    then the shared legend's.
    """
    legends = [ax.get_legend() for ax in fig.axes] + list(fig.legends)
    return {
        "title": next(t.get_text() for t in fig.texts if t.get_gid() == "title"),
        "size_px": [round(fig.get_figwidth() * fig.dpi), round(fig.get_figheight() * fig.dpi)],
        "legend": [t.get_text() for lg in legends if lg is not None for t in lg.get_texts()],
        "lanes": [[t.get_text() for t in ax.get_yticklabels()] for ax in fig.axes],
        "time": [[t.get_text() for t in ax.get_xticklabels()] for ax in fig.axes],
        "xlabel": fig.axes[-1].get_xlabel(),
        "boxes": sorted(t.get_text() for ax in fig.axes for t in ax.texts),
    }


def manifest_entry(fig_spec: Figure) -> tuple[dict[str, Any], bytes]:
    from sla_sea.pictures.plot import figure_bytes  # noqa: PLC0415

    fig = draw(fig_spec)
    png = figure_bytes(fig, "png")
    entry = {
        "command": fig_spec.command,
        "sha256": hashlib.sha256(png).hexdigest(),
        **drawn_text(fig),
    }
    return entry, png


def main(argv: list[str]) -> int:
    sys.path.insert(0, str(ROOT / "src"))
    if argv == ["--check"]:
        stored = json.loads(MANIFEST.read_text(encoding="utf-8"))
        stale = [
            f.name
            for f in FIGURES
            if {k: v for k, v in stored.get(f.name, {}).items() if k not in ("sha256",)}
            != {"command": f.command, **drawn_text(draw(f))}
        ]
        for name in stale:
            sys.stdout.write(f"stale: docs/img/{name}\n")
        return 1 if stale else 0
    manifest: dict[str, Any] = {}
    for f in FIGURES:
        entry, png = manifest_entry(f)
        (IMG / f.name).write_bytes(png)
        manifest[f.name] = entry
        sys.stdout.write(f"wrote docs/img/{f.name}: {f.command}\n")
    MANIFEST.write_text(json.dumps(manifest, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    for script in sorted(set(OTHER_PICTURES.values())):
        subprocess.run([sys.executable, str(ROOT / script)], check=True, cwd=ROOT)
        sys.stdout.write(f"ran {script}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
