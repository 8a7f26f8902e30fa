#include "bridge/rtl_host_port.hpp"

#include <verilated.h>
#include <verilated_fst_c.h>

#include <string>

#include "Vlw_engine.h"

namespace lockworm::neural {

RtlHostPort::RtlHostPort(const RtlOptions& options)
    : context_(std::make_unique<VerilatedContext>()) {
  context_->randReset(options.rand_reset);
  context_->randSeed(options.seed);
  if (!options.trace_fst.empty()) context_->traceEverOn(true);
  top_ = std::make_unique<Vlw_engine>(context_.get(), "lw_engine");
  tracing_ = options.tracing;
  if (!options.trace_fst.empty()) {
    trace_ = std::make_unique<VerilatedFstC>();
    top_->trace(trace_.get(), 99);
    trace_->open(options.trace_fst.c_str());
  }
  budget_ = options.cycle_budget != 0
                ? options.cycle_budget
                : hls::step_cycles(hls::kMaxNeurons, hls::kMaxMuscles, hls::kMaxEntries);
  top_->clk_i = 0;
  top_->rst_ni = 0;
  top_->host_req_i = 0;
  top_->host_we_i = 0;
  top_->host_addr_i = 0;
  top_->host_wdata_i = 0;
  top_->eval();
  for (int i = 0; i < 4; ++i) tick();
  top_->rst_ni = 1;
  tick();
}

RtlHostPort::~RtlHostPort() {
  if (trace_) trace_->close();
  top_->final();
}

// One clock cycle: inputs set by the caller are sampled at the rising edge.
void RtlHostPort::tick() {
  top_->clk_i = 1;
  top_->eval();
  if (trace_ && tracing_) trace_->dump(static_cast<uint64_t>(2 * cycles_ + 1));
  top_->clk_i = 0;
  top_->eval();
  if (trace_ && tracing_) trace_->dump(static_cast<uint64_t>(2 * cycles_ + 2));
  ++cycles_;
}

void RtlHostPort::write(uint32_t addr, uint32_t data) {
  top_->host_req_i = 1;
  top_->host_we_i = 1;
  top_->host_addr_i = addr;
  top_->host_wdata_i = data;
  tick();
  top_->host_req_i = 0;
  top_->host_we_i = 0;
}

uint32_t RtlHostPort::read(uint32_t addr) {
  top_->host_req_i = 1;
  top_->host_we_i = 0;
  top_->host_addr_i = addr;
  tick();
  top_->host_req_i = 0;
  top_->eval();
  if (!top_->host_rvalid_o) throw std::logic_error("lw_engine: host read returned no rvalid");
  return top_->host_rdata_o;
}

uint32_t RtlHostPort::step() {
  write(hls::address(hls::kRegionReg, hls::kRegCtrl),
        hls::kCtrlStart | (take_hang_fault() ? 1u << hls::kCtrlHangBit : 0u));
  uint64_t busy = 0;
  while (top_->busy_o) {
    if (busy == budget_)
      throw hls::EngineHangError("lw_engine: step " + std::to_string(steps_ + 1) + " did not finish within " +
                            std::to_string(budget_) + " cycles");
    tick();
    ++busy;
  }
  if (!top_->done_o) throw std::logic_error("lw_engine: step ended without done");
  ++steps_;
  return static_cast<uint32_t>(busy);
}

}  // namespace lockworm::neural
