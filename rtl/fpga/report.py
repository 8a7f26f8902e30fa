#!/usr/bin/env python3
"""Bitstream flow helpers for rtl/fpga (python3 standard library only).

  report.py time OUT.json -- COMMAND...   run COMMAND, record its wall time
  report.py report --out report.json ...  summarise the flow's outputs

The report lists the resources yosys inferred and nextpnr placed against
what the iCE40 UP5K has, the post-route fmax, the cycles of one neural step
of the full connectome and what they take at fmax and at the board clock,
and the SPI traffic of one closed-loop step (rtl/fpga/README.md).
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

# Full hermaphrodite somatic network, counted in the shared connectome tables
# (../shared/data/connectome/README.md): 282 somatic neurons, the 95
# body-wall muscles, and as engine entries 2194 chemical edges (Varshney et
# al. 2011), each of the 514 undirected gap-junction pairs (517 less the 3
# self-pairs, which the loader drops) once at both of its ends, and the 552 neuron-to-body-wall-muscle rows (OpenWorm c302).
FULL_NEURONS = 282
FULL_MUSCLES = 95
FULL_ENTRIES = 2194 + 2 * 514 + 552

# Closed-loop step over SPI: sensory inputs written, CTRL written, status
# polled, theta read. ~20 sensory i_ext words per step (the sensory encoder's
# channels); they are scattered over neuron indices, so the budget assumes one
# single-word transaction each, and shows the single-burst case too.
INPUT_WORDS = 20


def step_cycles(tool, neurons, muscles, entries):
    """hls::step_cycles_at_most (hls/lw_host_port.cpp) through the lw_fpga_step_cycles tool."""
    out = subprocess.run([tool, str(neurons), str(muscles), str(entries)], check=True,
                         capture_output=True, text=True).stdout
    return int(out.strip())


def write_atomic(path, text):
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".tmp-", suffix=".json")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


def cmd_time(args):
    # argparse may or may not have swallowed the "--" itself.
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        sys.exit("report.py time: expected OUT.json -- COMMAND...")
    start = time.monotonic()
    rc = subprocess.call(command)
    seconds = time.monotonic() - start
    name = os.path.basename(command[0])
    print(f"[fpga] {name}: {seconds:.1f} s")
    if rc != 0:
        sys.exit(rc)
    write_atomic(args.out, json.dumps({"command": name, "seconds": round(seconds, 2)}) + "\n")


def load_json(path, what):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"report.py: cannot read {what} {path}: {e}")


def inferred_memories(log_path):
    """Which cell each RTL memory became, from yosys' memory_libmap lines."""
    cells = {"$__ICE40_RAM4K_": "SB_RAM40_4K", "$__ICE40_SPRAM_": "SB_SPRAM256KA"}
    out = {}
    pattern = re.compile(r"^mapping memory (\S+) via (\S+)")
    with open(log_path, errors="replace") as f:
        for line in f:
            m = pattern.match(line)
            if m:
                out[m.group(1)] = cells.get(m.group(2), m.group(2))
    return out


def critical_path(pnr):
    """The worst clock-to-clock path: endpoints, delay split, the RTL nets on it."""
    paths = [p for p in pnr.get("critical_paths", []) if p.get("from", "").startswith("posedge")
             and p.get("to", "").startswith("posedge")]
    if not paths:
        return None
    steps = paths[0]["path"]
    logic = sum(s["delay"] for s in steps if s["type"] != "routing")
    routing = sum(s["delay"] for s in steps if s["type"] == "routing")
    nets = []
    for s in steps:
        net = s.get("net")
        if net:
            # yosys names mapped nets after the RTL signal plus cell suffixes.
            base = re.split(r"_SB_|\$", net)[0]
            if base and base not in nets:
                nets.append(base)
    return {
        "from": steps[0]["to"]["cell"],
        "to": steps[-1]["to"]["cell"],
        "delay_ns": round(logic + routing, 2),
        "logic_ns": round(logic, 2),
        "routing_ns": round(routing, 2),
        "rtl_signals": nets,
    }


# The fastest SCK the SPI slave's protocol allows, per system clock (README).
SCK_PER_CLOCK = 1.25


