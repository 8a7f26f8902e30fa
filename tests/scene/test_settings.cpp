// Command-line changes to a scene (lockworm run/check --set, --duration):
// each sets one key of the document before it is checked.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scene/scene.hpp"

namespace lockworm::scene {
namespace {

std::string error_of(nlohmann::json doc, const std::string& assignment) {
  try {
    apply_setting(doc, assignment);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Settings, SetJsonValuesBareWordsAndNewObjects) {
  auto doc = nlohmann::json::parse(R"({"worm": {"rings": 13}, "stimuli": [{"type": "touch", "time_s": 1}]})");
  apply_setting(doc, "worm.rings=25");
  apply_setting(doc, "driver.backend=hls");            // a bare word is a string; driver is created
  apply_setting(doc, "driver.ablate=[\"AVB\", \"DB\"]");  // JSON
  apply_setting(doc, "stimuli.0.time_s=2.5");           // an array element by its index
  apply_setting(doc, "run.seed=\"7\"");                 // a quoted number stays a string
  EXPECT_EQ(doc["worm"]["rings"], 25);
  EXPECT_EQ(doc["driver"]["backend"], "hls");
  EXPECT_EQ(doc["driver"]["ablate"], nlohmann::json::parse(R"(["AVB", "DB"])"));
  EXPECT_EQ(doc["stimuli"][0]["time_s"], 2.5);
  EXPECT_EQ(doc["run"]["seed"], "7");
}

TEST(Settings, MalformedSettingsNameThemselves) {
  const auto doc = nlohmann::json::parse(R"({"worm": {"rings": 13}, "stimuli": [{"type": "touch"}]})");
  EXPECT_NE(error_of(doc, "worm.rings").find("--set 'worm.rings': not allowed; allowed: key.path=value"),
            std::string::npos);
  EXPECT_NE(error_of(doc, "=3").find("not allowed"), std::string::npos);
  EXPECT_NE(error_of(doc, "worm..rings=3").find("empty key"), std::string::npos);
  EXPECT_NE(error_of(doc, "worm.rings.x=3").find("worm.rings is not an object"), std::string::npos);
  EXPECT_NE(error_of(doc, "stimuli.3.time_s=1").find("stimuli is an array of 1; '3' is not one of its indices"),
            std::string::npos);
  // Too large for an index or for a double: an error, not an escaped exception.
  EXPECT_NE(error_of(doc, "stimuli.99999999999999999999.time_s=1").find("is not one of its indices"),
            std::string::npos);
  EXPECT_NE(error_of(doc, "worm.rings=1e999").find("a number a double can hold"), std::string::npos);
}

// Found by tests/fuzz/fuzz_scene: a number too large for a double is a
// syntax error naming the file, as any other.
TEST(Settings, ANumberTooLargeForADoubleIsInvalidJson) {
  const auto file = std::filesystem::path(::testing::TempDir()) / "lockworm-overflow.json";
  std::ofstream(file) << R"({"worm": {"rings": 210E8000000000}})";
  std::string what;
  try {
    load_scene(file);
  } catch (const SceneError& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("lockworm-overflow.json: not valid JSON"), std::string::npos) << what;
}

// The changed document is checked like a file, and the error says it was changed.
TEST(Settings, ChangedScenesAreCheckedAndResolved) {
  const auto file = std::filesystem::path(::testing::TempDir()) / "lockworm-settings.json";
  std::ofstream(file) << R"({"worm": {"rings": 13}, "run": {"duration_s": 1}})";
  const Scene s = load_scene(file, {"run.duration_s=0.25", "worm.rings=15"});
  EXPECT_EQ(s.run.duration, 0.25);
  EXPECT_EQ(s.physics.body.rings, 15);
  EXPECT_EQ(s.resolved["run"]["duration_s"], 0.25) << "recorded in the resolved scene";
  std::string what;
  try {
    load_scene(file, {"worm.rings=7"});
  } catch (const SceneError& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("worm.rings: 7 is out of range"), std::string::npos) << what;
  EXPECT_NE(what.find("(the scene as changed by --set worm.rings=7)"), std::string::npos) << what;
  EXPECT_EQ(load_scene(file, {}).physics.body.rings, 13) << "the file itself is unchanged";
}

}  // namespace
}  // namespace lockworm::scene
