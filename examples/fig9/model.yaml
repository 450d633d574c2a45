# The paper's Fig. 9 (Deschamps et al., "Coincidence Problem in CPS Simulations"):
# A and B each publish their logical time; C subtracts them. C's output is 0
# exactly when the two values it reads originate from the same logical instant.
sla: fig9
time_unit: ms
description: smallest coincidence example (paper, Fig. 9)

models:
  A: {period: 10, outputs: [t]}
  B: {period: 10, outputs: [t]}
  C: {period: 10, inputs: [a, b], outputs: [diff]}

dataflows:
  - A.t -> C.a
  - B.t -> C.b

constraints:
  # The data C combines must come from the same instant of A and of B.
  - name: c-coincident
    coincidence: C
    paths: [A -> C, B -> C]
  # A's value may be at most one period old when C reads it.
  - name: age
    latency: A -> C
    max: 10
