# What libcosim executes (as `sla import --mapping-out` writes it).
sea: libcosim
exchange: common-steps
processors:
  p: {order: [p], timestep: 20}
  q: {order: [q], timestep: 30}
  c: {order: [c], timestep: 50}
