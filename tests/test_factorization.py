"""Algorithm 1's parts and the Sec. 7 scene."""
import numpy as np
import pytest

from numeric import cubes
from numeric.factorization import eight_point, project_motion


def test_cube_scene_matches_the_paper():
    z = cubes.true_depths()
    assert (z.min(), z.max()) == (75.0, 350.0)  # "the depth of their corners ranges from 75 to 350"
    assert sorted(a for _, a in cubes.CUBES) == [30.0, 40.0, 60.0, 80.0]
    assert cubes.field_of_view_ok(90.0) and not cubes.field_of_view_ok(60.0)


def test_eight_point_recovers_the_first_motion():
    pts, _ = cubes.images()
    R, T = eight_point(np.array(pts[0]), np.array(pts[1]))
    Rt, Tt = cubes.cameras()[0]
    assert np.linalg.norm(R - Rt) < 1e-10 and np.linalg.norm(T - Tt / np.linalg.norm(Tt)) < 1e-10


@pytest.mark.parametrize("c", [2.5, -0.3])
def test_projection_63_64_undoes_any_scale_and_sign(c):
    R, T = cubes.cameras()[1]
    Rr, Tr = project_motion(c * np.r_[R.ravel(), T])
    assert np.linalg.norm(Rr - R) < 1e-12 and np.linalg.norm(Tr - T) < 1e-12


def test_an_edge_through_a_centre_is_refused(monkeypatch):
    monkeypatch.setattr(cubes, "CUBES", ((np.array([0.0, 0.0, 100.0]), 30.0),))
    with pytest.raises(ValueError, match="camera centre"):
        cubes.images()


def test_simulation_is_exact_without_noise_and_reproducible(tmp_path):
    from mvrank.cli import main
    from numeric.simulation import run
    d0 = run(levels=(0.0,), trials=1, seed=1)["mean_errors"]["0.0"]
    assert all(v < 1e-5 for lab in d0 for v in d0[lab].values()), d0  # rotation arccos is ~1e-6 deg at rounding
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        assert main(["simulate", "--trials", "2", "--levels", "2", "--seed", "5", "--out", str(d)]) == 0
    assert (a / "simulation.json").read_bytes() == (b / "simulation.json").read_bytes()
    assert main(["simulate", "--levels", "x"]) == 2
