"""The 38 claims of ``shared/claims.md`` with their recorded verdicts and findings.

A verdict here is what the registered checks computed (the tests assert they agree); ``open`` means
no check decides the claim yet, and ``finding`` says what was tried.
"""
from .registry import claim

NOT_YET = "not yet checked: no check is registered for this claim"

# Points (Section 3.1)
claim("C01", "np-kernel", "(11), (12)", "u = [X; -lambda] lies in ker N_p, so rank N_p <= m+3", "holds",
      "symbolic identity for m = 2..5 with symbolic homogeneous X (points at infinity included)")
claim("C02", "nl-kernel", "(13), (14)", "X_o and v lie in ker N_l, so rank N_l <= 2", "holds",
      "symbolic identity for m = 2..5")
claim("C03", "lemma1-steps", "Lemma 1 proof", "each step of Lemma 1's proof is an identity; D_p has full rank 3(m-1) when every x_i != 0",
      "holds", "D_i^T D_i = (x_i^T x_i) I_3 is the exact reason for full rank: over the reals x_i != 0 suffices "
      "(over C it would need x_i^T x_i != 0)")
claim("C04", "lemma1", "(17)", "rank M_p = rank N_p - (m+2) and 0 <= rank M_p <= 1, generic and degenerate", "holds",
      "exact and mpmath (dps 50) ranks satisfy rank M_p = rank N_p - (m+2) <= 1 on random scenes, points on a baseline, collinear centres with the point on or off their line, and points at infinity (m = 2..4)")
claim("C05", "comment1-depth", "Comment 1", "when rank M_p = 1 its kernel is spanned by [lambda_1, 1]", "refined",
      "true for finite points (exact: M_p [lambda_1, 1] = 0 with x_1 normalised; mpmath null vector ratio = lambda_1 to 40 digits); for a point at infinity X = [X; 0] the kernel is [1, 0], not of the form [lambda_1, 1]: the comment needs p finite")
claim("C06", "eq18-bilinear", "(18)", "2x2 minors inside row block i are multiples of x_i^T hat(T_i) R_i x_1", "holds",
      "each such minor equals x_{i,k} times the epipolar constraint built from the H&Z determinant formula for F, "
      "exactly with symbolic cameras (the multiple is an image coordinate, so the minor has multidegree (1,2))")
claim("C07", "eq19-trilinear", "(19)", "cross-block 2x2 minors are the 9 entries of (19) and span the same space as the "
      "trilinears from the minors of N_p on views 1, i, j", "refined",
      "the cross-block minors are the 9 entries of (19) and equal the H&Z point-point-point relations exactly; "
      "but they span only 8 dimensions (one linear relation), while the 36 maximal minors of N_p on views 1, i, j "
      "span 10: span(19) plus the products x_{c,k} * bilinear(a, b); (19) is a proper subspace")
claim("C08", "cor1-generators", "Cor. 1 (1)", "bilinear and trilinear constraints generate the ideal of a point's images", "refined",
      "exact multigraded pieces at rational cameras: the bilinears and trilinears of all pairs and triples span the true "
      "piece in every degree checked (m = 3: (1,1,0), (0,1,1), (1,1,1), (2,1,1), (1,2,1), (1,1,2); m = 4: (1,1,1,1)), for "
      "generic and for collinear centres; quadrilinears add nothing in (1,1,1,1) (bilinears alone give 50 of 50). "
      "Trilinears are needed ideal-theoretically even for generic cameras (bilinears give 9 of 10 in (1,1,1); 7 of 10 "
      "for collinear centres). But the minors of M_p, which the proof uses, do not generate the ideal: they miss the "
      "bilinear itself (only x_{i,k} times it: 0 of 1 in (1,1,0)), the constraint of views 2, 3, and give 8 of 10 in "
      "(1,1,1): the rank condition gives the ideal up to saturation. Footnote 7 ('must contain these as factors') is "
      "not what ideal membership means. Higher degrees not checked")
