"""Tests of the Python package against the CLI it mirrors (run by ./scripts/test.sh).

The CLI binary is $PERINET_BIN (scripts/test.sh sets it), else target/release/perinet.
"""
import json
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import perinet

REPO = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
BIN = Path(os.environ.get("PERINET_BIN", TARGET / "release" / "perinet"))

# A small wavy network pulled apart biaxially: ~350 nodes, ~200 steps, well under a second.
SMALL = textwrap.dedent(
    """\
    version = 1
    seed = 3
    [network.generate]
    box_min = [-20.0, -20.0, -1.5]
    box_max = [20.0, 20.0, 1.5]
    gamma = 0.3
    families = [ { direction = "+x", count = 4 }, { direction = "+y", count = 4 } ]
    rotate = false
    [effects.bonds]
    [effects.breakage]
    [effects.contact]
    [effects.crosslinks]
    [effects.vdw]
    [loading]
    mode = "biaxial"
    velocity = 10.0
    grip_width = 5.0
    [run]
    duration = 1.2
    [output]
    history_every = 0.05
    vtk_every = 0.2
    """
)


def long_scene(duration):
    """The small network pulled slowly for `duration` ns (about 6 ms of run per ns)."""
    return (
        SMALL.replace("velocity = 10.0", "velocity = 0.2")
        .replace("duration = 1.2", f"duration = {duration}")
        .replace("vtk_every = 0.2", "vtk_every = 0.0")
    )


def cli(*args, cwd=None):
    if not BIN.exists():
        pytest.fail(f"no perinet binary at {BIN}: build it (cargo build --release) or set PERINET_BIN")
    return subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True, cwd=cwd)


@pytest.fixture
def small(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL)
    return path


def read_history(path):
    lines = Path(path).read_text().splitlines()
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    return header, rows


# --- scenes ---------------------------------------------------------------------------


BAD = ["negative_spacing", "horizon_below_spacing", "unknown_nested_key", "toml_syntax_error",
       "material_youngs_in_pa", "table_segment_beyond_horizon",
       "output_lammps_dump_path", "dt_above_bound", "missing_network"]


@pytest.mark.parametrize("case", BAD)
def test_a_bad_scene_raises_the_cli_message(case, tmp_path):
    path = REPO / "tests" / "bad" / f"{case}.toml"
    r = cli("run", path, "--out", tmp_path / "out", "--quiet")
    assert r.returncode == 2
    assert r.stderr.startswith("error: ")
    want = r.stderr[len("error: "):].rstrip("\n")
    with pytest.raises(perinet.SceneError) as e:
        scene = perinet.load(path)
        scene.check()  # the time-step bound is checked when the model is built
    assert str(e.value) == want
    assert isinstance(e.value, ValueError)
    # From a TOML string, under the name given, the same message.
    with pytest.raises(perinet.SceneError) as e2:
        perinet.loads(path.read_text(), path=str(path)).check()
    assert str(e2.value) == want


def test_a_missing_file_is_a_scene_error_naming_it(tmp_path):
    with pytest.raises(perinet.SceneError, match="nope.toml"):
        perinet.load(tmp_path / "nope.toml")


def test_check_gives_what_the_cli_prints(small):
    r = cli("check", small)
    assert r.returncode == 0, r.stderr
    want = json.loads(r.stdout[r.stdout.index("{"):])
    got = perinet.load(small).check()
    # Only the timings differ from one check to the next.
    assert got.pop("estimate").keys() == want.pop("estimate").keys()
    assert got == want
    assert got["dt_ns"] < got["dt_bound_ns"] and got["probe"]["steps"] == 50


def test_scene_from_a_string_and_the_default():
    s = perinet.loads(SMALL)
    assert s.path == "<string>"
    assert s.to_dict()["loading"]["velocity"] == 10.0
    d = perinet.default_scene()
    assert d.title.startswith("S2")
    assert "cut_half_width = 200.0" in perinet.DEFAULT_SCENE_TOML


# --- runs -----------------------------------------------------------------------------


