# %% [markdown]
# # 6. The geometry of rank drops (Section 5)
#
# Each picture is an exact configuration from `numeric.configurations` (seed given), drawn in 3-D, with the rank
# of its multiple-view matrix computed beside it. Camera centres `o_i = -R_i^T T_i` are black, `o_1` is the origin.

# %%
import matplotlib
import matplotlib.pyplot as plt
from numeric import configurations as cf
from theory.matrices import M_l, M_p
from theory.ranks import exact_rank

def affine(v):
    return [float(v[k] / v[3]) for k in range(3)]

def draw(ax, sc, title, point=True, line=False):
    centres = [[0.0, 0.0, 0.0]] + [[float(c) for c in cf.centre(cam)] for cam in sc.cams.values()]
    ax.scatter(*zip(*centres), color="black")
    for k, c in enumerate(centres, start=1):
        ax.text(*c, f" o{k}")
    if point:
        ax.scatter(*affine(sc.X), color="red", s=40)
    if line:
        X, V = affine(sc.X), affine(sc.V)
        ax.plot(*zip(X, V), color="blue")
    ax.set_title(title, fontsize=9)

fig = plt.figure(figsize=(12, 4))
sc1 = cf.point_on_baseline(2, 5, view=2)
r1 = exact_rank(M_p(cf.images_of(sc1), sc1.cams))
draw(fig.add_subplot(131, projection="3d"), sc1, f"point on the baseline o1 o2: rank M_p = {r1}")
sc2 = cf.collinear_centres(3, 6)
r2 = exact_rank(M_p(cf.images_of(sc2), sc2.cams))
draw(fig.add_subplot(132, projection="3d"), sc2, f"collinear centres, point on their line: rank M_p = {r2}")
sc3 = cf.coplanar_centres_line(3, 7)
r3 = exact_rank(M_l(cf.lines_of(sc3), sc3.cams))
draw(fig.add_subplot(133, projection="3d"), sc3, f"line coplanar with the centres: rank M_l = {r3}", point=False,
     line=True)
plt.tight_layout()
print("ranks:", r1, r2, r3)
assert (r1, r2, r3) == (0, 0, 0)

# %% [markdown]
# Moving the point off the line of the centres restores rank 1 (Cor. 2): the drop is exactly the degeneracy.

# %%
off = cf.collinear_centres(3, 6, point_on_line=False)
print("point off the line of collinear centres: rank M_p =", exact_rank(M_p(cf.images_of(off), off.cams)))
assert exact_rank(M_p(cf.images_of(off), off.cams)) == 1

# %% [markdown]
# The ledger's counterexamples, checked live with `mvrank check`'s analysis (`numeric.user_check`) on the scene
# files the ledger wrote: C09 (trilinears vanish, the bilinear does not: rank 2), C30 (three different 3-D lines
# through `p` give rank 1 with `D_1 = x_1`), C32 (the stated conditions of Sec. 5.2 leave rank 2).

# %%
import json
from numeric.user_check import analyse, parse_scene

ledger = {c["id"]: c for c in json.load(open("docs/ledger/ledger.json"))["claims"]}
for cid in ("C09", "C30", "C32", "C33"):
    text = open(f"docs/ledger/scenes/{cid}.json").read()
    res = analyse(parse_scene(text, cid))
    print(f"{cid} ({ledger[cid]['verdict']}): rank {res['rank']}, exact {res['exact_rank_of_input']}, "
          f"consistent: {res['consistent']} -- {json.loads(text)['comment'][:110]}")
    assert res["rank"] == res["exact_rank_of_input"] == ledger[cid]["scene"]["rank"]