claim("C09", "cor1-tri-implies-bi", "Cor. 1 (2)", "trilinears imply bilinears except for a point on the baseline", "refined",
      "the exception belongs to the other view: the trilinears of views (1, i, j) imply the bilinear (1, i) unless block j "
      "vanishes (p on the baseline o_1 o_j). Exact counterexample: p on o_1 o_3 and an unrelated x_2, all nine (19) "
      "vanish and (18) for views 1, 2 does not. As printed (block i zero) the exception is vacuous: then (18) for "
      "(1, i) holds trivially. Set-theoretic only: (18) has multidegree (1,1,0) and cannot lie in the ideal of (19)")
claim("C10", "cor2-degenerate", "Cor. 2", "rank M_p = 0 exactly when the point lies on a line through all centres", "holds",
      "exact and mpmath: rank 0 for a point on the line of collinear centres (and for any point on the baseline when m = 2), rank 1 off it and for a point on one baseline only (m >= 3); rank 1 comes with rank N_p = m+3 (a unique preimage)")
# Lines (Section 3.2)
claim("C11", "lemma2", "Lemma 2, (24)", "the proof's steps are identities, rank M_l = rank N_l - 1, 0 <= rank M_l <= 1", "holds",
      "steps (21)-(23) are symbolic identities for m = 2..5 (D_l D_l^T = diag(|l_1|^2 I, 1)); ranks agree exactly at random scenes")
claim("C12", "comment2-geometry", "Comment 2", "a row of M_l scaled to [v, 1] gives the direction of L and 1/|v| its distance", "holds",
      "exact with |l_1| = 1: v x d = 0 and 1/|v|^2 is the squared distance of L to o_1; true also for arbitrary invertible R_i (only frame 1 need be Euclidean); a row with l_i^T T_i = 0 (L coplanar with o_1, o_i) cannot be scaled")
claim("C13", "cor3-line-trilinear", "Cor. 3", "line constraints are generated by three views at a time", "refined",
      "for m = 4 at exact cameras, in multidegrees (1,1,0,0), (2,2,0,0), (1,1,1,0), (0,1,1,1), (2,1,1,0), (1,1,1,1): no "
      "two-view constraint exists, and the three-view constraints of all four triples ((26) as H&Z line trilinears, (25) "
      "as det[R_a^T l_a, R_b^T l_b, R_c^T l_c]) span the true ideal piece (30 of 30 in (1,1,1,1): nothing new in four "
      "views). But the 2x2 minors of M_l generate less (3 of 4 in (1,1,1,0), 0 of 4 in (0,1,1,1), 24 of 30 in "
      "(1,1,1,1)): every minor involves view 1, and (25) appears only times l_{1,c}; the rank condition gives the "
      "ideal up to saturation, not the ideal. Higher degrees and m > 4 not checked")
claim("C14", "comment3-rotations", "Comment 3, (25)", "(25) involves the rotations only", "holds",
      "the (25) minors (first three columns of M_l) contain no T symbol; each equals l_{1,k} det[l_1, R_i^T l_i, R_j^T l_j]")
claim("C15", "eq26-not-sufficient", "(26)", "(26) is necessary but not sufficient for rank M_l <= 1", "holds",
      "exact: with l_i^T T_i = 0 every (26) vanishes identically while rank M_l = 2 (m = 3, 4)")
claim("C16", "cor4-degenerate", "Cor. 4", "rank M_l = 0 exactly when all centres lie on one plane with L", "holds",
      "exact and mpmath: rank M_l = 0 exactly in the cases where o_1..o_m and L are coplanar, decided independently from the rank of the homogeneous points (m = 2..5)")
# Incidence (Section 3.3)
claim("C17", "lemma3-inclusion", "Lemma 3, (35)", "1 <= rank M_lp <= rank N_p - (m+1) <= 2, rank(hat(x_i) R_i hat(l_1)) >= 1", "holds",
      "steps (27)-(33) are symbolic identities; the rank chain holds exactly at random scenes")
