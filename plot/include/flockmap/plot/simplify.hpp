#pragma once

#include <cstddef>
#include <vector>

#include "flockmap/core/types.hpp"

namespace flockmap::plot {

/// Ramer-Douglas-Peucker: the indices (increasing, first and last included) of the points of
/// `points` to draw so that no dropped point lies farther than `tolerance` from the polyline
/// through the kept ones. A turn sharper than the tolerance is always kept. O(n log n) for
/// typical paths; iterative, so long paths cannot overflow the stack.
std::vector<std::size_t> simplify_polyline(const std::vector<core::Vec2>& points, double tolerance);

}  // namespace flockmap::plot
