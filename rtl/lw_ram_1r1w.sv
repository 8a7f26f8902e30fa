// Simple dual-port RAM: one write port, one registered read port. Written in
// the form yosys maps onto iCE40 EBR (SB_RAM40_4K). No reset: the host loads
// every word the engine reads.
module lw_ram_1r1w #(
  parameter int Width = 16,
  parameter int Depth = 512,
  localparam int AddrW = $clog2(Depth)
) (
  input  logic             clk_i,
  input  logic             we_i,
  input  logic [AddrW-1:0] waddr_i,
  input  logic [Width-1:0] wdata_i,
  input  logic [AddrW-1:0] raddr_i,
  output logic [Width-1:0] rdata_o
);
  logic [Width-1:0] mem [Depth];

  always_ff @(posedge clk_i) begin
    if (we_i) mem[waddr_i] <= wdata_i;
    rdata_o <= mem[raddr_i];
  end
endmodule
