// Single-port RAM with a registered read, no read during a write: the only
// form yosys 0.23 (`synth_ice40 -spram`) maps onto the UP5K's SB_SPRAM256KA
// blocks. Holds the connection list, which would not fit in EBR.
module lw_spram #(
  parameter int Width = 32,
  parameter int Depth = 16384,
  localparam int AddrW = $clog2(Depth)
) (
  input  logic             clk_i,
  input  logic             we_i,
  input  logic [AddrW-1:0] addr_i,
  input  logic [Width-1:0] wdata_i,
  output logic [Width-1:0] rdata_o
);
  logic [Width-1:0] mem [Depth];

  always_ff @(posedge clk_i) begin
    if (we_i) mem[addr_i] <= wdata_i;
    else rdata_o <= mem[addr_i];
  end
endmodule