claim("C18", "eq36-degree5", "(36)", "non-trivial 3x3 minors of (36) have degree 5, quadratic in l_1 and x_2, not multilinear", "refined",
      "degree 5, multidegree (2,2,1) or (2,1,2) as stated, but every one factors exactly as l_{1,c} * x_{2,t} * h with h "
      "the point-line-point trilinear of views (2,1,3) (H&Z trifocal relation, equal up to a constant with symbolic cameras): "
      "the constraint is multilinear after removing a monomial, and each minor lies in the ideal of that trilinear")
claim("C19", "lp-quadrilinear", "Sec. 3.3.1", "for m = 4, minors with one row from each of views 2, 3, 4 are the quadrilinears "
      "of four lines through a point", "holds",
      "each equals l_{1,c} * det[l_1^T Pi_1; r_2 Pi_2; r_3 Pi_3; r_4 Pi_4] with r_i a row of hat(x_i), exactly with symbolic cameras")
claim("C20", "lemma4-intersection", "Lemma 4, (41)", "for lines through the point, rank M_pl <= 1, minors are (41)", "holds",
      "(37)-(39) are symbolic identities (with l_m^T T_m in the last entry of (38): the printed l_m^T hat(x_m) T_m is a typo); "
      "the 2x2 minors equal the H&Z point-line-line relation exactly")
claim("C21", "cor5-planar", "Cor. 5", "appending the plane rows keeps every rank condition", "holds",
      "exact and mpmath ranks with the plane rows of Cor. 5 within Lemmas 1-4's bounds on coplanar scenes; note the plane row lifts the rank-0 degeneracy of Cor. 2 (a point on the centre line gets rank 1: the plane fixes it)")
claim("C22", "eq46-homography", "(46), (47)", "with the plane row the minors give the homographies (46), (47)", "holds",
      "the minors with the plane row and one row of block i equal the back-project-and-reproject transfer polynomials "
      "r^T Pi_i [pi^2 w; -pi^1 w] exactly (cleared of 1/pi^2, so valid for pi^2 = 0 too)")
claim("C23", "cor6-duality", "Cor. 6", "rank conditions of coplanar points imply those of their lines and conversely", "holds",
      "exact and mpmath: the line through two points' images has rank M_l <= 1, with or without a plane; the intersection of two lines' images has rank M_p <= 1 for coplanar lines and 2 for skew ones, so coplanarity is needed only in that direction")
claim("C24", "eq49-coplanar", "(49)", "M~_pl has rank <= 1 exactly when the four points are coplanar", "refined",
      "rank <= 1 exactly for coplanar points and 2 otherwise (exact and mpmath, m = 2..4), but the minors are linear, not quadratic, in each image x_i^j (symbolic cameras, m = 2, 3; degree 4 in the four images of view 1 jointly); the equivalence with the homography constraints with pi eliminated is not checked")
# The universal matrix (Section 4)
claim("C25", "thm1", "Theorem 1", "rank bounds (51)/(52), attained generically", "holds-generic",
      "exact rank over QQ equals the bound at two random scenes for every pattern of m = 2..6 views")
claim("C26", "thm1-no-quadrilinear", "Sec. 4", "no new multilinear four-view relation except for lines through a point", "open", NOT_YET)
claim("C27", "cor7-planar", "Cor. 7, (53)", "appending [pi^1 D_1, pi^2] keeps Theorem 1's conditions", "holds-generic",
      "exact rank over QQ with the plane row equals Theorem 1's bound at two random coplanar scenes for every pattern of m = 2..6")
claim("C28", "remark1-infinity", "Remark 1", "rank conditions unchanged at infinity and under projective/non-rigid maps", "refined",
      "ranks at infinity equal the generic ones for every pattern (exact and mpmath, m = 3, 4); folding a square along its diagonal keeps every vertex-and-edge condition (60), but the coplanarity condition (49) of its four vertices goes from rank 1 to 2: only the incidences the map preserves are preserved")
claim("C29", "remark2-occlusion", "Remark 2", "occlusion keeps the rank condition; mismatches raise the rank", "holds-generic",
      "exact and mpmath: omitting an occluded view's rows or replacing its point by two lines through it keeps rank <= 1; a mismatched view raises rank M_p to 2 at random scenes")
