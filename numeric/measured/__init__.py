"""Measured data: a user's pixels against the rank conditions.

* :mod:`numeric.measured.dataset`, :mod:`numeric.measured.readers` -- a dataset (cameras, point and line tracks)
  and its readers (VGG layout; COLMAP through :mod:`numeric.measured.colmap_model`, binary or text, every camera
  model, with :mod:`numeric.measured.camera_models` carrying each observation's noise through its undistortion);
* :mod:`numeric.measured.filtered` -- the dataset without what the check rejects, in the input's format;
* :mod:`numeric.measured.noise_model` -- noise per image and segment length (``mvrank check --noise image``);
* :mod:`numeric.measured.mv_rows`, :mod:`numeric.measured.track_scores` -- the rows of M (50) over many tracks
  and the per-track tests (first-order chi^2, gold standard, Sampson);
* :mod:`numeric.measured.track_check` -- ``mvrank check DATASET``: every track decided, the suspect view;
* :mod:`numeric.measured.check_result` -- ``mvrank.check``: the check of a Reconstruction in memory or a folder,
  as typed, frozen records;
* :mod:`numeric.measured.snooping`, :mod:`numeric.measured.residual_mixture`, :mod:`numeric.measured.observation_check`
  -- the test of one observation (the w-test of the linearised rank condition, its Bonferroni bound per track),
  a scale mixture fitted to real residuals, and every observation of a dataset tested under them;
* :mod:`numeric.measured.planting`, :mod:`numeric.measured.anchors` -- bad observations planted in a real COLMAP
  model, and the reprojection filters COLMAP users run (re-fitted; after pycolmap's bundle adjustment), for
  ``tools/bench_verification.py``;
* :mod:`numeric.measured.transfer` -- a feature predicted in a held-out view (the rank condition's transfer);
* :mod:`numeric.measured.mismatch`, :mod:`numeric.measured.benchmark` -- planted mismatches and the
  ``mvrank benchmark`` report;
* :mod:`numeric.measured.scene_file`, :mod:`numeric.measured.scene_rank`, :mod:`numeric.measured.scene_report` --
  ``mvrank check SCENE.json``: a user's scene file read exactly, its rank decided and why, the report;
* :mod:`numeric.measured.image_gold`, :mod:`numeric.measured.agreement` -- maximum-likelihood triangulation through
  the full camera model, and the check's agreement with it (kappa, AUC);
* :mod:`numeric.measured.synthetic_dataset`, :mod:`numeric.measured.synthetic_tracks`,
  :mod:`numeric.measured.synthetic_colmap` -- data with known truth (the last: COLMAP models, distorted cameras).
"""
