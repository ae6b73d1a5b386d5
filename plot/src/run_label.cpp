#include "run_label.hpp"

#include <fmt/format.h>

namespace flockmap::plot {

std::string run_label(const scenario::Scenario& s, long long steps) {
  std::string weights;
  switch (s.consensus.design) {
    case core::WeightDesign::ratio:
      weights = "ratio consensus";
      break;
    case core::WeightDesign::wd1:
      weights = "weight design 1";
      break;
    case core::WeightDesign::wd2:
      weights = "weight design 2";
      break;
  }
  const char* temporal =
      s.temporal == core::TemporalMode::weighted ? "weighted fusion" : "normal-average fusion";
  return fmt::format("{}: {} agents ({} informed), {}, {}, {} steps", s.name, s.agents.count,
                     s.agents.informed, weights, temporal, steps);
}

}  // namespace flockmap::plot
