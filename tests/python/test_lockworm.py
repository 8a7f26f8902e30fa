"""The lockworm Python module against the lockworm program: the same scene
run both ways gives the same files byte for byte; the tables read as numpy
arrays hold the CSV's values; a Simulation stepped from Python passes
through the states the run recorded; bad scenes fail as the program does.

Run from the repository's root folder with Debian's interpreter, the
module on PYTHONPATH and the program in LOCKWORM_CLI (ctest -R python does).
"""

import copy
import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import lockworm

CLI = os.environ.get("LOCKWORM_CLI", "build/bin/lockworm")
TOUCH = "tests/cli/neural-touch-control.json"  # hls, 0.05 s, a 0 uN touch (stimuli.csv)
SHORT = "tests/cli/neural-short.json"          # rtl, 0.05 s, no stimuli


def cli(*args):
    return subprocess.run([CLI, *args], capture_output=True, text=True)


def files(folder):
    return sorted(os.listdir(folder))


def assert_same_files(a, b):
    assert files(a) == files(b)
    for name in files(a):
        with open(os.path.join(a, name), "rb") as fa, open(os.path.join(b, name), "rb") as fb:
            assert fa.read() == fb.read(), f"{name} differs between {a} and {b}"


def csv_floats(path):
    """The CSV read by the csv module alone: header, and rows as floats."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(c) for c in r] for r in rows[1:]])


def csv_rows(path):
    with open(path, newline="") as f:
        return list(csv.reader(f))


@pytest.fixture(scope="module")
def touch_runs(tmp_path_factory):
    """The touch-control scene run by the program and by the module."""
    base = tmp_path_factory.mktemp("touch")
    r = cli("run", TOUCH, "--out", str(base / "cli"), "--quiet")
    assert r.returncode == 0, r.stderr
    summary = lockworm.run(TOUCH, out=base / "py")
    return base / "cli", base / "py", summary


def test_run_writes_the_programs_files_byte_for_byte(touch_runs):
    a, b, summary = touch_runs
    # summary.json holds only what the simulation determines (no wall time),
    # so it is compared whole with the rest.
    assert {"summary.json", "trajectory.csv", "neurons.csv", "muscles.csv", "stimuli.csv", "trajectory.wcon",
            "scene.resolved.json", "report.html"} <= set(files(a))
    assert_same_files(a, b)
    with open(a / "summary.json") as f:
        assert summary == json.load(f)


def test_a_changed_dict_runs_as_the_programs_set_backend_and_duration(tmp_path):
    r = cli("run", SHORT, "--out", str(tmp_path / "cli"), "--quiet", "--backend", "float", "--duration", "0.03",
            "--set", "driver.command_mV=55")
    assert r.returncode == 0, r.stderr
    scene = lockworm.load_scene(SHORT)
    scene["driver"]["command_mV"] = 55
    summary = lockworm.run(scene, out=tmp_path / "dict", backend="float", duration=0.03)
    assert summary["backend"] == "float" and summary["neural_steps"] == 30
    assert_same_files(tmp_path / "cli", tmp_path / "dict")
    # The same change as the program's --set, on the file itself.
    lockworm.run(SHORT, out=tmp_path / "set", backend="float", duration=0.03, set={"driver.command_mV": 55})
    assert_same_files(tmp_path / "cli", tmp_path / "set")


def test_tables_hold_the_csv_values(touch_runs):
    _, b, _ = touch_runs
    out = lockworm.read_outputs(b)
    for name, table in [("trajectory.csv", out.trajectory), ("neurons.csv", out.neurons),
                        ("muscles.csv", out.muscles)]:
        header, values = csv_floats(b / name)
        assert table.columns == header
        assert table.values.shape == values.shape and values.shape[0] > 1
        assert np.array_equal(table.values, values)
        assert np.array_equal(table[header[-1]], values[:, -1])
    header, values = csv_floats(b / "trajectory.csv")
    positions = out.positions()
    assert positions.shape == (values.shape[0], out.summary["nodes"], 3)
    assert np.array_equal(positions[:, 7, 2], values[:, header.index("n7_z_m")])
    assert out.neuron_names == [c[:-3] for c in csv_rows(b / "neurons.csv")[0][1:]]
    assert out.neurons.columns[1:] == [n + "_mV" for n in out.neuron_names]
    assert out.muscles.columns[1:] == lockworm.muscle_names
    # stimuli.csv has text columns: each column on its own.
    rows = csv_rows(b / "stimuli.csv")
    assert out.stimuli.columns == rows[0]
    assert list(out.stimuli["event"]) == [r[rows[0].index("event")] for r in rows[1:]] == ["on", "off"]
    assert np.array_equal(out.stimuli["time_s"], [float(r[0]) for r in rows[1:]])
    assert out.scene == json.load(open(b / "scene.resolved.json"))


def g9(values):
    """Numbers as the CSV writer prints them (9 significant digits)."""
    return [format(float(v), ".9g") for v in values]


def test_a_stepped_simulation_passes_through_the_recorded_states(touch_runs):
    _, b, _ = touch_runs
    trajectory, neurons, muscles = csv_rows(b / "trajectory.csv"), csv_rows(b / "neurons.csv"), csv_rows(b / "muscles.csv")
    sim = lockworm.Simulation(TOUCH)
    assert sim.neuron_names == [c[:-3] for c in neurons[0][1:]]
    assert g9(sim.body_positions().ravel()) == trajectory[1][1:]  # the initial frame
    frames = {row[0]: row[1:] for row in trajectory[1:]}
    checked = 0
    for n in (10, 13, 27):  # 10, 23, 50 steps: frames at 10, 50 ms (every 10 physics steps)
        sim.step(n)
        steps = sim.neural_steps
        assert g9(sim.neuron_voltages()) == neurons[steps][1:], f"neurons after {steps} steps"
        assert g9(sim.muscle_activations()) == muscles[steps][1:], f"muscles after {steps} steps"
        if format(sim.time, ".9g") in frames:
            assert g9(sim.body_positions().ravel()) == frames[format(sim.time, ".9g")]
            checked += 1
    assert checked == 2 and sim.neural_steps == 50
    assert sim.midline().shape[1] == 2
    assert sim.time == pytest.approx(0.05)


def test_touch_from_python_acts_as_the_scenes_touch(tmp_path):
    """A touch given by Simulation.touch() at 10 ms does what the same touch
    in the scene's stimuli[] does in a run, and something else than none."""
    touch = {"type": "touch", "time_s": 0.01, "duration_s": 0.02, "position": 0.05, "force_uN": 2.0}
    scene = lockworm.load_scene(SHORT)
    scene["stimuli"] = [touch]
    lockworm.run(scene, out=tmp_path / "run", backend="hls", report=False)
    neurons = csv_rows(tmp_path / "run" / "neurons.csv")
    sim = lockworm.Simulation(SHORT, backend="hls")
    sim.step(10)
    sim.touch(position=0.05, force_uN=2.0, duration_s=0.02, kind="gentle")
    sim.step(40)
    assert g9(sim.neuron_voltages()) == neurons[50][1:]
    untouched = lockworm.Simulation(SHORT, backend="hls").step(50)
    assert g9(untouched.neuron_voltages()) != neurons[50][1:]
    with pytest.raises(ValueError, match="allowed: gentle, harsh, tap"):
        sim.touch(kind="pinch")
    # Stimuli added from Python are read by the scene's own stimulus reader.
    with pytest.raises(ValueError, match=r"^add_stimulus: forse_uN: unknown key; allowed here: type, time_s"):
        sim.add_stimulus({"type": "touch", "forse_uN": 1.0})
    with pytest.raises(ValueError, match=r"^add_stimulus: position: 2 is out of range"):
        sim.touch(position=2)
    with pytest.raises(ValueError, match="no sensory channel here"):
        sim.add_stimulus({"type": "chemical"})


