#!/usr/bin/python3
"""A gentle touch to the head of a crawling worm, from Python.

Loads scenes/crawl-neural.json (the motor circuit driving the body), lets it
crawl, touches the head (ALM/AVM), and prints what the command interneurons
and the body do: AVA's potential rising and the nose's speed along the body
turning negative (a reversal). Run from the repository's root folder:

    PYTHONPATH=build/python /usr/bin/python3 examples/touch_response.py
    ... --crawl 2 --after 1 --backend hls        (seconds before and after the touch)
"""

import argparse
import os

import numpy as np

import lockworm

here = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scene", default=os.path.relpath(os.path.join(here, "..", "scenes", "crawl-neural.json")))
parser.add_argument("--backend", default="hls", help="rtl, hls or float (default hls, bit-exact with rtl)")
parser.add_argument("--crawl", type=float, default=2.0, help="simulated seconds before the touch")
parser.add_argument("--after", type=float, default=1.0, help="simulated seconds after the touch")
parser.add_argument("--force", type=float, default=1.0, help="touch force (uN)")
args = parser.parse_args()

sim = lockworm.Simulation(lockworm.load_scene(args.scene), backend=args.backend)
commands = [n for n in sim.neuron_names if n.startswith(("AVA", "AVB"))]


def nose_speed(before, after, seconds):
    """Speed of the nose along the body's axis (head minus second midline
    point): positive forward, negative backward (um/s)."""
    axis = before[0] - before[1]
    axis /= np.linalg.norm(axis)
    return 1e6 * float(np.dot(after[0] - before[0], axis)) / seconds


def report(label, window=0.2):
    start = sim.midline()
    sim.advance(window)
    volts = ", ".join(f"{n} {sim.voltage(n):6.1f} mV" for n in commands)
    print(f"t = {sim.time:5.2f} s  {label:<14} nose {nose_speed(start, sim.midline(), window):+7.1f} um/s  {volts}")


print(f"{args.scene}: {len(sim.neuron_names)} neurons on {sim.backend}")
sim.advance(max(args.crawl - 0.2, 0.0))
report("crawling")
sim.touch(position=0.05, force_uN=args.force, duration_s=0.5, kind="gentle")
for _ in range(max(1, round(args.after / 0.2))):
    report("after touch")
