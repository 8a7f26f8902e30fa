#include "engine/rtl_host_port.hpp"

#include <verilated.h>
#include <verilated_fst_c.h>

#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "Vlw_engine.h"
#include "Vlw_engine_v6k10.h"
// The models' internals, for their clock trigger state (ModelOf::edge).
// Verilator's generated headers use anonymous structs, which -Wpedantic
// rejects; they are not the project's code.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpedantic"
#include "Vlw_engine___024root.h"
#include "Vlw_engine_v6k10___024root.h"
#pragma GCC diagnostic pop

// Verilator 5.006's scheduler steps, which eval() runs in loops
// (ModelOf::edge). They are the generated models' own functions, declared in
// no header; with another Verilator the edge goes through eval() instead.
#if VERILATOR_VERSION_INTEGER == 5006000
#define LOCKWORM_RTL_DIRECT_EDGE 1
#define LOCKWORM_RTL_SCHEDULER(Root)              \
  void Root##___eval_ico(Root* vlSelf);           \
  void Root##___eval_triggers__act(Root* vlSelf); \
  void Root##___eval_act(Root* vlSelf);           \
  void Root##___eval_nba(Root* vlSelf);
LOCKWORM_RTL_SCHEDULER(Vlw_engine___024root)
LOCKWORM_RTL_SCHEDULER(Vlw_engine_v6k10___024root)
#undef LOCKWORM_RTL_SCHEDULER
#else
#define LOCKWORM_RTL_DIRECT_EDGE 0
#endif

namespace lockworm::engine {

using Pins = RtlPins;

// The ports of a verilated lw_engine behind one interface, so that the host
// port below drives every model the same way. The busy loop of a step is
// inside the model (clock_while_busy), so that a step costs one virtual call
// and one copy of the pins, not one per half-cycle.
class RtlModel {
 public:
  virtual ~RtlModel() = default;
  // The pins and the clock as given, then an eval (a waveform's falling edge
  // and the reset before the first edge).
  virtual void eval(uint8_t clk, const Pins& pins) = 0;
  // One rising clock edge with these pins.
  virtual void rise(const Pins& pins) = 0;
  // Rising edges with these pins while busy_o, at most `budget`; returns how
  // many.
  virtual uint64_t clock_while_busy(const Pins& pins, uint64_t budget) = 0;
  // One read per rising edge at pins.addr, pins.addr + 1, ... (req set, we
  // clear), each word taken as it settles after its edge; false if a read
  // returned no rvalid.
  virtual bool read_burst(Pins pins, std::span<uint32_t> out) = 0;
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
  void eval(uint8_t clk, const Pins& pins) override {
    direct_last_ = false;
    set(pins);
    top_.clk_i = clk;
    top_.eval();
  }
  void rise(const Pins& pins) override {
    set(pins);
    edge(true);
  }
  uint64_t clock_while_busy(const Pins& pins, uint64_t budget) override {
    set(pins);
    uint64_t n = 0;
    // The pins are set once: only the first edge sees them change.
    for (; n < budget && top_.busy_o != 0; ++n) edge(n == 0);
    return n;
  }
  bool read_burst(Pins pins, std::span<uint32_t> out) override {
    for (uint32_t& word : out) {
      set(pins);
      edge(true);
      if (top_.host_rvalid_o == 0) return false;
      word = top_.host_rdata_o;
      ++pins.addr;
    }
    return true;
  }
  bool rvalid() const override { return top_.host_rvalid_o != 0; }
  uint32_t rdata() const override { return top_.host_rdata_o; }
  bool busy() const override { return top_.busy_o != 0; }
  bool done() const override { return top_.done_o != 0; }
  void trace(VerilatedFstC* trace, int levels) override {
    top_.trace(trace, levels);
    traced_ = true;
  }
  void final() override { top_.final(); }

