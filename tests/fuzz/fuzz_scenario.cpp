// libFuzzer target for the scenario parser: arbitrary text through parse_scenario (what
// load_scenario does with a file's text, and every process with the text a leader announces),
// then, for a scenario it accepts, what every process derives from it before it runs
// (make_schedule: the number of steps, the path; the grid; the start positions) and the
// round trip the processes compare (to_yaml, parsed again, must give the same text; and
// first_difference of it with itself is empty). Any exception but ScenarioError is a finding,
// as are a crash, a leak or a sanitizer report.
#include <cstddef>
#include <cstdint>
#include <string>

#include "flockmap/scenario/scenario.hpp"
#include "flockmap/scenario/schedule.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace flockmap::scenario;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scenario s;
  try {
    s = parse_scenario(text, "fuzz.yaml");
  } catch (const ScenarioError&) {
    return 0;  // refused, with a message: what bad input must get
  }
  try {
    (void)make_schedule(s);
    (void)s.make_grid();
    (void)s.start_positions();
  } catch (const ScenarioError&) {
    return 0;  // a scenario the run refuses (a region that cannot hold its agents)
  }
  const std::string yaml = to_yaml(s);
  const Scenario again = parse_scenario(yaml, "fuzz.yaml");  // must not throw
  if (to_yaml(again) != yaml) __builtin_trap();
  if (!first_difference(yaml, yaml).empty()) __builtin_trap();
  return 0;
}
