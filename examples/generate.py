"""Writes the example scenes for ``mvrank check`` (run: ``python examples/generate.py``).

Every number comes from the exact scenes of ``theory.scenes`` / ``numeric.configurations`` with the seed
named below, written as exact rational strings, except ``noisy.json`` (seeded Gaussian noise, floats).
"""
import json
import random
from pathlib import Path

import sympy as sp

from numeric import configurations as cf
from theory.scenes import random_scene

HERE = Path(__file__).parent


def q(v):
    return [str(sp.nsimplify(e)) for e in v]


def cameras(sc):
    out = [{"R": [q([1, 0, 0]), q([0, 1, 0]), q([0, 0, 1])], "T": q([0, 0, 0])}]
    for i in sorted(sc.cams):
        out.append({"R": [q(sc.cams[i].R.row(r)) for r in range(3)], "T": q(sc.cams[i].T)})
    return out


def write(name, doc, comment):
    doc = {"comment": comment, **doc}
    (HERE / name).write_text(json.dumps(doc, indent=1) + "\n")


sc = random_scene(4, 11, extra_lines_per_view=1)
feats = [{"view": 1, "point": q(sc.image(1))}, {"view": 2, "point": q(sc.image(2))},
         {"view": 2, "line": q(sc.lines_through_point(2)[0])}, {"view": 3, "line": q(sc.coimage(3))},
         {"view": 4, "point": q(sc.image(4))}, {"view": 4, "line": q(sc.coimage(4))}]
write("consistent.json", {"cameras": cameras(sc), "features": feats},
      "random_scene(4, seed=11): a point and lines through it; rank 1 = Theorem 1's bound")

bad = [dict(f) for f in feats]
bad[4] = {"view": 4, "point": q(random_scene(4, 12).image(4))}
write("mismatch.json", {"cameras": cameras(sc), "features": bad},
      "consistent.json with the point of view 4 taken from random_scene(4, seed=12): a wrong correspondence")

cc = cf.collinear_centres(3, 13)
write("collinear.json", {"cameras": cameras(cc), "features": [{"view": i, "point": q(cc.image(i))} for i in (1, 2, 3)]},
      "collinear_centres(3, seed=13): the point on the line of the camera centres, rank 0 (Cor. 2)")

lp, l1 = cf.lp_rank_one(3, 14)
write("case1_degenerate.json", {"cameras": cameras(lp), "features": [{"view": 1, "line": q(l1)}] +
                                 [{"view": i, "point": q(lp.image(i))} for i in (2, 3)]},
      "lp_rank_one(3, seed=14): M_lp of rank 1 (Sec. 5.2 (b)), centres on a line along the point at infinity")

pl = random_scene(3, 15, plane=True)
write("plane.json", {"cameras": cameras(pl), "features": [{"view": i, "point": q(pl.image(i))} for i in (1, 2, 3)],
                     "plane": q(list(pl.plane[0]) + [pl.plane[1]])},
      "random_scene(3, seed=15, plane=True): a point on the given plane, with the plane row (53)")

rng = random.Random(16)
ns = random_scene(3, 16)


def noisy(v):
    v = [float(e) for e in v / max(abs(e) for e in v)]
    return [x + rng.gauss(0, 1e-4) for x in v]


write("noisy.json", {"cameras": cameras(ns), "features": [{"view": i, "point": noisy(ns.image(i))} for i in (1, 2, 3)]},
      "random_scene(3, seed=16) with Gaussian noise (std 1e-4, random.Random(16)) on unit-max images: use --tol 1e-3")
