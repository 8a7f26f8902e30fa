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


def held(net, excite=(), inhibit=()):
    """A depolarised neuron exciting / inhibiting the named neurons at 1.9 nS."""
    net["neurons"].append(dict(DRIVER))
    for post in excite:
        net["chemical"].append({"pre": "DRIVE", "post": post, "class": "excitatory", "nS": 1.9})
    for post in inhibit:
        net["chemical"].append({"pre": "DRIVE", "post": post, "class": "inhibitory", "nS": 1.9})


def silenced(net, prefix):
    for n in net["neurons"]:
        if n["name"].startswith(prefix):
            n["rest_mV"] = -120.0


def muscles_held(net, quadrants):
    net["neurons"].append(dict(DRIVER))
    for k in range(1, 9):
        for q in quadrants:
            net["muscle"].append({"neuron": "DRIVE", "muscle": f"{q}{k:02d}", "weight": 1.99})


def aib(net, excites="ASER", inhibits="ASEL"):
    """AIB from ASE, exciting DB_u1 (AIBR-DB1 in c302's table)."""
    net["neurons"].append({"name": "AIB", "model": "graded", "capacitance_pF": 5.0, "leak_nS": 0.5})
    net["chemical"] += [{"pre": excites, "post": "AIB", "class": "excitatory", "nS": 5.0},
                        {"pre": inhibits, "post": "AIB", "class": "inhibitory", "nS": 5.0},
                        {"pre": "AIB", "post": "DB_u1", "class": "excitatory", "nS": 1.9}]


def anterior_fields(net):
    """Units 2-12's B-type neurons sense the opposite side over the sixth of
    the body ahead of them (Wen et al. 2012's direction of coupling)."""
    for n in net["neurons"]:
        p = n.get("proprioceptor")
        if p and n["name"].startswith(("DB_u", "VB_u")):
            u = int(n["name"].split("_u")[1])
            if u > 1:
                p["to"] = (u - 1) / 12
                p["from"] = max(0.0, p["to"] - 1 / 6)
                p["side"] = "ventral" if p["side"] == "dorsal" else "dorsal"


GAIN = ["driver.senses.attractant_mV_per_mM=1000"]
ABLATE_ASE = ['driver.ablate=["ASEL","ASER"]']
# name: (network edit or None, seconds, extra --set, klinotaxis assay?)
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
}


def run(work, name, heading, edit, seconds, sets):
    out = work / f"{name}-{heading}"
    cmd = [str(LOCKWORM), "run", str(SCENE), "--out", str(out), "--backend", "hls", "-q",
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
    return summary["behaviour"]["heading"]["heading_deg"][-1], summary["distance_mm"], to_source[0] - to_source[-1]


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
            edit, seconds, sets, klinotaxis = CASES[name]
            headings = range(0, 360, 45) if klinotaxis else [0]
            results = list(pool.map(lambda h: run(work, name, h, edit, seconds, sets), headings))
            if klinotaxis:
                approach = sum(r[2] for r in results) / len(results)
                print(f"{name:32s} mean approach {approach:+.2f} mm over {len(results)} headings, {seconds} s")
            else:
                heading, distance, _ = results[0]
                print(f"{name:32s} heading {heading:+6.0f} deg  distance {distance:.2f} mm  ({seconds} s)")


if __name__ == "__main__":
    main()
