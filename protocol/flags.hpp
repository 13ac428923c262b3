#pragma once
// Command-line flags for every fogbot program: --name VALUE or --name=VALUE, --switch, --help. Each
// flag binds to a variable holding its default; parse() validates numbers and reports the first bad
// flag in a sentence. Pure: no globals, writes only to the stream it is given.
#include <cstdint>
#include <ostream>
#include <string>
#include <variant>
#include <vector>

namespace fogbot::protocol {

class Flags {
 public:
  enum class Outcome { run, help, error };

  Flags(std::string program, std::string summary) : program_(std::move(program)), summary_(std::move(summary)) {}

  void add(const std::string& name, std::string* target, const std::string& help);
  void add(const std::string& name, double* target, const std::string& help);
  void add(const std::string& name, std::int64_t* target, const std::string& help);
  void add(const std::string& name, std::uint32_t* target, const std::string& help);
  /// A switch: present means true.
  void add(const std::string& name, bool* target, const std::string& help);

  /// Parses argv. On help, prints usage to `out`; on error, prints the reason and a hint to `err`.
  Outcome parse(int argc, char** argv, std::ostream& out, std::ostream& err) const;
  /// Exit status for main: 0 for help, 2 for a bad flag.
  static int exit_status(Outcome outcome) { return outcome == Outcome::help ? 0 : 2; }
  [[nodiscard]] std::string usage() const;

 private:
  using Target = std::variant<std::string*, double*, std::int64_t*, std::uint32_t*, bool*>;
  struct Flag {
    std::string name;
    Target target;
    std::string help;
    std::string default_text;
  };
  void add_flag(const std::string& name, Target target, const std::string& help, std::string default_text);
  static bool assign(const Flag& flag, const std::string& value, std::string& why);

  std::string program_;
  std::string summary_;
  std::vector<Flag> flags_;
};

}  // namespace fogbot::protocol
