"""sla_sea: check, before running it, that a distributed co-simulation is faithful.

Public API::

    sla = sla_sea.load_sla("model.yaml")
    sea = sla_sea.load_sea("mapping.yaml", sla)
    report = sla_sea.check(sla, sea)        # every constraint, with explanations
    ages = sla_sea.chain_metrics(sla, sea, path)   # data ages, reaction times
    timeline = sla_sea.predict(sla, sea)    # the predicted execution
    result = sla_sea.allocate(sla, processors=3)   # needs cvxpy (imported on demand)
    run = sla_sea.simulate(sla, sea, impls)        # the executor
    page = sla_sea.report_html(report)      # the HTML report (fragment=True in a notebook)
    fig = sla_sea.plot_timeline(timeline)   # the picture (needs matplotlib)

Every name is imported on first use, so ``import sla_sea`` costs nothing and
heavy dependencies (cvxpy, matplotlib, mosaik) are imported only by the
functions that need them.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

if TYPE_CHECKING:
    from sla_sea.allocator import allocate
    from sla_sea.analysis.chains import ChainMetrics, JobChain, chain_metrics
    from sla_sea.analysis.checker import CheckOptions, check, is_valid, iter_diagnostics
    from sla_sea.analysis.report import Report
    from sla_sea.diagnostics import Diagnostic, LoadError, Severity
    from sla_sea.engines.inprocess import simulate
    from sla_sea.loader import load_sea, load_sea_text, load_sla, load_sla_text
    from sla_sea.model import (
        CoincidenceConstraint,
        Dataflow,
        LatencyConstraint,
        Model,
        Path,
        Processor,
        Sea,
        Sla,
    )
    from sla_sea.pictures.plot import PlotError, plot_timeline
    from sla_sea.pictures.timeline import Timeline, predict
    from sla_sea.render.html import report_html

#: Where each public name lives. Every name is imported on first use (PEP 562):
#: importing any submodule runs this file, so eager imports here would make
#: ``sla-check`` load the timeline, and the allocator entry would pull in cvxpy,
#: which checking must not pay for.
_HOMES: dict[str, str] = {
    "ChainMetrics": "sla_sea.analysis.chains",
    "JobChain": "sla_sea.analysis.chains",
    "chain_metrics": "sla_sea.analysis.chains",
    "CheckOptions": "sla_sea.analysis.checker",
    "check": "sla_sea.analysis.checker",
    "is_valid": "sla_sea.analysis.checker",
    "iter_diagnostics": "sla_sea.analysis.checker",
    "Diagnostic": "sla_sea.diagnostics",
    "LoadError": "sla_sea.diagnostics",
    "Severity": "sla_sea.diagnostics",
    "load_sea": "sla_sea.loader",
    "load_sea_text": "sla_sea.loader",
    "load_sla": "sla_sea.loader",
    "load_sla_text": "sla_sea.loader",
    "CoincidenceConstraint": "sla_sea.model",
    "Dataflow": "sla_sea.model",
    "LatencyConstraint": "sla_sea.model",
    "Model": "sla_sea.model",
    "Path": "sla_sea.model",
    "Processor": "sla_sea.model",
    "Sea": "sla_sea.model",
    "Sla": "sla_sea.model",
    "Report": "sla_sea.analysis.report",
    "Timeline": "sla_sea.pictures.timeline",
    "predict": "sla_sea.pictures.timeline",
    "allocate": "sla_sea.allocator",
    "tune_steps": "sla_sea.allocator.tune",
    "simulate": "sla_sea.engines.inprocess",
    "report_html": "sla_sea.render.html",
    "plot_timeline": "sla_sea.pictures.plot",
    "PlotError": "sla_sea.pictures.plot",
}

__all__ = [
    "ChainMetrics",
    "CheckOptions",
    "CoincidenceConstraint",
    "Dataflow",
    "Diagnostic",
    "JobChain",
    "LatencyConstraint",
    "LoadError",
    "Model",
    "Path",
    "PlotError",
    "Processor",
    "Report",
    "Sea",
    "Severity",
    "Sla",
    "Timeline",
    "__version__",
    "allocate",
    "chain_metrics",
    "check",
    "is_valid",
    "iter_diagnostics",
    "load_sea",
    "load_sea_text",
    "load_sla",
    "load_sla_text",
    "plot_timeline",
    "predict",
    "report_html",
    "simulate",
    "tune_steps",
]


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        msg = f"module 'sla_sea' has no attribute {name!r}"
        raise AttributeError(msg)
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
