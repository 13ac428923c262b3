#include "protocol/flags.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace fogbot::protocol {

void Flags::add_flag(const std::string& name, Target target, const std::string& help, std::string default_text) {
  for (const auto& f : flags_) {
    if (f.name == name) throw std::logic_error("flag --" + name + " defined twice");
  }
  flags_.push_back(Flag{name, target, help, std::move(default_text)});
}

void Flags::add(const std::string& name, std::string* target, const std::string& help) {
  add_flag(name, target, help, target->empty() ? "" : *target);
}
void Flags::add(const std::string& name, double* target, const std::string& help) {
  std::ostringstream s;
  s << *target;
  add_flag(name, target, help, s.str());
}
void Flags::add(const std::string& name, std::int64_t* target, const std::string& help) {
  add_flag(name, target, help, std::to_string(*target));
}
void Flags::add(const std::string& name, std::uint32_t* target, const std::string& help) {
  add_flag(name, target, help, std::to_string(*target));
}
void Flags::add(const std::string& name, bool* target, const std::string& help) { add_flag(name, target, help, ""); }

bool Flags::assign(const Flag& flag, const std::string& value, std::string& why) {
  return std::visit(
      [&](auto* target) -> bool {
        using T = std::remove_pointer_t<decltype(target)>;
        if constexpr (std::is_same_v<T, std::string>) {
          *target = value;
          return true;
        } else if constexpr (std::is_same_v<T, bool>) {
          *target = true;
          return true;
        } else if constexpr (std::is_same_v<T, double>) {
          char* end = nullptr;
          errno = 0;
          const double v = std::strtod(value.c_str(), &end);
          if (value.empty() || *end != '\0' || errno != 0 || !std::isfinite(v)) {
            why = "expects a number, got '" + value + "'";
            return false;
          }
          *target = v;
          return true;
        } else {
          char* end = nullptr;
          errno = 0;
          const long long v = std::strtoll(value.c_str(), &end, 10);
          if (value.empty() || *end != '\0' || errno != 0) {
            why = "expects a whole number, got '" + value + "'";
            return false;
          }
          if constexpr (std::is_same_v<T, std::uint32_t>) {
            if (v < 0 || v > static_cast<long long>(std::numeric_limits<std::uint32_t>::max())) {
              why = "expects a whole number from 0 to 4294967295, got '" + value + "'";
              return false;
            }
          }
          *target = static_cast<T>(v);
          return true;
        }
      },
      flag.target);
}

Flags::Outcome Flags::parse(int argc, char** argv, std::ostream& out, std::ostream& err) const {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      out << usage();
      return Outcome::help;
    }
    if (arg.rfind("--", 0) != 0) {
      err << program_ << ": unexpected argument '" << arg << "' (see --help)\n";
      return Outcome::error;
    }
    std::string name = arg.substr(2), value;
    bool has_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    const Flag* flag = nullptr;
    for (const auto& f : flags_) {
      if (f.name == name) flag = &f;
    }
    if (flag == nullptr) {
      err << program_ << ": unknown flag --" << name << " (see --help)\n";
      return Outcome::error;
    }
    const bool is_switch = std::holds_alternative<bool*>(flag->target);
    if (is_switch && has_value) {
      err << program_ << ": --" << name << " takes no value\n";
      return Outcome::error;
    }
    if (!is_switch && !has_value) {
      if (i + 1 >= argc) {
        err << program_ << ": --" << name << " needs a value\n";
        return Outcome::error;
      }
      value = argv[++i];
    }
    std::string why;
    if (!assign(*flag, value, why)) {
      err << program_ << ": --" << name << " " << why << "\n";
      return Outcome::error;
    }
  }
  return Outcome::run;
}

std::string Flags::usage() const {
  std::ostringstream s;
  s << "usage: " << program_ << " [flags]\n\n" << summary_ << "\n\nflags:\n";
  for (const auto& f : flags_) {
    const bool is_switch = std::holds_alternative<bool*>(f.target);
    std::string left = "  --" + f.name + (is_switch ? "" : " VALUE");
    s << left;
    if (left.size() < 28) s << std::string(28 - left.size(), ' ');
    else s << "\n" << std::string(28, ' ');
    s << f.help;
    if (!f.default_text.empty()) s << " (default " << f.default_text << ")";
    s << "\n";
  }
  s << "  --help                    print this help and exit\n";
  return s.str();
}

}  // namespace fogbot::protocol