def test_inject_drives_a_neuron_as_the_command_does(tmp_path):
    """The forward command is command_mV of drive to AVB: the same drive
    injected from Python into a scene without command gives the same run."""
    forward = lockworm.Simulation(SHORT, backend="hls").step(40)
    sim = lockworm.Simulation(SHORT, backend="hls", set={"driver.command": "none"})
    avb = [n for n in sim.neuron_names if n.startswith("AVB")]
    assert avb
    for n in avb:
        sim.inject(n, 60.0)
    sim.step(40)
    assert np.array_equal(sim.neuron_voltages(), forward.neuron_voltages())
    assert np.array_equal(sim.body_positions(), forward.body_positions())
    none = lockworm.Simulation(SHORT, backend="hls", set={"driver.command": "none"}).step(40)
    assert not np.array_equal(none.neuron_voltages(), forward.neuron_voltages())
    with pytest.raises(ValueError, match="NOPE"):
        sim.inject("NOPE", 1.0)


def test_two_halves_step_as_one(tmp_path):
    a = lockworm.Simulation(TOUCH).step(20).step(17)
    b = lockworm.Simulation(TOUCH).step(37)
    assert np.array_equal(a.body_positions(), b.body_positions())
    assert np.array_equal(a.neuron_voltages(), b.neuron_voltages())


