# %% [markdown]
# # 10. Real measurements: matching and transfer (Remark 2, Section 5)
#
# The paper: "the rank condition on M gives a very effective criterion to tell whether or not a set of (mixed)
# features indeed corresponds one to another. If the features are miss-matched ... the rank condition will be
# violated" (Remark 2), and the rank conditions "allow us to *transfer* multiple features to a new view"
# (Section 5). Every other notebook works on scenes the suite drew itself. Here the features are real: Harris
# corners and line segments detected in photographs of the VGG Multiview Dataset's *model house* (its views and
# tracks are printed below; `data/vgg/README.md`), with the cameras of its own reconstruction.
#
# With real pixels every `M` has full rank: the question is whether its smallest singular values are what the
# pixel noise explains. Notation: a track is one 3-D feature's images in the `k` views that see it; `M` is its
# multiple-view matrix in calibrated coordinates (`x = K^-1 [u, v, 1]`, `l = K^T (e0~ x e1~)` for a segment with
# end points `e0, e1`), with the first view of the track as the reference (`Pi_1 = [I, 0]`, eq. (15)).

# %%
import numpy as np
import matplotlib.pyplot as plt
from numeric.base.paths import VGG, DOCS
from numeric.measured.readers import read_dataset
from numeric.measured.track_check import check_dataset, groups, statistic
from numeric.measured.track_scores import gold_points

ds = read_dataset(VGG / "model-house")
print(ds.summary())
print("cameras:", ds.m, "| view 0: K =", np.round(ds.cameras[0].K, 1).tolist())
print("notes:", "; ".join(ds.notes))
assert ds.m == 10 and len(ds.point_tracks) == 672 and len(ds.line_tracks) == 30

# %% [markdown]
# ## The statistic: a noise-normalised smallest singular value
#
# For a point, `rank M_p <= 1` (Lemma 1). With `M = U S V^T`, the residual `E = U_o^T M V_o` (the trailing
# singular values, `U_o, V_o` the singular vectors beyond the rank) is, to first order, linear in the pixel noise:
# `dE = U_o^T dM V_o`. Dividing it by its own covariance gives
#
#     chi^2 = vec(E)^T (J_E J_E^T)^+ vec(E),   J_E = d vec(E) / d(pixels),
#
# which under Gaussian noise of `sigma` px is `sigma^2` times a chi-square with `D = 2k - 3` degrees of freedom
# (`2k - 4` for a line): exactly the degrees of freedom of maximum-likelihood triangulation, whose reprojection
# error it approximates to first order. The score of a track is `sqrt(chi^2 / D)`: an RMS residual in pixels.
# On the real tracks the two agree:

# %%
g = next(g for g in groups(ds, "point") if g.k == 5)
c, dof = statistic("point", g.meas, g.V)
gold, _ = gold_points(g.meas, g.V)
ratio = c / gold
print(f"{len(c)} tracks in 5 views, D = {dof}: rank statistic / maximum likelihood: median {np.median(ratio):.5f}, "
      f"1st-99th percentile {np.percentile(ratio, 1):.4f} .. {np.percentile(ratio, 99):.4f}")
assert dof == 7 and abs(np.median(ratio) - 1) < 1e-3

# %% [markdown]
# ## Checking the whole sequence
#
# `mvrank check data/vgg/model-house` does this for every track; the noise level is estimated per kind as
# `median(chi^2 / F_D^-1(1/2))` (each normalised statistic has median `sigma^2` under the model, so a minority of
# mismatches does not move it), and a track is flagged when its chi-square test at the false-alarm rate rejects. The flagged tracks
# are marked on the first view's features:

# %%
res = check_dataset(ds)
s = res["summary"]
print(f"points: {s['points']['flagged']} of {s['points']['tested']} flagged, sigma {s['points']['sigma_px']:.3f} px; "
      f"lines: {s['lines']['flagged']} of {s['lines']['tested']} flagged, sigma {s['lines']['sigma_px']:.3f} px")
view = 0
flag_pt = {t["row"] for t in res["tracks"] if t["kind"] == "point" and not t["consistent"]}
flag_ln = {t["row"] for t in res["tracks"] if t["kind"] == "line" and not t["consistent"]}
fig, ax = plt.subplots(figsize=(11, 6.5))
seg = ds.segments[view]
for r, row in enumerate(ds.line_tracks):
    if row[view] >= 0:
        a = seg[row[view]]
        ax.plot(a[[0, 2]], a[[1, 3]], color="tab:red" if r in flag_ln else "tab:blue", lw=2.2 if r in flag_ln else 1.2)
