"""The state every section of the model-file reader shares (see ``sla_file``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from sla_sea.loading.endpoints import (
    Graph,
    ModelInfo,
)
from sla_sea.loading.fields import Reader
from sla_sea.loading.files import LoadLimits
from sla_sea.loading.reporter import Reporter
from sla_sea.loading.yamlnodes import YNode, YScalar
from sla_sea.model import (
    Dataflow,
    Model,
)

if TYPE_CHECKING:
    # A model file without `structure:` loads no importer.
    from sla_sea.importers.structure import Structure
    from sla_sea.masters.plan import MasterChoice, Plan


@dataclass(slots=True)
class Imported:
    """The models a configuration gave, while the model file adds to them."""

    structure: Structure
    models: dict[str, Model] = field(default_factory=dict)
    names: set[str] = field(default_factory=set)
    #: What the configuration's master executes, if a master applies.
    plan: Plan | None = None
    #: The configuration as its file writes it, before the master's periods (``tune:``
    #: reads where each step is written).
    written: Structure | None = None


class SlaReader(Reader):
    """What the model file's sections read into: models, the graph, dataflows."""

    def __init__(
        self,
        report: Reporter,
        file: str,
        limits: LoadLimits = LoadLimits(),
        master: MasterChoice | None = None,
    ) -> None:
        super().__init__(report, None)
        self.file = file
        self.limits = limits
        #: ``sla-check --master``: the master (and base step) that overrides the file's.
        self.master = master
        #: Models and dataflows from the `structure:` configuration, if any.
        self.imported: Imported | None = None
        #: Texts of the configuration files read, for snippets.
        self.sources: dict[str, str] = {}
        self.infos: dict[str, ModelInfo] = {}
        self.models: list[Model] = []
        #: Models the file says step as FMUs (`fmu: true`): reads from them have a value time.
        self.fmu_models: set[str] = set()
        self.graph = Graph(self.infos)
        self.dataflows: list[Dataflow] = []
        self.fed: dict[tuple[str, str], Dataflow] = {}

    def name(self, node: YNode, what: str) -> str | None:
        # Names from a configuration are spelt as it spells them (dots, brackets...).
        if (
            self.imported is not None
            and isinstance(node, YScalar)
            and node.tag == "str"
            and node.text in self.imported.names
        ):
            return node.text
        return super().name(node, what)
