#!/usr/bin/env python3
"""Which unit of the motor circuit sets the rhythm in each medium
(docs/locomotion.md, "Where the swimming rhythm comes from").

For each case it runs the motor circuit (hls, 8 s) and prints, for the
dorsal and the ventral B-type neuron of each of the 12 units, how often it
switches on (on-switches per second after the first 2 s, read from the
run's neurons.csv), next to the summary's frequency (Hz), wavelength (BL)
and speed (mm/s). A unit that switches at the body's rate is entrained; one
that switches faster runs a rhythm of its own.

The cases: the shipped agar crawl, water swim and backward crawl, the
swim's scene in liquids of 1, 3 and 10 Pa s, and both media with the
B-type receptors
whose fields the tail cuts short (units 10-12) given a gain scaled by
(sensed length / full length)^0.65, a network-file change only; and the
nearest lead to the published gaits, Boyle, Berri & Cohen's rules with a
softer body and activation-dependent muscle damping (bbc_rules, BBC_BODY).
The backward cases print the A-type neurons (DA, VA) instead. Run from
the repository after `make build`:

    python3 scripts/unit-rhythm-probe.py [--only NAME ...] [--work DIR]

Nothing here is part of the simulator: the probe only edits network files
and passes scene settings.
"""
import argparse
import copy
import csv
import json
import pathlib
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parent.parent
LOCKWORM = ROOT / "build" / "bin" / "lockworm"
BASE = json.loads((ROOT / "networks" / "motor-circuit.json").read_text())
UNITS = 12
FIELD_UNITS = 4          # the motor circuit's field: a third of the body
STRETCH_GAIN_MV = 250.0  # the neural driver's default driver.stretch_gain_mV
TAIL_EXPONENT = 0.65
SETTLE_S = 2.0


def tail_compensated(net):
    """B-type receptors cut short by the tail: gain scaled by (n / N)^p."""
    for n in net["neurons"]:
        p = n.get("proprioceptor")
        if not p or not n["name"].startswith(("DB_", "VB_")):
            continue
        sensed = round((p["to"] - p["from"]) * UNITS)
        if sensed < FIELD_UNITS:
            p["gain_mV"] = STRETCH_GAIN_MV * (sensed / FIELD_UNITS) ** TAIL_EXPONENT
    return net


def bbc_fields(net, full=6, b_gain=350.0, a_gain=450.0, exponent=0.5, gradient=0.0, nmj=1.0):
    """Boyle, Berri & Cohen 2012's rules on the motor circuit (worm.cc):
    fields of `full` units (B-type towards the tail, A-type mirrored towards
    the head), a field cut short by the body's end scaled by
    (sensed/full)^exponent (theirs: 0.5), their stretch weight 0.4 + 0.08 i
    (rising towards the tail for the B-type, towards the head for the
    A-type) blended in by `gradient`, and their neuromuscular gradient 1 - 0.6 m/24
    (normalised to a mean of 1; BBC's extra / 1.5 on the head muscle left
    out) blended in by `nmj`; per-class gains b_gain and a_gain (mV)."""
    for n in net["neurons"]:
        p = n.get("proprioceptor")
        if not p:
            continue
        unit = int(n["name"].split("_u")[1])
        if n["name"].startswith(("DB_", "VB_")):
            p["from"] = (unit - 1) / UNITS
            p["to"] = min(1.0, p["from"] + full / UNITS)
            gain, weight = b_gain, (0.4 + 0.08 * (unit - 1)) / 0.84
        elif n["name"].startswith(("DA_", "VA_")):
            p["to"] = unit / UNITS
            p["from"] = max(0.0, p["to"] - full / UNITS)
            gain, weight = a_gain, (0.4 + 0.08 * (UNITS - unit)) / 0.84
        else:
            continue
        sensed = round((p["to"] - p["from"]) * UNITS)
        p["gain_mV"] = gain * ((1 - gradient) + gradient * weight) * (sensed / full) ** exponent
    mean = 1.0 - 0.6 * 11.5 / 24
    for m in net["muscle"]:
        index = int(m["muscle"][3:]) - 1
        scale = (1 - nmj) + nmj * (1.0 - 0.6 * index / 24) / mean
        m["weight"] = max(-1.99, min(1.99, m["weight"] * scale))
    return net


def bbc_rules(net):
    """BBC's rules as in the lead (docs/locomotion.md): fields of 6 units,
    their sqrt tail scaling and neuromuscular gradient, no stretch
    gradient, gains B 350 mV and A 450 mV (tuned)."""
    return bbc_fields(net)