ok = [ds.corners[view][row[view]] for r, row in enumerate(ds.point_tracks) if row[view] >= 0 and r not in flag_pt]
bad = [ds.corners[view][row[view]] for r, row in enumerate(ds.point_tracks) if row[view] >= 0 and r in flag_pt]
ax.plot(*np.array(ok).T, ".", color="tab:blue", ms=4, label=f"consistent point tracks ({len(ok)})")
ax.plot(*np.array(bad).T, "x", color="tab:red", ms=6, mew=1.5, label=f"flagged point tracks ({len(bad)})")
ax.plot([], [], color="tab:blue", lw=1.2, label="consistent line tracks")
ax.plot([], [], color="tab:red", lw=2.2, label="flagged line tracks")
ax.set_aspect("equal")
ax.invert_yaxis()
ax.set_xlabel("x (px)")
ax.set_ylabel("y (px)")
ax.set_title(f"model house, view {view}: tracks seen in this view, flagged at 1 % (estimated sigma)", fontsize=10)
ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=9)
plt.tight_layout()
plt.show()
assert s["points"]["tested"] == 672 and 0 < s["points"]["flagged"] < 672

# %% [markdown]
# About a sixth of the house's tracks are flagged at the nominal rate (`--false-alarm`, default printed above). That is the data, not the statistic: the
# gold standard flags the same tracks (above, the two statistics agree), and real localisation errors are
# heavier-tailed than one Gaussian, with the normalised residual growing with the length of the track (the
# cameras carry error too). The false-alarm rate is the model's; the *ranking* of tracks by their statistic is
# what tells mismatches from correct tracks, and the benchmark measures that.
#
# ## Planted mismatches: score histograms and ROC curves
#
# `mvrank benchmark` plants wrong correspondences into a share of the tracks seen in at least three views, over
# seeded replicates (the protocol heads `docs/realdata/benchmark.md`): one view's feature is replaced by a random one
# of the same image, the nearest other one a few pixels away, or,
# for points, the corner nearest the epipolar line of another view of the track. Here the house's *nearest* point
# mismatches (a few pixels: the hardest for a local test) and its *epipolar* ones (invisible to one pair of views):

# %%
from numeric.measured.mismatch import roc, run_kind

near = run_kind(ds, 2, "point", "nearest", 2004, 0.2, 5, keep_scores=True)
epi = run_kind(ds, 2, "point", "epipolar", 2004, 0.2, 5, keep_scores=True)
fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
neg, pos = near["_scores"]["rank"]
bins = np.linspace(0, 40, 41)
axes[0].hist(np.clip(neg, 0, 40), bins=bins, alpha=0.6, density=True, label=f"correct tracks ({len(neg)})")
axes[0].hist(np.clip(pos, 0, 40), bins=bins, alpha=0.6, density=True, label=f"planted, nearest ({len(pos)})")
axes[0].set_yscale("log")
axes[0].set_xlabel("-ln p (natural log) of the rank statistic's p-value, clipped at 40")
axes[0].set_ylabel("density")
axes[0].legend(fontsize=8)
axes[0].set_title("model house, points", fontsize=10)
names = {"rank": "rank (noise-normalised)", "gold": "maximum likelihood", "naive": "naive sigma_2/sigma_1",
         "sampson": "pairwise epipolar (Sampson)"}
for ax, row, title in ((axes[1], near, "nearest mismatch (>= 3 px)"), (axes[2], epi, "epipolar mismatch")):
    for m, style in (("gold", "-"), ("rank", "--"), ("naive", "-."), ("sampson", ":")):
        fa, det = roc(*row["_scores"][m])
        ax.plot(fa, det, style, lw=1.6, label=f"{names[m]}, AUC {row['methods'][m]['auc']:.4f}")
    ax.set_xscale("log")
    ax.set_xlim(1e-3, 1)
    ax.set_ylim(0, 1.01)
    ax.axvline(0.01, color="grey", lw=0.8)
    ax.set_xlabel("false-alarm rate (log)")
    ax.set_ylabel("detection rate")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="lower right")
plt.tight_layout()
plt.show()
for row, name in ((near, "nearest"), (epi, "epipolar")):
    print(f"{name}: " + ", ".join(f"{m} AUC {row['methods'][m]['auc']:.4f}" for m in ("rank", "gold", "naive", "sampson")))

