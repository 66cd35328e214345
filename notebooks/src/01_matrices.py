# %% [markdown]
# # 1. Image, coimage and the matrices N_p, N_l (Sections 2, 3.1-3.2)
#
# With the paper open at Section 3: a point `p` with homogeneous coordinates `X` is seen in view `i` as
# `lambda_i x_i = Pi_i X` with `Pi_i = [R_i, T_i]` and `Pi_1 = [I, 0]` (15). Stacking the views gives `N_p` (11),
# whose kernel holds `[X; -lambda_1; ...; -lambda_m]`; Lemma 1 (17) says `rank M_p = rank N_p - (m + 2)`.
# Everything below is computed by the packages (`theory.matrices`, `theory.scenes`); nothing is defined here.

# %%
import sympy as sp
from theory.matrices import M_l, M_p, N_l, N_p
from theory.ranks import exact_rank
from theory.scenes import random_scene
from theory.symbols import point_image, symbolic_cameras

m = 3
sc = random_scene(m, 1)  # exact rational cameras and a point X, line (X, V); seed 1
xs = {i: sc.image(i) for i in range(1, m + 1)}
Np = N_p(xs, sc.cams)
print("N_p is", Np.shape)
Np

# %% [markdown]
# The kernel vector: the point and its depths. `N_p [X; -lambda_1; ...; -lambda_m] = 0`.

# %%
kernel = Np.nullspace()
assert len(kernel) == 1
v = kernel[0] / kernel[0][3]
print("kernel / its 4th entry:", list(v))
print("X =", list(sc.X))
assert list(v[:4]) == list(sc.X)

# %% [markdown]
# Lemma 1 as a computation: the rank of `M_p` (16) is that of `N_p` minus `m + 2`, and at most 1 for images of one
# point. An unrelated third image breaks it: rank 2.

# %%
Mp = M_p(xs, sc.cams)
print("rank N_p =", exact_rank(Np), " rank M_p =", exact_rank(Mp))
assert exact_rank(Mp) == exact_rank(Np) - (m + 2) == 1
bad = dict(xs)
bad[3] = sp.Matrix([1, 2, 3])
print("with an unrelated x_3: rank N_p =", exact_rank(N_p(bad, sc.cams)), " rank M_p =", exact_rank(M_p(bad, sc.cams)))
assert exact_rank(M_p(bad, sc.cams)) == exact_rank(N_p(bad, sc.cams)) - (m + 2) == 2

# %% [markdown]
# Lines (Lemma 2): the coimages `l_i` of one line give `N_l` (13) of rank 2 and `M_l` (23) of rank 1.

# %%
ls = {i: sc.coimage(i) for i in range(1, m + 1)}
print("rank N_l =", exact_rank(N_l(ls, sc.cams)), " rank M_l =", exact_rank(M_l(ls, sc.cams)))
assert exact_rank(N_l(ls, sc.cams)) == 2 and exact_rank(M_l(ls, sc.cams)) == 1

# %% [markdown]
# The same matrix with symbolic cameras, as the tables expand it (`mvrank tables`):

# %%
M_p({i: point_image(i) for i in (1, 2)}, symbolic_cameras(2))

# %% [markdown]
# The ledger's checks for the claims of this part that are not plain `holds`, run now from the registry (each
# builds its configurations, exact and in floating point, and the finding is filled from what they computed):

# %%
from claims.ledger import live
print(live("C05"))
print()
