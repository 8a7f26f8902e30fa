#!/usr/bin/env python3
"""What the full connectome does with the motor circuit's class properties.

Issue 15 item 3 asks the whole somatic network to crawl. The connectome
circuit (neural/circuits.cpp) gives every contact the same conductance, and
docs/locomotion.md ("What does not work yet") shows that it never undulates.
This probe tests the next hypothesis without changing the code: keep every
neuron, synapse and junction of the tables, but give the ventral-cord motor
classes and the command interneurons the motor circuit's per-class
properties, taken from the motor circuit's own network file:

  * the engine's sigmoid (half-point and slope);
  * AVBL/R and AVAL/R: each half of the motor circuit's lumped AVB or AVA
    (capacitance and leak halved);
  * sensory neurons: the motor circuit's resting potential for them;
  * every (pre class, post class) pair that the motor circuit wires (for
    example AVB-DB gap, DB -> VD, VD -> VB) gives each post-synaptic neuron
    the motor circuit's per-unit conductance in total, split between its
    partners in proportion to their contacts in the tables; the ventral
    command gap junctions get the dorsal one's value (see --ventral-ratio);
  * neuromuscular junctions of DB, VB, DA, VA, DD, VD: each muscle gets the
    motor circuit's weight (+1 or -1) from each class in total, split by
    contacts;
  * B-type receptive fields start at the neuron's most anterior muscle and
    run the motor circuit's field length towards the tail (A-type: from the
    most posterior muscle towards the head), the motor circuit's own rule.

Every other connection keeps the tables' uniform per-contact conductance.
It writes the network with `lockworm network`, runs the cases below on hls
and prints frequency, wavelength, speed and displacement from each run's
summary. About 15 s on one core.

  scripts/connectome-class-probe.py [--lockworm build/bin/lockworm] [--keep DIR]
"""
import argparse
import collections
import json
import os
import re
import subprocess
import sys
import tempfile

MOTOR = ("DB", "VB", "DA", "VA", "DD", "VD")
CALIBRATED = MOTOR + ("AVB", "AVA")  # the classes whose pairs take the motor circuit's conductances
PER_CONTACT_NS = 0.0025  # ConnectomeOptions::synapse_nS and gap_nS (neural/connectome.hpp)


def klass(name):
    """The class a neuron or motor-circuit unit belongs to for calibration."""
    m = re.match(r"^(DB|VB|DA|VA|DD|VD|AS)(\d+|_u\d+)$", name)
    if m:
        return m.group(1)
    if name in ("AVBL", "AVBR", "AVB"):
        return "AVB"
    if name in ("AVAL", "AVAR", "AVA"):
        return "AVA"
    return name


def network(lockworm, source, path):
    subprocess.run([lockworm, "network", source, "--out", path], check=True, stdout=subprocess.DEVNULL)
    with open(path) as f:
        return json.load(f)