# %% [markdown]
# The rank statistic's curve lies on the maximum-likelihood one; the pairwise epipolar test misses the epipolar
# mismatches (each was chosen to satisfy one pair's constraint), which is the paper's point about a global
# condition over all views against cascaded pairwise ones. The unnormalised `sigma_2 / sigma_1` of `M` does
# less well over the whole curve (AUC): rows of views at different distances carry different scales, and nothing
# says what size is noise. At the smallest false-alarm rates the order turns: there the "correct" tracks
# with the highest scores are the house's own gross errors (the worst tracks listed above), which the
# noise-normalised tests put above a planted shift of a few pixels and the naive one does not.
# The committed table for the three sequences is `docs/realdata/benchmark.md`; the same rows are computed here:

# %%
import json

committed = json.loads((DOCS / "realdata" / "benchmark.json").read_text())
for live, name in ((near, "nearest"), (epi, "epipolar")):
    row = next(r for r in committed["mismatch"] if r["dataset"] == "model-house" and r["kind"] == "point"
               and r["mismatch"] == name)
    assert all(row["methods"][m]["auc"] == live["methods"][m]["auc"] for m in row["methods"]), name
print(f"largest |AUC(rank) - AUC(gold)| over the committed table: {committed['goal']['largest_gap']:.4f}")

# %% [markdown]
# ## Transfer to a held-out view
#
# A track seen in `k >= 3` views predicts its feature in one of them from the others. Through the rank condition:
# the kernel `[lambda_1, 1]` of `M_p` of the other views gives the depth in the reference view (Comment 1), so
# `X = lambda_1 x_1`, projected into the held-out view. For the house's tracks in 7 views, with the fourth view
# held out, and the track whose error is the median one drawn (the lower of the two middle ones, for an even count):

# %%
from numeric.measured.transfer import kernel_point


g7 = next(g for g in groups(ds, "point") if g.k == 7)
held = 3
keep = [v for v in range(g7.k) if v != held]
Vk = g7.V.reordered(keep)
Ph = g7.V.reordered([keep[0], held]).P[:, 1]

X_rank = kernel_point(g7.meas[:, keep], Vk)
_, X_ml = gold_points(g7.meas[:, keep], Vk)
q_r = (Ph[:, :, :3] @ X_rank[:, :, None])[..., 0] + Ph[:, :, 3]
q_m = (Ph[:, :, :3] @ X_ml[:, :, None])[..., 0] + Ph[:, :, 3]
u_rank, u_ml, u_meas = q_r[:, :2] / q_r[:, 2:], q_m[:, :2] / q_m[:, 2:], g7.meas[:, held]
err_rank = np.linalg.norm(u_rank - u_meas, axis=1)
# the lower median, one track even for an even count; errors compared at 1e-9 px (below that the digits are the
# BLAS's) and ties broken by the track's row, so every machine draws the same track
n = int(np.lexsort((np.asarray(g7.rows), np.round(err_rank, 9)))[(len(err_rank) - 1) // 2])
print(f"{len(err_rank)} tracks in 7 views, view position {held} held out: median error {np.median(err_rank):.3f} px "
      f"through the kernel, {np.median(np.linalg.norm(u_ml - u_meas, axis=1)):.3f} px by maximum likelihood; "
      f"drawn: the (lower) median track, row {g7.rows[n]}")
fig, axes = plt.subplots(1, 2, figsize=(10, 4.8))
corners_v = ds.corners[g7.views[n, held]]
for ax, half in zip(axes, (12, 1.0)):
    close = corners_v[np.abs(corners_v - u_meas[n]).max(axis=1) < half]
    ax.plot(*close.T, "o", color="lightgrey", ms=8, label="corners of that view")
    ax.plot(*u_meas[n], "o", color="black", ms=10, mfc="none", mew=1.5, label="measured corner")
    ax.plot(*u_rank[n], "x", color="tab:red", ms=11, mew=2, label=f"from M_p's kernel ({err_rank[n]:.2f} px)")
    ax.plot(*u_ml[n], "+", color="tab:blue", ms=13, mew=2,
            label=f"maximum likelihood ({np.linalg.norm(u_ml[n] - u_meas[n]):.2f} px)")
    circle = plt.Circle(u_meas[n], s["points"]["sigma_px"], color="grey", fill=False, ls="--", lw=1)
    ax.add_patch(circle)
    ax.set_xlim(u_meas[n, 0] - half, u_meas[n, 0] + half)
    ax.set_ylim(u_meas[n, 1] + half, u_meas[n, 1] - half)
    ax.set_aspect("equal")
    ax.set_xlabel("x (px)")
    ax.set_ylabel("y (px)")
axes[0].set_title(f"track {g7.rows[n]}: view {g7.views[n, held]} predicted from the other {g7.k - 1} views", fontsize=10)
axes[1].set_title(f"zoom: 2 px across; dashed circle: sigma = {s['points']['sigma_px']:.2f} px", fontsize=10)
axes[1].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1))
plt.tight_layout()
plt.show()
tr = next(r for r in committed["transfer"] if r["dataset"] == "model-house" and r["kind"] == "point")
print(f"over the house's {tr['tracks']} point tracks (one held-out view each): median error "
      f"{tr['rank']['median_px']:.3f} px through the kernel, {tr['gold']['median_px']:.3f} px by maximum likelihood")
