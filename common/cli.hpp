#pragma once
// The command line of every fogbot program, on CLI11 (Debian's libcli11-dev): one place that decides
// what --help prints and how a bad flag ends. A program adds its options to `app` as CLI11 options,
// then calls parse(); a bad flag, a bad value and a configuration its owner refuses all end with
// "program: reason" on stderr and exit status 2, help with status 0.
#include <CLI/CLI.hpp>

#include <exception>
#include <iosfwd>
#include <optional>
#include <string>

namespace fogbot::cli {

/// Exit status of a command line or configuration that cannot run.
inline constexpr int kBadUsage = 2;

class Program {
 public:
  /// `summary` is the paragraph --help prints above the options.
  Program(std::string name, std::string summary);

  /// Parses argv into the options. nullopt: run on. Otherwise the exit status: 0 after --help (the
  /// usage on `out`), 2 after a bad flag or value (the reason, naming the flag, on `err`).
  std::optional<int> parse(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
  std::optional<int> parse(int argc, char** argv);

  /// Reports a configuration that its owner refused (the exception's text names the field) and
  /// returns 2.
  int refuse(const std::exception& why, std::ostream& err) const;
  int refuse(const std::exception& why) const;

  [[nodiscard]] const std::string& name() const { return name_; }
  CLI::App app;

 private:
  std::string name_;
};

}  // namespace fogbot::cli
