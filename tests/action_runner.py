"""Runs a composite GitHub Action's steps here, the way a runner does.

Only what ``action.yml`` uses is implemented, and anything else fails loudly:
``${{ }}`` expressions over ``inputs``, ``steps.<id>.outputs``,
``steps.<id>.outcome``, ``github.action_path``, ``runner.temp`` and
``runner.os``, with ``==``, ``!=``, ``!``, ``&&``, ``||``, parentheses and the
status functions; a step's ``if:`` without a status function means
``success() && (...)``, as on GitHub. ``run:`` steps run under
``bash --noprofile --norc -eo pipefail`` (GitHub's ``shell: bash``) with the
``GITHUB_OUTPUT``, ``GITHUB_PATH``, ``GITHUB_ENV`` and ``GITHUB_STEP_SUMMARY``
files; ``uses:`` steps are not run, but recorded with their evaluated inputs.
"""

from __future__ import annotations

import os
import re
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

TEMPLATE = re.compile(r"\$\{\{(.*?)\}\}", re.DOTALL)
TOKEN = re.compile(r"\s*(?:('(?:[^']|'')*')|(==|!=|&&|\|\||[!()])|([A-Za-z_][\w.-]*))")
STATUS = ("always()", "success()", "failure()", "cancelled()")


@dataclass
class Step:
    """What happened to one step."""

    name: str
    outcome: str  # success, failure or skipped
    code: int | None = None
    uses: str | None = None
    inputs: dict[str, str] = field(default_factory=dict)
    stdout: str = ""
    stderr: str = ""


@dataclass
class Result:
    """The action's run: each step, its outputs, and the exit code it gives the job."""

    steps: list[Step]
    outputs: dict[str, str]
    summary: str

    @property
    def code(self) -> int:
        """0 when the job passes, else the exit code of the last failing step."""
        failed = [s.code for s in self.steps if s.outcome == "failure"]
        return int(failed[-1] or 1) if failed else 0

    def step(self, name: str) -> Step:
        return next(s for s in self.steps if s.name == name)

    @property
    def log(self) -> str:
        return "".join(s.stdout + s.stderr for s in self.steps)


class Context:
    """The values expressions read, and their evaluation."""

    def __init__(self, values: dict[str, Any]) -> None:
        self.values = values
        self.failed = False

    def lookup(self, name: str) -> Any:
        value: Any = self.values
        for part in name.split("."):
            if not isinstance(value, dict):
                return None
            value = value.get(part)
        return value

    def evaluate(self, text: str) -> Any:
        stream: list[str] = []
        pos = 0
        while text[pos:].strip():
            m = TOKEN.match(text, pos)
            if m is None:
                msg = f"unsupported expression: {text!r}"
                raise ValueError(msg)
            stream.append(next(g for g in m.groups() if g))
            pos = m.end()
        value, rest = self._or(stream)
        if rest:
            msg = f"unsupported expression: {text!r}"
            raise ValueError(msg)
        return value

    def _or(self, s: list[str]) -> tuple[Any, list[str]]:
        left, s = self._and(s)
        while s[:1] == ["||"]:
            right, s = self._and(s[1:])
            left = left or right
        return left, s

    def _and(self, s: list[str]) -> tuple[Any, list[str]]:
        left, s = self._compare(s)
        while s[:1] == ["&&"]:
            right, s = self._compare(s[1:])
            left = left and right
        return left, s

    def _compare(self, s: list[str]) -> tuple[Any, list[str]]:
        left, s = self._unary(s)
        if s[:1] in (["=="], ["!="]):
            op = s[0]
            right, s = self._unary(s[1:])
            # GitHub compares strings ignoring case; null compares as ''.
            same = str(left or "").lower() == str(right or "").lower()
            return (same if op == "==" else not same), s
        return left, s

    def _unary(self, s: list[str]) -> tuple[Any, list[str]]:
        if s[:1] == ["!"]:
            value, rest = self._unary(s[1:])
            return not value, rest
        if s[:1] == ["("]:
            value, rest = self._or(s[1:])
            if rest[:1] != [")"]:
                raise ValueError("unbalanced parentheses")
            return value, rest[1:]
        head = s[0]
        if head.startswith("'"):
            return head[1:-1].replace("''", "'"), s[1:]
        if s[1:3] == ["(", ")"] and f"{head}()" in STATUS:
            return self._status(head), s[3:]
        if "." not in head:
            msg = f"unsupported name in an expression: {head}"
            raise ValueError(msg)
        return self.lookup(head), s[1:]

    def _status(self, name: str) -> bool:
        return {"always": True, "success": not self.failed, "failure": self.failed}.get(name, False)

    def substitute(self, text: str) -> str:
        """``text`` with every ``${{ expr }}`` replaced by its value ('' for null)."""

        def one(m: re.Match[str]) -> str:
            value = self.evaluate(m.group(1))
            return "" if value is None else str(value)

        return TEMPLATE.sub(one, text)

    def condition(self, text: str | None) -> bool:
        if text is None:
            return not self.failed
        inner = TEMPLATE.fullmatch(text.strip())
        expr = inner.group(1) if inner else text
        if not any(f in expr.replace(" ", "") for f in STATUS):
            expr = f"success() && ({expr})"
        return bool(self.evaluate(expr))


