# %% [markdown]
# # 3. Lines: the minors of M_l (Section 3.2, Cor. 3)
#
# `M_l = [l_i^T R_i hat(l_1), l_i^T T_i]` (23) has rank <= 1 for the coimages of one line. Its 2x2 minors are the
# line trilinears: (25), the rotation-only one, and (26), Hartley & Zisserman's line-line-line relation.

# %%
from theory.classify import classified, name_counts

cs = classified("lll")
print(len(cs), "minors of M_l for three views")
for name, k in sorted(name_counts(cs).items()):
    print(f"  {k:2d}  {name}")
assert len(cs) == 6

# %% [markdown]
# Rank 1 for one line, rank 2 for three unrelated lines (exact rational scene, seed 1):

# %%
import sympy as sp
from theory.matrices import M_l
from theory.ranks import exact_rank
from theory.scenes import random_scene

sc = random_scene(3, 1)
ls = {i: sc.coimage(i) for i in (1, 2, 3)}
print("one line:", exact_rank(M_l(ls, sc.cams)))
other = {1: ls[1], 2: sp.Matrix([1, 0, 2]), 3: sp.Matrix([0, 3, 1])}
print("unrelated lines:", exact_rank(M_l(other, sc.cams)))
assert exact_rank(M_l(ls, sc.cams)) == 1 and exact_rank(M_l(other, sc.cams)) == 2

# %% [markdown]
# Cor. 3: the constraints of m views of a line come from three views at a time. The ideal catalogue checks it per
# multidegree for m = 4 — and finds the exception of collinear centres (notebook 7):

# %%
from numeric import catalogue as ct

for cams in ("generic", "affine", "collinear"):
    task = ct.tasks(("lines",), (4,), (cams,))[0][0]
    rows = ct.run_task(task)["rows"]
    short = [(tuple(r["multidegree"]), r["dim_multilinear_by_views"]["3"], r["dim_ideal"]) for r in rows
             if r["dim_multilinear_by_views"]["3"] < r["dim_ideal"]]
    print(f"{cams:9s}: three views short in", short or "no degree")

# %%
import json
ledger = {c["id"]: c for c in json.load(open("docs/ledger/ledger.json"))["claims"]}
for cid in ("C11", "C12", "C13", "C14", "C15", "C16"):
    print(cid, ledger[cid]["slug"], "-", ledger[cid]["verdict"])
