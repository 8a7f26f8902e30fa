#!/usr/bin/env python3
"""Which drives change the motor circuit's course (docs/navigation.md,
"What turns this body, measured").

Each case is networks/motor-circuit.json with one change, run on
scenes/chemotaxis.json with the hls backend; it prints the heading and the
distance from each run's summary.json, and for the klinotaxis cases the
mean approach to the attractant over eight start headings. Run from the
repository after `make build`:

    python3 scripts/turning-probe.py [--only NAME ...] [--work DIR]

Nothing here is part of the simulator: the probe only edits network files.
"""
import argparse
import copy
import json
import math
import pathlib
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parent.parent
LOCKWORM = ROOT / "build" / "bin" / "lockworm"
SCENE = ROOT / "scenes" / "chemotaxis.json"
BASE = json.loads((ROOT / "networks" / "motor-circuit.json").read_text())
SOURCE_MM = (2.0, 1.5)  # the attractant of scenes/chemotaxis.json
DRIVER = {"name": "DRIVE", "model": "graded", "rest_mV": 0.0}  # a depolarised neuron: output ~1
# A drive that is on only while a harsh touch of the tail lasts: it senses
# PVD's stimulus (PVD itself is ablated in those runs, so the touch does
# nothing else), 100 uN at 1 mV/uN from -45 mV, output ~1.
TIMED = {"name": "DRIVE", "model": "graded", "rest_mV": -45.0, "sense": "harsh_touch_posterior"}


def timed(seconds):
    return [{"type": "harsh_touch", "time_s": 4.0, "duration_s": seconds, "position": 0.9, "force_uN": 100.0}]


def held(net, excite=(), inhibit=(), driver=DRIVER):
    """A depolarised neuron exciting / inhibiting the named neurons at 1.9 nS."""
    net["neurons"].append(dict(driver))
    for post in excite:
        net["chemical"].append({"pre": "DRIVE", "post": post, "class": "excitatory", "nS": 1.9})
    for post in inhibit:
        net["chemical"].append({"pre": "DRIVE", "post": post, "class": "inhibitory", "nS": 1.9})


def silenced(net, prefix):
    for n in net["neurons"]:
        if n["name"].startswith(prefix):
            n["rest_mV"] = -120.0


def muscles_held(net, quadrants, last=8, driver=DRIVER, weight=1.99):
    net["neurons"].append(dict(driver))
    for k in range(1, last + 1):
        for q in quadrants:
            if q != "MVL" or k != 24:  # MVL24 does not exist
                net["muscle"].append({"neuron": "DRIVE", "muscle": f"{q}{k:02d}", "weight": weight})


def whole_body_ventral(net):
    """Every ventral muscle on, every dorsal one relaxed, while the drive lasts."""
    muscles_held(net, ["MVL", "MVR"], 24, TIMED)
    net["muscle"] += [{"neuron": "DRIVE", "muscle": f"{q}{k:02d}", "weight": -1.99}
                      for k in range(1, 25) for q in ("MDL", "MDR")]


def aib(net, excites="ASER", inhibits="ASEL"):
    """AIB from ASE, exciting DB_u1 (AIBR-DB1 in c302's table)."""
    net["neurons"].append({"name": "AIB", "model": "graded", "capacitance_pF": 5.0, "leak_nS": 0.5})
    net["chemical"] += [{"pre": excites, "post": "AIB", "class": "excitatory", "nS": 5.0},
                        {"pre": inhibits, "post": "AIB", "class": "inhibitory", "nS": 5.0},
                        {"pre": "AIB", "post": "DB_u1", "class": "excitatory", "nS": 1.9}]


def anterior_fields(net, field=1 / 6):
    """Units 2-12's B-type neurons sense the opposite side over the part of
    the body ahead of them (Wen et al. 2012's direction of coupling)."""
    for n in net["neurons"]:
        p = n.get("proprioceptor")
        if p and n["name"].startswith(("DB_u", "VB_u")):
            u = int(n["name"].split("_u")[1])
            if u > 1:
                p["to"] = (u - 1) / 12
                p["from"] = max(0.0, p["to"] - field)
                p["side"] = "ventral" if p["side"] == "dorsal" else "dorsal"


def head_bend_timed(on, off):
    def edit(net):
        anterior_fields(net, 1 / 12)
        held(net, [on], [off], TIMED)
    return edit


