// Replays a host-port vector file on lw_engine under Icarus Verilog and
// writes what the engine answers, in the format of the C++ models, so a byte
// comparison checks the RTL in a second, four-state simulator (an X reaching
// an output prints as 'x' and fails the comparison) and, with the same
// bench, yosys's iCE40 netlist of it. The vector and output formats are
// documented in tests/rtl/make_vectors.cpp:
//   W <addr> <data>  |  R <addr> -> "R <addr> <data>"  |  S -> "S <busy cycles>"
//
// Timing mirrors bridge/rtl_host_port.cpp cycle for cycle: four reset cycles
// and one more after release, one clock per transaction, a read's answer
// taken after that clock, and a step counted as the cycles after the start
// write until busy falls. Inputs change only after the falling edge and
// outputs are sampled there, half a period from the rising edge, so the
// zero-delay gate netlist has settled and no race with the clock exists.
//
// Plusargs: +vectors=<file> +out=<file>.
`timescale 1ns / 1ps
module tb_lw_engine;
  `include "lw_formats.svh"
  // More than the longest step the cycle formula allows at full capacity
  // (hls::step_cycles_at_most: half the entries and rows, the rows, 22).
  localparam int Budget = LwMaxEntries + LwMaxNeurons + LwMaxMuscles + 22;

  logic clk = 1'b0;
  logic rst_n = 1'b0;
  logic req = 1'b0;
  logic we = 1'b0;
  logic [17:0] addr = '0;
  logic [31:0] wdata = '0;
  logic rvalid, busy, done;
  logic [31:0] rdata;

  always #5 clk = !clk;

  lw_engine dut (
    .clk_i(clk),
    .rst_ni(rst_n),
    .host_req_i(req),
    .host_we_i(we),
    .host_addr_i(addr),
    .host_wdata_i(wdata),
    .host_rvalid_o(rvalid),
    .host_rdata_o(rdata),
    .busy_o(busy),
    .done_o(done)
  );

  task automatic tick;
    @(posedge clk);
    @(negedge clk);
  endtask

  task automatic host_write(input logic [17:0] a, input logic [31:0] d);
    req = 1'b1;
    we = 1'b1;
    addr = a;
    wdata = d;
    tick();
    req = 1'b0;
    we = 1'b0;
  endtask

  int out;
  int line_no;

  task automatic host_read(input logic [17:0] a);
    req = 1'b1;
    we = 1'b0;
    addr = a;
    tick();
    req = 1'b0;
    if (rvalid !== 1'b1) $fatal(1, "vector line %0d: read of %h returned no rvalid", line_no, a);
    $fwrite(out, "R %h %h\n", a, rdata);
  endtask

  task automatic host_step;
    int cycles;
    bit running;
    host_write(18'((LwRegionReg << 14) | LwRegCtrl), 32'd1);
    cycles = 0;
    running = 1'b1;
    while (running) begin
      if (busy === 1'b0) running = 1'b0;
      else if (busy !== 1'b1) $fatal(1, "vector line %0d: busy is %b", line_no, busy);
      else if (cycles == Budget) $fatal(1, "vector line %0d: step did not finish in %0d cycles", line_no, Budget);
      else begin
        tick();
        cycles = cycles + 1;
      end
    end
    if (done !== 1'b1) $fatal(1, "vector line %0d: step ended without done", line_no);
    $fwrite(out, "S %0d\n", cycles);
  endtask

  initial begin
    string vec_path, out_path;
    int vec, code;
    bit at_end;
    logic [7:0] cmd;
    logic [17:0] a;
    logic [31:0] d;
    logic [8*1024-1:0] comment;  // $fgets wants a vector, not a string
    if (!$value$plusargs("vectors=%s", vec_path) || !$value$plusargs("out=%s", out_path))
      $fatal(1, "usage: vvp <bench> +vectors=<file> +out=<file>");
    vec = $fopen(vec_path, "r");
    if (vec == 0) $fatal(1, "cannot open %s", vec_path);
    out = $fopen(out_path, "w");
    if (out == 0) $fatal(1, "cannot write %s", out_path);

    repeat (4) tick();
    rst_n = 1'b1;
    tick();

    line_no = 0;
    at_end = 1'b0;
    while (!at_end) begin
      // " %c" skips blank space: blank lines are allowed (and not counted).
      code = $fscanf(vec, " %c", cmd);
      line_no = line_no + 1;
      if (code != 1) at_end = 1'b1;
      else begin
        unique case (cmd)
          "#": code = $fgets(comment, vec);
          "W": begin
            if ($fscanf(vec, "%h %h", a, d) != 2) $fatal(1, "%s:%0d: W wants <addr> <data>", vec_path, line_no);
            host_write(a, d);
          end
          "R": begin
            if ($fscanf(vec, "%h", a) != 1) $fatal(1, "%s:%0d: R wants <addr>", vec_path, line_no);
            host_read(a);
          end
          "S": host_step();
          default: $fatal(1, "%s:%0d: unknown command '%c' (allowed: W, R, S, #)", vec_path, line_no, cmd);
        endcase
      end
    end
    $fclose(vec);
    $fclose(out);
    $finish;
  end
endmodule
