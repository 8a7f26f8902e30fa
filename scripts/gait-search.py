#!/usr/bin/env python3
"""Search the motor circuit's proprioceptive rules and body for a gait that
adapts (docs/locomotion.md, "A search with Boyle, Berri & Cohen's stretch
gradient").

Each configuration is a network file written from networks/motor-circuit.json
plus scene settings, run on hls for 8 s on agar (`scenes/crawl-neural.json`)
and in water (`scenes/swim.json`); with --converged also on agar at 50 rings.
It is scored against the published ends (Fang-Yen et al. 2010: swimming
1.7-2 Hz and about 1.5 body lengths, crawling 0.3-0.5 Hz and about 0.65 BL)
and against a locked chain (every B-type neuron switching on at the same
rate). The rules are Boyle, Berri & Cohen 2012's (worm.cc), each blended in
by a knob: B-type fields `full` units towards the tail (A-type mirrored),
a cut field's gain scaled by (sensed / full)^exp, their stretch weight
0.4 + 0.08 i blended by `grad`, their neuromuscular gradient blended by `nmj`.
The body knobs are Young's modulus, the muscle spring's k1 and damping, the
active damping (`worm.active_damping`), the muscle gain and the command.

    python3 scripts/gait-search.py random N [--seed S] [--converged]
    python3 scripts/gait-search.py refine CENTRE.json N [--seed S] [--converged]
    python3 scripts/gait-search.py check CONFIG.json

`random` samples the space, `refine` perturbs the best so far from a centre,
both append every configuration to --log (JSON lines) and print each new
best; `check` prints one configuration's gait and each unit's switching rate
on agar, at 50 rings, at half the step, on float, in water (25 and 50
rings) and backwards. About one configuration a second on two cores.
Nothing here is part of the simulator: it only writes network files and
passes scene settings.
"""
import argparse
import copy
import importlib.util
import json
import math
import pathlib
import random
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

ROOT = pathlib.Path(__file__).resolve().parent.parent
LOCKWORM = ROOT / "build" / "bin" / "lockworm"
# The rules and the switch counting are unit-rhythm-probe.py's.
_spec = importlib.util.spec_from_file_location("unit_rhythm_probe", ROOT / "scripts" / "unit-rhythm-probe.py")
PROBE = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(PROBE)
BASE = PROBE.BASE
UNITS = PROBE.UNITS

# name: (low, high, sampled on a log scale)
SPACE = {
    "exp": (0.4, 1.1, False), "bgain": (150, 1000, True), "grad": (0.0, 1.0, False), "full": (3.5, 6.49, False),
    "E": (2000, 6000, True), "k1": (0.01, 0.12, True), "damp": (0.002, 0.12, True), "adamp": (0.0, 0.06, False),
    "mgain": (2, 40, True), "cmd": (45, 75, False), "nmj": (0.0, 1.0, False),
}


def network(p):
    return PROBE.bbc_fields(copy.deepcopy(BASE), full=int(round(p["full"])), b_gain=p["bgain"],
                            a_gain=1.3 * p["bgain"], exponent=p["exp"], gradient=p["grad"], nmj=p["nmj"])


def settings(p):
    return [f"worm.young_modulus_pa={p['E']:.1f}", f"worm.muscle_spring.k1={p['k1']:.5f}",
            f"worm.muscle_spring.damping={p['damp']:.5f}", f"worm.active_damping={p['adamp']:.5f}",
            f"driver.muscle_gain={p['mgain']:.4f}", f"driver.command_mV={p['cmd']:.2f}"]


def switch_rates(neurons_csv, classes):
    """On-switches per second of each unit's neuron of each class, the
    classes one after the other."""
    rates = PROBE.switch_rates(neurons_csv, classes)
    return [x for c in classes for x in rates[c]]


def run(p, scene, extra=(), backend="hls"):
    with tempfile.TemporaryDirectory() as tmp:
        d = pathlib.Path(tmp)
        (d / "net.json").write_text(json.dumps(network(p)))
        cmd = [str(LOCKWORM), "run", str(ROOT / "scenes" / scene), "--out", str(d / "out"), "--backend", backend,
               "--duration", "8", "--network", str(d / "net.json"), "-q"]
        for s in settings(p) + list(extra):
            cmd += ["--set", s]
        if subprocess.run(cmd, capture_output=True, text=True).returncode != 0:
            return None
        s = json.loads((d / "out" / "summary.json").read_text())
        classes = ("DA", "VA") if scene.startswith("reverse") else ("DB", "VB")
        return {"f": s["frequency_hz"], "lam": s["wavelength_body_lengths"], "v": s["speed_mm_per_s"],
                "rates": switch_rates(d / "out" / "neurons.csv", classes)}


def band(x, lo, hi):
    """Squared log distance of x outside [lo, hi]."""
    x = max(x, 0.05)
    return max(0.0, math.log(x / hi)) ** 2 + max(0.0, math.log(lo / x)) ** 2


def unlocked(rates):
    """How far the fastest B-type neuron outruns the slowest, past 25 %."""
    lo, hi = min(rates), max(rates)
    return 3.0 if lo <= 0 else max(0.0, hi / lo - 1.25)


def score(agar, water):
    c = 4 * band(agar["f"], 0.3, 0.5) + 4 * math.log(max(agar["lam"], 0.05) / 0.65) ** 2
    c += 2 * max(0.0, math.log(0.1 / max(agar["v"], 0.005))) ** 2 + unlocked(agar["rates"])
    c += 4 * band(water["f"], 1.7, 2.0) + 4 * math.log(max(water["lam"], 0.05) / 1.5) ** 2
    c += max(0.0, math.log(0.05 / max(water["v"], 0.002))) ** 2 + 2 * unlocked(water["rates"])
    return c


