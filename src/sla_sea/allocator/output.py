"""The mapping file the allocator writes (the ``mapping.yaml`` contract)."""

from __future__ import annotations

import re

from sla_sea.model import Sea

_PLAIN = re.compile(r"^[A-Za-z_][A-Za-z0-9_.\-]*$")
_RESERVED = {"true", "false", "yes", "no", "on", "off", "null", "y", "n", "~"}


def _scalar(name: str) -> str:
    # Quote what YAML would read as something else than the name (booleans, numbers).
    if _PLAIN.match(name) and name.lower() not in _RESERVED:
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def render_mapping(sea: Sea, header: tuple[str, ...] = ()) -> str:
    """``sea`` as ``mapping.yaml`` text; ``timestep`` only where it was given or chosen."""
    lines = [f"# {h}" if h else "#" for h in header]
    lines.append(f"sea: {_scalar(sea.name)}")
    if sea.exchange != "every-step":
        lines.append(f"exchange: {sea.exchange}")
    lines.append("processors:")
    for p in sea.processors:
        order = ", ".join(_scalar(m) for m in p.order)
        if p.phase:
            lines.append(
                f"  {_scalar(p.name)}: {{order: [{order}], timestep: {p.timestep}, "
                f"phase: {p.phase}}}"
            )
        elif p.timestep_given:
            lines.append(f"  {_scalar(p.name)}: {{order: [{order}], timestep: {p.timestep}}}")
        else:
            lines.append(f"  {_scalar(p.name)}: [{order}]")
    return "\n".join(lines) + "\n"
