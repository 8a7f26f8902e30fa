#include <algorithm>
#include <cstddef>
#include <string>

#include "scene/reader.hpp"
#include "scene/scene.hpp"
#include "sweep/sweep.hpp"

namespace lockworm::sweep {

namespace fs = std::filesystem;
using nlohmann::json;
using scene::Reader;
using scene::SceneError;

namespace {

const std::string kKeyAllowed = "a scene key path as lockworm run --set takes it (driver.backend, stimuli.0.time_s)";

// An override's key, checked for its form only: whether the scene has such a
// key is the run's to find out (a wrong one fails the runs that use it).
void check_key(const Reader& r, const std::string& key) {
  bool ok = !key.empty() && key.find('=') == std::string::npos && key.front() != '.' && key.back() != '.' &&
            key.find("..") == std::string::npos;
  if (!ok) r.fail(r.key_path(key), "not a key path; allowed: " + kKeyAllowed);
  if (key == "run.seed") r.fail(r.key_path(key), "run.seed is set by the sweep's seeds; allowed: " + kKeyAllowed + ", other than run.seed");
}

// The sweep file's `seeds`: a count n (seeds 0..n-1) or a list of seeds.
std::vector<int> read_seeds(Reader& top) {
  const std::string allowed = "a count 1..100000 (seeds 0..n-1) or a non-empty list of distinct integers 0..2147483647";
  const json* v = top.find("seeds");
  std::vector<int> seeds;
  if (!v) return seeds;
  if (v->is_number_integer()) {
    const auto n = v->get<long long>();
    if (n < 1 || n > 100000) top.fail("seeds", std::to_string(n) + " is out of range; allowed: " + allowed);
    for (int s = 0; s < n; ++s) seeds.push_back(s);
  } else if (v->is_array() && !v->empty()) {
    for (std::size_t i = 0; i < v->size(); ++i) {
      const json& s = (*v)[i];
      const std::string at = "seeds[" + std::to_string(i) + "]";
      if (!s.is_number_integer() || s.get<long long>() < 0 || s.get<long long>() > 2147483647)
        top.fail(at, "must be an integer 0..2147483647");
      const int seed = static_cast<int>(s.get<long long>());
      if (std::find(seeds.begin(), seeds.end(), seed) != seeds.end())
        top.fail(at, std::to_string(seed) + " is listed twice; allowed: " + allowed);
      seeds.push_back(seed);
    }
  } else {
    top.fail("seeds", "must be " + allowed);
  }
  top.resolve("seeds", seeds);
  return seeds;
}

std::string setting(const std::string& key, const json& value) { return key + "=" + value.dump(); }

}  // namespace

Sweep load_sweep(const fs::path& file) {
  Sweep sweep;
  sweep.source = file.string();
  const json document = scene::read_scene_document(file);
  Reader top(document, "", sweep.source, sweep.resolved);

  const auto scene_name = top.optional_text("scene", "the base scene file, relative to the sweep file");
  if (!scene_name) top.fail("scene", "missing; required for a sweep, allowed: the base scene file, relative to the sweep file");
  sweep.scene = (file.parent_path() / *scene_name).lexically_normal();
  if (!fs::is_regular_file(sweep.scene))
    top.fail("scene", *scene_name + ": not a file (looked for " + sweep.scene.string() +
                          "); allowed: a scene file, relative to the sweep file");

  std::vector<std::string> common;  // applied to every run, before its own overrides
  if (const auto duration = top.optional_number("duration_s", 1e-6, 1e5, "1e-6..1e5 s (run.duration_s of every run)"))
    common.push_back(setting("run.duration_s", *duration));
  {
    Reader set = top.child("set");
    for (const std::string& key : set.keys()) {
      check_key(set, key);
      set.resolve(key, *set.find(key));
      common.push_back(setting(key, *set.find(key)));
    }
    set.finish();
  }

  // The runs' own overrides: the grid's cartesian product, or the list.
  std::vector<std::vector<std::pair<std::string, json>>> combos;
  (void)top.find("grid");  // named among the keys allowed, whichever the file has
  (void)top.find("runs");
  if (top.has("grid") && top.has("runs")) top.fail("runs", "a sweep has a grid or a list of runs, not both");
  if (top.has("grid")) {
    Reader grid = top.child("grid");
    std::vector<std::pair<std::string, const json*>> axes;
    for (const std::string& key : grid.keys()) {
      check_key(grid, key);
      const json* values = grid.find(key);
      if (!values->is_array() || values->empty())
        grid.fail(grid.key_path(key), "must be a non-empty list of the values to run (a list value as a list in the list: [[\"AVB\"]])");
      grid.resolve(key, *values);
      axes.emplace_back(key, values);
      sweep.override_keys.push_back(key);
    }
    grid.finish();
    if (axes.empty()) top.fail("grid", "has no keys; allowed: key path -> list of values");
    combos.emplace_back();
    // The last key varies fastest (keys in the order JSON objects keep: sorted).
    for (const auto& [key, values] : axes) {
      std::vector<std::vector<std::pair<std::string, json>>> next;
      for (const auto& combo : combos)
        for (const json& value : *values) {
          next.push_back(combo);
          next.back().emplace_back(key, value);
        }
      combos = std::move(next);
    }
  } else if (top.has("runs")) {
    if (!document.at("runs").is_array() || document.at("runs").empty())
      top.fail("runs", "must be a non-empty list of objects, each key path -> value");
    top.objects("runs", [&](Reader& run, std::size_t) {
      combos.emplace_back();
      for (const std::string& key : run.keys()) {
        check_key(run, key);
        const json& value = *run.find(key);
        run.resolve(key, value);
        combos.back().emplace_back(key, value);
        if (std::find(sweep.override_keys.begin(), sweep.override_keys.end(), key) == sweep.override_keys.end())
          sweep.override_keys.push_back(key);
      }
    });
  } else {
    combos.emplace_back();  // the base scene alone (with its seeds)
  }

  const std::vector<int> seeds = read_seeds(top);
  top.finish();

  // Every combination times every seed, the seed varying fastest.
  const std::size_t count = combos.size() * std::max<std::size_t>(seeds.size(), 1);
  const std::size_t width = std::max<std::size_t>(4, std::to_string(count - 1).size());
  json& listed = sweep.resolved["run_list"] = json::array();
  for (const auto& combo : combos)
    for (std::size_t s = 0; s < std::max<std::size_t>(seeds.size(), 1); ++s) {
      SweepRun run;
      const std::string index = std::to_string(sweep.runs.size());
      run.id = std::string(width - index.size(), '0') + index;
      run.overrides = combo;
      run.settings = common;
      for (const auto& [key, value] : combo) run.settings.push_back(setting(key, value));
      if (!seeds.empty()) {
        run.seed = seeds[s];
        run.settings.push_back(setting("run.seed", *run.seed));
      }
      listed.push_back({{"id", run.id}, {"settings", run.settings}});
      sweep.runs.push_back(std::move(run));
    }
  sweep.resolved["scene"] = sweep.scene.string();
  return sweep;
}

}  // namespace lockworm::sweep
