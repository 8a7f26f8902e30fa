#!/usr/bin/env bash
# What the engine's word widths cost on the iCE40 UP5K: the board top
# synthesised (yosys) and placed and routed (nextpnr-ice40, 24 MHz asked) at
# several (VFrac, KFrac), one table row each: logic cells, DSPs, block RAMs
# and the fmax nextpnr reports. docs/tradeoffs.md has the measured table.
#
#   rtl/fpga/width_sweep.sh OUT_DIR [V,K ...]     (run from the repository root;
#                                                 default 6,10 8,14 10,16 12,19)
# About a minute and a half per setting.
set -euo pipefail
out=${1:?usage: rtl/fpga/width_sweep.sh OUT_DIR [V,K ...]}
shift
settings=("$@")
[ ${#settings[@]} -gt 0 ] || settings=(6,10 8,14 10,16 12,19)
rtl=rtl
[ -f "$rtl/lw_engine.sv" ] || { echo "width_sweep.sh: run it from the repository root (no $rtl/lw_engine.sv here)" >&2; exit 2; }
sources="$rtl/lw_engine.sv $rtl/lw_ram_1r1w.sv $rtl/lw_spram.sv $rtl/fpga/lw_spi_slave.sv $rtl/fpga/lw_ice40_top.sv"
mkdir -p "$out"
printf '| V / K | logic cells | DSP | EBR | fmax (MHz) |\n|---|---|---|---|---|\n'
for s in "${settings[@]}"; do
  v=${s%,*}
  k=${s#*,}
  d="$out/v${v}k${k}"
  mkdir -p "$d"
  yosys -q -l "$d/yosys.log" -p "read_verilog -sv -I$rtl $sources; chparam -set UsePll 1 -set VFrac $v -set KFrac $k lw_ice40_top; synth_ice40 -top lw_ice40_top -dsp -spram -json $d/top.json"
  # --timing-allow-fail: a setting that misses 24 MHz still reports its fmax.
  nextpnr-ice40 --up5k --package sg48 --pcf "$rtl/fpga/icebreaker.pcf" --json "$d/top.json" --asc "$d/top.asc" \
    --freq 24 --report "$d/report.json" --timing-allow-fail -q -l "$d/nextpnr.log"
  python3 - "$d/report.json" "$v" "$k" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))
u = r["utilization"]
fmax = min(c["achieved"] for c in r["fmax"].values())
print(f"| Q7.{sys.argv[2]} / Q1.{sys.argv[3]} | {u['ICESTORM_LC']['used']} | {u['ICESTORM_DSP']['used']} | "
      f"{u['ICESTORM_RAM']['used']} | {fmax:.1f} |")
EOF
done
