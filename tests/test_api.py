"""``mvrank.check`` from Python: its module's doctested example, and the result's document is what the command
writes, on a Reconstruction in memory as on its folder."""
import doctest
import json

import numpy as np

import numeric.base.collector as collector
import numeric.measured.check_result as check_result
from mvrank import check
from mvrank.cli import main


def test_the_examples_in_the_docstring_run():
    failed, tried = doctest.testmod(check_result, optionflags=doctest.ELLIPSIS)
    assert tried >= 10 and failed == 0
    failed, tried = doctest.testmod(collector)
    assert tried >= 3 and failed == 0


def test_the_collector_is_back_after_a_check_and_after_a_failed_one(tmp_path):
    import gc

    from numeric.measured import synthetic_colmap as sc
    ds, _ = sc.scene("OPENCV", m=4, n=60, sigma_px=0.5, seed=3)
    assert gc.isenabled()
    check(ds)
    assert gc.isenabled()
    try:
        with collector.paused():
            assert not gc.isenabled()
            raise RuntimeError("inside")
    except RuntimeError:
        pass
    assert gc.isenabled()
    gc.disable()
    try:
        with collector.paused():
            pass
        assert not gc.isenabled()              # the state it found: a caller's disabled collector stays so
    finally:
        gc.enable()


def _timeless(doc):
    doc = json.loads(json.dumps(doc))
    for k in ("seconds", "read_seconds"):
        doc["summary"].pop(k, None)
    return doc


def test_a_reconstruction_in_memory_gives_the_commands_document(tmp_path, capsys):
    import pycolmap

    from numeric.measured import synthetic_colmap as sc
    from numeric.measured.colmap_model import write_colmap
    ds, planted = sc.scene("OPENCV", m=5, n=150, sigma_px=0.5, mismatches=4, seed=12)
    write_colmap(ds, tmp_path, binary=True)
    r = pycolmap.Reconstruction(str(tmp_path))
    for test in ("observation", "track"):
        res = check(r, test=test)
        assert main(["check", str(tmp_path), "--json", "--test", test]) == 0
        cli = json.loads(capsys.readouterr().out)
        assert _timeless(res.to_json()) == _timeless(cli)
        assert len(res.tracks) == res.points.tested and res.points.test == test
        assert [t.id for t in res.tracks] == [t["id"] for t in cli["tracks"]]
        if test == "observation":
            t = res.tracks[0]
            assert len(t.observations) == len(t.views) and np.isclose(t.p, cli["tracks"][0]["p"])
            again = check(r, noise_from=res.noise_model)
            assert again.points.sigma_source == "given" and again.noise_model == res.noise_model
        else:
            assert res.noise_model is None and res.tracks[0].observations == ()
    try:
        check(r, test="nonsense")
    except ValueError as e:
        assert "one of" in str(e)
    else:
        raise AssertionError("a bad test name is refused")
