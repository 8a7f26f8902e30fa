// lockworm neural engine: a time-multiplexed graded-potential network of up
// to 512 neurons (graded or bistable), 16384 connection entries and 128
// muscle drivers, configured and stepped through a word-wide host port.
//
// One step visits every target in order, neurons first, then muscles. It
// streams the connection entries in two lanes through a 6-stage pipeline
// (entries -> presynaptic V -> activation table -> multiply -> pair sum ->
// accumulate -> hand-off), two entries per cycle, and one marker per
// target's row, issued beside the row's last entry if the row is odd, in a
// cycle of its own if not; the marker hands the row's sums to a finish
// pipeline of its own (four multipliers for a neuron, one for a muscle), so
// finishing one target overlaps streaming the next and a target costs half
// its entries (rounded down) plus one cycle. The entry list is split into an
// even and an odd bank (two SPRAMs each), so any two consecutive entries are
// read in one cycle; each lane has its own copy of the V bank, the type bits
// and the activation table. The row sums are exact (wide enough for a full entry
// memory) and saturate once, when the row is complete, so the lanes' order
// does not matter. Neurons read the old bank of V and write the new one, so
// the result does not depend on the update order; muscles read the new bank,
// so they wait for the last neuron's write. The arithmetic is specified in
// docs/neural-engine.md and is bit-exact with hls/lw_engine.cpp. Cycles per
// step:
//   sum over rows of floor(entries / 2) + neurons + muscles + 24.
//
// VFrac and KFrac are the fraction bits of V (Q7.VFrac, mV) and K
// (Q1.KFrac); every other width follows from them. The defaults (V Q7.8,
// K Q1.14) are the FPGA build and the only setting yosys synthesises; the
// allowed range is LwVFracMin..LwVFracMax and LwKFracMin..LwKFracMax in
// lw_formats.svh (the entry packs a KWidth weight and the 9-bit index below
// its kind bits, so KFrac <= 19).
module lw_engine #(
  parameter int VFrac = 8,   // = LwVFracDefault
  parameter int KFrac = 14   // = LwKFracDefault
) (
  input  logic        clk_i,
  input  logic        rst_ni,
  // Host port (LwAddrWidth = 18 address bits, 32-bit data). Reads answer one
  // cycle later on host_rdata_o with host_rvalid_o.
  input  logic        host_req_i,
  input  logic        host_we_i,
  input  logic [17:0] host_addr_i,
  input  logic [31:0] host_wdata_i,
  output logic        host_rvalid_o,
  output logic [31:0] host_rdata_o,
  output logic        busy_o,
  output logic        done_o
);
  `include "lw_formats.svh"

  localparam int VW = 1 + LwVInt + VFrac;           // V
  localparam int KW = 1 + LwKInt + KFrac;           // K
  localparam int SW = 1 + LwSInt + 2 * KFrac;       // S = KW + KW: a K*K product
  localparam int PW = 1 + LwPInt + KFrac + VFrac;   // P = KW + VW: a K*V product
  localparam int KF = KFrac;
  // Every multiplier takes a K operand and a K or V one; its product is as
  // wide as the wider of S and P.
  localparam int MW = (VW > KW) ? VW : KW;
  localparam int ProdW = KW + MW;
  localparam int NIdxW = LwIndexBits;
  localparam int EAddrW = $clog2(LwMaxEntries);
  localparam int EEndW = EAddrW + 1;
  localparam int MIdxW = $clog2(LwMaxMuscles);
  // Every intermediate fits XW bits (34 at the defaults): the widest is a sum
  // of two ProdW-bit values plus a rounding constant. Saturation checks that
  // the bits above the target width all equal its sign bit, which maps onto
  // LUTs instead of magnitude comparators' carry chains.
  localparam int XW = ProdW + 2;
  // The row accumulators are exact: a pair of products is ProdW + 1 bits, and
  // a row holds at most LwMaxEntries / 2 pairs. The gap-weight sum is a sum
  // of K words, kept at least as wide as S so that it saturates to S.
  localparam int AW = ProdW + EAddrW + 1;
  localparam int GW = (KW + EAddrW + 1 > SW) ? KW + EAddrW + 1 : SW;
  localparam logic signed [XW-1:0] Half = XW'(1) <<< (KF - 1);
  localparam logic signed [KW-1:0] KOne = KW'(1 << KF);

  // ---- fixed-point primitives (the same as hls/lw_formats.hpp) ----
  function automatic logic signed [XW-1:0] ext_v(input logic signed [VW-1:0] a);
    ext_v = {{(XW - VW){a[VW-1]}}, a};
  endfunction
  function automatic logic signed [XW-1:0] ext_k(input logic signed [KW-1:0] a);
    ext_k = {{(XW - KW){a[KW-1]}}, a};
  endfunction
  function automatic logic signed [XW-1:0] ext_s(input logic signed [SW-1:0] a);
    ext_s = {{(XW - SW){a[SW-1]}}, a};
  endfunction
  function automatic logic signed [XW-1:0] ext_p(input logic signed [PW-1:0] a);
    ext_p = {{(XW - PW){a[PW-1]}}, a};
  endfunction
  function automatic logic signed [XW-1:0] ext_prod(input logic signed [ProdW-1:0] a);
    ext_prod = {{(XW - ProdW){a[ProdW-1]}}, a};
  endfunction
  // The multiplier's second operand from a V or a K word (sign-extended).
  function automatic logic signed [MW-1:0] mop_v(input logic signed [VW-1:0] a);
    mop_v = MW'(a);
  endfunction
  function automatic logic signed [MW-1:0] mop_k(input logic signed [KW-1:0] a);
    mop_k = MW'(a);
  endfunction
  function automatic logic signed [VW-1:0] sat_v(input logic signed [XW-1:0] x);
    if (&x[XW-1:VW-1] || ~|x[XW-1:VW-1]) sat_v = x[VW-1:0];
    else sat_v = {x[XW-1], {(VW - 1){!x[XW-1]}}};
  endfunction
  function automatic logic signed [KW-1:0] sat_k(input logic signed [XW-1:0] x);
    if (&x[XW-1:KW-1] || ~|x[XW-1:KW-1]) sat_k = x[KW-1:0];
    else sat_k = {x[XW-1], {(KW - 1){!x[XW-1]}}};
  endfunction
  function automatic logic signed [PW-1:0] sat_p(input logic signed [XW-1:0] x);
    if (&x[XW-1:PW-1] || ~|x[XW-1:PW-1]) sat_p = x[PW-1:0];
    else sat_p = {x[XW-1], {(PW - 1){!x[XW-1]}}};
  endfunction
  // A complete row sum saturated to S or P (the accumulators are wider than
  // XW, so these take them directly).
  function automatic logic signed [SW-1:0] sat_s_acc(input logic signed [AW-1:0] x);
    if (&x[AW-1:SW-1] || ~|x[AW-1:SW-1]) sat_s_acc = x[SW-1:0];
    else sat_s_acc = {x[AW-1], {(SW - 1){!x[AW-1]}}};
  endfunction
  function automatic logic signed [SW-1:0] sat_s_g(input logic signed [GW-1:0] x);
    if (&x[GW-1:SW-1] || ~|x[GW-1:SW-1]) sat_s_g = x[SW-1:0];
    else sat_s_g = {x[GW-1], {(SW - 1){!x[GW-1]}}};
  endfunction
  function automatic logic signed [PW-1:0] sat_p_acc(input logic signed [AW-1:0] x);
    if (&x[AW-1:PW-1] || ~|x[AW-1:PW-1]) sat_p_acc = x[PW-1:0];
    else sat_p_acc = {x[AW-1], {(PW - 1){!x[AW-1]}}};
  endfunction
  // Round to nearest (ties up) and drop KF fraction bits.
  function automatic logic signed [XW-1:0] rnd(input logic signed [XW-1:0] x);
    rnd = (x + Half) >>> KF;
  endfunction
  // Activation table index: the top LwSigBits of V, offset binary.
  function automatic logic [LwSigBits-1:0] sig_index(input logic [VW-1:0] v);
    sig_index = {~v[VW-1], v[VW-2 -: LwSigBits-1]};
  endfunction
  // A row end is clamped to the entry memory.
  function automatic logic [EEndW-1:0] clamp_end(input logic [EEndW-1:0] e);
    clamp_end = (e > EEndW'(LwMaxEntries)) ? EEndW'(LwMaxEntries) : e;
  endfunction

  // StPre0/StPre1 fetch the first row end of a phase; StStream issues one
  // entry or one row-end marker per cycle; StGap waits for the last neuron's
  // new V to reach the V memory before the muscles read it; StTail waits for
  // the last theta write.
  typedef enum logic [3:0] {
    StIdle, StPre0, StPre1, StStream, StGap, StTail, StFinish, StHang
  } state_e;

  state_e state_q, state_d;
  logic idle;
  assign idle = (state_q == StIdle);
  assign busy_o = !idle;

  // ---- host decode ----
  logic [3:0] region;
  logic [13:0] off;
  logic host_wr, host_rd, off_ok;
  assign region = host_addr_i[17:14];
  assign off = host_addr_i[13:0];
  assign host_wr = host_req_i && host_we_i;
  assign host_rd = host_req_i && !host_we_i;
  always_comb begin
    unique case (region)
      4'(LwRegionReg):     off_ok = (off <= 14'(LwRegMaxMuscles));
      4'(LwRegionV), 4'(LwRegionIExt), 4'(LwRegionKLeak), 4'(LwRegionELeak), 4'(LwRegionRowEnd),
      4'(LwRegionType), 4'(LwRegionVOn), 4'(LwRegionVOff):
                           off_ok = (off < 14'(LwMaxNeurons));
      4'(LwRegionSigmoid): off_ok = (off < 14'(1 << LwSigBits));
      4'(LwRegionEntry):   off_ok = 1'b1;
      4'(LwRegionTheta), 4'(LwRegionMRowEnd):
                           off_ok = (off < 14'(LwMaxMuscles));
      default:             off_ok = 1'b0;
    endcase
  end
  // Memories and configuration registers are the host's only while idle.
  logic mem_wr;
  assign mem_wr = host_wr && idle && off_ok;
  function automatic logic hit(input logic [3:0] r, input logic [3:0] want);
    hit = (r == want);
  endfunction

  // ---- registers ----
  logic [9:0] n_neurons_q;
  logic [7:0] n_muscles_q;
  logic signed [VW-1:0] e_exc_q, e_inh_q;
  logic signed [KW-1:0] alpha_q, theta_max_q;
  logic done_q, err_q, bank_q;
  logic [31:0] cyc_q, last_cyc_q, steps_q;
  logic start;
  assign start = host_wr && hit(region, 4'(LwRegionReg)) && off == 14'(LwRegCtrl) && host_wdata_i[0] && idle;
  assign done_o = done_q;

  logic [9:0] n_eff;
  logic [7:0] m_eff;
  assign n_eff = (n_neurons_q > 10'(LwMaxNeurons)) ? 10'(LwMaxNeurons) : n_neurons_q;
  assign m_eff = (n_muscles_q > 8'(LwMaxMuscles)) ? 8'(LwMaxMuscles) : n_muscles_q;

  // An access the engine must refuse: out of range, or to memory or
  // configuration while a step runs. Reads of registers are always allowed.
  logic bad_access;
  always_comb begin
    bad_access = 1'b0;
    if (host_req_i) begin
      if (!off_ok) bad_access = 1'b1;
      else if (!idle) begin
        if (!hit(region, 4'(LwRegionReg))) bad_access = 1'b1;
        else if (host_we_i && off != 14'(LwRegStatus)) bad_access = 1'b1;
      end
    end
  end

  // ---- engine datapath registers ----
  // The gap after the last neuron marker: its new V is written 13 cycles
  // after it issues (6 stream stages, 7 finish stages), and the first muscle
  // entries read V one cycle after they issue, so the muscles start issuing
  // 13 cycles after the last neuron marker: 11 gap cycles and one StPre1.
  localparam int GapCycles = 11;
  // The last muscle marker's theta is written 10 cycles after it issues (6
  // stream stages, 4 finish stages); StFinish is the tenth.
  localparam int TailCycles = 9;

  logic muscle_q, muscle_d;
  logic [9:0] idx_q, idx_d;
  logic [EEndW-1:0] ptr_q, ptr_d, end_q, end_d;
  logic [3:0] wait_q, wait_d;
  logic rbank;
  assign rbank = muscle_q ? !bank_q : bank_q;

  // memory read data
  logic [VW:0] v_rdata;
  logic [KW-1:0] kleak_rdata, sig_rdata, theta_rdata;
  logic [VW-1:0] eleak_rdata, iext_rdata, von_rdata, voff_rdata;
  logic [EEndW-1:0] rowend_rdata, mrowend_rdata;
  logic type_rdata;
  logic [31:0] even_rdata, odd_rdata;  // the entry banks

  // Each cycle of StStream issues the entries at ptr and ptr + 1 (lane a and
  // lane b) while both are in the row; otherwise the row's marker (idx),
  // beside the row's last entry in lane a if one is left, alone if not. The
  // marker travels down the stream pipeline with or behind the row's last
  // entries: at stage 1 it reads the target's own V and type through lane
  // b's V port (free, since lane b carries no entry in a marker's cycle),
  // and at stage 6, when the row's sums are complete, it hands them to the
  // finish pipeline and clears them for the next row, whose entries are
  // already in the pipeline behind it. So a row costs half its entries
  // (rounded down) plus one cycle, whatever the finish takes.
  logic in_stream, issue, issue_b, marker, last_row;
  logic [EEndW-1:0] ptr_p1;
  assign ptr_p1 = ptr_q + 1'b1;
  assign in_stream = (state_q == StStream);
  assign issue = in_stream && (ptr_q < end_q);
  assign issue_b = issue && (ptr_p1 < end_q);
  assign marker = in_stream && !issue_b;
  assign last_row = (idx_q + 10'd1) == (muscle_q ? 10'(m_eff) : n_eff);

  // Row-end prefetch: the row-end memories are read at idx + 1 (idx + 2 in
  // a marker cycle, as idx advances), so the next row's end is on their read
  // port whenever a marker needs it, even for back-to-back empty rows.
  // StPre0 and the gap read row 0 of the next phase. Both sums depend on
  // idx_q alone, so they form beside the end-of-row compare and the marker
  // only picks one: an adder after the compare (idx + 1 + marker) was the
  // bitstream's critical path, at 25.7 MHz.
  logic [NIdxW-1:0] re_addr, idx_p1, idx_p2;
  assign idx_p1 = idx_q[NIdxW-1:0] + NIdxW'(1);
  assign idx_p2 = idx_q[NIdxW-1:0] + NIdxW'(2);
  assign re_addr = (state_q == StPre0 || state_q == StGap) ? '0 : (marker ? idx_p2 : idx_p1);
  logic [EEndW-1:0] next_end;
  assign next_end = clamp_end(muscle_q ? mrowend_rdata : rowend_rdata);

  // stream pipeline: v* lane a's entry valid, b* lane b's (never without
  // lane a), mk* marker valid, m*_idx the marker's target index; the
  // marker's own V and type come through lane b at stage 3 and travel on in
  // pm*_v, pm*_on, pm*_type.
  logic v1_q, v2_q, v3_q, v4_q, v5_q;
  logic b1_q, b2_q, b3_q, b4_q;
  logic mk1_q, mk2_q, mk3_q, mk4_q, mk5_q, mk6_q;
  logic sel1_q;  // the pair began at an odd entry: lane a is the odd bank
  logic [NIdxW-1:0] m1_idx_q, m2_idx_q, m3_idx_q, m4_idx_q, m5_idx_q, m6_idx_q;
  logic [1:0] p2_kind_q, p3_kind_q, p4_kind_q, p2b_kind_q, p3b_kind_q, p4b_kind_q;
  logic signed [KW-1:0] p2_w_q, p3_w_q, p4_w_q, p2b_w_q, p3b_w_q, p4b_w_q;
  logic signed [VW-1:0] p3_v_q, p3b_v_q, pm4_v_q, pm5_v_q, pm6_v_q;
  logic p3_on_q, p3_type_q, p3b_on_q, p3b_type_q, pm4_on_q, pm4_type_q, pm5_on_q, pm5_type_q, pm6_on_q, pm6_type_q;
  // The bits between the index and the kind are unused at narrow K.
  /* verilator lint_off UNUSEDSIGNAL */
  logic [31:0] s1_entry, s1b_entry;
  /* verilator lint_on UNUSEDSIGNAL */
  logic [NIdxW-1:0] s1_pre, s1b_pre;
  logic [1:0] s1_kind, s1b_kind;
  assign s1_entry = sel1_q ? odd_rdata : even_rdata;
  assign s1b_entry = sel1_q ? even_rdata : odd_rdata;
  assign s1_pre = s1_entry[KW +: NIdxW];
  assign s1b_pre = s1b_entry[KW +: NIdxW];
  assign s1_kind = muscle_q ? 2'(LwKindExc) : s1_entry[31:30];
  assign s1b_kind = muscle_q ? 2'(LwKindExc) : s1b_entry[31:30];

  // Exact row accumulators (stage 5), fed by the pair sums of stage 4, read
  // by the marker at stage 6.
  logic signed [AW-1:0] acc_exc_q, acc_inh_q, acc_gv_q;
  logic signed [GW-1:0] acc_g_q;
  logic signed [ProdW:0] pair_exc_q, pair_inh_q, pair_gv_q;
  logic signed [KW:0] pair_g_q;

  // the stream's multipliers (stage 3), one per lane
  logic [VW:0] vb_rdata;
  logic [KW-1:0] sigb_rdata;
  logic typeb_rdata;
  logic signed [KW-1:0] s3_out, s3b_out;
  logic signed [MW-1:0] mul_b, mulb_b;
  logic signed [ProdW-1:0] prod_q, prodb_q;
  always_comb begin
    if (p3_type_q) s3_out = p3_on_q ? KOne : '0;
    else s3_out = sig_rdata;
    mul_b = (p3_kind_q == 2'(LwKindGap)) ? mop_v(p3_v_q) : mop_k(s3_out);
    if (p3b_type_q) s3b_out = p3b_on_q ? KOne : '0;
    else s3b_out = sigb_rdata;
    mulb_b = (p3b_kind_q == 2'(LwKindGap)) ? mop_v(p3b_v_q) : mop_k(s3b_out);
  end
  // A lane's product where its entry is of the given kind, else 0.
  function automatic logic signed [ProdW:0] lane_prod(input logic valid, input logic [1:0] kind,
                                                      input logic [1:0] want, input logic signed [ProdW-1:0] p);
    lane_prod = (valid && kind == want) ? {p[ProdW-1], p} : '0;
  endfunction
  function automatic logic signed [KW:0] lane_w(input logic valid, input logic [1:0] kind,
                                                input logic signed [KW-1:0] w);
    lane_w = (valid && kind == 2'(LwKindGap)) ? {w[KW-1], w} : '0;
  endfunction

  // The neuron finish pipeline, one stage per cycle and one neuron per
  // cycle if need be: the four products on four multipliers of their own
  // (SB_MAC16s), then the four saturating adds in the order of the
  // specification, each in its own stage so that no cycle chains two
  // adder-saturate steps (the iCE40 build needs that to reach 24 MHz), then
  // the new V, then the latch and the write (stage 8). f<k>_v_q: stage k
  // holds a neuron.
  logic f1_v_q, f2_v_q, f3_v_q, f4_v_q, f5_v_q, f6_v_q, f7_v_q;
  logic [NIdxW-1:0] f1_idx_q, f2_idx_q, f3_idx_q, f4_idx_q, f5_idx_q, f6_idx_q, f7_idx_q;
  logic signed [VW-1:0] f1_vv_q, f2_vv_q, f3_vv_q, f4_vv_q, f5_vv_q, f6_vv_q;
  logic f1_on_q, f2_on_q, f3_on_q, f4_on_q, f5_on_q, f6_on_q, f7_on_q;
  logic f1_type_q, f2_type_q, f3_type_q, f4_type_q, f5_type_q, f6_type_q, f7_type_q;
  logic signed [KW-1:0] f1_kleak_q, f1_sexc_q, f1_sinh_q, f1_g_q;
  logic signed [VW-1:0] f1_dleak_q, f1_dexc_q, f1_dinh_q;
  logic signed [PW-1:0] f1_gv_q, f2_gv_q, f3_gv_q, f4_gv_q;
  logic signed [PW-1:0] f2_p1_q;  // a K*V product fits P (PW = KW + VW) exactly
  logic signed [ProdW-1:0] f2_p2_q, f2_p3_q, f2_p4_q, f3_p3_q, f3_p4_q, f4_p4_q, f5_p4_q;
  logic signed [PW-1:0] f3_acc_q, f4_acc_q, f5_acc_q, f6_acc_q;
  logic signed [VW-1:0] f7_vnext_q, f7_von_q, f7_voff_q;
  logic on_next;

  // The muscle finish pipeline (stage 5 writes theta).
  logic g1_v_q, g2_v_q, g3_v_q, g4_v_q;
  logic [MIdxW-1:0] g1_idx_q, g2_idx_q, g3_idx_q, g4_idx_q;
  logic signed [KW-1:0] g1_drive_q, g1_theta_q, g2_theta_q, g3_theta_q, g2_diff_q, g4_thsat_q, theta_next;
  logic signed [ProdW-1:0] g3_prod_q;

  always_comb begin
    if (!f7_type_q) on_next = 1'b0;
    else if (f7_vnext_q >= f7_von_q) on_next = 1'b1;
    else if (f7_vnext_q <= f7_voff_q) on_next = 1'b0;
    else on_next = f7_on_q;
    // Clamp to 0, then to theta_max, in that order (as the HLS twin does; a
    // negative theta_max therefore wins). Written with one comparator and
    // the two sign bits so the two clamps do not chain.
    if (g4_thsat_q[KW-1]) theta_next = theta_max_q[KW-1] ? theta_max_q : '0;
    else if (g4_thsat_q > theta_max_q) theta_next = theta_max_q;
    else theta_next = g4_thsat_q;
  end

  // ---- control ----
  // The transitions out of the busy states read registers only; the one
  // that reads the host port (start, from idle) is a mux after them. The
  // logic is the same as one case statement, but kept apart a cycle-based
  // simulator re-evaluates only that mux when a host pin changes.
  state_e run_state_d;
  logic run_muscle_d;
  logic [9:0] run_idx_d;
  logic [EEndW-1:0] run_ptr_d;
  always_comb begin
    state_d = run_state_d;
    muscle_d = run_muscle_d;
    idx_d = run_idx_d;
    ptr_d = run_ptr_d;
    if (start && host_wdata_i[LwCtrlHangBit]) begin
      state_d = StHang;  // fault injection: busy until reset, done never rises
    end else if (start) begin
      state_d = StPre0;
      muscle_d = 1'b0;
      idx_d = '0;
      ptr_d = '0;
    end
  end

  always_comb begin
    run_state_d = state_q;
    run_muscle_d = muscle_q;
    run_idx_d = idx_q;
    run_ptr_d = ptr_q;
    end_d = end_q;
    wait_d = wait_q;
    unique case (state_q)
      StIdle: ;  // start is the mux above
      StPre0: run_state_d = StPre1;
      StPre1: begin
        end_d = next_end;
        wait_d = '0;
        if (idx_q != (muscle_q ? 10'(m_eff) : n_eff)) run_state_d = StStream;
        else if (muscle_q) run_state_d = StTail;
        else run_state_d = StGap;
      end
      StStream: begin
        if (issue_b) run_ptr_d = ptr_q + EEndW'(2);
        else begin  // the marker, with the row's last entry if one is left
          if (issue) run_ptr_d = ptr_p1;
          end_d = next_end;
          run_idx_d = idx_q + 1'b1;
          if (last_row && muscle_q) run_state_d = StTail;
          else if (last_row) run_state_d = StGap;
        end
      end
      StGap: begin
        wait_d = wait_q + 1'b1;
        if (wait_q == 4'(GapCycles - 1)) begin
          run_state_d = StPre1;
          run_muscle_d = 1'b1;
          run_idx_d = '0;
        end
      end
      StTail: begin
        wait_d = wait_q + 1'b1;
        if (wait_q == 4'(TailCycles - 1)) run_state_d = StFinish;
      end
      StFinish: run_state_d = StIdle;
      StHang: run_state_d = StHang;
      default: run_state_d = StIdle;
    endcase
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q <= StIdle;
      muscle_q <= 1'b0;
      idx_q <= '0;
      ptr_q <= '0;
      end_q <= '0;
      wait_q <= '0;
      v1_q <= 1'b0;
      v2_q <= 1'b0;
      v3_q <= 1'b0;
      v4_q <= 1'b0;
      v5_q <= 1'b0;
      b1_q <= 1'b0;
      b2_q <= 1'b0;
      b3_q <= 1'b0;
      b4_q <= 1'b0;
      mk1_q <= 1'b0;
      mk2_q <= 1'b0;
      mk3_q <= 1'b0;
      mk4_q <= 1'b0;
      mk5_q <= 1'b0;
      mk6_q <= 1'b0;
      f1_v_q <= 1'b0;
      f2_v_q <= 1'b0;
      f3_v_q <= 1'b0;
      f4_v_q <= 1'b0;
      f5_v_q <= 1'b0;
      f6_v_q <= 1'b0;
      f7_v_q <= 1'b0;
      g1_v_q <= 1'b0;
      g2_v_q <= 1'b0;
      g3_v_q <= 1'b0;
      g4_v_q <= 1'b0;
      bank_q <= 1'b0;
      done_q <= 1'b0;
      err_q <= 1'b0;
      cyc_q <= '0;
      last_cyc_q <= '0;
      steps_q <= '0;
      n_neurons_q <= '0;
      n_muscles_q <= '0;
      e_exc_q <= '0;
      e_inh_q <= '0;
      alpha_q <= '0;
      theta_max_q <= '0;
    end else begin
      state_q <= state_d;
      muscle_q <= muscle_d;
      idx_q <= idx_d;
      ptr_q <= ptr_d;
      end_q <= end_d;
      wait_q <= wait_d;
      v1_q <= issue;
      v2_q <= v1_q;
      v3_q <= v2_q;
      v4_q <= v3_q;
      v5_q <= v4_q;
      b1_q <= issue_b;
      b2_q <= b1_q;
      b3_q <= b2_q;
      b4_q <= b3_q;
      mk1_q <= marker;
      mk2_q <= mk1_q;
      mk3_q <= mk2_q;
      mk4_q <= mk3_q;
      mk5_q <= mk4_q;
      mk6_q <= mk5_q;
      // muscle_q is still 0 when the last neuron marker reaches stage 6: the
      // gap outlasts the stream pipeline.
      f1_v_q <= mk6_q && !muscle_q;
      f2_v_q <= f1_v_q;
      f3_v_q <= f2_v_q;
      f4_v_q <= f3_v_q;
      f5_v_q <= f4_v_q;
      f6_v_q <= f5_v_q;
      f7_v_q <= f6_v_q;
      g1_v_q <= mk6_q && muscle_q;
      g2_v_q <= g1_v_q;
      g3_v_q <= g2_v_q;
      g4_v_q <= g3_v_q;

      if (start) begin
        done_q <= 1'b0;
        cyc_q <= '0;
      end else if (!idle) begin
        cyc_q <= cyc_q + 1'b1;
      end
      if (state_q == StFinish) begin
        bank_q <= !bank_q;
        done_q <= 1'b1;
        last_cyc_q <= cyc_q + 1'b1;
        steps_q <= steps_q + 1'b1;
      end

      if (bad_access) err_q <= 1'b1;
      else if (host_wr && hit(region, 4'(LwRegionReg)) && off == 14'(LwRegStatus) && host_wdata_i[2]) err_q <= 1'b0;

      if (mem_wr && hit(region, 4'(LwRegionReg))) begin
        unique case (off)
          14'(LwRegNNeurons): n_neurons_q <= host_wdata_i[9:0];
          14'(LwRegNMuscles): n_muscles_q <= host_wdata_i[7:0];
          14'(LwRegEExc):     e_exc_q <= host_wdata_i[VW-1:0];
          14'(LwRegEInh):     e_inh_q <= host_wdata_i[VW-1:0];
          14'(LwRegMAlpha):   alpha_q <= host_wdata_i[KW-1:0];
          14'(LwRegThetaMax): theta_max_q <= host_wdata_i[KW-1:0];
          default: ;
        endcase
      end
    end
  end

  // Datapath registers without reset: each is written before it is read
  // within a step (the valid bits and the state machine guarantee it). The
  // finish stages load only when a neuron or muscle enters them, so a
  // cycle-based simulator evaluates their 34-bit chains once per target
  // rather than on every clock.
  always_ff @(posedge clk_i) begin
    // stage 1 -> 2 (the entries' fields; the marker's index)
    sel1_q <= ptr_q[0];
    p2_kind_q <= s1_kind;
    p2_w_q <= s1_entry[KW-1:0];
    p2b_kind_q <= s1b_kind;
    p2b_w_q <= s1b_entry[KW-1:0];
    m2_idx_q <= m1_idx_q;
    if (marker) m1_idx_q <= idx_q[NIdxW-1:0];
    // stage 2 -> 3 (presynaptic V and type)
    p3_kind_q <= p2_kind_q;
    p3_w_q <= p2_w_q;
    p3_v_q <= v_rdata[VW-1:0];
    p3_on_q <= v_rdata[VW];
    p3_type_q <= type_rdata;
    p3b_kind_q <= p2b_kind_q;
    p3b_w_q <= p2b_w_q;
    p3b_v_q <= vb_rdata[VW-1:0];
    p3b_on_q <= vb_rdata[VW];
    p3b_type_q <= typeb_rdata;
    m3_idx_q <= m2_idx_q;
    // stage 3 -> 4 through the multipliers
    prod_q <= p3_w_q * mul_b;
    prodb_q <= p3b_w_q * mulb_b;
    p4_kind_q <= p3_kind_q;
    p4_w_q <= p3_w_q;
    pm4_v_q <= p3b_v_q;
    pm4_on_q <= p3b_on_q;
    pm4_type_q <= p3b_type_q;
    p4b_kind_q <= p3b_kind_q;
    p4b_w_q <= p3b_w_q;
    m4_idx_q <= m3_idx_q;
    // stage 4 -> 5: the two lanes' products summed per kind (kind 3 is
    // reserved and adds nothing)
    pair_exc_q <= lane_prod(v4_q, p4_kind_q, 2'(LwKindExc), prod_q) + lane_prod(b4_q, p4b_kind_q, 2'(LwKindExc), prodb_q);
    pair_inh_q <= lane_prod(v4_q, p4_kind_q, 2'(LwKindInh), prod_q) + lane_prod(b4_q, p4b_kind_q, 2'(LwKindInh), prodb_q);
    pair_gv_q <= lane_prod(v4_q, p4_kind_q, 2'(LwKindGap), prod_q) + lane_prod(b4_q, p4b_kind_q, 2'(LwKindGap), prodb_q);
    pair_g_q <= lane_w(v4_q, p4_kind_q, p4_w_q) + lane_w(b4_q, p4b_kind_q, p4b_w_q);
    pm5_v_q <= pm4_v_q;
    pm5_on_q <= pm4_on_q;
    pm5_type_q <= pm4_type_q;
    m5_idx_q <= m4_idx_q;
    pm6_v_q <= pm5_v_q;
    pm6_on_q <= pm5_on_q;
    pm6_type_q <= pm5_type_q;
    m6_idx_q <= m5_idx_q;

    // A marker at stage 6 takes the row's sums; the next row's first pair,
    // at stage 5 in the same cycle, starts the new sums.
    if (state_q == StPre1 || mk6_q) begin
      acc_exc_q <= v5_q ? AW'(pair_exc_q) : '0;
      acc_inh_q <= v5_q ? AW'(pair_inh_q) : '0;
      acc_gv_q <= v5_q ? AW'(pair_gv_q) : '0;
      acc_g_q <= v5_q ? GW'(pair_g_q) : '0;
    end else if (v5_q) begin
      acc_exc_q <= acc_exc_q + AW'(pair_exc_q);
      acc_inh_q <= acc_inh_q + AW'(pair_inh_q);
      acc_gv_q <= acc_gv_q + AW'(pair_gv_q);
      acc_g_q <= acc_g_q + GW'(pair_g_q);
    end

    // neuron finish, stage 1: the row's sums (complete now: the marker is at
    // stage 6), each saturated once, and the target's own state (read by the
    // marker at stage 1, and its parameters at stage 5)
    if (mk6_q && !muscle_q) begin
      f1_idx_q <= m6_idx_q;
      f1_vv_q <= pm6_v_q;
      f1_on_q <= pm6_on_q;
      f1_type_q <= pm6_type_q;
      f1_sexc_q <= sat_k(rnd(ext_s(sat_s_acc(acc_exc_q))));
      f1_sinh_q <= sat_k(rnd(ext_s(sat_s_acc(acc_inh_q))));
      f1_g_q <= sat_k(ext_s(sat_s_g(acc_g_q)));
      f1_gv_q <= sat_p_acc(acc_gv_q);
      f1_kleak_q <= kleak_rdata;
      f1_dleak_q <= sat_v(ext_v(eleak_rdata) - ext_v(pm6_v_q) + ext_v(iext_rdata));
      f1_dexc_q <= sat_v(ext_v(e_exc_q) - ext_v(pm6_v_q));
      f1_dinh_q <= sat_v(ext_v(e_inh_q) - ext_v(pm6_v_q));
    end
    // stage 2: the four products
    if (f1_v_q) begin
      f2_idx_q <= f1_idx_q;
      f2_vv_q <= f1_vv_q;
      f2_on_q <= f1_on_q;
      f2_type_q <= f1_type_q;
      f2_gv_q <= f1_gv_q;
      f2_p1_q <= f1_kleak_q * f1_dleak_q;
      f2_p2_q <= f1_sexc_q * mop_v(f1_dexc_q);
      f2_p3_q <= f1_sinh_q * mop_v(f1_dinh_q);
      f2_p4_q <= f1_g_q * mop_v(f1_vv_q);
    end
    // stages 3-6: one saturating add each
    if (f2_v_q) begin
      f3_idx_q <= f2_idx_q;
      f3_vv_q <= f2_vv_q;
      f3_on_q <= f2_on_q;
      f3_type_q <= f2_type_q;
      f3_gv_q <= f2_gv_q;
      f3_p3_q <= f2_p3_q;
      f3_p4_q <= f2_p4_q;
      f3_acc_q <= sat_p(ext_p(f2_p1_q) + ext_prod(f2_p2_q));
    end
    if (f3_v_q) begin
      f4_idx_q <= f3_idx_q;
      f4_vv_q <= f3_vv_q;
      f4_on_q <= f3_on_q;
      f4_type_q <= f3_type_q;
      f4_gv_q <= f3_gv_q;
      f4_p4_q <= f3_p4_q;
      f4_acc_q <= sat_p(ext_p(f3_acc_q) + ext_prod(f3_p3_q));
    end
    if (f4_v_q) begin
      f5_idx_q <= f4_idx_q;
      f5_vv_q <= f4_vv_q;
      f5_on_q <= f4_on_q;
      f5_type_q <= f4_type_q;
      f5_p4_q <= f4_p4_q;
      f5_acc_q <= sat_p(ext_p(f4_acc_q) + ext_p(f4_gv_q));
    end
    if (f5_v_q) begin
      f6_idx_q <= f5_idx_q;
      f6_vv_q <= f5_vv_q;
      f6_on_q <= f5_on_q;
      f6_type_q <= f5_type_q;
      f6_acc_q <= sat_p(ext_p(f5_acc_q) - ext_prod(f5_p4_q));
    end
    // stage 7: the new V, and the thresholds (read at stage 5 by index)
    if (f6_v_q) begin
      f7_idx_q <= f6_idx_q;
      f7_on_q <= f6_on_q;
      f7_type_q <= f6_type_q;
      f7_von_q <= von_rdata;
      f7_voff_q <= voff_rdata;
      f7_vnext_q <= sat_v(ext_v(f6_vv_q) + rnd(ext_p(f6_acc_q)));
    end

    // muscle finish: drive, difference, product, new theta (then the clamp
    // and the write at stage 5)
    if (mk6_q && muscle_q) begin
      g1_idx_q <= m6_idx_q[MIdxW-1:0];
      g1_drive_q <= sat_k(rnd(ext_s(sat_s_acc(acc_exc_q))));
      g1_theta_q <= theta_rdata;
    end
    if (g1_v_q) begin
      g2_idx_q <= g1_idx_q;
      g2_theta_q <= g1_theta_q;
      g2_diff_q <= sat_k(ext_k(g1_drive_q) - ext_k(g1_theta_q));
    end
    if (g2_v_q) begin
      g3_idx_q <= g2_idx_q;
      g3_theta_q <= g2_theta_q;
      g3_prod_q <= alpha_q * mop_k(g2_diff_q);
    end
    if (g3_v_q) begin
      g4_idx_q <= g3_idx_q;
      g4_thsat_q <= sat_k(ext_k(g3_theta_q) + rnd(ext_prod(g3_prod_q)));
    end
  end

  // ---- memories ----
  // The finish reads each target's parameters by the marker's index: leak,
  // rest and input at stream stage 5, the thresholds at finish stage 5
  // (each answers a cycle later).
  logic [NIdxW-1:0] fin_raddr, thr_raddr;
  assign fin_raddr = idle ? off[NIdxW-1:0] : m5_idx_q;
  assign thr_raddr = idle ? off[NIdxW-1:0] : f5_idx_q;

  logic v_we;
  logic [NIdxW:0] v_waddr, v_raddr;
  logic [VW:0] v_wdata;
  assign v_we = idle ? (mem_wr && hit(region, 4'(LwRegionV))) : f7_v_q;
  assign v_waddr = idle ? {bank_q, off[NIdxW-1:0]} : {!bank_q, f7_idx_q};
  assign v_wdata = idle ? host_wdata_i[VW:0] : {on_next, f7_vnext_q};
  // Lane a's V port follows the stream (and serves the host); lane b's reads
  // a marker's own target (old bank) at stage 1, else its stream.
  assign v_raddr = idle ? {bank_q, off[NIdxW-1:0]} : {rbank, s1_pre};
  lw_ram_1r1w #(.Width(VW + 1), .Depth(2 * LwMaxNeurons)) u_v (
    .clk_i, .we_i(v_we), .waddr_i(v_waddr), .wdata_i(v_wdata), .raddr_i(v_raddr), .rdata_o(v_rdata)
  );
  // Lane b's copies of V, type and the activation table: the same writes,
  // their own read port.
  lw_ram_1r1w #(.Width(VW + 1), .Depth(2 * LwMaxNeurons)) u_v_b (
    .clk_i, .we_i(v_we), .waddr_i(v_waddr), .wdata_i(v_wdata),
    .raddr_i(mk1_q ? {bank_q, m1_idx_q} : {rbank, s1b_pre}), .rdata_o(vb_rdata)
  );

  lw_ram_1r1w #(.Width(1), .Depth(LwMaxNeurons)) u_type (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionType))), .waddr_i(off[NIdxW-1:0]), .wdata_i(host_wdata_i[0]),
    .raddr_i(idle ? off[NIdxW-1:0] : s1_pre), .rdata_o(type_rdata)
  );
  lw_ram_1r1w #(.Width(1), .Depth(LwMaxNeurons)) u_type_b (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionType))), .waddr_i(off[NIdxW-1:0]), .wdata_i(host_wdata_i[0]),
    .raddr_i(mk1_q ? m1_idx_q : s1b_pre), .rdata_o(typeb_rdata)
  );
  lw_ram_1r1w #(.Width(VW), .Depth(LwMaxNeurons)) u_iext (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionIExt))), .waddr_i(off[NIdxW-1:0]),
    .wdata_i(host_wdata_i[VW-1:0]), .raddr_i(fin_raddr), .rdata_o(iext_rdata)
  );
  lw_ram_1r1w #(.Width(KW), .Depth(LwMaxNeurons)) u_kleak (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionKLeak))), .waddr_i(off[NIdxW-1:0]),
    .wdata_i(host_wdata_i[KW-1:0]), .raddr_i(fin_raddr), .rdata_o(kleak_rdata)
  );
  lw_ram_1r1w #(.Width(VW), .Depth(LwMaxNeurons)) u_eleak (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionELeak))), .waddr_i(off[NIdxW-1:0]),
    .wdata_i(host_wdata_i[VW-1:0]), .raddr_i(fin_raddr), .rdata_o(eleak_rdata)
  );
  lw_ram_1r1w #(.Width(EEndW), .Depth(LwMaxNeurons)) u_rowend (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionRowEnd))), .waddr_i(off[NIdxW-1:0]),
    .wdata_i(host_wdata_i[EEndW-1:0]), .raddr_i(idle ? off[NIdxW-1:0] : re_addr), .rdata_o(rowend_rdata)
  );
  lw_ram_1r1w #(.Width(VW), .Depth(LwMaxNeurons)) u_von (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionVOn))), .waddr_i(off[NIdxW-1:0]),
    .wdata_i(host_wdata_i[VW-1:0]), .raddr_i(thr_raddr), .rdata_o(von_rdata)
  );
  lw_ram_1r1w #(.Width(VW), .Depth(LwMaxNeurons)) u_voff (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionVOff))), .waddr_i(off[NIdxW-1:0]),
    .wdata_i(host_wdata_i[VW-1:0]), .raddr_i(thr_raddr), .rdata_o(voff_rdata)
  );
  lw_ram_1r1w #(.Width(KW), .Depth(1 << LwSigBits)) u_sigmoid (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionSigmoid))), .waddr_i(off[LwSigBits-1:0]),
    .wdata_i(host_wdata_i[KW-1:0]), .raddr_i(idle ? off[LwSigBits-1:0] : sig_index(v_rdata[VW-1:0])),
    .rdata_o(sig_rdata)
  );
  lw_ram_1r1w #(.Width(KW), .Depth(1 << LwSigBits)) u_sigmoid_b (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionSigmoid))), .waddr_i(off[LwSigBits-1:0]),
    .wdata_i(host_wdata_i[KW-1:0]), .raddr_i(sig_index(vb_rdata[VW-1:0])), .rdata_o(sigb_rdata)
  );

  logic th_we;
  assign th_we = idle ? (mem_wr && hit(region, 4'(LwRegionTheta))) : g4_v_q;
  lw_ram_1r1w #(.Width(KW), .Depth(LwMaxMuscles)) u_theta (
    .clk_i, .we_i(th_we), .waddr_i(idle ? off[MIdxW-1:0] : g4_idx_q),
    .wdata_i(idle ? host_wdata_i[KW-1:0] : theta_next), .raddr_i(idle ? off[MIdxW-1:0] : m5_idx_q[MIdxW-1:0]),
    .rdata_o(theta_rdata)
  );
  lw_ram_1r1w #(.Width(EEndW), .Depth(LwMaxMuscles)) u_mrowend (
    .clk_i, .we_i(mem_wr && hit(region, 4'(LwRegionMRowEnd))), .waddr_i(off[MIdxW-1:0]),
    .wdata_i(host_wdata_i[EEndW-1:0]), .raddr_i(idle ? off[MIdxW-1:0] : re_addr[MIdxW-1:0]), .rdata_o(mrowend_rdata)
  );

  // The entry list in two banks: entry k is word k / 2 of bank k % 2. A pair
  // from ptr reads the odd bank at ptr / 2 and the even bank at (ptr + 1) / 2,
  // whichever of them comes first.
  logic entry_wr;
  assign entry_wr = mem_wr && hit(region, 4'(LwRegionEntry));
  lw_spram #(.Width(32), .Depth(LwMaxEntries / 2)) u_entry_even (
    .clk_i, .we_i(entry_wr && !off[0]), .addr_i(idle ? off[EAddrW-1:1] : ptr_p1[EAddrW-1:1]),
    .wdata_i(host_wdata_i), .rdata_o(even_rdata)
  );
  lw_spram #(.Width(32), .Depth(LwMaxEntries / 2)) u_entry_odd (
    .clk_i, .we_i(entry_wr && off[0]), .addr_i(idle ? off[EAddrW-1:1] : ptr_q[EAddrW-1:1]),
    .wdata_i(host_wdata_i), .rdata_o(odd_rdata)
  );

  // ---- host reads: answered the next cycle ----
  logic rvalid_q, rd_ok_q, rd_odd_q;
  logic [3:0] rd_region_q;
  logic [31:0] reg_rdata_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      rvalid_q <= 1'b0;
      rd_ok_q <= 1'b0;
      rd_region_q <= '0;
      rd_odd_q <= 1'b0;
    end else begin
      rvalid_q <= host_rd;
      rd_ok_q <= host_rd && !bad_access;
      rd_region_q <= region;
      rd_odd_q <= off[0];
    end
  end
  always_ff @(posedge clk_i) begin
    unique case (off)
      14'(LwRegId):         reg_rdata_q <= LwIdValue;
      14'(LwRegStatus):     reg_rdata_q <= {29'd0, err_q, done_q, !idle};
      14'(LwRegNNeurons):   reg_rdata_q <= 32'(n_neurons_q);
      14'(LwRegNMuscles):   reg_rdata_q <= 32'(n_muscles_q);
      14'(LwRegEExc):       reg_rdata_q <= {{(32 - VW){1'b0}}, e_exc_q};
      14'(LwRegEInh):       reg_rdata_q <= {{(32 - VW){1'b0}}, e_inh_q};
      14'(LwRegMAlpha):     reg_rdata_q <= {{(32 - KW){1'b0}}, alpha_q};
      14'(LwRegThetaMax):   reg_rdata_q <= {{(32 - KW){1'b0}}, theta_max_q};
      14'(LwRegCycles):     reg_rdata_q <= last_cyc_q;
      14'(LwRegSteps):      reg_rdata_q <= steps_q;
      14'(LwRegMaxNeurons): reg_rdata_q <= LwMaxNeurons;
      14'(LwRegMaxEntries): reg_rdata_q <= LwMaxEntries;
      14'(LwRegMaxMuscles): reg_rdata_q <= LwMaxMuscles;
      default:              reg_rdata_q <= '0;
    endcase
  end
  assign host_rvalid_o = rvalid_q;
  always_comb begin
    host_rdata_o = '0;
    if (rd_ok_q) begin
      unique case (rd_region_q)
        4'(LwRegionReg):     host_rdata_o = reg_rdata_q;
        4'(LwRegionV):       host_rdata_o = 32'(v_rdata);
        4'(LwRegionIExt):    host_rdata_o = 32'(iext_rdata);
        4'(LwRegionKLeak):   host_rdata_o = 32'(kleak_rdata);
        4'(LwRegionELeak):   host_rdata_o = 32'(eleak_rdata);
        4'(LwRegionRowEnd):  host_rdata_o = 32'(rowend_rdata);
        4'(LwRegionType):    host_rdata_o = 32'(type_rdata);
        4'(LwRegionVOn):     host_rdata_o = 32'(von_rdata);
        4'(LwRegionVOff):    host_rdata_o = 32'(voff_rdata);
        4'(LwRegionSigmoid): host_rdata_o = 32'(sig_rdata);
        4'(LwRegionEntry):   host_rdata_o = rd_odd_q ? odd_rdata : even_rdata;
        4'(LwRegionTheta):   host_rdata_o = 32'(theta_rdata);
        4'(LwRegionMRowEnd): host_rdata_o = 32'(mrowend_rdata);
        default:             host_rdata_o = '0;
      endcase
    end
  end
endmodule
