# Fig. 9, first partition: A and B on one processor, C on another. Both paths
# cross a processor boundary and are delayed by one step each, so C reads
# values of the same instant: C[lt+1] = A[lt] - B[lt] = 0 (coincidence holds).
sea: fig9-partition-1
processors:
  lp1: [A, B]
  lp2: [C]
