# %% [markdown]
# # 5. The universal multiple-view matrix (Section 4, Theorem 1)
#
# A pattern has one letter a view, `p` or `l`: the first chooses `D_1` (`x_1` or `hat(l_1)`), the others
# `D_i^perp` (`hat(x_i)` or `l_i^T`) in (50). Theorem 1: for images of a point on a line, `1 <= rank M <= 2` when
# `D_1 = hat(l_1)` and some later view is a point (case 1, (51)); otherwise `0 <= rank M <= 1` (case 2, (52)).
# Below: every pattern of three views, with and without the plane row of (53), at one exact random scene.

# %%
from theory.matrices import M_corner, pattern_matrix
from theory.patterns import all_patterns
from theory.ranks import exact_rank
from theory.scenes import random_scene

sc = random_scene(3, 2, plane=True, extra_lines_per_view=3)  # seed 2: cameras, X on a line, a plane through them
table = []
for P in all_patterns(3, plane=None):
    M = pattern_matrix(P, sc.features(P), sc.cams, sc.plane)
    table.append((str(P), M.shape, exact_rank(M), P.rank_bound))
print(f"{'pattern':12s} {'shape':8s} rank  Theorem 1 bound")
for name, shape, r, bound in table:
    print(f"{name:12s} {str(shape):8s} {r:4d}  {bound}")
assert all(r == bound for _, _, r, bound in table)

# %% [markdown]
# At a generic scene every rank meets its bound (C25). The cube-corner instance (60): a point and three lines
# through it in every view stack into one `M^j`, still of rank 1, whose kernel `[lambda_1, 1]` gives the depth (`lambda_1 x_1` is the point):

# %%
xs = {i: sc.image(i) for i in (1, 2, 3)}
lines = {i: sc.lines_through_point(i) for i in (1, 2, 3)}
Mc = M_corner(xs, lines, sc.cams)
print("M^j is", Mc.shape, "of rank", exact_rank(Mc))
k = Mc.nullspace()[0]
lam = k[0] / k[1]
print("kernel [lambda_1, 1] with lambda_1 =", lam, "; lambda_1 x_1 =", list(lam * xs[1]), "; X =", list(sc.X))
assert exact_rank(Mc) == 1 and lam * xs[1] == sc.X[:3, 0] / sc.X[3]

# %% [markdown]
# Regenerate the full rank table (every pattern up to 7 views, several scenes) with
# `python -m pytest --exhaustive -k C25`, or the tables of minors with `mvrank tables`.

# %%
import json
ledger = {c["id"]: c for c in json.load(open("docs/ledger/ledger.json"))["claims"]}
for cid in ("C25", "C26", "C27", "C28", "C29"):
    print(cid, ledger[cid]["slug"], "-", ledger[cid]["verdict"])

# %% [markdown]
# The ledger's checks for the claims of this part that are not plain `holds`, run now from the registry (each
# builds its configurations, exact and in floating point, and the finding is filled from what they computed):

# %%
from claims.ledger import live
print(live("C25"))
print()
print(live("C27"))
print()
print(live("C28"))
print()
print(live("C29"))
print()
