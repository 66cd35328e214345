"""The ideal catalogue behind ``mvrank ideals``.

* :mod:`numeric.ideals.arrangements` -- exact camera arrangements (generic, collinear, coplanar centres);
* :mod:`numeric.ideals.catalogue` -- per family, arrangement, view count and multidegree: what the minors of M
  generate, against the ideal of the configuration, certified over a named prime;
* :mod:`numeric.ideals.piece_graph` -- the same pieces as a task graph (a node per multidegree, after the pieces one
  degree below it), its widths and critical path.
"""