def calibrate(conn, motor, ventral_ratio):
    conn["engine"]["sigmoid_half_mV"] = motor["engine"]["sigmoid_half_mV"]
    conn["engine"]["sigmoid_slope_mV"] = motor["engine"]["sigmoid_slope_mV"]
    motor_neuron = {n["name"]: n for n in motor["neurons"]}
    sensor_rest = [n["rest_mV"] for n in motor["neurons"] if n.get("sense")][0]
    for n in conn["neurons"]:
        if n.get("sense"):
            n["rest_mV"] = sensor_rest
        if klass(n["name"]) in ("AVB", "AVA"):
            lumped = motor_neuron[klass(n["name"])]
            n["capacitance_pF"] = lumped["capacitance_pF"] / 2
            n["leak_nS"] = lumped["leak_nS"] / 2

    # The motor circuit's per-unit conductance of each class pair it wires.
    def wired(a, b):
        return a in CALIBRATED and b in CALIBRATED

    chem = {(klass(s["pre"]), klass(s["post"])): s["nS"] for s in motor["chemical"]
            if wired(klass(s["pre"]), klass(s["post"]))}
    gap = {(klass(g["a"]), klass(g["b"])): g["nS"] for g in motor["gap"] if wired(klass(g["a"]), klass(g["b"]))}
    if ventral_ratio is not None:
        gap[("AVB", "VB")] = gap[("AVB", "DB")] * ventral_ratio
        gap[("AVA", "VA")] = gap[("AVA", "DA")] * ventral_ratio

    def share(edges, table, key, post, store):
        """Each post-synaptic neuron's total from a wired class pair is the
        motor circuit's per-unit value, split by contact counts."""
        total = collections.Counter()
        for e in edges:
            if key(e) in table:
                total[(key(e), post(e))] += e["nS"] / PER_CONTACT_NS
        for e in edges:
            if key(e) in table:
                store(e, table[key(e)] * (e["nS"] / PER_CONTACT_NS) / total[(key(e), post(e))])

    def set_nS(e, value):
        e["nS"] = value

    share(conn["chemical"], chem, lambda s: (klass(s["pre"]), klass(s["post"])), lambda s: s["post"], set_nS)
    for g in conn["gap"]:  # the pre-class of a wired pair first
        if (klass(g["b"]), klass(g["a"])) in gap:
            g["a"], g["b"] = g["b"], g["a"]
    share(conn["gap"], gap, lambda g: (klass(g["a"]), klass(g["b"])), lambda g: g["b"], set_nS)

    total = collections.Counter()
    for m in conn["muscle"]:
        if klass(m["neuron"]) in MOTOR:
            total[(klass(m["neuron"]), m["muscle"])] += abs(m["weight"])
    for m in conn["muscle"]:
        if klass(m["neuron"]) in MOTOR:
            m["weight"] = (1.0 if m["weight"] > 0 else -1.0) * abs(m["weight"]) / total[(klass(m["neuron"]), m["muscle"])]

    db1 = motor_neuron["DB_u1"]["proprioceptor"]
    field = db1["to"] - db1["from"]
    first = collections.defaultdict(lambda: 99)
    last = collections.defaultdict(lambda: -1)
    for m in conn["muscle"]:
        k = int(m["muscle"][3:])
        first[m["neuron"]] = min(first[m["neuron"]], k)
        last[m["neuron"]] = max(last[m["neuron"]], k)
    for n in conn["neurons"]:
        p = n.get("proprioceptor")
        if not p or n["name"] not in first:
            continue
        front, back = (first[n["name"]] - 1) / 24, last[n["name"]] / 24
        if klass(n["name"]) in ("DB", "VB"):
            p["from"], p["to"] = front, min(1.0, front + field)
        else:
            p["from"], p["to"] = max(0.0, back - field), back
    return conn


CASES = [
    ("agar, forward, 6 s", "scenes/connectome.json", 6, []),
    ("agar, forward, 12 s", "scenes/connectome.json", 12, []),
    ("agar, backward, 6 s", "scenes/connectome.json", 6, ["--set", "driver.command=backward"]),
    ("agar, DB and VB ablated, 6 s", "scenes/connectome.json", 6, ["--set", 'driver.ablate=["DB","VB"]']),
    ("water, forward, 6 s", "scenes/swim.json", 6, []),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lockworm", default="build/bin/lockworm")
    ap.add_argument("--keep", help="folder for the network file and the runs (default: a temporary one)")
    ap.add_argument("--ventral-ratio", type=float, default=1.0,
                    help="ventral/dorsal command gap conductance (the motor circuit's is c302's 39/16; default 1)")
    args = ap.parse_args()
    if not os.path.exists(args.lockworm):
        sys.exit(f"{args.lockworm}: not found; build lockworm first (cmake --build build) or pass --lockworm")
    out = args.keep or tempfile.mkdtemp(prefix="connectome-class-probe-")
    os.makedirs(out, exist_ok=True)
    conn = network(args.lockworm, "connectome", os.path.join(out, "connectome.json"))
    motor = network(args.lockworm, "motor-circuit", os.path.join(out, "motor-circuit.json"))
    path = os.path.join(out, "connectome-class.json")
    with open(path, "w") as f:
        json.dump(calibrate(conn, motor, args.ventral_ratio), f, indent=1)
    print(f"network: {path}")
    print("| case | Hz | BL | mm/s | displacement mm | wave |")
    print("|---|---|---|---|---|---|")
    for i, (label, scene, seconds, extra) in enumerate(CASES):
        run = os.path.join(out, f"run{i}")
        subprocess.run([args.lockworm, "run", scene, "--backend", "hls", "--network", path, "--duration", str(seconds),
                        "--out", run, "-q", *extra], check=True)
        with open(os.path.join(run, "summary.json")) as f:
            s = json.load(f)
        wave = {1.0: "head to tail", -1.0: "tail to head"}.get(s["wave_direction"], "none")
        print(f"| {label} | {s['frequency_hz']:.2f} | {s['wavelength_body_lengths']:.2f} | "
              f"{s['speed_mm_per_s']:.3f} | {s['displacement_mm']:.3f} | {wave} |")


if __name__ == "__main__":
    main()
