"""What ``sla-check`` on R-ROSACE loads, and what its start-up costs.

Usage: ``python benchmarks/bench_startup.py [--runs 15]``.

Runs ``python -X importtime -m sla_sea check`` on the five R-ROSACE mappings as
a process, ``--runs`` times, and prints: the number of ``sla_sea`` modules and
of other modules it imports, the third-party packages among them, the median
import time of the ``sla_sea`` modules (the sum of their own times, as ``-X
importtime`` reports them) and the median wall time of the whole run. The
checker path must stay light: the third-party list is expected to be ``yaml``
alone, plus whatever ``site`` loads for the environment (``.pth`` hooks,
``sitecustomize``), which every Python process pays.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "rrosace"


def one_run() -> tuple[float, dict[str, int]]:
    """Wall seconds, and each imported module's own import time (us)."""
    argv = [sys.executable, "-X", "importtime", "-m", "sla_sea", "check"]
    argv += [str(EXAMPLE / "model.yaml"), *map(str, sorted((EXAMPLE / "mappings").glob("*.yaml")))]
    start = time.perf_counter()
    proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    modules: dict[str, int] = {}
    for line in proc.stderr.splitlines():
        if line.startswith("import time:") and "|" in line and "cumulative" not in line:
            own, _, name = line.split("|")
            modules[name.strip()] = int(own.removeprefix("import time:"))
    return wall, modules


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=15)
    args = parser.parse_args()
    walls, imports = [], []
    modules: dict[str, int] = {}
    for _ in range(args.runs):
        wall, modules = one_run()
        walls.append(wall)
        imports.append(sum(t for m, t in modules.items() if m.split(".")[0] == "sla_sea") / 1e6)
    own = sorted(m for m in modules if m.split(".")[0] == "sla_sea")
    tops = {m.split(".")[0] for m in modules}
    third = sorted(t for t in tops - set(sys.stdlib_module_names) - {"sla_sea"} if t[0] != "_")
    print(f"sla_sea modules imported: {len(own)}")
    print(f"other modules imported:   {len(modules) - len(own)}")
    print(f"third-party packages:     {', '.join(third) or '-'}")
    median = statistics.median(imports) * 1000
    print(f"import of the sla_sea modules (median of {args.runs}): {median:.1f} ms")
    print(f"sla-check wall time (median of {args.runs}): {statistics.median(walls) * 1000:.0f} ms")


if __name__ == "__main__":
    main()