def error_of(*args):
    r = cli(*args)
    assert r.returncode == 2
    prefix = "lockworm: error: "
    assert r.stderr.startswith(prefix)
    return r.stderr[len(prefix):].strip()


@pytest.mark.parametrize("scene", ["bad-unknown-key.json", "bad-range.json", "bad-type.json", "bad-neural-dt.json"])
def test_bad_scenes_raise_the_programs_message(scene, tmp_path):
    path = "tests/cli/" + scene
    expected = error_of("check", path)
    with pytest.raises(ValueError) as e:
        lockworm.check(path)
    assert str(e.value) == expected
    document = lockworm.load_scene(path)  # read, not checked
    with pytest.raises(ValueError) as e:
        lockworm.check(copy.deepcopy(document))
    assert str(e.value) == expected
    with pytest.raises(ValueError) as e:
        lockworm.run(document, out=tmp_path / "out")
    assert str(e.value) == expected
    assert not os.path.exists(tmp_path / "out") and not os.path.exists(tmp_path / "out.partial")


def test_a_bad_key_in_a_dict_is_named():
    scene = lockworm.load_scene(SHORT)
    scene["worm"]["ringz"] = 20
    with pytest.raises(ValueError, match=r"tests/cli/neural-short.json: worm.ringz"):
        lockworm.check(scene)
    with pytest.raises(ValueError, match=r"<scene>: driver.backend"):
        lockworm.Simulation({"driver": {"type": "neural", "backend": "vhdl"}})
    with pytest.raises(ValueError, match="not valid JSON"):
        lockworm.load_scene("tests/cli/bad-syntax.json")
    with pytest.raises(ValueError, match="no neural engine"):
        lockworm.Simulation("tests/cli/short-crawl.json")
    with pytest.raises(ValueError, match="duration"):
        lockworm.run(SHORT, out="never", duration=-1)
    assert lockworm.check(SHORT) == cli("check", SHORT).stdout.strip().split(": ", 1)[1]


def test_the_example_runs():
    r = subprocess.run([sys.executable, "examples/touch_response.py", "--crawl", "0.2", "--after", "0.2"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0].endswith("neurons on hls") and "crawling" in lines[1] and "after touch" in lines[2]


def test_ctrl_c_stops_a_run_with_nothing_written(tmp_path):
    """SIGINT during lockworm.run (the GIL released) raises KeyboardInterrupt
    between two steps and leaves no output folder, as the program does."""
    out = tmp_path / "long"
    code = f"import lockworm; lockworm.run({SHORT!r}, out={str(out)!r}, backend='hls', duration=600)"
    p = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    try:
        staging = tmp_path / "long.partial"
        for _ in range(300):  # until the run has started writing
            if staging.exists():
                break
            time.sleep(0.05)
        assert staging.exists()
        time.sleep(0.3)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=60)
    finally:
        p.kill()
    assert p.returncode != 0 and "KeyboardInterrupt" in err
    assert not out.exists() and not staging.exists()


def test_stepping_releases_the_gil():
    """Another Python thread keeps running while a Simulation steps: its
    longest pause is short next to the step() call (a held GIL would stop
    it for the whole call). The step count is calibrated on this machine so
    the call lasts about half a second however fast the host is."""
    sim = lockworm.Simulation(SHORT, backend="hls")
    begun = time.perf_counter()
    sim.step(100)
    per_step = (time.perf_counter() - begun) / 100
    steps = max(300, int(0.5 / per_step))
    stepping = threading.Thread(target=sim.step, args=(steps,))
    start = last = time.perf_counter()
    longest = 0.0
    stepping.start()  # returns once the new thread lets go of the GIL
    while stepping.is_alive():
        now = time.perf_counter()
        longest, last = max(longest, now - last), now
    took = time.perf_counter() - start
    assert sim.neural_steps == 100 + steps
    assert longest < took / 4, (steps, took, longest)
