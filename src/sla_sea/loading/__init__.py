"""The loader's internals, one job per module, behind the façade :mod:`sla_sea.loader`.

Reading a file (``files``), reporting its problems (``reporter``), typed field
access (``fields``), dataflow and path strings (``paths``), and the two file
formats (``sla_file``, ``sea_file``). Import the public API from
:mod:`sla_sea.loader`; these modules may change. The allocation options file
(``allocation_file``) is read here too, but is not in the façade: its options
belong to the allocator, which ``sla-check`` never imports.
"""
