"""Every limit a user meets, in one place: the parser and help of ``mvrank``, ``mvrank check`` and the README use these
(here in ``numeric`` so that ``numeric.measured.scene_file`` can read them without importing the console command).

A test compares the README's statements of these limits with the values here.
"""
TABLE_VIEWS = (2, 6)            # mvrank tables --views / --patterns: views per instance
TABLE_DEFAULT_VIEWS = (2, 3, 4)
SPECIAL_INSTANCES = ("m3-corner", "m2-coplanar", "m3-coplanar")   # (60) and (49), selectable with --patterns
JOBS = (1, 64)                  # --jobs
CHECK_MAX_VIEWS = 20            # mvrank check: cameras
CHECK_MAX_FEATURES_PER_VIEW = 50
CHECK_MAX_NUMBER_CHARS = 200    # characters of one number (a JSON number or a string)
CHECK_MAX_EXPONENT = 1000       # |decimal exponent| of one number
CHECK_MAX_FILE_BYTES = 2_000_000
CHECK_MAX_NESTING = 20          # depth of JSON nesting
DPS = (15, 1000)                # mvrank check --dps
SIM_TRIALS = (1, 100_000)       # mvrank simulate --trials
SIM_LEVELS_PX = (0.0, 50.0)     # mvrank simulate --levels
SIM_SEED = (0, 2 ** 32 - 1)     # mvrank simulate --seed
SIM_BA_MAX_ITER = (1, 100_000)  # mvrank simulate --ba-max-iter
BA_MAX_ITER = 50                # its default: Levenberg-Marquardt iterations of bundle adjustment per trial
PRECISION_MAX_K = (1, 300)      # mvrank precision --max-k
MODEL_MAX_BYTES = 4_000_000_000  # mvrank check / reconstruct / benchmark on a COLMAP model: its files together
MODEL_MAX_VIEWS = 10_000        # registered images of a COLMAP model
