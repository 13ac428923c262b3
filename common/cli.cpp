#include "common/cli.hpp"

#include <iostream>
#include <vector>

namespace fogbot::cli {

Program::Program(std::string name, std::string summary) : app(std::move(summary), name), name_(std::move(name)) {
  // Every option's default is printed next to it, so that --help is the complete reference.
  app.option_defaults()->always_capture_default();
  app.get_formatter()->column_width(34);
}

std::optional<int> Program::parse(int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    // CLI11 checks required options before it complains of unknown ones; a mistyped flag is the
    // more useful thing to name (it is often the required one, misspelt).
    const auto unknown = app.remaining();
    if (dynamic_cast<const CLI::RequiredError*>(&e) != nullptr && !unknown.empty()) {
      err << name_ << ": " << CLI::ExtrasError(unknown).what() << "\n";
    } else {
      err << name_ << ": " << e.what() << "\n";
    }
    err << name_ << ": run with --help for the options\n";
    return kBadUsage;
  }
  return std::nullopt;
}

std::optional<int> Program::parse(int argc, char** argv) { return parse(argc, argv, std::cout, std::cerr); }

int Program::refuse(const std::exception& why, std::ostream& err) const {
  err << name_ << ": " << why.what() << "\n";
  return kBadUsage;
}

int Program::refuse(const std::exception& why) const { return refuse(why, std::cerr); }

}  // namespace fogbot::cli
