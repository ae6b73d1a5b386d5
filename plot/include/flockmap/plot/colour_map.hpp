#pragma once

namespace flockmap::plot {

/// A colour with components in [0, 1].
struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
};

/// matplotlib's viridis (perceptually uniform) at t in [0, 1], linearly interpolated between
/// its 256 entries; t is clamped (NaN gives the low end: draw unknown values separately).
Rgb viridis(double t);

/// a + f (b - a).
Rgb mix(const Rgb& a, const Rgb& b, double f);

}  // namespace flockmap::plot