assert np.median(err_rank) < 2 and err_rank[n] < 2

# %% [markdown]
# The kernel's point lies exactly on the reference view's ray, so it carries that view's noise; maximum
# likelihood spreads the error over every view. The ledger's claim C29 (Remark 2) states what these numbers say
# about the paper's matching criterion, computed by its check `real-mismatches` from the same benchmark.

# %%
ledger = {c["id"]: c for c in json.loads((DOCS / "ledger" / "ledger.json").read_text())["claims"]}
print("C29", ledger["C29"]["verdict"] + ":", ledger["C29"]["finding"][ledger["C29"]["finding"].index("On real"):])

# %% [markdown]
# ## Motion and structure from the real features (Section 6 on a real sequence)
#
# The paper's factorization "can be easily generalized to any other objects and arbitrarily many views". Here it
# meets the house: the view graph's incremental start (`numeric/motion/incremental.py`: pycolmap's robust
# estimators), Algorithm 1 with points from it (`numeric/motion/tracks.py`: tracks that miss views, gross mismatches
# trimmed), and bundle adjustment from it (`numeric/motion/tracks_bundle.py`, with the Huber loss: the house's
# cameras come from the sequence's own calibration, not from these corners, so no loss makes them the optimum),
# against the cameras of the dataset's own reconstruction. Rotation errors are in degrees; the picture is a view from above (the reference
# view's x and z axes), the recovered structure and cameras mapped into the dataset's frame by the similarity that
# best aligns the recovered points with the dataset's 3-D points.

# %%
from numeric.motion import reconstruct as rc

runs, results = rc.Runs(loss="huber"), {}
from numeric.motion.observations import Observations
obs = Observations.of(ds)
for name in ("eight-point", "incremental", "points", "bundle-adjustment"):
    results[name] = rc.run_method(ds, name, 0, obs, runs)    # points and bundle adjustment start from incremental
    e = rc.errors(ds, results[name], 0)
    print(f"{name:>17}: rotation error median {e['median_rotation_deg']:.3f} deg, max {e['max_rotation_deg']:.3f}; "
          f"translation direction median {e['median_translation_deg']:.2f} deg"
          + (f"; {e['views_without_estimate']} view without estimate" if e["views_without_estimate"] else ""))
ref_cam = ds.cameras[0]
truth_X = ds.points3d @ ref_cam.R.T + ref_cam.t                       # the dataset's points, reference frame
true_R, true_T = rc.true_motion(ds, 0)
true_c = np.array([-R.T @ T for R, T in zip(true_R, true_T)])
fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 5.2), gridspec_kw={"width_ratios": [1.1, 1], "wspace": 0.3})
run = results["bundle-adjustment"]
keep = np.isfinite(run["X"][:, 0])
keep[run["rejected_points"]] = False
s, Q, c = rc.similarity(run["X"][keep], truth_X[keep])
X = s * run["X"][keep] @ Q.T + c
centres = np.array([s * Q @ (-R.T @ T) + c for R, T in zip(run["R"], run["T"])])
ax.plot(truth_X[keep, 0], truth_X[keep, 2], "o", color="silver", ms=5, label="dataset's 3-D points")
ax.plot(X[:, 0], X[:, 2], ".", color="tab:blue", ms=2, label="recovered points (bundle adjustment)")
ax.plot(true_c[:, 0], true_c[:, 2], "o", mfc="none", color="black", ms=9, label="dataset's camera centres")
ax.plot(centres[:, 0], centres[:, 2], "x", color="tab:red", ms=8, mew=2, label="recovered camera centres")
ax.set_xlabel("x (view 0's frame, the dataset's units)")
ax.set_ylabel("z, depth (view 0's frame, the dataset's units)")
ax.set_aspect("equal")
ax.set_title("seen from above: recovered (similarity-aligned) over the dataset's", fontsize=10)
ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)
style = {"eight-point": ("s", "tab:gray"), "incremental": ("^", "tab:green"), "points": ("o", "tab:blue"),
         "bundle-adjustment": ("D", "tab:red")}