def test_run_returns_the_history_summary_and_frames_it_wrote(small, tmp_path):
    out = tmp_path / "out"
    rows = []
    res = perinet.load(small).run(out=out, threads=1, progress=rows.append)
    assert res.out == str(out)
    header, text_rows = read_history(out / "history.csv")
    assert list(res.history) == header
    for k, name in enumerate(header):
        col = res.history[name]
        assert len(col) == len(text_rows)
        want = [r[k] for r in text_rows]
        if col.dtype == np.int64:
            assert col.tolist() == [int(v) for v in want], name
        else:
            # Exact doubles: the CSV holds shortest round-trip floats.
            assert col.tolist() == [float(v) for v in want], name
    assert res.history["broken_bonds"].dtype == np.int64
    assert res.history["broken_bonds"][-1] > 0, "the run did not break anything"
    assert res.summary == json.loads((out / "summary.json").read_text())
    assert res.summary["stopped"] is None
    # Frames: t = 0, every 0.2 ns, the end; arrays shaped by node.
    nodes = res.summary["derived"]["counts"]["nodes"]
    assert len(res.frames) == res.summary["vtk_frames"] >= 5
    assert [f.step for f in res.frames] == sorted(f.step for f in res.frames)
    assert res.frames[0].step == 0 and res.frames[-1].step == res.summary["steps"]
    for f in res.frames:
        assert f.positions.shape == (nodes, 3) and f.velocities.shape == (nodes, 3)
        assert f.damage.shape == (nodes,)
        assert (out / "vtk" / f"frame_{f.step:06d}.vtp").exists()
    assert res.frames[0].damage.max() == 0.0 and res.frames[-1].damage.max() > 0.0
    assert not np.array_equal(res.frames[0].positions, res.frames[-1].positions)
    # The progress callback saw every history row, in order.
    assert [p["step"] for p in rows] == res.history["step"].tolist()
    assert rows[-1]["steps"] == res.summary["steps"]
    assert [p["broken_bonds"] for p in rows] == res.history["broken_bonds"].tolist()
    assert [p["force_x_pN"] for p in rows] == res.history["force_x_pN"].tolist()


def test_the_same_run_as_the_cli(small, tmp_path):
    assert cli("run", small, "--out", tmp_path / "cli", "--quiet", "--threads", "1").returncode == 0
    res = perinet.load(small).run(out=tmp_path / "py", threads=2)
    assert (tmp_path / "py" / "history.csv").read_bytes() == (tmp_path / "cli" / "history.csv").read_bytes()
    assert res.summary["threads"] == 2


def test_run_without_an_output_folder_leaves_nothing(small, tmp_path, monkeypatch):
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    res = perinet.run(perinet.load(small))
    assert res.out is None
    assert len(res.frames) >= 5 and res.history["step"][-1] == res.summary["steps"]
    assert list(tmp.iterdir()) == []


def test_bad_arguments_are_clear():
    s = perinet.loads(SMALL)
    with pytest.raises(ValueError, match="threads = -1"):
        s.run(threads=-1)
    with pytest.raises(TypeError, match="perinet.Scene"):
        perinet.run("scene.toml")


def test_a_raising_callback_stops_the_run_and_propagates(tmp_path):
    out = tmp_path / "out"
    calls = []

    def cb(p):
        calls.append(p["step"])
        if len(calls) == 3:
            raise ZeroDivisionError("enough")

    scene = perinet.loads(long_scene(20.0))
    with pytest.raises(ZeroDivisionError, match="enough"):
        scene.run(out=out, threads=1, progress=cb)
    assert len(calls) == 3, "the callback was called after it raised"
    summary = json.loads((out / "summary.json").read_text())
    assert "ZeroDivisionError" in summary["stopped"], summary["stopped"]
    assert summary["steps"] < summary["derived"]["steps"]
    # The run waits for the callback at each row, so it stopped at the row that raised.
    _, rows = read_history(out / "history.csv")
    assert [int(r[0]) for r in rows] == calls
    assert summary["steps"] == calls[-1]


