"""Motion and structure: Algorithm 1 (Sec. 6), bundle adjustment, the Section 7 experiment, measured sequences.

* :mod:`numeric.motion.algorithm1` -- Algorithm 1, batched over trials seen in every view (and one trial);
* :mod:`numeric.motion.tracks` -- the same Algorithm 1 on measured tracks (views missed, free lines, outliers);
* :mod:`numeric.motion.observations` -- the calibrated measurements per track, the incidences found in them, the
  view graph;
* :mod:`numeric.motion.incremental` -- every view posed from the view graph by resection (bundle adjustment's start
  on models of many views);
* :mod:`numeric.motion.lm` -- the one bundle adjustment: Levenberg-Marquardt with the Schur complement, batched;
* :mod:`numeric.motion.bundle`, :mod:`numeric.motion.tracks_bundle` -- bundle adjustment of the Section 7 scene
  (and its Cramer-Rao bound) and of measured tracks, on that solver;
* :mod:`numeric.motion.cubes`, :mod:`numeric.motion.simulation` -- the scene and the experiment of Sec. 7;
* :mod:`numeric.motion.noise_free` -- noise-free scenes (C37);
* :mod:`numeric.motion.errors` -- the error measures of Sec. 7;
* :mod:`numeric.motion.reconstruct` -- ``mvrank reconstruct``: every method on a measured sequence.
"""
