# pre-commit hook for repositories of simulation configurations.
# Usage (in the consuming repository's .pre-commit-config.yaml):
#
#   - repo: https://github.com/sla-sea/sla_sea
#     rev: v0.1.0
#     hooks:
#       - id: sla-check
#         args: [model.yaml, mappings/centralized.yaml, mappings/distributed.yaml]
#
# The hook checks the files named in `args`, not the staged files: a change to
# either the model or a mapping can break any (model, mapping) pair.
- id: sla-check
  name: sla-check (SLA/SEA latency and coincidence constraints)
  description: check that each mapping keeps every constraint of the model
  entry: sla-check
  language: python
  pass_filenames: false
  files: \.(ya?ml)$
  require_serial: true