GAIN = ["driver.senses.attractant_mV_per_mM=1000"]
NO_PVD = ['driver.ablate=["PVD"]']
ABLATE_ASE = ['driver.ablate=["ASEL","ASER"]']
# name: (network edit or None, seconds, extra --set, klinotaxis assay?,
# stimuli or None, times at which to print the body's shape)
CASES = {
    "intact": (None, 12, [], False),
    "head-ventral": (lambda n: held(n, ["VB_u1"]), 12, [], False),
    "head-ventral-dorsal-off": (lambda n: held(n, ["VB_u1"], ["DB_u1"]), 12, [], False),
    "head-ventral-2-units": (lambda n: held(n, ["VB_u1", "VB_u2"]), 12, [], False),
    "ventral-3-units-dorsal-off": (lambda n: held(n, ["VB_u1", "VB_u2", "VB_u3"], ["DB_u1", "DB_u2", "DB_u3"]),
                                   12, [], False),
    "vd-silenced": (lambda n: silenced(n, "VD_"), 12, [], False),
    "dd-silenced": (lambda n: silenced(n, "DD_"), 12, [], False),
    "intact-20s": (None, 20, [], False),
    "ventral-muscles-1-8-20s": (lambda n: muscles_held(n, ["MVL", "MVR"]), 20, [], False),
    "dorsal-muscles-1-8-20s": (lambda n: muscles_held(n, ["MDL", "MDR"]), 20, [], False),
    "anterior-fields": (anterior_fields, 12, [], False),
    "anterior-fields-head-ventral": (lambda n: (anterior_fields(n), held(n, ["VB_u1"])), 12, [], False),
    "klinotaxis-shipped": (None, 30, [], True),
    "klinotaxis-shipped-gain": (None, 30, GAIN, True),
    "klinotaxis-aib": (aib, 30, GAIN, True),
    "klinotaxis-aib-ase-ablated": (aib, 30, GAIN + ABLATE_ASE, True),
    "klinotaxis-aib-ase-swapped": (lambda n: aib(n, "ASEL", "ASER"), 30, GAIN, True),
    "whole-body-ventral-4s": (whole_body_ventral, 10, NO_PVD, False, timed(4.0), (4, 5, 6, 8, 9)),
    "whole-body-ventral-4s-gain-40": (whole_body_ventral, 10, NO_PVD + ["driver.muscle_gain=40"], False, timed(4.0),
                                      (4, 5, 6, 8, 9)),
    "whole-body-ventral-2s": (whole_body_ventral, 10, NO_PVD, False, timed(2.0), (6, 7)),
    "anterior-unit-ahead": (lambda n: anterior_fields(n, 1 / 12), 14, NO_PVD, False, timed(3.0)),
    "anterior-unit-ahead-head-ventral-3s": (head_bend_timed("VB_u1", "DB_u1"), 14, NO_PVD, False, timed(3.0)),
    "anterior-unit-ahead-head-dorsal-3s": (head_bend_timed("DB_u1", "VB_u1"), 14, NO_PVD, False, timed(3.0)),
}


def bend(nose, t):
    """The midline's total turning (deg) and head-tail distance (body lengths) at time t."""
    i = min(range(len(nose["t"])), key=lambda k: abs(nose["t"][k] - t))
    x, y = nose["x"][i], nose["y"][i]
    a = [math.atan2(y[k + 1] - y[k], x[k + 1] - x[k]) for k in range(len(x) - 1)]
    turn = sum((a[k + 1] - a[k] + math.pi) % (2 * math.pi) - math.pi for k in range(len(a) - 1))
    length = sum(math.hypot(x[k + 1] - x[k], y[k + 1] - y[k]) for k in range(len(x) - 1))
    return math.degrees(turn), math.hypot(x[0] - x[-1], y[0] - y[-1]) / length


def run(work, name, heading, edit, seconds, sets, stimuli=None, shapes=()):
    out = work / f"{name}-{heading}"
    scene = SCENE
    if stimuli is not None:
        doc = json.loads(SCENE.read_text())
        doc["stimuli"] = stimuli
        scene = work / f"{name}.scene.json"
        scene.write_text(json.dumps(doc))
    cmd = [str(LOCKWORM), "run", str(scene), "--out", str(out), "--backend", "hls", "-q",
           "--set", f"run.duration_s={seconds}", "--set", f"worm.heading_deg={heading}"]
    if edit:
        net = copy.deepcopy(BASE)
        edit(net)
        path = work / f"{name}.json"
        path.write_text(json.dumps(net))
        cmd += ["--network", str(path)]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)
    summary = json.loads((out / "summary.json").read_text())
    nose = json.loads((out / "trajectory.wcon").read_text())["data"][0]
    to_source = [math.hypot(x[0] - SOURCE_MM[0], y[0] - SOURCE_MM[1]) for x, y in zip(nose["x"], nose["y"])]
    heading = summary["behaviour"]["heading"]["heading_deg"]
    shape = "".join("  at %g s: bend %+.0f deg, head-tail %.2f BL" % ((t,) + bend(nose, t)) for t in shapes)
    return heading, summary["distance_mm"], to_source[0] - to_source[-1], shape


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", choices=sorted(CASES), help="cases to run (default: all)")
    parser.add_argument("--work", type=pathlib.Path, help="folder for the runs (default: a temporary one)")
    args = parser.parse_args()
    if not LOCKWORM.exists():
        sys.exit(f"{LOCKWORM.relative_to(ROOT)} is missing: run `make build` first")
    work = args.work or pathlib.Path(tempfile.mkdtemp(prefix="turning-probe-"))
    work.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(2) as pool:
        for name in args.only or CASES:
            edit, seconds, sets, klinotaxis, *timing = CASES[name]
            headings = range(0, 360, 45) if klinotaxis else [0]
            results = list(pool.map(lambda h: run(work, name, h, edit, seconds, sets, *timing), headings))
            if klinotaxis:
                approach = sum(r[2] for r in results) / len(results)
                print(f"{name:32s} mean approach {approach:+.2f} mm over {len(results)} headings, {seconds} s")
            else:
                heading, distance, _, shape = results[0]
                course = " ".join("%+.0f" % h for h in heading[::2])
                print(f"{name:32s} heading {heading[-1]:+6.0f} deg  distance {distance:.2f} mm  ({seconds} s)")
                print(f"{'':32s} heading each second: {course}{shape}")


if __name__ == "__main__":
    main()