# Geometry of rank drops (Section 5)
claim("C30", "sec51-generic", "Sec. 5.1", "rank M = 1 (case 2) means one point, one line, point on line", "fails",
      "exact counterexample (pattern plll, seed 300, recorded in the evidence): rank M = 1 with three lines l_2, l_3, l_4 through p whose planes have rank N_l = 3, i.e. they are not images of one 3-D line; with D_1 = x_1, rank 1 only says the lines pass through p (Lemma 4)")
claim("C31", "eq55-degenerate", "(55)", "(55) has rank 0 in the configuration of Fig. 8", "holds",
      "exact and mpmath: (55) has rank 0 in the Fig. 8 configuration and rank 1 once p leaves the plane (eps = 1/10, 1/10^6) and at generic scenes")
claim("C32", "sec52-lp", "Sec. 5.2", "rank M_lp = 2 generically; = 1 iff R_i^-1 x_i parallel and orthogonal to l_1 and R_i^-1 T_i orthogonal to l_1",
      "refined",
      "'only if' holds; 'if' fails for m >= 3: with every R_i^{-1} x_i parallel to d and orthogonal to l_1 and every R_i^{-1} T_i orthogonal to l_1, rank M_lp is still 2 unless the centres o_2..o_m also lie on one line parallel to d (exact counterexample m = 3 in the evidence); with that condition added the 'iff' holds in every case checked (m = 2..5)")
claim("C33", "eq59-degenerate", "(59)", "(59) has rank 1 in the configuration of Fig. 10", "holds",
      "exact and mpmath: rank (59) = 1 when o_2..o_4 lie on a line through the point at infinity and that line is L; with the paper's conditions of Sec. 5.2 alone the rank is 2 (see C32)")
# Factorization (Sections 6 and 7)
claim("C34", "eq60-kernel", "(60)", "alpha^j = [lambda_1^j, 1] spans ker M^j", "holds",
      "exact: M^j [lambda_1, 1] = 0 with x_1 normalised, rank 1 (m = 2..4), mpmath null vector ratio = lambda_1; finite corners only (as C05)")
claim("C35", "eq62-rank11", "(62)", "P_i has rank 11 with more than 6 points or 12 lines", "refined",
      "the 8-corner P_i has rank 11 (exact and mpmath), but 6 generic points already give rank 11 (the paper says more than 6), 11 lines on 11 distinct corners suffice (not 12), and lines through one corner add at most what its point adds (two lines per corner: 6 corners)")
claim("C36", "eq63-64", "(63), (64)", "the projection recovers (R_i, T_i) exactly from noise-free P_i", "holds",
      "exact null space of the 8-corner P_i is 1-dimensional; (63)-(64) at dps 50 recover R and T to 5e-51")
claim("C37", "alg1-exact", "Algorithm 1", "Algorithm 1 recovers motion and structure from noise-free data", "holds",
      "on the four-cube scene of Sec. 7 (32 corners, 3 edges each, 4 views; numeric/cubes.py) and on random scenes, "
      "float64: |R - R_true| and the scaled |T - T_true| below 1e-12, structure error below 1e-12, points only and "
      "mixed; it converges in one or two iterations. The paper's rotation error arccos((tr(R R~^T) - 1)/2) is "
      "ill-conditioned at 0 (about 1e-6 degrees from rounding alone)")
claim("C38", "sec7-mixed-better", "Sec. 7", "mixed features give lower errors than points only", "open",
      "not decided: 'mvrank simulate --trials 20 --levels 1,3,5 --seed 38' (numeric/simulation.py, the four-cube scene of "
      "numeric/cubes.py) gave lower mean rotation and structure errors for mixed features at every level (e.g. 1-2 "
      "rotation 0.85/0.65, 4.52/3.55, 9.34/6.69 degrees points/mixed), but higher translation errors for motions 1-3 "
      "and 1-4 at 3 px (24.3/24.5, 22.1/22.8 degrees); 20 trials are too few to decide, and the paper's 1000 trials "
      "take about 75 minutes here. The cube positions are not given in the paper, and the absolute errors are larger "
      "than its figures suggest")
