# Paper Figs. 13e/15c: FCCs isolated, MON before COM for both FCCs.
# Coincidence is violated at both MONs (exit code 1).
sea: fcc-reverse-order
processors:
  lp1:
    - elevator
    - engine
    - flight_dynamics
    - h_filter
    - vz_filter
    - va_filter
    - q_filter
    - az_filter
    - flight_mode
    - fcu
    - cables
  lp2:
    - fcc1_mon
    - fcc1_com
    - fcc2_mon
    - fcc2_com
