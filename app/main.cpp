// sheer: real-time ray tracing of translucent woven fabric.
#include <cstdio>
#include <exception>
#include <vector>

#include "app/commands.h"
#include "base/error.h"
#include "base/parallel.h"

namespace sheer {

void AddGlobalOptions(CLI::App* command, GlobalOptions* options) {
  command->add_option("--backend", options->backend, "Compute backend")
      ->check(CLI::IsMember({"cpu", "cuda"}))
      ->capture_default_str();
  command->add_option("--threads", options->threads, "CPU worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
}

void ApplyGlobalOptions(const GlobalOptions& options) { SetThreadCount(options.threads); }

}  // namespace sheer

int main(int argc, char** argv) {
  using namespace sheer;
  CLI::App app{"Sheer: a real-time ray tracer for translucent woven fabric", "sheer"};
  app.require_subcommand(1);
  // A bad command line is one line and exit status 2 (bad input files and failures exit 1)
  app.failure_message(
      [](const CLI::App*, const CLI::Error& e) { return std::string("sheer: ") + e.what() + " (see sheer --help)\n"; });
  CommandRunner runs[] = {AddRenderCommand(app), AddViewCommand(app), AddBenchCommand(app), AddKdtreeCommand(app),
                          AddBsdfCommand(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    auto subcommands = app.get_subcommands();
    const std::string name = subcommands.front()->get_name();
    const char* names[] = {"render", "view", "bench", "kdtree", "bsdf"};
    for (int i = 0; i < 5; ++i)
      if (name == names[i]) return runs[i]();
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "sheer: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "sheer: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sheer: %s\n", e.what());
    return 1;
  }
}
