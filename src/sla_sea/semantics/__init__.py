"""The semantic kernel: what the SLA/SEA semantics says, written once.

- :mod:`.readrule`: which producer instance a consumer instance reads;
- :mod:`.valuetime`: a read's age in value time (FMU outputs are the state at
  the end of their step), and the reads that come from the consumer's future;
- :mod:`.clock`: hyperperiod, base step, the instants of a window;
- :mod:`.chain`: a path's composition of reads, its warm-up and window, and
  the one scan of a window that every analysis runs.

A change to the semantics touches one of these files. The engines
(:mod:`sla_sea.engines`) implement the same rules operationally, without
importing anything from here, so that the property tests compare the two.
"""