def evaluate(p, converged):
    agar = run(p, "crawl-neural.json")
    if agar is None or agar["f"] == 0:
        return {"p": p, "agar": agar, "water": None, "cost": 99.0}
    water = run(p, "swim.json")
    if water is None:
        return {"p": p, "agar": agar, "water": None, "cost": 99.0}
    c = score(agar, water)
    if converged and c < 3:
        fine = run(p, "crawl-neural.json", ["worm.rings=50"])
        agar["rings50"] = fine
        if fine is None or fine["f"] == 0:
            c += 10
        else:
            for k in ("f", "lam", "v"):
                c += 20 * max(0.0, abs(fine[k] - agar[k]) / max(abs(fine[k]), 1e-3) - 0.07)
    return {"p": p, "agar": agar, "water": water, "cost": c}


def sample(rng):
    return {k: math.exp(rng.uniform(math.log(lo), math.log(hi))) if log else rng.uniform(lo, hi)
            for k, (lo, hi, log) in SPACE.items()}


def perturb(rng, centre, spread=0.08):
    p = {}
    for k, (lo, hi, log) in SPACE.items():
        if log:
            v = math.exp(math.log(centre[k]) + rng.gauss(0, spread * (math.log(hi) - math.log(lo))))
        else:
            v = centre[k] + rng.gauss(0, spread * (hi - lo))
        p[k] = min(hi, max(lo, v))
    return p


def brief(g):
    return "-" if g is None else f"{g['f']:.3f} Hz {g['lam']:.3f} BL {g['v']:.4f} mm/s"


def search(args, first):
    rng = random.Random(args.seed)
    best = {"cost": math.inf, "p": first}
    results = []
    with open(args.log, "a") as log, ThreadPoolExecutor(2) as pool:
        done = 0
        while done < args.n:
            if args.mode == "random":
                batch = [sample(rng), sample(rng)]
            else:
                batch = [first] if done == 0 else []
                batch += [perturb(rng, best["p"]) for _ in range(2 - len(batch))]
            for r in pool.map(lambda p: evaluate(p, args.converged), batch):
                log.write(json.dumps(r) + "\n")
                if r["cost"] < best["cost"]:
                    best = r
                    print(f"{done}: cost {r['cost']:.3f}  agar {brief(r['agar'])}  water {brief(r['water'])}", flush=True)
                results.append(r)
            done += len(batch)
    # Whether adaptation and a locked crawl come together: of the runs that
    # swim and crawl, those whose B-type neurons on agar all switch within
    # 25 % of each other, with their swim's frequency over their crawl's.
    both = [r for r in results if r["water"] and r["water"]["f"] > 0]
    locked = [r for r in both if unlocked(r["agar"]["rates"]) == 0.0]
    ratios = sorted((r["water"]["f"] / r["agar"]["f"] for r in locked), reverse=True)
    print(f"{len(both)} of {len(results)} crawl and swim; {len(locked)} crawl locked, their swim/crawl frequency "
          f"ratios: " + " ".join(f"{x:.2f}" for x in ratios[:10]))
    print(json.dumps(best["p"]))


def check(p):
    cases = [("agar", "crawl-neural.json", [], "hls"), ("agar, 50 rings", "crawl-neural.json", ["worm.rings=50"], "hls"),
             ("agar, dt/2", "crawl-neural.json", ["solver.dt_s=0.002"], "hls"),
             ("agar, float", "crawl-neural.json", [], "float"), ("water", "swim.json", [], "hls"),
             ("water, 50 rings", "swim.json", ["worm.rings=50"], "hls"), ("backward", "reverse-neural.json", [], "hls"),
             ("backward, 50 rings", "reverse-neural.json", ["worm.rings=50"], "hls")]
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda c: (c[0], run(p, c[1], c[2], c[3])), cases))
    print(f"on-switches per second after {PROBE.SETTLE_S:g} s, units 1 (head) to 12 (tail): dorsal | ventral")
    for name, g in results:
        if g is None:
            print(f"{name}: failed")
            continue
        r = g["rates"]
        print(f"{name}: {brief(g)}\n  " + " ".join(f"{x:.2f}" for x in r[:UNITS]) + " | " +
              " ".join(f"{x:.2f}" for x in r[UNITS:]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="mode", required=True)
    for mode in ("random", "refine"):
        s = sub.add_parser(mode)
        if mode == "refine":
            s.add_argument("centre", type=pathlib.Path, help="a configuration (JSON object of the knobs)")
        s.add_argument("n", type=int, help="configurations to run")
        s.add_argument("--seed", type=int, default=1)
        s.add_argument("--converged", action="store_true", help="also score the agar crawl at 50 rings")
        s.add_argument("--log", type=pathlib.Path, default=pathlib.Path("gait-search.jsonl"))
    c = sub.add_parser("check")
    c.add_argument("config", type=pathlib.Path)
    args = ap.parse_args()
    if not LOCKWORM.exists():
        sys.exit(f"{LOCKWORM} is missing: run `make build` first")
    if args.mode == "check":
        check(json.loads(args.config.read_text()))
    else:
        search(args, json.loads(args.centre.read_text()) if args.mode == "refine" else None)


if __name__ == "__main__":
    main()
