# Paper Figs. 12c/13c/15a: the four FCC lanes isolated on their own logical
# processor, COM before MON for both FCCs. Each MON reads the COM output of the
# same step, computed from the same sensor samples it reads itself.
# Expected: every constraint holds (exit code 0).
sea: fcc-in-order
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
    - fcc1_com
    - fcc1_mon
    - fcc2_com
    - fcc2_mon