def _read_outputs(path: Path) -> dict[str, str]:
    out: dict[str, str] = {}
    lines = iter(path.read_text(encoding="utf-8").splitlines())
    for line in lines:
        if "<<" in line and "=" not in line.split("<<")[0]:
            key, marker = line.split("<<", 1)
            block = []
            for inner in lines:
                if inner == marker:
                    break
                block.append(inner)
            out[key] = "\n".join(block)
        elif "=" in line:
            key, value = line.split("=", 1)
            out[key] = value
    return out


def run_action(
    action_dir: Path,
    inputs: dict[str, str],
    *,
    workspace: Path,
    temp: Path,
    env: dict[str, str] | None = None,
) -> Result:
    """Run ``action_dir/action.yml`` with ``inputs`` from ``workspace``, as a job step would."""
    action = yaml.safe_load((action_dir / "action.yml").read_text(encoding="utf-8"))
    declared = action.get("inputs", {})
    unknown = set(inputs) - set(declared)
    if unknown:
        msg = f"inputs not declared by the action: {sorted(unknown)}"
        raise ValueError(msg)
    values = {k: inputs.get(k, str(v.get("default", ""))) for k, v in declared.items()}
    missing = [k for k, v in declared.items() if v.get("required") and not values[k]]
    if missing:
        msg = f"required inputs missing: {missing}"
        raise ValueError(msg)
    temp.mkdir(parents=True, exist_ok=True)
    ctx = Context(
        {
            "inputs": values,
            "steps": {},
            "github": {"action_path": str(action_dir), "workspace": str(workspace)},
            "runner": {"temp": str(temp), "os": "Linux"},
        }
    )
    base = dict(os.environ if env is None else env)
    base.update(
        GITHUB_ACTIONS="true",
        GITHUB_ACTION_PATH=str(action_dir),
        GITHUB_WORKSPACE=str(workspace),
        RUNNER_TEMP=str(temp),
        GITHUB_STEP_SUMMARY=str(temp / "step_summary.md"),
    )
    (temp / "step_summary.md").write_text("", encoding="utf-8")
    paths: list[str] = []
    steps: list[Step] = []
    for i, spec in enumerate(action["runs"]["steps"]):
        steps.append(
            _step(i, spec, ctx=ctx, base=base, paths=paths, workspace=workspace, temp=temp)
        )
        if steps[-1].outcome == "failure":
            ctx.failed = True
        if "id" in spec:
            ctx.values["steps"][spec["id"]]["outcome"] = steps[-1].outcome
    outputs = {k: ctx.substitute(str(v["value"])) for k, v in action.get("outputs", {}).items()}
    summary = (temp / "step_summary.md").read_text(encoding="utf-8")
    return Result(steps, outputs, summary)


def _step(
    i: int,
    spec: dict[str, Any],
    *,
    ctx: Context,
    base: dict[str, str],
    paths: list[str],
    workspace: Path,
    temp: Path,
) -> Step:
    name = spec.get("name", f"step {i}")
    if "id" in spec:
        ctx.values["steps"][spec["id"]] = {"outputs": {}, "outcome": "skipped"}
    if not ctx.condition(spec.get("if")):
        return Step(name, "skipped", uses=spec.get("uses"))
    if "uses" in spec:
        with_ = {k: ctx.substitute(str(v)) for k, v in spec.get("with", {}).items()}
        return Step(name, "success", uses=spec["uses"], inputs=with_)
    if spec.get("shell") != "bash":
        msg = f"step {name!r}: only `shell: bash` is run here"
        raise ValueError(msg)
    script = temp / f"step-{i}.sh"
    script.write_text(spec["run"], encoding="utf-8")
    outputs, path_file, env_file = (temp / f"{k}-{i}" for k in ("output", "path", "env"))
    for f in (outputs, path_file, env_file):
        f.write_text("", encoding="utf-8")
    env = dict(base)
    env.update({k: ctx.substitute(str(v)) for k, v in spec.get("env", {}).items()})
    env.update(GITHUB_OUTPUT=str(outputs), GITHUB_PATH=str(path_file), GITHUB_ENV=str(env_file))
    env["PATH"] = os.pathsep.join([*paths, env.get("PATH", "")])
    cwd = workspace / ctx.substitute(str(spec.get("working-directory", ".")))
    done = subprocess.run(
        ["bash", "--noprofile", "--norc", "-eo", "pipefail", str(script)],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    if "id" in spec:
        ctx.values["steps"][spec["id"]]["outputs"] = _read_outputs(outputs)
    paths[:0] = reversed(path_file.read_text(encoding="utf-8").splitlines())
    base.update(_read_outputs(env_file))
    outcome = "success" if done.returncode == 0 else "failure"
    return Step(name, outcome, done.returncode, stdout=done.stdout, stderr=done.stderr)
