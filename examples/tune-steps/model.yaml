# The fresh-data requirements of c, on the configuration libcosim runs.
sla: tune-steps
time_unit: ms
structure: OspSystemStructure.xml
constraints:
  - {name: p-fresh, latency: p.t -> c.in1, max: 40}
  - {name: q-fresh, latency: q.t -> c.in2, max: 40}
# The step sizes `sla allocate --tune-steps` may choose, in ms.
tune:
  p: {min: 10, max: 20}
  q: {min: 10, max: 30}
  c: {min: 20, max: 60}
