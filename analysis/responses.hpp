// Responses the summary measures on the recorded midlines: the speed along
// the body axis and the latency of a reversal after a stimulus.
#pragma once

#include <optional>
#include <vector>

#include "analysis/record.hpp"

namespace lockworm::analysis {

// Centroid travel from one frame to the next along the earlier frame's body
// axis, centroid to nose (tail -> head positive).
double axial_travel(const MidlineFrame& from, const MidlineFrame& to);

// Mean speed of the centroid along the body axis (tail -> head positive)
// over [from, to]: forward crawling is positive, reversing negative. 0 when
// the record holds fewer than two frames there.
double axial_speed(const MidlineRecord& frames, double from, double to);

// Time from `onset` until the worm starts to move backward: the centroid's
// travel along the body axis (tail -> head positive) is accumulated from the
// onset; the reversal starts at its maximum, once it has fallen back from
// that maximum by `threshold_m` (body undulation alone does not). Empty when
// it never does within the record.
std::optional<double> reversal_latency(const MidlineRecord& frames, double onset,
                                       double threshold_m = 20e-6);

}  // namespace lockworm::analysis
