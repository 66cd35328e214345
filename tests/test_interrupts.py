"""Ctrl-C at any instant: 30 SIGINTs at seeded random instants between 0.1 and 20 s over seven commands (during the
imports, while a pool starts, runs or shuts down, while files are written), each run ending within 3 s of its
signal with one line and exit status 130, no traceback and no half-written output; the same again with the cores
kept busy by two other processes. A run that finished before its signal must have finished cleanly."""
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
VGG = ROOT / "data" / "vgg"
COMMANDS = {
    "tables": ["tables", "--views", "5", "--jobs", "2", "--out", "{out}"],
    "ideals": ["ideals", "--jobs", "2", "--out", "{out}"],
    "ideals-by-pieces": ["ideals", "--granularity", "piece", "--jobs", "2", "--out", "{out}"],
    "check": ["check", str(VGG / "corridor"), "--json"],
    "reconstruct": ["reconstruct", str(VGG / "model-house"), "--json"],
    "simulate": ["simulate", "--trials", "1000", "--jobs", "2", "--out", "{out}"],
    "benchmark": ["benchmark", "--replicates", "100", "--out", "{out}"],
}
INTERRUPTS, AT_ONCE, SEED = 30, 3, 2026
INSTANTS = (0.1, 20.0)   # seconds after the start between which the signals are drawn
EXIT_WITHIN = 3.0     # seconds from the signal to the end of the process (the bound)


def _plan(seed: int) -> list[tuple[str, float, bool]]:
    rng = random.Random(seed)
    names = sorted(COMMANDS)
    return [(names[k % len(names)], round(rng.uniform(*INSTANTS), 2), rng.random() < 0.5) for k in range(INTERRUPTS)]


def _outputs_whole(out: Path) -> list[str]:
    """What is wrong with an output directory after the run: staged temporary files, or JSON that does not parse."""
    bad = []
    if not out.exists():
        return bad
    for f in out.rglob("*"):
        if f.name.startswith("."):
            bad.append(f"staged file left: {f.name}")
        elif f.suffix == ".json":
            try:
                json.loads(f.read_text())
            except ValueError:
                bad.append(f"{f.name} is not whole JSON")
    return bad


def _run_batch(batch, tmp: Path) -> list[str]:
    procs = []
    for k, (name, at, group) in batch:
        out = tmp / f"run{k}"
        argv = [a.format(out=out) for a in COMMANDS[name]]
        p = subprocess.Popen([sys.executable, "-m", "mvrank"] + argv, stdout=subprocess.DEVNULL,
                             stderr=open(tmp / f"err{k}", "w"), cwd=tmp, start_new_session=True)
        procs.append({"k": k, "name": name, "at": at, "group": group, "p": p, "t0": time.monotonic(), "out": out,
                      "sent": None})
    failures = []
    while procs:
        now = time.monotonic()
        for r in list(procs):
            p, code = r["p"], r["p"].poll()
            label = f"#{r['k']} {r['name']} at {r['at']} s ({'group' if r['group'] else 'process'})"
            if code is not None:
                err = (tmp / f"err{r['k']}").read_text()
                if "Traceback" in err:
                    failures.append(f"{label}: traceback: {err[-600:]}")
                if r["sent"] is None:
                    if code not in (0, 1):
                        failures.append(f"{label}: finished before its signal with status {code}: {err[-300:]}")
                else:
                    took = now - r["sent"]
                    if code == 130:
                        lines = err.strip().splitlines()
                        if not lines or lines[-1] != "mvrank: interrupted" or err.count("interrupted") != 1:
                            failures.append(f"{label}: stderr does not end with one 'mvrank: interrupted': {err[-300:]}")
                    elif code not in (0, 1):      # the signal may arrive as the run ends
                        failures.append(f"{label}: status {code} after SIGINT: {err[-300:]}")
                    if took > EXIT_WITHIN:
                        failures.append(f"{label}: ended {took:.1f} s after its signal")
                failures += [f"{label}: {b}" for b in _outputs_whole(r["out"])]
                procs.remove(r)
                continue
            if r["sent"] is None and now - r["t0"] >= r["at"]:
                (os.killpg if r["group"] else os.kill)(p.pid, signal.SIGINT)
                r["sent"] = time.monotonic()
            elif r["sent"] is not None and now - r["sent"] > EXIT_WITHIN + 10:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
                failures.append(f"{label}: still running {EXIT_WITHIN + 10:.0f} s after its signal (killed)")
                procs.remove(r)
        time.sleep(0.02)
    return failures


def _all(tmp: Path, seed: int) -> list[str]:
    plan = list(enumerate(_plan(seed)))
    failures = []
    for i in range(0, len(plan), AT_ONCE):
        failures += _run_batch(plan[i:i + AT_ONCE], tmp)
    return failures


def test_the_plan_reaches_every_command_and_both_targets():
    plan = _plan(SEED)
    assert len(plan) == INTERRUPTS and {n for n, _, _ in plan} == set(COMMANDS)
    assert all(INSTANTS[0] <= at <= INSTANTS[1] for _, at, _ in plan) and {g for *_, g in plan} == {True, False}
    assert min(at for _, at, _ in plan) < 2 and max(at for _, at, _ in plan) > 15


@pytest.mark.slow
def test_thirty_interrupts_at_random_instants(tmp_path):
    failures = _all(tmp_path, SEED)
    assert not failures, failures


@pytest.mark.slow
def test_thirty_interrupts_with_the_cores_busy(tmp_path):
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(2)]
    try:
        failures = _all(tmp_path, SEED + 1)
    finally:
        for h in hogs:
            h.kill()
            h.wait()
    assert not failures, failures