def spi_budget(clock_mhz, neurons_in, muscles, compute_cycles, sck_fmax_mhz=None):
    # The protocol's limit, and no faster than the SCK-clocked shifters close.
    sck_mhz = clock_mhz * SCK_PER_CLOCK
    if sck_fmax_mhz is not None:
        sck_mhz = min(sck_mhz, sck_fmax_mhz)
    # Frames with their CRC (rtl/fpga/README.md): a write is command, 3
    # address bytes, 2 count bytes, the words, 2 CRC bytes and the ack byte;
    # a read adds a 2-byte header CRC, the ack byte, a pad byte and the
    # 2-byte MISO CRC; a no-op is 4 bytes (status, write counter, CRC).
    write_overhead = 6 + 2 + 1
    write_single = write_overhead + 2   # one 16-bit word
    start = write_overhead + 2
    poll = 4
    theta = 6 + 2 + 1 + 1 + 2 * muscles + 2
    scattered = neurons_in * write_single + start + poll + theta
    burst = write_overhead + 2 * neurons_in + start + poll + theta
    # In system clocks: CS set up 1 clock before SCK and held 1 after it,
    # high 8 clocks between frames, and n + 12 more after a write of n
    # words while the slave closes the frame and applies them.
    frame_clocks = 1 + 1 + 8
    gaps_scattered = (neurons_in + 3) * frame_clocks + neurons_in * (1 + 12) + (1 + 12)
    gaps_burst = 4 * frame_clocks + (neurons_in + 12) + (1 + 12)

    def us(nbytes, gaps):
        return 8 * nbytes / sck_mhz + gaps / clock_mhz

    compute_us = compute_cycles / clock_mhz
    return {
        "sck_mhz": sck_mhz,
        "input_words": neurons_in,
        "theta_words": muscles,
        "bytes_scattered_inputs": scattered,
        "bytes_burst_inputs": burst,
        "spi_us_scattered_inputs": round(us(scattered, gaps_scattered), 1),
        "spi_us_burst_inputs": round(us(burst, gaps_burst), 1),
        "compute_us": round(compute_us, 1),
        "step_us_scattered_inputs": round(us(scattered, gaps_scattered) + compute_us, 1),
        "step_us_burst_inputs": round(us(burst, gaps_burst) + compute_us, 1),
    }


