// georient: the command-line program. Thin: registers the subcommands (one file each), parses
// the arguments and maps failures to the documented exit codes:
//   0 ok, 1 bad input (a file that cannot be read or is malformed), 2 usage,
//   3 data that cannot determine the transform.
#include <csignal>
#include <iostream>
#include <map>

#include "cli.hpp"
#include "georient/atomic_file.hpp"
#include "georient/error.hpp"
#include "georient/version.hpp"

namespace {

// SIGINT/SIGTERM: remove the temporaries of unfinished outputs (the previous files stay intact),
// then die of the same signal. remove_pending_temporaries() is async-signal-safe.
extern "C" void on_termination_signal(int sig) {
  georient::remove_pending_temporaries();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace georient::cli;
  std::signal(SIGINT, on_termination_signal);
  std::signal(SIGTERM, on_termination_signal);
  CLI::App app{"georient: photogrammetric absolute orientation (target = s * R * source + t)",
               "georient"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "georient " GEORIENT_VERSION);
  app.footer(
      "Exit codes: 0 ok, 1 bad input, 2 usage, 3 data that cannot determine the transform.\n"
      "Run `georient SUBCOMMAND --help` for each subcommand.");
  std::map<std::string, Runner> runners;
  runners["solve"] = add_solve_command(app);
  runners["apply"] = add_apply_command(app);
  runners["batch"] = add_batch_command(app);
  runners["icp"] = add_icp_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  const std::string sub = app.get_subcommands().front()->get_name();
  try {
    return runners.at(sub)();
  } catch (const UsageError& e) {
    std::cerr << "georient " << sub << ": usage: " << e.what() << '\n';
    return kExitUsage;
  } catch (const georient::RequestError& e) {  // the request does not fit the data: usage
    std::cerr << "georient " << sub << ": usage: " << e.what() << '\n';
    return kExitUsage;
  } catch (const std::exception& e) {  // georient::Error and anything else: bad input
    std::cerr << "georient " << sub << ": ERROR: " << e.what() << '\n';
    return kExitBadInput;
  }
}
