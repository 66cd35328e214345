# %% [markdown]
# # 9. Precision: where float64 stops deciding rank and mpmath does not
#
# The precision study (`mvrank precision`, committed in `docs/precision.json`): near-degenerate configurations at
# distance `eps = 10^-k`, exact rank over QQ against numerical rank decisions in float64 and in mpmath at 30, 50 and
# 100 digits (inputs rounded to the working precision and `M` formed in it). Read here from the committed results;
# `mvrank precision --max-k 20` reruns a short version.

# %%
import json
doc = json.load(open("docs/precision.json"))
keys = ["float64", "dps 30", "dps 50", "dps 100"]
print(f"{'family':62s} " + " ".join(f"{k:>8s}" for k in keys))
for fam in doc["families"]:
    right = {}
    for key in keys:
        ok = [p["k"] for p in fam["points"] if p["exact_rank"] == p[key]]
        bad = [p["k"] for p in fam["points"] if p["exact_rank"] != p[key]]
        right[key] = (min(bad) - 1) if bad else max(ok)
    print(f"{fam['family'][:62]:62s} " + " ".join(f"{right[k]:8d}" for k in keys))
    assert right["float64"] <= right["dps 100"]

# %% [markdown]
# Each number is the largest `k` such that every decision down to `eps = 10^-k` was right. float64 stops near the
# square root of its precision or earlier; 100 digits go much further. The plot:

# %%
from IPython.display import Image
Image("docs/precision.png")
