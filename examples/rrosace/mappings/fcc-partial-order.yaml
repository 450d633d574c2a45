# Paper Figs. 13d/15b: FCCs isolated; FCC1 runs MON before COM, FCC2 COM
# before MON. FCC1's MON compares the current sensor samples with a COM command
# computed one FCC cycle (20 ms) earlier from older samples: coincidence is
# violated at fcc1_mon only (exit code 1). The paper notes that the simulated
# requirements still pass: FCC2 hides the problem.
sea: fcc-partial-order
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
    - fcc2_com
    - fcc2_mon
