#!/usr/bin/env python3
"""Whether the receptive fields cut short at the body's ends make the agar
gait depend on the rings (docs/locomotion.md, "Converged numerics").

Each case is networks/motor-circuit.json with the proprioceptive fields of
some units changed, run on a scene at 25, 33, 41, 50, 65, 75 and 100 rings
(hls, the scene's 6 s); it prints frequency (Hz), wavelength (BL) and speed
(mm/s) from each run's summary.json, and the spread over the rings. Run
from the repository after `make build`:

    python3 scripts/field-probe.py [--only NAME ...] [--work DIR]

Nothing here is part of the simulator: the probe only edits network files.
"""
import argparse
import copy
import json
import pathlib
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parent.parent
LOCKWORM = ROOT / "build" / "bin" / "lockworm"
BASE = json.loads((ROOT / "networks" / "motor-circuit.json").read_text())
RINGS = (25, 33, 41, 50, 65, 75, 100)
FIELD = 1 / 3  # the motor circuit's field length (body lengths)


def fields(net, classes, change):
    """change(from, to) -> (from, to) for the proprioceptors of the classes."""
    for n in net["neurons"]:
        p = n.get("proprioceptor")
        if p and n["name"].startswith(classes):
            p["from"], p["to"] = change(p["from"], p["to"])
    return net


def b_start_at_most(cap):
    """B-type fields start at most at `cap`, so none near the tail is shorter than 1 - cap."""
    return lambda net: fields(net, ("DB", "VB"), lambda a, b: (min(a, cap), b))


def a_head_full_length(net):
    """A-type fields cut short by the head keep the full length, starting at the head."""
    return fields(net, ("DA", "VA"), lambda a, b: (a, b) if b - a >= FIELD - 1e-9 else (0.0, FIELD))


def b_neighbour_gaps(nS):
    """Gap junctions between neighbouring units of each class (c302: DB2-DB3 6
    contacts, VB1-VB2 4, VB8-VB9 3, ...), all at nS."""
    def change(net):
        for c in ("DB", "VB", "DA", "VA"):
            net["gap"] += [{"a": f"{c}_u{i}", "b": f"{c}_u{i + 1}", "nS": nS} for i in range(1, 12)]
        return net
    return change


# name: (scene, change of the network)
CASES = {
    "shipped, forward": ("crawl-neural.json", lambda net: net),
    "shipped, backward": ("reverse-neural.json", lambda net: net),
    "shipped, swim": ("swim.json", lambda net: net),
    "B fields of 1/3 at the tail, forward": ("crawl-neural.json", b_start_at_most(1 - FIELD)),
    "B fields of 1/3 at the tail, swim": ("swim.json", b_start_at_most(1 - FIELD)),
    "B fields of at least 0.2, forward": ("crawl-neural.json", b_start_at_most(0.8)),
    "B fields of at least 0.2, swim": ("swim.json", b_start_at_most(0.8)),
    "A fields of 1/3 at the head, backward": ("reverse-neural.json", a_head_full_length),
    "neighbour gaps 0.02 nS, forward": ("crawl-neural.json", b_neighbour_gaps(0.02)),
    "neighbour gaps 0.02 nS, backward": ("reverse-neural.json", b_neighbour_gaps(0.02)),
}


def run(work, index, name, scene, network, rings):
    out = work / f"run{index}"
    cmd = [str(LOCKWORM), "run", str(ROOT / "scenes" / scene), "--network", str(network), "--out", str(out),
           "--backend", "hls", "-q", "--set", f"worm.rings={rings}"]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
    if done.returncode != 0:
        sys.exit(f"{name}, {rings} rings: {done.stderr.strip()}")
    s = json.loads((out / "summary.json").read_text())
    return s["frequency_hz"], s["wavelength_body_lengths"], s["speed_mm_per_s"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="case names to run (default all)")
    parser.add_argument("--work", type=pathlib.Path, help="folder for the runs (default a temporary one)")
    args = parser.parse_args()
    work = args.work or pathlib.Path(tempfile.mkdtemp(prefix="field-probe-"))
    work.mkdir(parents=True, exist_ok=True)
    cases = {k: v for k, v in CASES.items() if not args.only or k in args.only}
    jobs = []
    for name, (scene, change) in cases.items():
        network = work / f"{len(jobs)}.json"
        network.write_text(json.dumps(change(copy.deepcopy(BASE))))
        jobs += [(name, scene, network, r) for r in RINGS]
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda ij: run(work, ij[0], *ij[1]), enumerate(jobs)))
    print("| case | " + " | ".join(f"{r} rings" for r in RINGS) + " | spread (max/min - 1) |")
    print("|---|" + "---|" * (len(RINGS) + 1))
    for name in cases:
        rows = [res for job, res in zip(jobs, results) if job[0] == name]
        spread = [max(abs(r[i]) for r in rows) / max(min(abs(r[i]) for r in rows), 1e-12) - 1 for i in range(3)]
        cells = " | ".join(f"{f:.2f} / {w:.2f} / {v:.3f}" for f, w, v in rows)
        print(f"| {name} | {cells} | " + " / ".join(f"{100 * s:.0f} %" for s in spread) + " |")


if __name__ == "__main__":
    main()
