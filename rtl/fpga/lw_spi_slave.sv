// SPI slave (mode 0, CS active low) that turns a byte protocol into accesses
// on the engine's host port: bursts of 32- or 16-bit words with an
// auto-incrementing (or fixed) word address. Every frame carries a CRC-16
// (CCITT-FALSE: poly 0x1021, init 0xFFFF), checked here on MOSI and sent
// back on MISO. The protocol is specified in rtl/fpga/README.md.
//
// Two clock domains, so that SCK is not limited by oversampling (which
// allowed at most clk/4) but may run a little faster than clk itself (up to
// 1.25 clk; the README counts why):
// - SCK's own domain shifts bits: MOSI into bytes at each rise, MISO out of
//   a shift register at each fall, both CRCs a bit at a time. CS high clears
//   it at once, so a frame starts clean however soon SCK follows CS.
// - The system clock's domain reads each byte after a toggle has crossed
//   (the byte stays put for eight SCK periods), runs the protocol a byte at a
//   time, and sets up the byte MISO sends next. The MISO byte k + 1 is set up
//   when byte k starts and may depend only on MOSI bytes up to k - 2 (those
//   are certainly seen by then); the one answer that cannot wait, the ack
//   byte after a CRC, is chosen in SCK's domain from its own MOSI CRC.
//
// A write burst is held in a buffer until its CRC has checked and CS has
// risen right after the ack byte; only then are its words replayed onto the
// host port, one per clock. A frame that fails its CRC, or whose length
// differs from its header's count (a corrupted count), writes nothing.
module lw_spi_slave #(
  parameter int AddrWidth = 18,
  // Words a write frame may carry (the replay buffer's depth).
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
  // 0x00 is a no-op.
  localparam logic [7:0] CmdNop = 8'h00;
  // Status byte, the first on MISO of every frame. Bit 7 is constant 1 so
  // that it is already on MISO when CS falls, whatever the master's
  // CS-to-SCK delay; the 1010 pattern tells a live link from a floating MISO
  // and gives the flags four SCK periods to cross into SCK's domain.
  localparam logic [3:0] StatusTag = 4'b1010;
  // The ack byte after a write's CRC and a read's header CRC: complements,
  // so that turning a refusal into an acceptance takes eight bit errors.
  localparam logic [7:0] AckOk = 8'h3C;
  localparam logic [7:0] AckBad = 8'hC3;
  localparam logic [15:0] CrcPoly = 16'h1021;
  localparam logic [15:0] CrcInit = 16'hFFFF;
  // MOSI byte positions: command, address (3), count (2), then a write's
  // words or a read's header CRC (2), the read's ack byte and a pad byte
  // that gives the first word time to be fetched.
  localparam int ReadAckAt = 8;
  localparam int ReadDataAt = 10;
  // Bytes counted per frame; counts saturate (only a read can be longer).
  localparam int NW = 10;

  // One bit of CRC-16/CCITT-FALSE, MSB first. A stream followed by its own
  // CRC leaves the register at zero.
  function automatic logic [15:0] crc_bit(input logic [15:0] crc, input logic b);
    crc_bit = {crc[14:0], 1'b0} ^ ((crc[15] ^ b) ? CrcPoly : 16'h0000);
  endfunction

  // What SCK's domain loads into MISO when a byte ends.
  typedef enum logic [1:0] {
    TxByte,  // the byte set up by the system clock's domain
    TxCrc,   // the 16-bit CRC of MISO so far (two bytes)
    TxAck,   // 3C if the MOSI CRC so far is zero, else C3
    TxCont   // the CRC's second byte: keep shifting
  } tx_kind_e;

  // ======== SCK's domain ========
  logic [2:0] bit_q;          // bits of the current byte already received
  logic [6:0] rx_sr_q;
  logic byte0_q;              // the status byte is going out
  logic [15:0] crc_i_q;       // CRC of the MOSI bits so far
  logic crc_i_zero_q;         // ... is zero (a frame's CRC checked)
  logic [15:0] crc_o_q;       // CRC of the MISO bits so far
  logic [3:0] st1_q, st2_q;   // the status flags, synchronised to SCK
  logic [15:0] tx_q;          // MISO shift register, bit 15 is on the pin
  logic [3:0] status_q;       // (system clock) L C D B
  tx_kind_e hold_kind_q;      // (system clock) the next MISO byte
  logic [7:0] hold_byte_q;

  logic [15:0] crc_i_next;
  assign crc_i_next = crc_bit(crc_i_q, spi_mosi_i);

  always_ff @(posedge spi_sck_i or posedge spi_cs_ni) begin
    if (spi_cs_ni) begin
      bit_q <= '0;
      rx_sr_q <= '0;
      byte0_q <= 1'b1;
      crc_i_q <= CrcInit;
      crc_i_zero_q <= 1'b0;
      crc_o_q <= CrcInit;
      st1_q <= '0;
      st2_q <= '0;
    end else begin
      bit_q <= bit_q + 1'b1;
      rx_sr_q <= {rx_sr_q[5:0], spi_mosi_i};
      crc_i_q <= crc_i_next;
      // Registered here so that the ack, chosen half an SCK period later,
      // needs no 16-bit compare on that half-period path.
      crc_i_zero_q <= (crc_i_next == '0);
      crc_o_q <= crc_bit(crc_o_q, tx_q[15]);
      if (bit_q == 3'd7) byte0_q <= 1'b0;
      // Two SCK rises of synchronisation; the flags go out from the fifth.
      if (byte0_q && bit_q == 3'd0) st1_q <= status_q;
      if (byte0_q && bit_q == 3'd1) st2_q <= st1_q;
    end
  end

  // Toggled when a byte starts and when it is complete. They, and the byte
  // they announce, outlive CS: the last byte is read after CS has risen.
  // No reset: the system clock's domain follows the toggles through reset,
  // so only changes after it count. The toggles power up as zero (as iCE40
  // flops do); a four-state simulator would otherwise toggle X forever.
  logic start_t_q = 1'b0, done_t_q = 1'b0;
  logic rx_zero_q;
  logic [7:0] rx_byte_q;
  always_ff @(posedge spi_sck_i) begin
    if (!spi_cs_ni) begin
      if (bit_q == 3'd0) start_t_q <= !start_t_q;
      if (bit_q == 3'd7) begin
        rx_byte_q <= {rx_sr_q, spi_mosi_i};
        rx_zero_q <= (crc_i_next == '0);  // the same compare as crc_i_zero_q
        done_t_q <= !done_t_q;
      end
    end
  end

  // MISO moves on SCK's fall, half a period before the master samples it.
  always_ff @(negedge spi_sck_i or posedge spi_cs_ni) begin
    if (spi_cs_ni) tx_q <= {StatusTag, 12'd0};
    else if (bit_q == 3'd0) begin
      unique case (hold_kind_q)
        TxByte:  tx_q <= {hold_byte_q, 8'd0};
        TxCrc:   tx_q <= crc_o_q;
        TxAck:   tx_q <= {crc_i_zero_q ? AckOk : AckBad, 8'd0};
        default: tx_q <= {tx_q[14:0], 1'b0};
      endcase
    end else if (byte0_q && bit_q == 3'd4) tx_q <= {st2_q, 12'd0};
    else tx_q <= {tx_q[14:0], 1'b0};
  end
  assign spi_miso_o = tx_q[15];

  // ======== the system clock's domain ========
  // CS: two synchroniser flops, two more and one to find its rise, so that
  // a frame is closed only after the toggles of its last byte (which precede
  // CS's rise by at least one clock) have crossed. The toggles' synchronisers
  // need no reset: they follow the toggles through reset.
  logic [4:0] cs_q;
  logic [2:0] start_s, done_s;
  always_ff @(posedge clk_i) begin
    cs_q <= {cs_q[3:0], spi_cs_ni};
    start_s <= {start_s[1:0], start_t_q};
    done_s <= {done_s[1:0], done_t_q};
  end
  logic got, started, close;
  assign got = done_s[2] != done_s[1];       // rx_byte_q holds a new byte
  assign started = start_s[2] != start_s[1]; // MISO has loaded a byte
  assign close = cs_q[3] && !cs_q[4];

  // ---- frame state ----
  logic [NW-1:0] n_got_q, n_got_d;    // MOSI bytes complete
  logic [NW-1:0] n_tx_q, n_tx_d;      // bytes started
  logic nop_q, nop_d, rd_q, rd_d, fix_q, fix_d, half_q, half_d;
  logic bad_q, bad_d;                 // this frame is malformed
  logic last_bad_q;                   // the previous one was
  logic crc_fail_q, crc_fail_d;       // this frame failed its CRC
  logic last_crc_q;                   // the previous one did
  logic hdr_ok_q, hdr_ok_d;           // a read's header checked
  logic ok_q, ok_d;                   // a write's CRC checked
  logic [15:0] hdr_q, hdr_d;          // the last two header bytes
  logic [AddrWidth-1:0] addr_q, addr_d;
  logic [15:0] left_q, left_d;        // read words not yet sent
  logic [23:0] cur_q, cur_d;          // the sent word's remaining bytes
  logic [1:0] cur_n_q, cur_n_d;       // how many
  logic [1:0] tail_q, tail_d;         // after a read's words: CRC, CONT, zeros
  logic [31:0] rbuf_q;                // the word read ahead
  logic [23:0] wacc_q, wacc_d;        // a write word's bytes so far
  logic [1:0] wb_q, wb_d;             // how many
  logic req_q, req_d, we_q, we_d, inc_q, inc_d;
  logic [31:0] wdata_q, wdata_d;
  tx_kind_e hold_kind_d;
  logic [7:0] hold_byte_d;
  logic [7:0] seq_q;                  // write frames applied, mod 256
  // ---- write buffer and its replay ----
  logic [BufAw:0] wptr_q, wptr_d;
  logic buf_we;
  logic [31:0] buf_wdata, buf_rdata;
  logic [BufAw:0] cm_left_q;
  logic [BufAw-1:0] cm_ptr_q;
  logic cm_rd_q, cm_fix_q;

  // Where a write's CRC starts (6 + its words' bytes), its second CRC byte
  // (also the byte before the ack) and its end (after the ack) fall; set
  // when the count arrives, so that no adder sits on the commit path.
  logic [NW-1:0] crc_at_q, crc_at_d, c0_at_q, c0_at_d, end_at_q, end_at_d;
  logic [NW-1:0] crc_at_new;
  logic [NW-1:0] n_got_inc, n_tx_inc;
  assign n_got_inc = (n_got_q == '1) ? n_got_q : n_got_q + 1'b1;
  assign n_tx_inc = (n_tx_q == '1) ? n_tx_q : n_tx_q + 1'b1;

  logic replaying, closing;
  assign replaying = (cm_left_q != '0) || cm_rd_q || (req_q && we_q);
  // CS has risen but the frame is not closed yet (a write's commit pending).
  assign closing = cs_q[1] && !cs_q[4];
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) status_q <= '0;
    else status_q <= {last_bad_q, last_crc_q, done_i, busy_i || replaying || closing};
  end

  logic [7:0] b;
  assign b = rx_byte_q;
  // The address (ending with this byte) and the count, as header fields.
  logic [23:0] addr_field;
  logic [15:0] count_field;
  assign addr_field = {hdr_q, b};
  assign count_field = {hdr_q[7:0], b};
  assign crc_at_new = NW'(6) + (half_q ? NW'({count_field[7:0], 1'b0}) : NW'({count_field[7:0], 2'b00}));

  always_comb begin
    n_got_d = n_got_q;
    n_tx_d = n_tx_q;
    nop_d = nop_q;
    rd_d = rd_q;
    fix_d = fix_q;
    half_d = half_q;
    bad_d = bad_q;
    crc_fail_d = crc_fail_q;
    hdr_ok_d = hdr_ok_q;
    ok_d = ok_q;
    hdr_d = hdr_q;
    addr_d = addr_q;
    crc_at_d = crc_at_q;
    c0_at_d = c0_at_q;
    end_at_d = end_at_q;
    left_d = left_q;
    cur_d = cur_q;
    cur_n_d = cur_n_q;
    tail_d = tail_q;
    wacc_d = wacc_q;
    wb_d = wb_q;
    req_d = 1'b0;
    we_d = we_q;
    inc_d = inc_q;
    wdata_d = wdata_q;
    hold_kind_d = hold_kind_q;
    hold_byte_d = hold_byte_q;
    wptr_d = wptr_q;
    buf_we = 1'b0;
    buf_wdata = half_q ? {16'd0, wacc_q[7:0], b} : {wacc_q, b};

    // An access issued last cycle moves the address on.
    if (req_q && inc_q) addr_d = addr_q + 1'b1;

    // ---- a MOSI byte has arrived ----
    if (got) begin
      n_got_d = n_got_inc;
      hdr_d = {hdr_q[7:0], b};
      if (n_got_q == '0) begin
        nop_d = (b == CmdNop);
        rd_d = b[6];
        fix_d = b[1];
        half_d = b[0];
        bad_d = (b != CmdNop) && !(b[7] && b[5:2] == 4'd0);
      end else if (!nop_q && !bad_q) begin
        if (n_got_q == NW'(3)) begin
          // Address bits above the engine's port must be zero, so that a
          // corrupted address cannot alias into a live region.
          if (addr_field[23:AddrWidth] != '0) bad_d = 1'b1;
          else addr_d = addr_field[AddrWidth-1:0];
        end else if (n_got_q == NW'(5)) begin
          left_d = count_field;
          crc_at_d = crc_at_new;
          c0_at_d = crc_at_new + NW'(1);
          end_at_d = crc_at_new + NW'(3);
          if (!rd_q && (count_field == '0 || count_field > 16'(MaxBurst))) bad_d = 1'b1;
        end else if (rd_q && n_got_q == NW'(7)) begin
          // A read touches the engine only once its header has checked.
          if (rx_zero_q) begin
            hdr_ok_d = 1'b1;
            if (left_q != '0) begin
              req_d = 1'b1;
              we_d = 1'b0;
              inc_d = !fix_q;
            end
          end else crc_fail_d = 1'b1;
        end else if (!rd_q && n_got_q >= NW'(6) && n_got_q < crc_at_q) begin
          wacc_d = {wacc_q[15:0], b};
          wb_d = wb_q + 1'b1;
          if (wb_q == (half_q ? 2'd1 : 2'd3)) begin
            wb_d = '0;
            buf_we = 1'b1;
            wptr_d = wptr_q + 1'b1;
          end
        end else if (!rd_q && n_got_q == c0_at_q) begin
          ok_d = rx_zero_q;
          crc_fail_d = !rx_zero_q;
        end
      end
    end

    // ---- MISO has loaded byte k = n_tx_q: set up byte k + 1 ----
    // From MOSI bytes up to k - 2 only: byte k - 1 may not have crossed yet.
    if (started) begin
      n_tx_d = n_tx_inc;
      hold_kind_d = TxByte;
      hold_byte_d = '0;
      if (n_tx_q == NW'(0)) hold_byte_d = seq_q;
      else if (n_tx_q == NW'(1)) hold_kind_d = TxCrc;
      else if (n_tx_q == NW'(2)) hold_kind_d = TxCont;
      else if (!nop_q && !bad_q) begin
        if (!rd_q) begin
          if (n_tx_q == c0_at_q) hold_kind_d = TxAck;
        end else if (n_tx_q == NW'(ReadAckAt - 1)) hold_kind_d = TxAck;
        else if (n_tx_q >= NW'(ReadDataAt - 1) && hdr_ok_q) begin
          if (cur_n_q != '0) begin
            hold_byte_d = cur_q[23:16];
            cur_d = {cur_q[15:0], 8'd0};
            cur_n_d = cur_n_q - 1'b1;
          end else if (left_q != '0) begin
            // The read-ahead word goes out; fetch the one after it.
            hold_byte_d = half_q ? rbuf_q[15:8] : rbuf_q[31:24];
            cur_d = half_q ? {rbuf_q[7:0], 16'd0} : rbuf_q[23:0];
            cur_n_d = half_q ? 2'd1 : 2'd3;
            left_d = left_q - 1'b1;
            if (left_q > 16'd1) begin
              req_d = 1'b1;
              we_d = 1'b0;
              inc_d = !fix_q;
            end
          end else begin
            // Then the CRC of everything sent, then zeros: a master clocking
            // past its count reads no engine word.
            if (tail_q == 2'd0) hold_kind_d = TxCrc;
            else if (tail_q == 2'd1) hold_kind_d = TxCont;
            if (tail_q != 2'd2) tail_d = tail_q + 1'b1;
          end
        end
      end
    end

    // ---- CS has risen: the next frame starts from scratch ----
    if (close) begin
      n_got_d = '0;
      n_tx_d = '0;
      nop_d = 1'b0;
      bad_d = 1'b0;
      crc_fail_d = 1'b0;
      hdr_ok_d = 1'b0;
      ok_d = 1'b0;
      left_d = '0;
      cur_n_d = '0;
      tail_d = '0;
      wb_d = '0;
      wptr_d = '0;
      hold_kind_d = TxByte;
      hold_byte_d = '0;
    end

    // Replay: one buffered word per clock, a clock after its buffer read.
    if (cm_rd_q) begin
      req_d = 1'b1;
      we_d = 1'b1;
      inc_d = !cm_fix_q;
      wdata_d = buf_rdata;
    end
  end

  // How a frame ended. A frame cut inside its command byte or header, a read
  // cut before the end of its ack byte, and a write that does not end right
  // after its ack byte (nothing of it is written) are reported in the next
  // status byte. Reads and no-ops may stop anywhere after that.
  logic partial, ends_bad, commit;
  assign partial = (n_tx_q != n_got_q);
  always_comb begin
    if (n_tx_q == '0) ends_bad = 1'b0;
    else if (n_got_q == '0) ends_bad = 1'b1;
    else if (nop_q || bad_q) ends_bad = 1'b0;
    else if (rd_q) ends_bad = !crc_fail_q && (n_got_q < NW'(ReadAckAt + 1));
    else ends_bad = partial || (n_got_q != end_at_q);
  end
  assign commit = close && !nop_q && !bad_q && !rd_q && ok_q && !ends_bad;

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
      n_got_q <= '0;
      n_tx_q <= '0;
      nop_q <= 1'b0;
      rd_q <= 1'b0;
      fix_q <= 1'b0;
      half_q <= 1'b0;
      bad_q <= 1'b0;
      last_bad_q <= 1'b0;
      crc_fail_q <= 1'b0;
      last_crc_q <= 1'b0;
      hdr_ok_q <= 1'b0;
      ok_q <= 1'b0;
      hdr_q <= '0;
      addr_q <= '0;
      crc_at_q <= '0;
      c0_at_q <= '0;
      end_at_q <= '0;
      left_q <= '0;
      cur_q <= '0;
      cur_n_q <= '0;
      tail_q <= '0;
      rbuf_q <= '0;
      wacc_q <= '0;
      wb_q <= '0;
      req_q <= 1'b0;
      we_q <= 1'b0;
      inc_q <= 1'b0;
      wdata_q <= '0;
      hold_kind_q <= TxByte;
      hold_byte_q <= '0;
      seq_q <= '0;
      wptr_q <= '0;
      cm_left_q <= '0;
      cm_ptr_q <= '0;
      cm_rd_q <= 1'b0;
      cm_fix_q <= 1'b0;
    end else begin
      n_got_q <= n_got_d;
      n_tx_q <= n_tx_d;
      nop_q <= nop_d;
      rd_q <= rd_d;
      fix_q <= fix_d;
      half_q <= half_d;
      bad_q <= bad_d;
      crc_fail_q <= crc_fail_d;
      hdr_ok_q <= hdr_ok_d;
      ok_q <= ok_d;
      hdr_q <= hdr_d;
      addr_q <= addr_d;
      crc_at_q <= crc_at_d;
      c0_at_q <= c0_at_d;
      end_at_q <= end_at_d;
      left_q <= left_d;
      cur_q <= cur_d;
      cur_n_q <= cur_n_d;
      tail_q <= tail_d;
      if (host_rvalid_i) rbuf_q <= host_rdata_i;
      wacc_q <= wacc_d;
      wb_q <= wb_d;
      req_q <= req_d;
      we_q <= we_d;
      inc_q <= inc_d;
      wdata_q <= wdata_d;
      hold_kind_q <= hold_kind_d;
      hold_byte_q <= hold_byte_d;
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

  assign host_req_o = req_q;
  assign host_we_o = we_q;
  assign host_addr_o = addr_q;
  assign host_wdata_o = wdata_q;
endmodule