for name, (marker, colour) in style.items():
    e = rc.errors(ds, results[name], 0)
    ax2.semilogy(e["views"], e["rotation_deg"], marker=marker, color=colour, lw=1,
                 label=f"{name} (median {e['median_rotation_deg']:.3f} deg)")
ax2.set_xlabel("view (0 is the reference)")
ax2.set_ylabel("rotation error (degrees, log scale)")
ax2.set_xticks(range(1, ds.m))
ax2.set_title("where the methods differ: each view's rotation error", fontsize=10)
ax2.legend(fontsize=8, loc="upper left")
plt.show()
medians = {name: rc.errors(ds, r, 0)["median_rotation_deg"] for name, r in results.items()}
assert medians["bundle-adjustment"] < 0.05 and medians["bundle-adjustment"] == min(medians.values())
assert medians["points"] > medians["incremental"]          # Algorithm 1 moved away from its start (C39)

# %% [markdown]
# On this sequence Algorithm 1 with points is better than the pairwise eight-point algorithm (which cannot even
# estimate one view: it shares 7 tracks with view 0) but moves away from the incremental start it began at
# (the ledger's C39: it minimises the algebraic residual of (61), not the image error), and bundle adjustment
# brings the rotations closest to the dataset's. The table for all three sequences, with where Algorithm 1 and its mixed variant fall short and
# why, is `docs/reconstruct/reconstruct.md`.

# %% [markdown]
# ## The same check on a COLMAP model
#
# A COLMAP sparse model (`cameras`, `images`, `points3D` in `.bin` or `.txt`) is read through pycolmap, with
# whatever camera model it has. `data/colmap/model-house-opencv` is the house above moved into per-image OPENCV
# cameras (with radial and tangential distortion), its real residuals kept, written by pycolmap. The rank
# conditions hold for the calibrated rays; a detector's noise lives in the distorted pixels. So each
# observation is mapped to its ray by the camera model, and its noise carried through the Jacobian of that map:
# the statistic measures residuals in the image as taken. Below, its flags against the gold standard in that
# image (maximum-likelihood triangulation through the full camera model) and against the shortcut of one
# isotropic sigma after undistortion.

# %%
from numeric.base.paths import COLMAP_EXAMPLE
from numeric.measured.agreement import agreement
model = read_dataset(COLMAP_EXAMPLE)
print(model.summary())
print("\n".join(model.notes))
row = agreement(model)
print(f"flags: the check {100 * row['flagged']:.1f} %, the gold standard {100 * row['gold_flagged']:.1f} %")
print(f"Cohen's kappa {row['kappa']:.3f}, AUC {row['auc']:.4f}; one sigma after undistortion: kappa "
      f"{row['undistorted_kappa']:.3f}, AUC {row['undistorted_auc']:.4f}")
assert row["kappa"] >= 0.9

# %% [markdown]
# The two sets of flags agree (Cohen's kappa: 1 is full agreement, 0 what their flag rates alone would give). The
# track ids are COLMAP's POINT3D_IDs and the images their names, so `mvrank check MODEL --write-filtered DIR`
# can hand COLMAP back the model without what the check rejects. The committed table measures the same on larger
# models, with per-image cameras and stronger distortion; the page docs/colmap.md walks through the command's
# output.

# %%
table = json.loads((DOCS / "realdata" / "colmap-agreement.json").read_text())["rows"]
for r in table:
    print(f"{r['label']:40s} {r['views']:4d} images  kappa {r['kappa']:.3f}  (one sigma after undistortion: "
          f"{r['undistorted_kappa']:.3f})")

# %% [markdown]
# ## The ledger for this part
#
# Each claim this notebook's numbers bear on in one line, with the committed ledger's verdict; *now* marks a claim whose checks
# ran again as this notebook ran (and computed the same verdict). Each claim's finding, with its evidence, is in
# the ledger (`mvrank verify`; the site's page *Run the proofs*).

# %%
from claims.ledger import part_summary
print(part_summary(["C29"], live=[]))
