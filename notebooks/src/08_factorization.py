# %% [markdown]
# # 8. Factorization and the experiment (Sections 6-7)
#
# Algorithm 1: start from the eight-point algorithm on views 1, 2, then alternate — motions from the null vectors
# of `P_i` (62) given the depths, depths from all views (61) given the motions — until the depths stop moving. The
# scene is the paper's four cubes (`numeric.cubes`), four views, with noise on the points and a rotation of each
# line.

# %%
import numpy as np
import matplotlib.pyplot as plt
from numeric import cubes, simulation
from numeric.factorization import algorithm1

rng = np.random.default_rng(2004)
pts, lns = cubes.images(noise_px=2.0, noise_deg=0.4, rng=rng)
truth = cubes.cameras()
alpha_true = cubes.true_depths() / cubes.true_depths()[0]

def rotation_error(res):
    R = np.array([[R for R, _ in res.motions]])
    T = np.array([[T for _, T in res.motions]])
    return simulation.errors(R, T, res.depths[None], truth, alpha_true)["rotation 1-2"][0]

its = range(1, 16)
err_points = [rotation_error(algorithm1(pts, None, max_iter=k)) for k in its]
err_mixed = [rotation_error(algorithm1(pts, lns, max_iter=k)) for k in its]
plt.plot(list(its), err_points, "o-", label="points only")
plt.plot(list(its), err_mixed, "s-", label="points and lines")
plt.xlabel("iteration"); plt.ylabel("rotation error, views 1-2 (degrees)"); plt.legend()
print("after 15 iterations: points only %.3f deg, mixed %.3f deg" % (err_points[-1], err_mixed[-1]))
assert err_mixed[-1] < 5 and err_points[-1] < 5

# %% [markdown]
# Noise-free, both recover the motion to rounding error (C37):

# %%
p0, l0 = cubes.images(0.0, 0.0)
for name, res in (("points only", algorithm1(p0, None)), ("mixed", algorithm1(p0, l0))):
    print(f"{name}: rotation error below 1e-5 degrees: {rotation_error(res) < 1e-5}, after {res.iterations} iteration(s)")
    assert rotation_error(res) < 1e-5

# %% [markdown]
# A reduced run of the experiment (10 trials at 0, 2 and 4 px, seed 7; the paper's 1000 trials and the comparison
# with bundle adjustment: `mvrank simulate --trials 1000`). Median rotation error between views 1 and 2:

# %%
run = simulation.run(levels=(0.0, 2.0, 4.0), trials=10, seed=7, methods=("eight-point", "points", "mixed"))
for method in ("eight-point", "points", "mixed"):
    meds = [run["summary"][str(px)][method]["rotation 1-2"]["median"] for px in (0.0, 2.0, 4.0)]
    plt.figure(2)
    plt.plot([0, 2, 4], meds, "o-", label=method)
    print(f"{method:12s}", " ".join(f"{v:7.3f}" for v in meds))
plt.figure(2); plt.xlabel("noise (pixels)"); plt.ylabel("median rotation error 1-2 (degrees)"); plt.legend()
plt.show()

# %%
import json
ledger = {c["id"]: c for c in json.load(open("docs/ledger/ledger.json"))["claims"]}
for cid in ("C34", "C35", "C36", "C37", "C38"):
    print(cid, ledger[cid]["slug"], "-", ledger[cid]["verdict"])

# %% [markdown]
# The ledger's checks for the claims of this part that are not plain `holds`, run now from the registry (each
# builds its configurations, exact and in floating point, and the finding is filled from what they computed):

# %%
from claims.ledger import live
print(live("C35"))
print()
