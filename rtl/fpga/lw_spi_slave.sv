// SPI slave (mode 0, CS active low) that turns a byte protocol into accesses
// on the engine's host port: bursts of 32- or 16-bit words with an
// auto-incrementing (or fixed) word address. Every frame carries a CRC-16
// (CCITT-FALSE: poly 0x1021, init 0xFFFF), checked here on MOSI and sent
// back on MISO. The protocol is specified in rtl/fpga/README.md.
//
// SCK, CS and MOSI are oversampled in the system clock domain (2-flop
// synchronisers plus one edge-detect flop), so SCK must stay at or below
// clk/4. MOSI is taken at the detected SCK rise; MISO moves to the next bit
// right after that detection, 2-3 system clocks after the edge, which the
// master samples a full SCK period later. Changing MISO on the falling edge
// instead would leave no margin at clk/4 once the synchroniser delay is added.
//
// A write burst is held in a buffer until its CRC has checked and CS has
// risen right after the ack byte; only then are its words replayed onto the
// host port, one per clock. A frame that fails its CRC, or whose length
// differs from its header's count (a corrupted count), writes nothing.
module lw_spi_slave #(
  parameter int AddrWidth = 18,
  // Words a write frame may carry. The replay (MaxBurst + 3 clocks after CS
  // rises) must end before the next frame can latch its address (125 clocks
  // after its CS falls at SCK = clk/4), because both use the address register.
  parameter int MaxBurst = 64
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
  localparam int BufAw = $clog2(MaxBurst);
  // Command byte: 1 r 0 0 0 0 f h (r read, f fixed address, h 16-bit words);
  // 0x00 is a no-op that returns the status byte, the write counter and
  // their CRC.
  localparam logic [7:0] CmdNop = 8'h00;
  // Status byte, shifted out during the command byte. Bit 7 is constant 1 so
  // that it is already on MISO when CS falls, whatever the master's CS-to-SCK
  // delay; the 1010 pattern tells a live link from a floating MISO.
  localparam logic [3:0] StatusTag = 4'b1010;
  // The ack byte after a write's CRC and a read's header CRC: complements,
  // so that turning a refusal into an acceptance takes eight bit errors.
  localparam logic [7:0] AckOk = 8'h3C;
  localparam logic [7:0] AckBad = 8'hC3;
  localparam logic [15:0] CrcPoly = 16'h1021;
  localparam logic [15:0] CrcInit = 16'hFFFF;

  // One bit of CRC-16/CCITT-FALSE, MSB first. A stream followed by its own
  // CRC leaves the register at zero.
  function automatic logic [15:0] crc_bit(input logic [15:0] crc, input logic b);
    crc_bit = {crc[14:0], 1'b0} ^ ((crc[15] ^ b) ? CrcPoly : 16'h0000);
  endfunction

  typedef enum logic [3:0] {
    PhCmd, PhAddr, PhCount, PhHcrc, PhDummy, PhData, PhCrc, PhAck, PhEnd, PhPoll, PhIgnore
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
  logic [15:0] left_q, left_d;         // words of the burst not yet moved
  logic [31:0] rbuf_q;                 // the word read ahead for the next load
  logic req_q, req_d, we_q, we_d, inc_q, inc_d;
  logic [31:0] wdata_q, wdata_d;
  logic bad_q, bad_d;                  // this transaction is malformed
  logic last_bad_q;                    // the previous one was
  logic [15:0] crc_i_q, crc_i_d;       // CRC of the MOSI bits so far
  logic [15:0] crc_o_q, crc_o_d;       // CRC of the MISO bits so far
  logic crc_sent_q, crc_sent_d;        // a read's MISO CRC has been loaded
  logic crc_fail_q, crc_fail_d;        // this transaction failed its CRC
  logic last_crc_q;                    // the previous one did
  logic ok_q, ok_d;                    // this write's CRC checked
  logic [7:0] seq_q;                   // write frames applied, mod 256
  // ---- write buffer and its replay ----
  logic [BufAw:0] wptr_q, wptr_d;      // words of this write in the buffer
  logic buf_we;
  logic [31:0] buf_wdata, buf_rdata;
  logic [BufAw:0] cm_left_q;           // buffered words still to replay
  logic [BufAw-1:0] cm_ptr_q;
  logic cm_rd_q, cm_fix_q;             // buffer read issued last clock

  // The field that completes with this SCK rise, and its length.
  logic [31:0] field;
  logic [4:0] field_last;
  assign field = {in_q, mosi};
  always_comb begin
    unique case (phase_q)
      PhAddr:                 field_last = 5'd23;
      PhCount, PhHcrc, PhCrc: field_last = 5'd15;
      PhData:                 field_last = half_q ? 5'd15 : 5'd31;
      default:                field_last = 5'd7;
    endcase
  end
  logic field_done;
  assign field_done = rise && (cnt_q == field_last);

  // Both CRCs including the bit of this rise: zero on MOSI after a frame's
  // own CRC; on MISO, the value to send next.
  logic [15:0] crc_i_next, crc_o_next;
  assign crc_i_next = crc_bit(crc_i_q, mosi);
  assign crc_o_next = crc_bit(crc_o_q, tx_q[31]);
  logic crc_ok;
  assign crc_ok = (crc_i_next == '0);

  // Busy while the engine steps and while a write is still being replayed,
  // so that a poll never sees "done" from before a start it has not applied.
  logic replaying;
  assign replaying = (cm_left_q != '0) || cm_rd_q || req_q;
  logic [7:0] status;
  assign status = {StatusTag, last_bad_q, last_crc_q, done_i, busy_i || replaying};

  // The next word for MISO: the read-ahead word while the burst lasts, then
  // the CRC of everything sent so far, then zeros (a master clocking past its
  // count reads no engine word, so nothing beyond the burst is ever read).
  logic [31:0] next_word;
  always_comb begin
    if (left_q != '0) next_word = half_q ? {rbuf_q[15:0], 16'd0} : rbuf_q;
    else if (!crc_sent_q) next_word = {crc_o_next, 16'd0};
    else next_word = '0;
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
    inc_d = inc_q;
    wdata_d = wdata_q;
    bad_d = bad_q;
    crc_i_d = crc_i_q;
    crc_o_d = crc_o_q;
    crc_sent_d = crc_sent_q;
    crc_fail_d = crc_fail_q;
    ok_d = ok_q;
    wptr_d = wptr_q;
    buf_we = 1'b0;
    buf_wdata = half_q ? {16'd0, field[15:0]} : field;

    // An access issued last cycle moves the address on.
    if (req_q && inc_q) addr_d = addr_q + 1'b1;

    if (!selected) begin
      phase_d = PhCmd;
      cnt_d = '0;
      tx_d = {status, 24'd0};
      bad_d = 1'b0;
      left_d = '0;
      crc_i_d = CrcInit;
      crc_o_d = CrcInit;
      crc_sent_d = 1'b0;
      crc_fail_d = 1'b0;
      ok_d = 1'b0;
      wptr_d = '0;
    end else if (rise) begin
      in_d = field[30:0];
      tx_d = {tx_q[30:0], 1'b0};
      cnt_d = field_done ? 5'd0 : cnt_q + 1'b1;
      crc_i_d = crc_i_next;
      crc_o_d = crc_o_next;
      if (phase_q == PhEnd) begin
        // A bit after a write's ack byte: the frame is longer than its
        // header said, so its count was corrupted.
        phase_d = PhIgnore;
        bad_d = 1'b1;
      end else if (field_done) begin
        unique case (phase_q)
          PhCmd: begin
            rd_d = field[6];
            fix_d = field[1];
            half_d = field[0];
            if (field[7:0] == CmdNop) begin
              phase_d = PhPoll;
              tx_d = {seq_q, 24'd0};
            end else if (field[7] && field[5:2] == 4'd0) phase_d = PhAddr;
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
              phase_d = PhCount;
            end
          end
          PhCount: begin
            left_d = field[15:0];
            if (rd_q) phase_d = PhHcrc;
            else if (field[15:0] == '0 || field[15:0] > 16'(MaxBurst)) begin
              phase_d = PhIgnore;
              bad_d = 1'b1;
            end else phase_d = PhData;
          end
          PhHcrc: begin
            // A read touches the engine only once its header has checked.
            tx_d = {crc_ok ? AckOk : AckBad, 24'd0};
            if (crc_ok) begin
              phase_d = PhDummy;
              if (left_q != '0) begin
                req_d = 1'b1;
                we_d = 1'b0;
                inc_d = !fix_q;
              end
            end else begin
              phase_d = PhIgnore;
              crc_fail_d = 1'b1;
            end
          end
          PhDummy, PhData: begin
            if (rd_q) begin
              // Hand the read-ahead word (or the CRC) to MISO and fetch the
              // word after it, if the burst has one.
              tx_d = next_word;
              if (left_q == '0) crc_sent_d = 1'b1;
              else left_d = left_q - 1'b1;
              if (left_q > 16'd1) begin
                req_d = 1'b1;
                we_d = 1'b0;
                inc_d = !fix_q;
              end
              phase_d = PhData;
            end else begin
              buf_we = 1'b1;
              wptr_d = wptr_q + 1'b1;
              left_d = left_q - 1'b1;
              if (left_q == 16'd1) phase_d = PhCrc;
            end
          end
          PhCrc: begin
            tx_d = {crc_ok ? AckOk : AckBad, 24'd0};
            ok_d = crc_ok;
            crc_fail_d = !crc_ok;
            phase_d = PhAck;
          end
          PhAck: phase_d = PhEnd;
          PhPoll: begin
            tx_d = {crc_o_next, 16'd0};
            phase_d = PhIgnore;
          end
          default: ;
        endcase
      end
    end

    // Replay: one buffered word per clock, a clock after its buffer read.
    if (cm_rd_q) begin
      req_d = 1'b1;
      we_d = 1'b1;
      inc_d = !cm_fix_q;
      wdata_d = buf_rdata;
    end
  end

  // A transaction ending inside a header field, or a write ending anywhere
  // but right after its ack byte (nothing of it is written), is reported in
  // the next status byte. Reads and no-ops may stop anywhere.
  logic ends_bad;
  always_comb begin
    unique case (phase_q)
      PhCmd:                            ends_bad = (cnt_q != '0);
      PhAddr, PhCount, PhHcrc, PhDummy: ends_bad = 1'b1;
      PhData:                           ends_bad = !rd_q;
      PhCrc, PhAck:                     ends_bad = 1'b1;
      default:                          ends_bad = 1'b0;
    endcase
  end
  logic close, commit;
  assign close = cs_q[1] && !cs_q[2];
  assign commit = close && (phase_q == PhEnd) && ok_q;

  lw_ram_1r1w #(.Width(32), .Depth(MaxBurst)) u_wbuf (
    .clk_i  (clk_i),
    .we_i   (buf_we),
    .waddr_i(wptr_q[BufAw-1:0]),
    .wdata_i(buf_wdata),
    .raddr_i(cm_ptr_q),
    .rdata_o(buf_rdata)
  );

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
      inc_q <= 1'b0;
      wdata_q <= '0;
      bad_q <= 1'b0;
      last_bad_q <= 1'b0;
      crc_i_q <= CrcInit;
      crc_o_q <= CrcInit;
      crc_sent_q <= 1'b0;
      crc_fail_q <= 1'b0;
      last_crc_q <= 1'b0;
      ok_q <= 1'b0;
      seq_q <= '0;
      wptr_q <= '0;
      cm_left_q <= '0;
      cm_ptr_q <= '0;
      cm_rd_q <= 1'b0;
      cm_fix_q <= 1'b0;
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
      inc_q <= inc_d;
      wdata_q <= wdata_d;
      bad_q <= bad_d;
      crc_i_q <= crc_i_d;
      crc_o_q <= crc_o_d;
      crc_sent_q <= crc_sent_d;
      crc_fail_q <= crc_fail_d;
      ok_q <= ok_d;
      wptr_q <= wptr_d;
      if (close) begin
        last_bad_q <= bad_q || ends_bad;
        last_crc_q <= crc_fail_q;
      end
      // The replay starts when CS rises on a complete, checked write.
      cm_rd_q <= (cm_left_q != '0);
      if (commit) begin
        seq_q <= seq_q + 1'b1;
        cm_left_q <= wptr_q;
        cm_ptr_q <= '0;
        cm_fix_q <= fix_q;
      end else if (cm_left_q != '0) begin
        cm_left_q <= cm_left_q - 1'b1;
        cm_ptr_q <= cm_ptr_q + 1'b1;
      end
    end
  end

  assign spi_miso_o = tx_q[31];
  assign host_req_o = req_q;
  assign host_we_o = we_q;
  assign host_addr_o = addr_q;
  assign host_wdata_o = wdata_q;
endmodule