def cmd_report(args):
    stat = load_json(args.yosys_stat, "yosys statistics")
    pnr = load_json(args.nextpnr_report, "nextpnr report")
    modules = stat.get("modules", {})
    top = modules.get("\\" + args.top) or next(iter(modules.values()))
    cells = top.get("num_cells_by_type", {})
    util = pnr.get("utilization", {})

    def res(cell, bel):
        u = util.get(bel, {})
        r = {"used": u.get("used"), "available": u.get("available")}
        if cell:
            r["yosys_cells"] = cells.get(cell, 0)
        return r

    # The system clock's fmax, and SCK's (the SPI slave's shifters run on the
    # SCK pin's own global net, named after the pin).
    clocks = {name: c["achieved"] for name, c in pnr["fmax"].items()}
    sck_fmax = min((f for name, f in clocks.items() if "spi_sck" in name), default=None)
    fmax = min(f for name, f in clocks.items() if "spi_sck" not in name)
    cycles = step_cycles(args.step_cycles, args.neurons, args.muscles, args.entries)
    times = {}
    for t in args.times:
        d = load_json(t, "stage time")
        times[d["command"]] = d["seconds"]

    report = {
        "device": "iCE40UP5K-SG48 (iCEBreaker)",
        "top": args.top,
        "resources": {
            "LUT4": {**res("SB_LUT4", "ICESTORM_LC"), "note": "used/available are logic cells (LUT4 + FF)"},
            "EBR": res("SB_RAM40_4K", "ICESTORM_RAM"),
            "SPRAM": res("SB_SPRAM256KA", "ICESTORM_SPRAM"),
            "DSP": res("SB_MAC16", "ICESTORM_DSP"),
            # IO cells and global buffers are inserted by nextpnr.
            "IO": res(None, "SB_IO"),
            "PLL": res("SB_PLL40_PAD", "ICESTORM_PLL"),
            "global_buffers": res(None, "SB_GB"),
        },
        "yosys_cells": cells,
        "memories": inferred_memories(args.yosys_log),
        "timing": {
            "system_clock_mhz": args.clock_mhz,
            "target_mhz": args.target_mhz,
            "fmax_mhz": round(fmax, 2),
            "meets_target": fmax >= args.target_mhz,
            "meets_system_clock": fmax >= args.clock_mhz,
            "sck_fmax_mhz": None if sck_fmax is None else round(sck_fmax, 2),
            "sck_limit_mhz": SCK_PER_CLOCK * args.clock_mhz,
            "critical_path": critical_path(pnr),
        },
        "neural_step": {
            "neurons": args.neurons,
            "muscles": args.muscles,
            "entries": args.entries,
            "cycles_at_most": cycles,
            "us_at_fmax": round(cycles / fmax, 1),
            "us_at_system_clock": round(cycles / args.clock_mhz, 1),
            "us_at_target": round(cycles / args.target_mhz, 1),
        },
        "closed_loop_spi": spi_budget(args.clock_mhz, INPUT_WORDS, args.muscles, cycles, sck_fmax),
        "stage_seconds": times,
    }
    write_atomic(args.out, json.dumps(report, indent=2) + "\n")

    r = report["resources"]
    print(f"[fpga] LC {r['LUT4']['used']}/{r['LUT4']['available']} (SB_LUT4 {r['LUT4']['yosys_cells']}), "
          f"EBR {r['EBR']['used']}/{r['EBR']['available']}, SPRAM {r['SPRAM']['used']}/{r['SPRAM']['available']}, "
          f"DSP {r['DSP']['used']}/{r['DSP']['available']}")
    print(f"[fpga] fmax {fmax:.2f} MHz (target {args.target_mhz} MHz, clock {args.clock_mhz} MHz); "
          f"full-connectome step at most {cycles} cycles = {cycles / fmax:.0f} us at fmax")
    spi = report["closed_loop_spi"]
    if sck_fmax is not None:
        print(f"[fpga] SCK fmax {sck_fmax:.2f} MHz (the link allows {SCK_PER_CLOCK * args.clock_mhz:g}); one closed-loop step: "
              f"{spi['spi_us_burst_inputs']} us of SPI at {spi['sck_mhz']:g} MHz, {spi['compute_us']} us of compute")
    print(f"[fpga] report: {args.out}")
    if fmax < args.clock_mhz:
        sys.exit(f"report.py: fmax {fmax:.2f} MHz is below the {args.clock_mhz} MHz system clock: "
                 "this bitstream would not work")
    if fmax < args.target_mhz:
        print(f"[fpga] WARNING: timing target {args.target_mhz} MHz missed (see timing.critical_path)")
    if sck_fmax is not None and sck_fmax < SCK_PER_CLOCK * args.clock_mhz:
        print(f"[fpga] WARNING: SCK closes at {sck_fmax:.2f} MHz only: run the link no faster")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    t = sub.add_parser("time", help="run a command and record its wall time")
    t.add_argument("out")
    t.add_argument("command", nargs=argparse.REMAINDER)
    r = sub.add_parser("report", help="write report.json")
    r.add_argument("--out", required=True)
    r.add_argument("--top", default="lw_ice40_top")
    r.add_argument("--yosys-stat", required=True)
    r.add_argument("--yosys-log", required=True)
    r.add_argument("--nextpnr-report", required=True)
    r.add_argument("--times", nargs="*", default=[])
    r.add_argument("--clock-mhz", type=float, required=True)
    r.add_argument("--target-mhz", type=float, required=True)
    r.add_argument("--step-cycles", required=True, help="the lw_fpga_step_cycles program")
    r.add_argument("--neurons", type=int, default=FULL_NEURONS)
    r.add_argument("--muscles", type=int, default=FULL_MUSCLES)
    r.add_argument("--entries", type=int, default=FULL_ENTRIES)
    args = p.parse_args()
    if args.what == "time":
        cmd_time(args)
    else:
        cmd_report(args)


if __name__ == "__main__":
    main()
