// `flockmap`: the user's entry point; each subcommand lives in app/src/cmd_*.cpp.
#include <vector>

#include "flockmap/app/command.hpp"
#include "flockmap/runtime/options.hpp"

int main(int argc, char** argv) {
  using namespace flockmap::app;
  using namespace flockmap::runtime;
  CLI::App app{"flockmap: map a scalar field with a swarm of mobile sensors", "flockmap"};
  app.require_subcommand(1);
  const std::vector<Action> actions = {add_sim_command(app), add_run_command(app),
                                       add_plot_command(app), add_compare_command(app)};
  return run_main(app, argc, argv, [&]() -> int {
    for (const auto& a : actions) {
      const int rc = a();
      if (rc >= 0) return rc;
    }
    return kExitBadInput;
  });
}
