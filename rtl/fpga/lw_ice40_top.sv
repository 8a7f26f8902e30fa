// iCEBreaker (iCE40 UP5K, SG48) board top: the neural engine behind an SPI
// slave on PMOD 1A. The PLL multiplies the 12 MHz oscillator to 24 MHz, and
// SCK may run at up to 1.25 times that (30 MHz): a closed-loop step's SPI
// traffic then takes less time than the engine's step (rtl/fpga/README.md
// has the budget).
//
// UsePll = 0 runs everything from the 12 MHz pin directly: for simulation
// and lint, which have no SB_PLL40_PAD model, and for an engine that does not
// close timing at 24 MHz.
module lw_ice40_top #(
  parameter bit UsePll = 1'b1,
  // Power-on reset length, 2^PorBits system clocks after the PLL locks.
  parameter int PorBits = 6,
  // The busy LED is held on 2^LedBits clocks after a step so that a single
  // step (under a millisecond) is visible.
  parameter int LedBits = 20,
  // The engine's fraction bits (rtl/lw_engine.sv). The board's build keeps
  // the defaults; other values are for measuring what wider or narrower
  // words cost in LUTs, DSPs and fmax (docs/tradeoffs.md).
  parameter int VFrac = 8,
  parameter int KFrac = 14
) (
  input  logic clk_i,         // 12 MHz oscillator
  input  logic btn_ni,        // user button, low = reset
  input  logic spi_sck_i,
  input  logic spi_cs_ni,
  input  logic spi_mosi_i,
  output logic spi_miso_o,
  output logic done_o,        // high from the end of a step until the next start
  output logic led_red_no,    // on while stepping (stretched)
  output logic led_green_no   // on while done
);
  // The engine's host port is 18 address bits wide (LwAddrWidth). Not taken
  // from lw_formats.svh: Verilator 5.006 applies rtl/lint.vlt's waiver for
  // that file to the first module including it only.
  localparam int HostAddrW = 18;

  // ---- clock ----
  logic clk, pll_lock;
  if (UsePll) begin : g_pll
    // icepll -i 12 -o 24: F_PFD 12 MHz, F_VCO 768 MHz, divide by 32.
    SB_PLL40_PAD #(
      .FEEDBACK_PATH("SIMPLE"),
      .DIVR(4'd0),
      .DIVF(7'd63),
      .DIVQ(3'd5),
      .FILTER_RANGE(3'd1)
    ) u_pll (
      .PACKAGEPIN(clk_i),
      .PLLOUTGLOBAL(clk),
      .EXTFEEDBACK(1'b0),
      .DYNAMICDELAY(8'd0),
      .LOCK(pll_lock),
      .BYPASS(1'b0),
      .RESETB(1'b1),
      .LATCHINPUTVALUE(1'b0),
      .SDI(1'b0),
      .SCLK(1'b0)
    );
  end else begin : g_no_pll
    assign clk = clk_i;
    assign pll_lock = 1'b1;
  end

  // ---- reset ----
  // iCE40 flops power up as zero; the initialisers say so for simulation.
  // Reset is held until the PLL has locked and the button is released, then
  // for 2^PorBits more clocks, and released synchronously.
  logic [1:0] lock_q = '0;
  logic [1:0] btn_q = '0;
  logic [PorBits:0] por_q = '0;
  always_ff @(posedge clk) begin
    lock_q <= {lock_q[0], pll_lock};
    btn_q <= {btn_q[0], btn_ni};
    if (!lock_q[1] || !btn_q[1]) por_q <= '0;
    else if (!por_q[PorBits]) por_q <= por_q + 1'b1;
  end
  logic rst_n;
  assign rst_n = por_q[PorBits];

  // ---- engine and host link ----
  logic host_req, host_we, host_rvalid, busy, done;
  logic [HostAddrW-1:0] host_addr;
  logic [31:0] host_wdata, host_rdata;

  lw_spi_slave #(.AddrWidth(HostAddrW)) u_spi (
    .clk_i        (clk),
    .rst_ni       (rst_n),
    .spi_sck_i    (spi_sck_i),
    .spi_cs_ni    (spi_cs_ni),
    .spi_mosi_i   (spi_mosi_i),
    .spi_miso_o   (spi_miso_o),
    .busy_i       (busy),
    .done_i       (done),
    .host_req_o   (host_req),
    .host_we_o    (host_we),
    .host_addr_o  (host_addr),
    .host_wdata_o (host_wdata),
    .host_rvalid_i(host_rvalid),
    .host_rdata_i (host_rdata)
  );

  lw_engine #(
    .VFrac(VFrac),
    .KFrac(KFrac)
  ) u_engine (
    .clk_i        (clk),
    .rst_ni       (rst_n),
    .host_req_i   (host_req),
    .host_we_i    (host_we),
    .host_addr_i  (host_addr),
    .host_wdata_i (host_wdata),
    .host_rvalid_o(host_rvalid),
    .host_rdata_o (host_rdata),
    .busy_o       (busy),
    .done_o       (done)
  );

  // ---- indicators ----
  logic [LedBits-1:0] led_q;
  always_ff @(posedge clk or negedge rst_n) begin
    if (!rst_n) led_q <= '0;
    else if (busy) led_q <= '1;
    else if (led_q != '0) led_q <= led_q - 1'b1;
  end
  assign done_o = done;
  assign led_red_no = (led_q == '0);
  assign led_green_no = !done;
endmodule