def test_the_gil_is_released_while_the_engine_runs():
    scene = perinet.loads(long_scene(60.0))
    done = {}
    t = threading.Thread(target=lambda: done.setdefault("res", scene.run(threads=1)))
    t.start()
    spins, t0 = 0, time.perf_counter()
    while t.is_alive():
        spins += 1
    elapsed = time.perf_counter() - t0
    t.join()
    assert done["res"].summary["stopped"] is None
    assert elapsed > 0.1, f"the run took only {elapsed:.3f} s: the test did not test"
    # Holding the GIL the run would leave this thread a few switch intervals at most.
    assert spins > 10_000 * elapsed, f"{spins} loop turns in {elapsed:.2f} s"


CHILD = """
import signal, sys, perinet
# A child started from a shell without job control inherits SIGINT ignored, and Python then
# installs no handler of its own: put back the one an interactive user has.
signal.signal(signal.SIGINT, signal.default_int_handler)
scene = perinet.loads(open(sys.argv[1]).read())
def cb(p):
    if p["step"] == 0:
        print("running", flush=True)
try:
    scene.run(out=sys.argv[2], threads=1, progress=cb)
except KeyboardInterrupt:
    print("KeyboardInterrupt reached Python", flush=True)
    raise
print("finished", flush=True)
"""


def test_ctrl_c_stops_the_run_cleanly_and_raises_keyboard_interrupt(tmp_path):
    scene = tmp_path / "long.toml"
    scene.write_text(long_scene(3000.0))  # about 20 s if nobody stops it
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-c", CHILD, str(scene), str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "running"
    time.sleep(0.3)
    t0 = time.perf_counter()
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=60)
    waited = time.perf_counter() - t0
    assert "KeyboardInterrupt reached Python" in stdout, (stdout, stderr)
    assert "finished" not in stdout
    assert p.returncode != 0 and "KeyboardInterrupt" in stderr
    assert waited < 5.0, f"the run took {waited:.1f} s to stop"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stopped"].startswith("interrupted by KeyboardInterrupt"), summary["stopped"]
    assert 0 < summary["steps"] < summary["derived"]["steps"]
    _, rows = read_history(out / "history.csv")
    assert int(rows[-1][0]) == summary["steps"], "the history ends at the row the run stopped"


# --- forces, export, pandas -------------------------------------------------------------


def test_forces_are_the_cli_forces(small, tmp_path):
    r = cli("forces", small, "--out", tmp_path / "f.csv", "--strain", "0.02,-0.01")
    assert r.returncode == 0, r.stderr
    want = json.loads(r.stdout)
    got = perinet.load(small).forces(strain=(0.02, -0.01))
    for k, v in want.items():
        assert got[k] == v, k
    _, rows = read_history(tmp_path / "f.csv")
    assert got["forces"].shape == (len(rows), 3)
    assert got["forces"].tolist() == [[float(x) for x in r[2:5]] for r in rows]
    assert got["fibre"].tolist() == [int(r[1]) for r in rows]
    assert np.abs(got["forces"]).max() > 0


def test_export_lammps_writes_what_the_cli_writes(small, tmp_path):
    r = cli("export-lammps", small, "--out", tmp_path / "cli", "--deck", "run")
    assert r.returncode == 0, r.stderr
    info = perinet.load(small).export_lammps(tmp_path / "py", deck="run")
    for name in ["data.perinet", "in.run"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    assert info["atoms"] == perinet.load(small).check()["counts"]["nodes"]
    assert any("contact" in w for w in info["warnings"])
    with pytest.raises(perinet.SceneError, match="deck"):
        perinet.load(small).export_lammps(tmp_path / "bad", deck="movie")


def test_the_history_as_a_dataframe(small, monkeypatch):
    res = perinet.load(small).run(threads=1)
    pd = pytest.importorskip("pandas")
    df = res.dataframe()
    assert list(df.columns) == list(res.history)
    assert df["force_x_pN"].tolist() == res.history["force_x_pN"].tolist()
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(ImportError, match="needs pandas"):
        res.dataframe()
    assert pd is not None
