#include "engine/rtl_host_port.hpp"

#include <verilated.h>
#include <verilated_fst_c.h>

#include <stdexcept>
#include <string>

#include "Vlw_engine.h"
#include "Vlw_engine_v6k10.h"

namespace lockworm::engine {

// The ports of a verilated lw_engine behind one interface, so that the host
// port below drives every model the same way.
class RtlModel {
 public:
  virtual ~RtlModel() = default;
  virtual void eval(uint8_t clk, uint8_t rst_n, uint8_t req, uint8_t we, uint32_t addr, uint32_t wdata) = 0;
  virtual bool rvalid() const = 0;
  virtual uint32_t rdata() const = 0;
  virtual bool busy() const = 0;
  virtual bool done() const = 0;
  virtual void trace(VerilatedFstC* trace, int levels) = 0;
  virtual void final() = 0;
};

namespace {

template <class Top>
class ModelOf final : public RtlModel {
 public:
  explicit ModelOf(VerilatedContext* context) : top_(context, "lw_engine") {}
  void eval(uint8_t clk, uint8_t rst_n, uint8_t req, uint8_t we, uint32_t addr, uint32_t wdata) override {
    top_.clk_i = clk;
    top_.rst_ni = rst_n;
    top_.host_req_i = req;
    top_.host_we_i = we;
    top_.host_addr_i = addr;
    top_.host_wdata_i = wdata;
    top_.eval();
  }
  bool rvalid() const override { return top_.host_rvalid_o != 0; }
  uint32_t rdata() const override { return top_.host_rdata_o; }
  bool busy() const override { return top_.busy_o != 0; }
  bool done() const override { return top_.done_o != 0; }
  void trace(VerilatedFstC* trace, int levels) override { top_.trace(trace, levels); }
  void final() override { top_.final(); }

 private:
  Top top_;
};

constexpr hls::Formats kNarrow{6, 10};  // bridge/CMakeLists.txt: -GVFrac=6 -GKFrac=10

}  // namespace

std::vector<hls::Formats> RtlHostPort::built_formats() { return {hls::kDefaultFormats, kNarrow}; }

RtlHostPort::RtlHostPort(const RtlOptions& options, const hls::Formats& formats)
    : context_(std::make_unique<VerilatedContext>()), formats_(formats) {
  context_->randReset(options.rand_reset);
  context_->randSeed(options.seed);
  if (!options.trace_fst.empty()) context_->traceEverOn(true);
  if (formats == hls::kDefaultFormats) {
    top_ = std::make_unique<ModelOf<Vlw_engine>>(context_.get());
  } else if (formats == kNarrow) {
    top_ = std::make_unique<ModelOf<Vlw_engine_v6k10>>(context_.get());
  } else {
    std::string built;
    for (const hls::Formats& f : built_formats()) built += (built.empty() ? "" : ", ") + hls::format_name(f);
    throw std::invalid_argument("lw_engine: no Verilator model is built at " + hls::format_name(formats) +
                                "; built: " + built);
  }
  tracing_ = options.tracing;
  if (!options.trace_fst.empty()) {
    trace_ = std::make_unique<VerilatedFstC>();
    top_->trace(trace_.get(), 99);
    trace_->open(options.trace_fst.c_str());
  }
  budget_ = options.cycle_budget != 0
                ? options.cycle_budget
                : hls::step_cycles(hls::kMaxNeurons, hls::kMaxMuscles, hls::kMaxEntries);
  top_->eval(0, 0, 0, 0, 0, 0);
  for (int i = 0; i < 4; ++i) tick();
  rst_n_ = 1;
  tick();
}

RtlHostPort::~RtlHostPort() {
  if (trace_) trace_->close();
  top_->final();
}

// One clock cycle: inputs set by the caller are sampled at the rising edge.
void RtlHostPort::tick() {
  top_->eval(1, rst_n_, req_, we_, addr_, wdata_);
  if (trace_ && tracing_) trace_->dump(static_cast<uint64_t>(2 * cycles_ + 1));
  top_->eval(0, rst_n_, req_, we_, addr_, wdata_);
  if (trace_ && tracing_) trace_->dump(static_cast<uint64_t>(2 * cycles_ + 2));
  ++cycles_;
}

void RtlHostPort::write(uint32_t addr, uint32_t data) {
  req_ = 1;
  we_ = 1;
  addr_ = addr;
  wdata_ = data;
  tick();
  req_ = 0;
  we_ = 0;
}

uint32_t RtlHostPort::read(uint32_t addr) {
  req_ = 1;
  we_ = 0;
  addr_ = addr;
  tick();
  req_ = 0;
  top_->eval(0, rst_n_, req_, we_, addr_, wdata_);
  if (!top_->rvalid()) throw std::logic_error("lw_engine: host read returned no rvalid");
  return top_->rdata();
}

uint32_t RtlHostPort::step() {
  write(hls::address(hls::kRegionReg, hls::kRegCtrl),
        hls::kCtrlStart | (take_hang_fault() ? 1u << hls::kCtrlHangBit : 0u));
  uint64_t busy = 0;
  while (top_->busy()) {
    if (busy == budget_)
      throw hls::EngineHangError("lw_engine: step " + std::to_string(steps_ + 1) + " did not finish within " +
                            std::to_string(budget_) + " cycles");
    tick();
    ++busy;
  }
  if (!top_->done()) throw std::logic_error("lw_engine: step ended without done");
  ++steps_;
  return static_cast<uint32_t>(busy);
}

}  // namespace lockworm::engine