# The body that goes with bbc_rules (tuned by a random search, see the doc):
# a softer body (E near Sznitman et al. 2010's 3.8 kPa), weaker muscles, and
# muscle dashpots that grow with activation (worm.active_damping).
BBC_BODY = ["worm.young_modulus_pa=3704", "worm.muscle_spring.k1=0.04744", "worm.muscle_spring.damping=0.00844",
            "worm.active_damping=0.0114", "driver.muscle_gain=5.30738", "driver.stretch_gain_mV=350"]

CASES = {
    "agar": ("crawl-neural.json", None, []),
    "water": ("swim.json", None, []),
    "backward": ("reverse-neural.json", None, []),
    "1-Pa-s": ("swim.json", None, ["medium.viscosity_pa_s=1"]),
    "3-Pa-s": ("swim.json", None, ["medium.viscosity_pa_s=3"]),
    "10-Pa-s": ("swim.json", None, ["medium.viscosity_pa_s=10"]),
    "agar-tail-comp": ("crawl-neural.json", tail_compensated, []),
    "agar-tail-comp-50-rings": ("crawl-neural.json", tail_compensated, ["worm.rings=50"]),
    "water-tail-comp": ("swim.json", tail_compensated, []),
    "agar-bbc-rules": ("crawl-neural.json", bbc_rules, BBC_BODY),
    "agar-bbc-rules-50-rings": ("crawl-neural.json", bbc_rules, BBC_BODY + ["worm.rings=50"]),
    "water-bbc-rules": ("swim.json", bbc_rules, BBC_BODY),
    "backward-bbc-rules": ("reverse-neural.json", bbc_rules, BBC_BODY),
}


def switch_rates(neurons_csv, classes):
    """On-switches per second of each class's unit neurons after SETTLE_S."""
    with open(neurons_csv, newline="") as f:
        rows = csv.reader(f)
        header = next(rows)
        cols = {cls: [header.index(f"{cls}_u{u}_mV") for u in range(1, UNITS + 1)] for cls in classes}
        t0 = t1 = None
        on = {cls: [None] * UNITS for cls in cols}
        count = {cls: [0] * UNITS for cls in cols}
        for row in rows:
            t = float(row[0])
            if t < SETTLE_S:
                continue
            t0 = t if t0 is None else t0
            t1 = t
            for cls, idx in cols.items():
                for u, c in enumerate(idx):
                    now = float(row[c]) > -25.0  # mid-band of the -30 / -20 mV latch
                    if on[cls][u] is not None and now and not on[cls][u]:
                        count[cls][u] += 1
                    on[cls][u] = now
    span = t1 - t0
    return {cls: [k / span for k in ks] for cls, ks in count.items()}


def run_case(name, work):
    scene, edit, sets = CASES[name]
    out = work / name
    cmd = [str(LOCKWORM), "run", str(ROOT / "scenes" / scene), "--out", str(out), "--backend", "hls",
           "--duration", "8"]
    if edit:
        net = work / f"{name}.network.json"
        net.write_text(json.dumps(edit(copy.deepcopy(BASE))))
        cmd += ["--network", str(net)]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        return name, None, r.stderr.strip().splitlines()[-1:]
    summary = json.loads((out / "summary.json").read_text())
    classes = ("DA", "VA") if scene.startswith("reverse") else ("DB", "VB")
    return name, summary, switch_rates(out / "neurons.csv", classes)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", nargs="+", choices=sorted(CASES), help="run only these cases")
    ap.add_argument("--work", type=pathlib.Path, help="keep the runs here (default: a temporary folder)")
    args = ap.parse_args()
    if not LOCKWORM.exists():
        sys.exit(f"{LOCKWORM} is missing: run `make build` first")
    names = args.only or list(CASES)
    with tempfile.TemporaryDirectory() as tmp:
        work = args.work or pathlib.Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        with ThreadPoolExecutor(2) as pool:
            results = list(pool.map(lambda n: run_case(n, work), names))
    print(f"on-switches per second after {SETTLE_S:g} s, units 1 (head) to 12 (tail)")
    for name, summary, rates in results:
        if summary is None:
            print(f"{name}: failed: {' '.join(rates)}")
            continue
        print(f"{name}: {summary['frequency_hz']:.3f} Hz, {summary['wavelength_body_lengths']:.3f} BL, "
              f"{summary['speed_mm_per_s']:.4f} mm/s")
        for cls, r in rates.items():
            print(f"  {cls} " + " ".join(f"{x:.2f}" for x in r))


if __name__ == "__main__":
    main()
