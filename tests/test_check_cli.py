"""``mvrank check``: the example scenes and every kind of bad input (one line, status 2, no traceback)."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from mvrank.cli import main

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
GOOD = json.loads((EXAMPLES / "consistent.json").read_text())


def _with(**changes):
    doc = json.loads(json.dumps(GOOD))
    for path, value in changes.items():
        obj = doc
        keys = path.split(".")
        for k in keys[:-1]:
            obj = obj[int(k)] if k.isdigit() else obj[k]
        last = keys[-1]
        if value is KeyError:
            del obj[last]
        elif last.isdigit():
            obj[int(last)] = value
        else:
            obj[last] = value
    return json.dumps(doc)


BAD = {
    "malformed JSON": ('{"cameras": [', "not valid JSON"),
    "not an object": ("[1, 2]", "expected a JSON object"),
    "missing cameras": (_with(cameras=KeyError), "missing field 'cameras'"),
    "missing features": (_with(features=KeyError), "missing field 'features'"),
    "missing T": (_with(**{"cameras.1.T": KeyError}), "cameras[1]: missing field 'T'"),
    "short vector": (_with(**{"features.0.point": [1, 2]}), "features[0].point: expected 3 numbers, got 2"),
    "zero vector": (_with(**{"features.2.line": [0, 0, 0]}), "features[2].line: the zero vector"),
    "NaN": (_with(**{"features.0.point": [1, 2, 3]}).replace("[1, 2, 3]", "[NaN, 2, 3]"), "not a finite number"),
    "Infinity": ('{"cameras": [{"R": [[Infinity,0,0],[0,1,0],[0,0,1]], "T": [0,0,0]}], "features": []}',
                 "not a finite number"),
    "text number": (_with(**{"features.0.point": ["one", 2, 3]}), "features[0].point[0]"),
    "singular R": (_with(**{"cameras.2.R": [[1, 0, 0], [0, 1, 0], [1, 1, 0]]}), "cameras[2].R is singular"),
    "one view": (json.dumps({"cameras": GOOD["cameras"][:1], "features": GOOD["features"][:1]}), "at least 2 views"),
    "view out of range": (_with(**{"features.1.view": 9}), "features[1].view = 9, but there are 4 cameras"),
    "view not a number": (_with(**{"features.1.view": "2"}), "features[1].view: expected a view number"),
    "no reference feature": (json.dumps({"cameras": GOOD["cameras"], "features": GOOD["features"][1:]}),
                             "view 1 (the reference) has no feature"),
    "two points in a view": (json.dumps({"cameras": GOOD["cameras"], "features": GOOD["features"] + [GOOD["features"][1]]}),
                             "already has a point"),
    "point and line in one feature": (_with(**{"features.0.line": [1, 0, 0]}), "exactly one of 'point' or 'line'"),
    "only view 1": (json.dumps({"cameras": GOOD["cameras"], "features": GOOD["features"][:1]}), "needs a second view"),
    "bad plane": (_with(plane=[1, 2, 3]), "plane: expected 4 numbers"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_scene_one_line_status_2(case, tmp_path, capsys):
    text, needle = BAD[case]
    f = tmp_path / "scene.json"
    f.write_text(text)
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("mvrank: error:") and needle in err[0], err


def test_missing_file_and_bad_options(tmp_path, capsys):
    assert main(["check", str(tmp_path / "nope.json")]) == 2
    assert main(["check", str(EXAMPLES / "consistent.json"), "--dps", "5"]) == 2
    assert main(["check", str(EXAMPLES / "consistent.json"), "--tol", "2"]) == 2
    assert all(l.startswith("mvrank: error:") for l in capsys.readouterr().err.strip().splitlines())


def test_no_traceback_from_the_console_script(tmp_path):
    f = tmp_path / "s.json"
    f.write_text("{")
    p = subprocess.run([sys.executable, "-m", "mvrank.cli", "check", str(f)], capture_output=True, text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr and p.stderr.count("\n") == 1


@pytest.mark.parametrize("name,status,needles", [
    ("consistent.json", 0, ["verdict: consistent", "rank 1"]),
    ("mismatch.json", 1, ["INCONSISTENT", "view 4 is the likely mismatch"]),
    ("collinear.json", 0, ["rank 0", "Cor. 2"]),
    ("case1_degenerate.json", 0, ["rank 1", "Sec. 5.2 (b)", "generic rank of this layout: 2"]),
    ("plane.json", 0, ["plane row (53)", "verdict: consistent"]),
    ("noisy.json", 1, ["INCONSISTENT"]),
])
def test_examples(name, status, needles, capsys):
    assert main(["check", str(EXAMPLES / name)]) == status
    out = capsys.readouterr().out
    assert all(n in out for n in needles), out


def test_noisy_example_with_tolerance_and_json(capsys):
    assert main(["check", str(EXAMPLES / "noisy.json"), "--tol", "1e-3", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["rank"] == 1 and res["bound"] == 1 and res["exact_rank_of_input"] == 2
    assert res["singular_values"][1] / res["singular_values"][0] < 1e-3


def test_general_first_camera_is_normalised(tmp_path, capsys):
    """Moving the whole scene by a rigid motion G (so Pi_1 != [I, 0]) must not change the verdict or the rank."""
    import sympy as sp
    from theory.scenes import quaternion_rotation
    G_R, G_T = quaternion_rotation(1, 2, 3, 4), sp.Matrix([1, -2, 5])
    doc = json.loads(json.dumps(GOOD))
    for cam in doc["cameras"]:
        R = sp.Matrix([[sp.Rational(v) for v in row] for row in cam["R"]])
        T = sp.Matrix([sp.Rational(v) for v in cam["T"]])
        cam["R"] = [[str(v) for v in (R * G_R).row(r)] for r in range(3)]
        cam["T"] = [str(v) for v in R * G_T + T]
    f = tmp_path / "moved.json"
    f.write_text(json.dumps(doc))
    assert main(["check", str(f), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["rank"] == 1 and res["exact_rank_of_input"] == 1
