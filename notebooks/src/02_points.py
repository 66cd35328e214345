# %% [markdown]
# # 2. Points: the minors of M_p (Section 3.1, Cor. 1)
#
# The 2x2 minors of `M_p = [hat(x_i) R_i x_1, hat(x_i) T_i]` (16), expanded with symbolic cameras, are the
# constraints that the rank condition `rank M_p <= 1` imposes. Each is named by comparing it (after removing its
# largest monomial factor) with the classical constraint built from its own formula: the fundamental matrix and
# the trifocal tensor by Hartley & Zisserman's determinant formulas (`theory.classical`).

# %%
from theory.classify import classified, name_counts

cs = classified("ppp")
print(len(cs), "minors of M_p for three views")
for name, k in sorted(name_counts(cs).items()):
    print(f"  {k:2d}  {name}")
print("multidegrees:", sorted({c.minor.multidegree for c in cs}))
assert len(cs) == 15 and all(c.name.startswith(("bilinear", "trilinear")) for c in cs)

# %% [markdown]
# Rows of one block give a bilinear (18) times an image coordinate; rows of two blocks give the trilinears (19).
# One of each, with its monomial factor:

# %%
for c in (next(c for c in cs if c.name.startswith("bilinear")), next(c for c in cs if c.name.startswith("trilinear"))):
    print(c.name, "| rows", c.minor.rows, "| monomial", c.monomial.as_expr(), "| multidegree", c.minor.multidegree)

# %% [markdown]
# Why quadrilinears add nothing (Cor. 1): in the multilinear degree (1,1,1,1) of four views, the bilinears and
# trilinears of all pairs and triples already span the true ideal piece, and the 81 quadrilinears lie in it
# (ideal catalogue, generic cameras, certified over QQ).

# %%
from numeric import catalogue as ct

task = ct.tasks(("points",), (4,), ("generic",))[0][0]
r = [r for r in ct.run_task(task)["rows"] if r["multidegree"] == [1, 1, 1, 1]][0]
print("(1,1,1,1): true", r["dim_ideal"], "| <= 3 views", r["dim_multilinear_by_views"]["3"],
      "| with quadrilinears", r["dim_multilinear_by_views"]["4"], "| new generators", r["new_generators"])
assert r["dim_multilinear_by_views"]["3"] == r["dim_multilinear_by_views"]["4"] == r["dim_ideal"]
assert r["new_generators"] == 0

# %% [markdown]
# The ledger's verdicts for the claims of this part (`mvrank verify`; evidence in `docs/ledger/`):

# %%
import json
ledger = {c["id"]: c for c in json.load(open("docs/ledger/ledger.json"))["claims"]}
for cid in ("C03", "C04", "C05", "C06", "C07", "C08", "C09", "C10"):
    print(cid, ledger[cid]["slug"], "-", ledger[cid]["verdict"])

# %% [markdown]
# The ledger's checks for the claims of this part that are not plain `holds`, run now from the registry (each
# builds its configurations, exact and in floating point, and the finding is filled from what they computed):

# %%
from claims.ledger import live
print(live("C07"))
print()
