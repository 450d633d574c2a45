"""Hostile configurations: how long each takes to be refused, and its peak memory.

Usage: ``python benchmarks/bench_hostile.py [--simulators 1000000] [--timeout 600]``.

Writes each hostile file of the FMI page's list into a temporary folder and runs,
as child processes, ``sla import FILE -o model.yaml`` and ``sla-check`` on a model
file that names it in ``structure:``. Prints, per case and route, the exit code, the
wall and CPU seconds and the child's peak resident memory (``ru_maxrss``), and the
first error line. Cases: a file of a million ``<Simulator>`` elements (42 MB, under
the 64 MiB byte limit, refused by the element limit), ``BaseStepSize`` ``1e-99999999``,
``stepSize`` ``1e999999999``, a 100,000-digit ``stepSize``, a step below 1 ns, and
``-o`` equal to ``--mapping-out``. Every one should exit 2 in seconds, far below 1 GiB.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_NS = 'xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure"'


def _osp(base: str, step: str) -> str:
    return (
        f'<?xml version="1.0"?>\n<OspSystemStructure {_NS}>\n'
        f"<BaseStepSize>{base}</BaseStepSize>\n"
        f'<Simulators><Simulator name="A" source="a.fmu" stepSize="{step}"/></Simulators>\n'
        "</OspSystemStructure>\n"
    )


def write_cases(folder: Path, simulators: int) -> dict[str, Path]:
    """The hostile files, by case name."""
    cases: dict[str, Path] = {}
    big = folder / "million.xml"
    with big.open("w") as out:
        out.write(f'<?xml version="1.0"?>\n<OspSystemStructure {_NS}>\n')
        out.write("<BaseStepSize>0.01</BaseStepSize>\n<Simulators>\n")
        out.writelines(f'<Simulator name="s{i}" stepSize="0.01"/>\n' for i in range(simulators))
        out.write("</Simulators>\n</OspSystemStructure>\n")
    cases[f"{simulators} <Simulator> elements"] = big
    texts = {
        "BaseStepSize 1e-99999999": _osp("1e-99999999", "0.01"),
        "stepSize 1e999999999": _osp("0.01", "1e999999999"),
        "stepSize of 100,000 digits": _osp("0.01", "0." + "1" * 100_000),
        "BaseStepSize 1e-10 (below 1 ns)": _osp("1e-10", "0.01"),
    }
    for i, (name, text) in enumerate(texts.items()):
        path = folder / f"case{i}.xml"
        path.write_text(text)
        cases[name] = path
    return cases


def run(argv: list[str], timeout: float) -> tuple[int, float, float, float, str]:
    """Exit code, wall s, CPU s, peak RSS MiB of the child, and its first error line.

    ``os.wait4`` gives the resources of that one child (``RUSAGE_CHILDREN`` would give
    the largest of all children so far).
    """
    with tempfile.TemporaryFile("w+") as out:
        start = time.perf_counter()
        child = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, text=True)
        while True:
            pid, status, usage = os.wait4(child.pid, os.WNOHANG)
            if pid:
                break
            if time.perf_counter() - start > timeout:
                child.kill()
            time.sleep(0.02)
        wall = time.perf_counter() - start
        child.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        text = out.read()
    first = next((ln for ln in text.splitlines() if ln.startswith("error")), "")
    rss = usage.ru_maxrss / 1024
    return child.returncode, wall, usage.ru_utime + usage.ru_stime, rss, first[:110]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--simulators", type=int, default=1_000_000)
    parser.add_argument("--timeout", type=float, default=600)
    args = parser.parse_args()
    bindir = Path(sys.executable).parent
    sla = str(bindir / "sla") if (bindir / "sla").exists() else "sla"
    check = str(bindir / "sla-check") if (bindir / "sla-check").exists() else "sla-check"
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        cases = write_cases(folder, args.simulators)
        size = os.path.getsize(next(iter(cases.values()))) / 1e6
        print(f"hostile inputs (the element file is {size:.0f} MB); one child process each")
        head = f"{'case':36} {'route':10} {'exit':>4} {'wall s':>7} {'cpu s':>6} {'MiB':>6}"
        print(f"{head}  message")
        (folder / "mapping.yaml").write_text("sea: s\nprocessors: {lp1: [A]}\n")
        for name, path in cases.items():
            model = folder / f"{path.stem}.yaml"
            model.write_text(f"sla: x\nstructure: {path.name}\n")
            routes = {
                "import": [sla, "import", str(path), "-o", str(folder / "out.yaml")],
                "structure": [check, str(model), str(folder / "mapping.yaml")],
            }
            for route, argv in routes.items():
                code, wall, cpu, rss, first = run(argv, args.timeout)
                print(f"{name:36} {route:10} {code:>4} {wall:7.2f} {cpu:6.2f} {rss:6.0f}  {first}")
        same = folder / "same.yaml"
        code, wall, cpu, rss, _ = run(
            [sla, "import", str(cases["BaseStepSize 1e-10 (below 1 ns)"]), "-o", str(same),
             "--mapping-out", str(same)],
            args.timeout,
        )  # fmt: skip
        print(f"{'-o equal to --mapping-out':36} {'import':10} {code:>4} {wall:7.2f} {cpu:6.2f}")


if __name__ == "__main__":
    main()
