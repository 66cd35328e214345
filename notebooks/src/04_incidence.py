# %% [markdown]
# # 4. Incidence and planes (Section 3.3): M_lp, M_pl, homographies, coplanar points
#
# A point on a line: `M_lp = [hat(x_i) R_i hat(l_1), hat(x_i) T_i]` (33) with rank <= 2. Its 3x3 minors (36) have
# degree 5 — but each is a monomial `l_(1,c) x_(2,t)` times a point-line-point trilinear (C18):

# %%
from theory.classify import classified, monomial_views, name_counts

cs = classified("lpp")
print(len(cs), "minors; multidegrees", sorted({c.minor.multidegree for c in cs}))
print("after the monomial:", sorted({c.reduced_multidegree for c in cs}), name_counts(cs))
assert all(sum(c.minor.multidegree) == 5 and c.reduced_multilinear for c in cs)

# %% [markdown]
# Lines through a point, `M_pl` (39), rank <= 1: its minors are the point-line-line trilinears (41). With a plane
# row (44) the homographies (46), (47) appear among the minors:

# %%
print("pll:", name_counts(classified("pll")))
print("ppp+plane:", name_counts(classified("ppp+plane")))

# %% [markdown]
# Four coplanar points and `M~_pl` (49), built from the virtual lines and point (48): rank 1 exactly when the
# points are coplanar (exact scenes, seed 3):

# %%
from theory.matrices import M_tilde_pl
from theory.ranks import exact_rank
from theory.scenes import coplanar_points

for cop in (True, False):
    cams, imgs = coplanar_points(3, 3, coplanar=cop)
    r = exact_rank(M_tilde_pl(imgs, cams))
    print("coplanar" if cop else "not coplanar", "-> rank", r)
    assert r == (1 if cop else 2)

# %% [markdown]
# But the minor of (49) captures coplanarity only set-theoretically: in its multidegree (one degree in each of the
# eight images of two views) the true ideal is larger than what it and the epipolar constraints generate. From the
# ledger's C24 evidence (ideal catalogue, certified over QQ; `mvrank verify C24 --exhaustive` for every
# arrangement):

# %%
import json
ledger = {c["id"]: c for c in json.load(open("docs/ledger/ledger.json"))["claims"]}
ev = next(ch for ch in ledger["C24"]["checks"] if ch["name"] == "catalogue-generic")["numbers"]["per arrangement"]
print(ev["generic"])
g = ev["generic"]
assert g["epipolar + (49)"] < g["dim_ideal"] == g["epipolar + triangulated coplanarity"]
for cid in ("C17", "C18", "C19", "C20", "C21", "C22", "C23", "C24"):
    print(cid, ledger[cid]["slug"], "-", ledger[cid]["verdict"])
