"""The floor every room stands on: nothing here imports another room.

* :mod:`numeric.base.paths` -- where the committed data and documents are;
* :mod:`numeric.base.limits` -- every limit a user meets (the parsers, the help and the README use these);
* :mod:`numeric.base.strict_json` -- JSON without NaN or Infinity;
* :mod:`numeric.base.linalg` -- batched cross-product matrices;
* :mod:`numeric.base.staging` -- the temporary files and directories being written, which an interrupt removes;
* :mod:`numeric.base.collector` -- the cyclic garbage collector paused while many acyclic records are built.
"""
