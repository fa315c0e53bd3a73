#include "betamu/version/version.hpp"

#include <iostream>

#include <CLI/CLI.hpp>

namespace betamu::version {

std::string version_line(const char* program) {
  return std::string(program) + " " + kVersion + " (git " + kGitRevision + ")";
}

std::optional<int> parse_command_line(CLI::App& app, int argc, const char* const* argv,
                                      const char* program) {
  app.set_version_flag("--version", version_line(program),
                       "print the version and git revision and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);  // the help text on stdout, 0
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::Success& e) {  // --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << program << ": " << e.what() << "\nrun " << program << " --help for usage\n";
    return kExitBadArguments;
  }
  return std::nullopt;
}

}  // namespace betamu::version