 private:
  void set(const Pins& pins) {
    top_.rst_ni = pins.rst_n;
    top_.host_req_i = pins.req;
    top_.host_we_i = pins.we;
    top_.host_addr_i = pins.addr;
    top_.host_wdata_i = pins.wdata;
  }
  // A rising edge without the falling one. Verilator sees a posedge when
  // clk_i is 1 at an eval and was 0 at the eval before it. lw_engine has no
  // logic on the falling edge and no path from the clock into its logic, so
  // an eval at clk_i = 0 only recomputes the input-dependent logic that the
  // next rising eval computes again from the same pins: a fifth of a cycle's
  // cost for nothing. Instead the model's memory of the clock (Verilator
  // 5.006's trigger state) is set to 0, which is all that eval left behind
  // that the next one reads.
  //
  // With Verilator 5.006 and no waveform, the edge skips eval() and runs its
  // steps once each: the input-combinational region (the logic that reads
  // the pins), the triggers (the model's own check of which edges clk_i and
  // rst_ni made), then the active and sequential regions (every always_ff,
  // then the logic that reads registers). eval() runs the input region and
  // the trigger check on every call, changed pins or not, and loops over the
  // checks until nothing is left to run, which here is after one pass: only
  // the pins are triggers, and no region writes a pin. So an edge whose pins
  // are those of the edge before it (a step's busy cycles) runs only the
  // last two regions, with the triggers the edge before it found. That is
  // about a quarter of a step's cost (docs/performance.md). Whether the pins
  // changed is the caller's word. Waveforms go through eval(), whose
  // activity flags the trace reads.
  void edge(bool pins_changed) {
#if LOCKWORM_RTL_DIRECT_EDGE
    if (!traced_) {
      auto* root = top_.rootp;
      if (pins_changed || !direct_last_) {
        root->__Vtrigrprev__TOP__clk_i = 0;
        top_.clk_i = 1;
        root->__VicoTriggered.at(0U) = 1U;
        scheduler<&Vlw_engine___024root___eval_ico, &Vlw_engine_v6k10___024root___eval_ico>(root);
        scheduler<&Vlw_engine___024root___eval_triggers__act, &Vlw_engine_v6k10___024root___eval_triggers__act>(root);
        root->__VnbaTriggered.clear();
        root->__VnbaTriggered.set(root->__VactTriggered);
      }
      direct_last_ = true;
      scheduler<&Vlw_engine___024root___eval_act, &Vlw_engine_v6k10___024root___eval_act>(root);
      scheduler<&Vlw_engine___024root___eval_nba, &Vlw_engine_v6k10___024root___eval_nba>(root);
      return;
    }
#endif
    direct_last_ = false;
    (void)pins_changed;
    if constexpr (requires { top_.rootp->__Vtrigrprev__TOP__clk_i; }) {
      top_.rootp->__Vtrigrprev__TOP__clk_i = 0;
    } else {
      top_.clk_i = 0;
      top_.eval();
    }
    top_.clk_i = 1;
    top_.eval();
  }
#if LOCKWORM_RTL_DIRECT_EDGE
  // The step of this model's scheduler: Default's for the default formats'
  // model, Narrow's for the other.
  template <auto Default, auto Narrow, class Root>
  static void scheduler(Root* root) {
    if constexpr (std::is_same_v<Top, Vlw_engine>) Default(root);
    else Narrow(root);
  }
#endif

  Top top_;
  bool traced_ = false;
  bool direct_last_ = false;  // the last edge was made here, not by eval()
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
                : hls::step_cycles_at_most(hls::kMaxNeurons, hls::kMaxMuscles, hls::kMaxEntries);
  top_->eval(0, pins_);
  for (int i = 0; i < 4; ++i) tick();
  pins_.rst_n = 1;
  tick();
}

RtlHostPort::~RtlHostPort() {
  if (trace_) trace_->close();
  top_->final();
}

// One clock cycle: inputs set by the caller are sampled at the rising edge.
// The falling edge is simulated only when a waveform is being written.
void RtlHostPort::tick() {
  top_->rise(pins_);
  if (trace_ && tracing_) {
    trace_->dump(static_cast<uint64_t>(2 * cycles_ + 1));
    top_->eval(0, pins_);
    trace_->dump(static_cast<uint64_t>(2 * cycles_ + 2));
  }
  ++cycles_;
}

void RtlHostPort::write(uint32_t addr, uint32_t data) {
  pins_.req = 1;
  pins_.we = 1;
  pins_.addr = addr;
  pins_.wdata = data;
  tick();
  pins_.req = 0;
  pins_.we = 0;
}

// rvalid_o and rdata_o come from registers (and the RAMs' registered read
// ports), so they are settled after the rising edge that answers the read.
uint32_t RtlHostPort::read(uint32_t addr) {
  pins_.req = 1;
  pins_.we = 0;
  pins_.addr = addr;
  tick();
  pins_.req = 0;
  if (!top_->rvalid()) throw std::logic_error("lw_engine: host read returned no rvalid");
  return top_->rdata();
}

// The same bus reads as read() each, back to back; with no waveform being
// written the loop runs inside the model, one call for the whole block.
void RtlHostPort::read_block(uint32_t first, std::span<uint32_t> out) {
  if (trace_ && tracing_) {
    HostPort::read_block(first, out);
    return;
  }
  Pins pins = pins_;
  pins.req = 1;
  pins.we = 0;
  pins.addr = first;
  const bool valid = top_->read_burst(pins, out);
  cycles_ += out.size();
  if (!valid) throw std::logic_error("lw_engine: host read returned no rvalid");
}

uint32_t RtlHostPort::step() {
  write(hls::address(hls::kRegionReg, hls::kRegCtrl),
        hls::kCtrlStart | (take_hang_fault() ? 1u << hls::kCtrlHangBit : 0u));
  uint64_t busy = 0;
  if (trace_ && tracing_) {
    for (; busy < budget_ && top_->busy(); ++busy) tick();
  } else {
    busy = top_->clock_while_busy(pins_, budget_);
    cycles_ += busy;
  }
  if (top_->busy())
    throw hls::EngineHangError("lw_engine: step " + std::to_string(steps_ + 1) + " did not finish within " +
                               std::to_string(budget_) + " cycles");
  if (!top_->done()) throw std::logic_error("lw_engine: step ended without done");
  ++steps_;
  return static_cast<uint32_t>(busy);
}

}  // namespace lockworm::engine
