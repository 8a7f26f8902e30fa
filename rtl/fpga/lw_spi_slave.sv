// SPI slave (mode 0, CS active low) that turns a byte protocol into accesses
// on the engine's host port: bursts of 32- or 16-bit words with an
// auto-incrementing (or fixed) word address. The protocol is specified in
// rtl/fpga/README.md.
//
// SCK, CS and MOSI are oversampled in the system clock domain (2-flop
// synchronisers plus one edge-detect flop), so SCK must stay at or below
// clk/4. MOSI is taken at the detected SCK rise; MISO moves to the next bit
// right after that detection, 2-3 system clocks after the edge, which the
// master samples a full SCK period later. Changing MISO on the falling edge
// instead would leave no margin at clk/4 once the synchroniser delay is added.
module lw_spi_slave #(
  parameter int AddrWidth = 18
) (
  input  logic                 clk_i,
  input  logic                 rst_ni,
  // SPI pins, asynchronous to clk_i
  input  logic                 spi_sck_i,
  input  logic                 spi_cs_ni,
  input  logic                 spi_mosi_i,
  output logic                 spi_miso_o,
  // engine state shown in the status byte
  input  logic                 busy_i,
  input  logic                 done_i,
  // host port master
  output logic                 host_req_o,
  output logic                 host_we_o,
  output logic [AddrWidth-1:0] host_addr_o,
  output logic [31:0]          host_wdata_o,
  input  logic                 host_rvalid_i,
  input  logic [31:0]          host_rdata_i
);
  // Command byte: 1 r 0 0 0 0 f h (r read, f fixed address, h 16-bit words);
  // 0x00 is a no-op that only returns the status byte.
  localparam logic [7:0] CmdNop = 8'h00;
  // Status byte, shifted out during the command byte. Bit 7 is constant 1 so
  // that it is already on MISO when CS falls, whatever the master's CS-to-SCK
  // delay; the 1010 pattern tells a live link from a floating MISO.
  localparam logic [3:0] StatusTag = 4'b1010;

  typedef enum logic [2:0] {
    PhCmd, PhAddr, PhCount, PhDummy, PhData, PhIgnore
  } phase_e;

  // ---- synchronisers ----
  logic [2:0] sck_q, cs_q;
  logic [1:0] mosi_q;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      sck_q <= '0;
      cs_q <= 3'b111;
      mosi_q <= '0;
    end else begin
      sck_q <= {sck_q[1:0], spi_sck_i};
      cs_q <= {cs_q[1:0], spi_cs_ni};
      mosi_q <= {mosi_q[0], spi_mosi_i};
    end
  end
  logic selected, rise, mosi;
  assign selected = !cs_q[1];
  assign rise = selected && sck_q[1] && !sck_q[2];
  assign mosi = mosi_q[1];

  // ---- transaction state ----
  phase_e phase_q, phase_d;
  logic [4:0] cnt_q, cnt_d;            // bits received in the current field
  logic [30:0] in_q, in_d;             // bits received so far, newest in bit 0
  logic [31:0] tx_q, tx_d;             // MISO shift register, MSB goes out next
  logic rd_q, rd_d, fix_q, fix_d, half_q, half_d;
  logic [AddrWidth-1:0] addr_q, addr_d;
  logic [15:0] left_q, left_d;         // read words not yet loaded into tx_q
  logic [31:0] rbuf_q;                 // the word read ahead for the next load
  logic req_q, req_d, we_q, we_d;
  logic [31:0] wdata_q, wdata_d;
  logic bad_q, bad_d;                  // this transaction is malformed
  logic last_bad_q;                    // the previous one was

  // The field that completes with this SCK rise, and its length.
  logic [31:0] field;
  logic [4:0] field_last;
  assign field = {in_q, mosi};
  always_comb begin
    unique case (phase_q)
      PhAddr:  field_last = 5'd23;
      PhCount: field_last = 5'd15;
      PhData:  field_last = half_q ? 5'd15 : 5'd31;
      default: field_last = 5'd7;
    endcase
  end
  logic field_done;
  assign field_done = rise && (cnt_q == field_last);

  logic [7:0] status;
  assign status = {StatusTag, last_bad_q, 1'b0, done_i, busy_i};

  // The next word for MISO: the read-ahead word while the burst lasts, zeros
  // after it (a master clocking past its count reads zeros and no engine
  // word, so nothing beyond the burst is ever read).
  logic [31:0] next_word;
  always_comb begin
    if (left_q == '0) next_word = '0;
    else if (half_q) next_word = {rbuf_q[15:0], 16'd0};
    else next_word = rbuf_q;
  end

  always_comb begin
    phase_d = phase_q;
    cnt_d = cnt_q;
    in_d = in_q;
    tx_d = tx_q;
    rd_d = rd_q;
    fix_d = fix_q;
    half_d = half_q;
    addr_d = addr_q;
    left_d = left_q;
    req_d = 1'b0;
    we_d = we_q;
    wdata_d = wdata_q;
    bad_d = bad_q;

    // An access issued last cycle moves the address on.
    if (req_q && !fix_q) addr_d = addr_q + 1'b1;

    if (!selected) begin
      phase_d = PhCmd;
      cnt_d = '0;
      tx_d = {status, 24'd0};
      bad_d = 1'b0;
      left_d = '0;
    end else if (rise) begin
      in_d = field[30:0];
      tx_d = {tx_q[30:0], 1'b0};
      cnt_d = field_done ? 5'd0 : cnt_q + 1'b1;
      if (field_done) begin
        unique case (phase_q)
          PhCmd: begin
            rd_d = field[6];
            fix_d = field[1];
            half_d = field[0];
            if (field[7:0] == CmdNop) phase_d = PhIgnore;
            else if (field[7] && field[5:2] == 4'd0) phase_d = PhAddr;
            else begin
              phase_d = PhIgnore;
              bad_d = 1'b1;
            end
          end
          PhAddr: begin
            // Address bits above the engine's port must be zero, so that a
            // corrupted address cannot alias into a live region.
            if (field[23:AddrWidth] != '0) begin
              phase_d = PhIgnore;
              bad_d = 1'b1;
            end else begin
              addr_d = field[AddrWidth-1:0];
              if (rd_q) phase_d = PhCount;
              else phase_d = PhData;
            end
          end
          PhCount: begin
            left_d = field[15:0];
            if (field[15:0] != '0) begin
              req_d = 1'b1;
              we_d = 1'b0;
            end
            phase_d = PhDummy;
          end
          PhDummy, PhData: begin
            if (phase_q == PhDummy || rd_q) begin
              // Hand the read-ahead word to MISO and fetch the one after
              // it, if the burst has one.
              tx_d = next_word;
              if (left_q != '0) left_d = left_q - 1'b1;
              if (left_q > 16'd1) begin
                req_d = 1'b1;
                we_d = 1'b0;
              end
              phase_d = PhData;
            end else begin
              req_d = 1'b1;
              we_d = 1'b1;
              wdata_d = half_q ? {16'd0, field[15:0]} : field;
            end
          end
          default: ;
        endcase
      end
    end
  end

  // A transaction ending inside a header field, or inside a word being
  // written (that word is dropped), is reported in the next status byte.
  // Reads may stop anywhere.
  logic ends_bad;
  always_comb begin
    unique case (phase_q)
      PhCmd:                    ends_bad = (cnt_q != '0);
      PhAddr, PhCount, PhDummy: ends_bad = 1'b1;
      PhData:                   ends_bad = !rd_q && (cnt_q != '0);
      default:                  ends_bad = 1'b0;
    endcase
  end
  logic close;
  assign close = cs_q[1] && !cs_q[2];

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      phase_q <= PhCmd;
      cnt_q <= '0;
      in_q <= '0;
      tx_q <= '0;
      rd_q <= 1'b0;
      fix_q <= 1'b0;
      half_q <= 1'b0;
      addr_q <= '0;
      left_q <= '0;
      rbuf_q <= '0;
      req_q <= 1'b0;
      we_q <= 1'b0;
      wdata_q <= '0;
      bad_q <= 1'b0;
      last_bad_q <= 1'b0;
    end else begin
      phase_q <= phase_d;
      cnt_q <= cnt_d;
      in_q <= in_d;
      tx_q <= tx_d;
      rd_q <= rd_d;
      fix_q <= fix_d;
      half_q <= half_d;
      addr_q <= addr_d;
      left_q <= left_d;
      if (host_rvalid_i) rbuf_q <= host_rdata_i;
      req_q <= req_d;
      we_q <= we_d;
      wdata_q <= wdata_d;
      bad_q <= bad_d;
      if (close) last_bad_q <= bad_q || ends_bad;
    end
  end

  assign spi_miso_o = tx_q[31];
  assign host_req_o = req_q;
  assign host_we_o = we_q;
  assign host_addr_o = addr_q;
  assign host_wdata_o = wdata_q;
endmodule
