// The SPI slave under Icarus Verilog, a second simulator beside the
// verilated board of test_spi_link.cpp, and the same bench on yosys's iCE40
// netlist of the slave (its SCK-clocked flops map onto falling-edge and
// asynchronously cleared cells). The two clocks are truly asynchronous
// here: the system clock runs at 24 MHz and SCK at its own rate, so their
// edges slide past each other through every phase.
//
// Behind the slave sits a 256-word memory with the engine's host-port timing
// (a read answers one clock later). For each SCK timing the bench writes a
// burst, reads it back, checks the acks and both CRCs, and sends a write
// with one data bit flipped, which must be refused and leave the memory as
// it was. It prints "tb_spi_slave: PASS" only if every check held.
//
// Plusargs: +half_min=<ps> +half_max=<ps> (SCK half periods; default 30 MHz).
`timescale 1ps / 1ps
module tb_spi_slave;
  localparam int ClockHalfPs = 20_833;  // 24 MHz
  localparam int Words = 24;

  logic clk = 1'b0;
  logic rst_n = 1'b0;
  logic sck = 1'b0, cs_n = 1'b1, mosi = 1'b0;
  wire miso;
  wire req, we;
  wire [17:0] addr;
  wire [31:0] wdata;
  logic rvalid = 1'b0;
  logic [31:0] rdata = '0;
  logic [31:0] mem [256];

  always #(ClockHalfPs) clk = !clk;

  lw_spi_slave dut (
    .clk_i        (clk),
    .rst_ni       (rst_n),
    .spi_sck_i    (sck),
    .spi_cs_ni    (cs_n),
    .spi_mosi_i   (mosi),
    .spi_miso_o   (miso),
    .busy_i       (1'b0),
    .done_i       (1'b0),
    .host_req_o   (req),
    .host_we_o    (we),
    .host_addr_o  (addr),
    .host_wdata_o (wdata),
    .host_rvalid_i(rvalid),
    .host_rdata_i (rdata)
  );

  always @(posedge clk) begin
    rvalid <= req && !we;
    if (req && we) mem[addr[7:0]] <= wdata;
    if (req && !we) rdata <= mem[addr[7:0]];
  end

  int errors = 0;
  int half_min = 16_667, half_max = 16_667;
  logic [7:0] tx [1100];
  logic [7:0] rx [1100];

  // CRC-16/CCITT-FALSE, one byte.
  function automatic logic [15:0] crc_byte(input logic [15:0] c, input logic [7:0] b);
    c = c ^ {b, 8'd0};
    for (int k = 0; k < 8; ++k) c = c[15] ? {c[14:0], 1'b0} ^ 16'h1021 : {c[14:0], 1'b0};
    return c;
  endfunction

  // The CRC of rx[0..n-1].
  function automatic logic [15:0] crc16(input int n);
    logic [15:0] c = 16'hFFFF;
    for (int i = 0; i < n; ++i) c = crc_byte(c, rx[i]);
    return c;
  endfunction

  // The CRC of tx[0..n-1], appended at tx[n], tx[n+1].
  task automatic put_crc(input int n);
    logic [15:0] c = 16'hFFFF;
    for (int i = 0; i < n; ++i) c = crc_byte(c, tx[i]);
    tx[n] = c[15:8];
    tx[n + 1] = c[7:0];
  endtask

  function automatic int half();
    return (half_max == half_min) ? half_min : half_min + ($urandom % (half_max - half_min + 1));
  endfunction

  // One frame of n bytes, mode 0; MISO is taken just before each rise.
  task automatic transfer(input int n, input int idle_clocks);
    cs_n = 1'b0;
    mosi = tx[0][7];
    #(2 * ClockHalfPs);
    for (int i = 0; i < 8 * n; ++i) begin
      if (i > 0) begin
        sck = 1'b0;
        mosi = tx[i / 8][7 - i % 8];
        #(half());
      end
      rx[i / 8][7 - i % 8] = miso;
      sck = 1'b1;
      #(half());
    end
    sck = 1'b0;
    #(2 * ClockHalfPs);
    cs_n = 1'b1;
    #(2 * ClockHalfPs * idle_clocks);
  endtask

  task automatic check(input logic ok, input string what);
    if (!ok) begin
      errors++;
      $display("tb_spi_slave: FAIL (SCK halves %0d-%0d ps): %s", half_min, half_max, what);
    end
  endtask

  task automatic header(input logic [7:0] cmd, input logic [23:0] a, input int count);
    tx[0] = cmd;
    tx[1] = a[23:16];
    tx[2] = a[15:8];
    tx[3] = a[7:0];
    tx[4] = 8'(count >> 8);
    tx[5] = 8'(count);
  endtask

  // A no-op: the status byte, the write counter and their CRC.
  task automatic poll(output logic [7:0] status);
    for (int i = 0; i < 4; ++i) tx[i] = 8'h00;
    transfer(4, 8);
    check(crc16(2) == {rx[2], rx[3]}, $sformatf("no-op CRC: %h %h %h %h, want %h", rx[0], rx[1], rx[2], rx[3], crc16(2)));
    status = rx[0];
  endtask

  task automatic write32(input logic [23:0] a, input int flip_bit);
    int n;
    header(8'h80, a, Words);
    for (int w = 0; w < Words; ++w)
      for (int b = 0; b < 4; ++b) tx[6 + 4 * w + b] = 8'((32'hA5000000 + (a << 8) + w) >> (24 - 8 * b));
    put_crc(6 + 4 * Words);
    n = 6 + 4 * Words + 3;
    tx[n - 1] = 8'h00;
    if (flip_bit >= 0) tx[6 + flip_bit / 8] = tx[6 + flip_bit / 8] ^ (8'h80 >> (flip_bit % 8));
    transfer(n, 8 + Words + 12);
    check(rx[n - 1] == (flip_bit >= 0 ? 8'hC3 : 8'h3C), $sformatf("write ack %h", rx[n - 1]));
  endtask

  task automatic read32_check(input logic [23:0] a);
    int n, end_at;
    header(8'hC0, a, Words);
    put_crc(6);
    n = 10 + 4 * Words + 2;
    for (int i = 8; i < n; ++i) tx[i] = 8'h00;
    transfer(n, 8);
    end_at = 10 + 4 * Words;
    check(rx[8] == 8'h3C, $sformatf("read ack %h", rx[8]));
    check(crc16(end_at) == {rx[end_at], rx[end_at + 1]}, "read CRC");
    for (int w = 0; w < Words; ++w)
      check({rx[10 + 4 * w], rx[11 + 4 * w], rx[12 + 4 * w], rx[13 + 4 * w]} == 32'hA5000000 + (a << 8) + w,
            $sformatf("word %0d read back", w));
  endtask

  task automatic round(input int lo, input int hi, input logic [23:0] a);
    logic [7:0] s;
    half_min = lo;
    half_max = hi;
    poll(s);
    check(s == 8'hA0, $sformatf("status %h before the round", s));
    write32(a, -1);
    poll(s);
    check(s == 8'hA0, $sformatf("status %h after a good write", s));
    check(rx[1] != 8'h00, "the write counter moved");
    read32_check(a);
    // A flipped data bit: refused, the memory keeps the first burst.
    write32(a + 24'h000001, 37);
    poll(s);
    check(s == 8'hA4, $sformatf("status %h after a refused write (C expected)", s));
    read32_check(a);
  endtask

  initial begin
    if ($value$plusargs("half_min=%d", half_min)) half_max = half_min;
    if ($value$plusargs("half_max=%d", half_max)) $display("tb_spi_slave: SCK halves up to %0d ps", half_max);
    // CS rises once during reset: the slave's SCK-domain clear is an edge in
    // simulation, a level on the chip.
    cs_n = 1'b0;
    #(10 * ClockHalfPs);
    cs_n = 1'b1;
    #(10 * ClockHalfPs);
    rst_n = 1'b1;
    #(10 * ClockHalfPs);
    round(half_min, half_max, 24'h000040);
    // Then a slow master, and one whose SCK wanders from 30 to 4.8 MHz.
    round(250_000, 250_000, 24'h000080);
    round(16_667, 104_167, 24'h0000C0);
    if (errors == 0) $display("tb_spi_slave: PASS");
    else $display("tb_spi_slave: %0d checks failed", errors);
    $finish;
  end
endmodule
