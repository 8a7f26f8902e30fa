// The fixed-point table exists twice, as rtl/lw_formats.svh and
// hls/lw_formats.hpp; this test reads the RTL half and checks every value
// against the C++ half, so the two cannot drift apart. Also checks the
// saturating primitives against plain wide arithmetic.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "hls/lw_formats.hpp"

namespace lockworm::hls {
namespace {

// Every `localparam int Name = value;` line (decimal or 32'h hex). Plain
// string scanning: GCC 12's std::regex trips -Wmaybe-uninitialized under the
// sanitizer build.
std::map<std::string, long long> read_svh(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot open " << path;
  std::map<std::string, long long> out;
  const std::string key = "localparam int ";
  std::string text;
  while (std::getline(in, text)) {
    const auto at = text.find(key);
    const auto eq = text.find('=');
    const auto end = text.find(';');
    if (at == std::string::npos || at != text.find_first_not_of(" \t") || eq == std::string::npos ||
        end == std::string::npos)
      continue;
    std::istringstream name_in(text.substr(at + key.size(), eq - at - key.size()));
    std::string name;
    name_in >> name;
    std::string value = text.substr(eq + 1, end - eq - 1);
    std::erase(value, ' ');
    std::erase(value, '_');
    const bool hex = value.rfind("32'h", 0) == 0;
    out[name] = std::stoll(hex ? value.substr(4) : value, nullptr, hex ? 16 : 10);
  }
  return out;
}

TEST(Formats, RtlTableMatchesCpp) {
  const auto rtl = read_svh(LOCKWORM_RTL_DIR "/lw_formats.svh");
  const std::map<std::string, long long> cpp = {
      {"LwVInt", kVInt}, {"LwKInt", kKInt}, {"LwSInt", kSInt}, {"LwPInt", kPInt},
      {"LwVFracDefault", kDefaultFormats.v_frac}, {"LwKFracDefault", kDefaultFormats.k_frac},
      {"LwVFracMin", kVFracMin}, {"LwVFracMax", kVFracMax}, {"LwKFracMin", kKFracMin}, {"LwKFracMax", kKFracMax},
      {"LwSigBits", kSigBits},
      {"LwMaxNeurons", kMaxNeurons}, {"LwMaxEntries", kMaxEntries}, {"LwMaxMuscles", kMaxMuscles},
      {"LwIndexBits", kIndexBits}, {"LwKindExc", kKindExc}, {"LwKindInh", kKindInh}, {"LwKindGap", kKindGap},
      {"LwAddrWidth", kAddrWidth},
      {"LwRegionReg", kRegionReg}, {"LwRegionV", kRegionV}, {"LwRegionIExt", kRegionIExt},
      {"LwRegionKLeak", kRegionKLeak}, {"LwRegionELeak", kRegionELeak}, {"LwRegionRowEnd", kRegionRowEnd},
      {"LwRegionType", kRegionType}, {"LwRegionVOn", kRegionVOn}, {"LwRegionVOff", kRegionVOff},
      {"LwRegionSigmoid", kRegionSigmoid}, {"LwRegionEntry", kRegionEntry}, {"LwRegionTheta", kRegionTheta},
      {"LwRegionMRowEnd", kRegionMRowEnd},
      {"LwRegId", kRegId}, {"LwRegCtrl", kRegCtrl}, {"LwRegStatus", kRegStatus}, {"LwRegNNeurons", kRegNNeurons},
      {"LwRegNMuscles", kRegNMuscles}, {"LwRegEExc", kRegEExc}, {"LwRegEInh", kRegEInh},
      {"LwRegMAlpha", kRegMAlpha}, {"LwRegThetaMax", kRegThetaMax}, {"LwRegCycles", kRegCycles},
      {"LwRegSteps", kRegSteps}, {"LwRegMaxNeurons", kRegMaxNeurons}, {"LwRegMaxEntries", kRegMaxEntries},
      {"LwRegMaxMuscles", kRegMaxMuscles}, {"LwIdValue", kIdValue}, {"LwCtrlHangBit", kCtrlHangBit},
  };
  EXPECT_EQ(rtl.size(), cpp.size()) << "the two tables name different sets of constants";
  for (const auto& [name, value] : cpp) {
    const auto it = rtl.find(name);
    ASSERT_NE(it, rtl.end()) << name << " missing from lw_formats.svh";
    EXPECT_EQ(it->second, value) << name;
  }
  EXPECT_EQ(kAddrWidth, kRegionShift + 4);
}

// lw_engine's parameter defaults are the table's defaults, and at them the
// widths are the FPGA build's 16/16/32/32 bits.
TEST(Formats, RtlParameterDefaultsMatch) {
  std::ifstream in(LOCKWORM_RTL_DIR "/lw_engine.sv");
  ASSERT_TRUE(in);
  std::map<std::string, long long> params;
  std::string text;
  const std::string key = "parameter int ";
  while (std::getline(in, text)) {
    const auto at = text.find(key);
    const auto eq = text.find('=');
    if (at == std::string::npos || eq == std::string::npos) continue;
    std::istringstream name_in(text.substr(at + key.size(), eq - at - key.size()));
    std::string name;
    name_in >> name;
    params[name] = std::stoll(text.substr(eq + 1));
  }
  EXPECT_EQ(params["VFrac"], kDefaultFormats.v_frac);
  EXPECT_EQ(params["KFrac"], kDefaultFormats.k_frac);
  EXPECT_EQ(kVWidth, 16);
  EXPECT_EQ(kKWidth, 16);
  EXPECT_EQ(kSWidth, 32);
  EXPECT_EQ(kPWidth, 32);
  EXPECT_EQ(kVFrac, 8);
  EXPECT_EQ(kKFrac, 14);
  // The widest allowed entry: KWidth weight bits and the index stay below the kind.
  EXPECT_LE((Formats{kVFracMax, kKFracMax}.k_width() + kIndexBits), 30);
  // The V region word (V and the latch) and every K word fit the 32-bit bus.
  EXPECT_LE((Formats{kVFracMax, kKFracMax}.v_width() + 1), 32);
}

TEST(Formats, SaturateNeverWraps) {
  EXPECT_EQ(saturate(40000, 16), 32767);
  EXPECT_EQ(saturate(-40000, 16), -32768);
  EXPECT_EQ(saturate(12345, 16), 12345);
  EXPECT_EQ(saturate(int64_t{1} << 40, 32), 2147483647);
  EXPECT_EQ(saturate(-(int64_t{1} << 40), 32), -2147483648LL);
}

TEST(Formats, RoundShiftIsNearestTiesUp) {
  for (int64_t x = -100000; x <= 100000; x += 7) {
    const int64_t want = static_cast<int64_t>(std::floor(static_cast<double>(x) / 16384.0 + 0.5));
    ASSERT_EQ(round_shift(x, 14), want) << x;
  }
}

TEST(Formats, EntryFieldsAndSigmoidIndex) {
  const uint32_t e = make_entry(kKindGap, 511, -3);
  EXPECT_EQ(entry_kind(e), kKindGap);
  EXPECT_EQ(entry_index(e), 511);
  EXPECT_EQ(entry_weight(e), -3);
  EXPECT_EQ(sigmoid_index(-32768), 0);
  EXPECT_EQ(sigmoid_index(-1), 127);
  EXPECT_EQ(sigmoid_index(0), 128);
  EXPECT_EQ(sigmoid_index(32767), 255);
  EXPECT_EQ(sigmoid_index(256 * 5 + 7), 133);  // 5.03 mV -> the bin of [5, 6) mV
}

}  // namespace
}  // namespace lockworm::hls
