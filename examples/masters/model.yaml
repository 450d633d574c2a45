# One SSP configuration, checked under the master that runs it. The file is written for
# libcosim (it has an `osp:FixedStepAlgorithm`): without `--master`, or `master:` here,
# sla-check predicts libcosim. `--master ecos` or `--master fmpy` predicts those instead.
sla: loop
time_unit: ms
structure: SystemStructure.ssd
constraints:
  - name: fresh-measurement
    latency: sensor -> controller
    max: 60
    description: the controller acts on a measurement at most 60 ms old
