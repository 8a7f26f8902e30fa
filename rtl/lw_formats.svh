// The neural engine's fixed-point formats, capacities and host address map.
// The C++ twin is hls/lw_formats.hpp; tests/neural/test_formats.cpp parses
// this file and fails if the two tables disagree. Included inside each module
// body, not imported: yosys 0.23 rejects `import pkg::*` and Icarus 11 crashes
// on pkg:: scoped names. No include guard, so every including module gets
// its own copy of the names.

// Formats (Qm.f = sign, m integer bits, f fraction bits; all saturate). The
// integer parts are fixed; the fraction bits of V and K are lw_engine's
// parameters VFrac and KFrac, and the widths follow (lw_engine.sv):
//   V Q7.VFrac (potentials, reversals, thresholds, input drive, mV)
//   K Q1.KFrac (per-step gains, weights, activations, theta)
//   S Q3.(2 KFrac) (sums of K*K products)
//   P Q9.(KFrac + VFrac) (sums of K*V products, mV)
// The defaults are the FPGA build: V Q7.8 (16 bit), K Q1.14 (16), S Q3.28
// (32), P Q9.22 (32). The allowed range is set by the entry layout (KWidth
// weight bits and the 9-bit index below the kind: KFrac <= 19) and by the
// trade-off study's axis; hls/lw_formats.hpp gives the reasons.
localparam int LwVInt     = 7;
localparam int LwKInt     = 1;
localparam int LwSInt     = 3;
localparam int LwPInt     = 9;
localparam int LwVFracDefault = 8;
localparam int LwKFracDefault = 14;
localparam int LwVFracMin = 4;
localparam int LwVFracMax = 12;
localparam int LwKFracMin = 8;
localparam int LwKFracMax = 19;
localparam int LwSigBits  = 8;   // activation table index: the top 8 bits of V

// Capacities.
localparam int LwMaxNeurons = 512;
localparam int LwMaxEntries = 16384;
localparam int LwMaxMuscles = 128;
localparam int LwIndexBits  = 9;   // neuron index field of an entry

// Connection entry: [KWidth-1:0] weight (K), [KWidth+8:KWidth] neuron index,
// [31:30] kind ([15:0], [24:16], [31:30] at the defaults).
localparam int LwKindExc = 0;
localparam int LwKindInh = 1;
localparam int LwKindGap = 2;

// Host address map: addr[17:14] selects a region, addr[13:0] the word in it.
localparam int LwAddrWidth     = 18;
localparam int LwRegionReg     = 0;
localparam int LwRegionV       = 1;   // {latch at bit VWidth, V} of the current bank
localparam int LwRegionIExt    = 2;
localparam int LwRegionKLeak   = 3;
localparam int LwRegionELeak   = 4;
localparam int LwRegionRowEnd  = 5;
localparam int LwRegionType    = 6;   // 0 graded, 1 bistable
localparam int LwRegionVOn     = 7;
localparam int LwRegionVOff    = 8;
localparam int LwRegionSigmoid = 9;
localparam int LwRegionEntry   = 10;
localparam int LwRegionTheta   = 11;
localparam int LwRegionMRowEnd = 12;

// Registers (word offsets in region 0).
localparam int LwRegId       = 0;   // read-only: LwIdValue
localparam int LwRegCtrl     = 1;   // write: bit 0 start one neural step, bit 1 with it: hang (fault injection)
localparam int LwCtrlHangBit = 1;
localparam int LwRegStatus   = 2;   // bit 0 busy, bit 1 done, bit 2 access error (write 1 to clear)
localparam int LwRegNNeurons = 3;
localparam int LwRegNMuscles = 4;
localparam int LwRegEExc     = 5;
localparam int LwRegEInh     = 6;
localparam int LwRegMAlpha   = 7;
localparam int LwRegThetaMax = 8;
localparam int LwRegCycles   = 9;   // read-only: cycles of the last step
localparam int LwRegSteps    = 10;  // read-only: steps since reset
localparam int LwRegMaxNeurons = 11; // read-only capacities
localparam int LwRegMaxEntries = 12;
localparam int LwRegMaxMuscles = 13;
localparam int LwIdValue     = 32'h4C57_0001;

