// A run's recorded midlines, walked from the first frame to the last as
// often as an analysis needs. A long run's record stays on disk (the run
// reads it back frame by frame), so no analysis holds the whole run in memory;
// a test or the study can hand a vector of frames instead.
#pragma once

#include <cstddef>
#include <functional>
#include <utility>
#include <vector>

#include "analysis/gait.hpp"

namespace lockworm::analysis {

class MidlineRecord {
 public:
  // visit gets every frame in time order; it returns false to stop the walk.
  using Visit = std::function<bool(const MidlineFrame&)>;
  using Walk = std::function<void(const Visit&)>;

  // The frames of a vector, which must outlive the record.
  MidlineRecord(const std::vector<MidlineFrame>& frames)  // NOLINT(google-explicit-constructor): a vector is a record
      : walk_([&frames](const Visit& visit) {
          for (const MidlineFrame& f : frames)
            if (!visit(f)) return;
        }),
        count_(frames.size()),
        first_(frames.empty() ? MidlineFrame{} : frames.front()),
        last_(frames.empty() ? MidlineFrame{} : frames.back()) {}
  // Frames from elsewhere: `walk` calls visit on each of `count` frames in
  // order; first and last are the first and last of them.
  MidlineRecord(Walk walk, std::size_t count, MidlineFrame first, MidlineFrame last)
      : walk_(std::move(walk)), count_(count), first_(std::move(first)), last_(std::move(last)) {}

  void walk(const Visit& visit) const { walk_(visit); }
  [[nodiscard]] std::size_t size() const { return count_; }
  [[nodiscard]] bool empty() const { return count_ == 0; }
  [[nodiscard]] const MidlineFrame& front() const { return first_; }
  [[nodiscard]] const MidlineFrame& back() const { return last_; }

 private:
  Walk walk_;
  std::size_t count_ = 0;
  MidlineFrame first_, last_;
};

}  // namespace lockworm::analysis
