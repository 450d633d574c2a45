# Fig. 9, second partition: A runs before C on C's processor (shared memory,
# no delay) while B is on another processor (one step of delay), so
# C[lt+1] = A[lt+1] - B[lt] = 1: the origins differ by one step (violated).
sea: fig9-partition-2
processors:
  lp1: [A, C]
  lp2: [B]
