#include "common/cli_checks.hpp"

#include <unistd.h>

#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace fogbot::cli {
namespace {

namespace fs = std::filesystem;

bool writable(const fs::path& path) { return ::access(path.c_str(), W_OK) == 0; }

// The folder a relative name without one is written into.
fs::path folder_of(const fs::path& path) { return path.has_parent_path() ? path.parent_path() : fs::path("."); }

}  // namespace

std::string why_not_writable_file(const std::string& text) {
  if (text.empty()) return "empty path";
  const fs::path path(text);
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (fs::is_directory(status)) return text + " is a folder";
  if (fs::exists(status)) return writable(path) ? "" : text + " is not writable";
  const fs::path folder = folder_of(path);
  if (!fs::is_directory(folder, error)) return "folder " + folder.string() + " does not exist";
  return writable(folder) ? "" : "folder " + folder.string() + " is not writable";
}

std::string why_not_writable_directory(const std::string& text) {
  if (text.empty()) return "empty path";
  std::error_code error;
  fs::path path(text);
  if (fs::exists(path, error)) {
    if (!fs::is_directory(path, error)) return text + " is not a folder";
    return writable(path) ? "" : text + " is not writable";
  }
  // Missing: it can be created when its nearest existing ancestor is a writable folder.
  for (fs::path ancestor = folder_of(path);; ancestor = folder_of(ancestor)) {
    if (fs::exists(ancestor, error)) {
      if (!fs::is_directory(ancestor, error)) return ancestor.string() + " is not a folder";
      return writable(ancestor) ? "" : "folder " + ancestor.string() + " is not writable";
    }
    if (ancestor == ancestor.parent_path() || ancestor == ".") return "no folder of " + text + " exists";
  }
}

CLI::Validator writable_file() {
  return CLI::Validator([](std::string& path) { return why_not_writable_file(path); }, "FILE", "writable file");
}

CLI::Validator writable_directory() {
  return CLI::Validator([](std::string& path) { return why_not_writable_directory(path); }, "DIR",
                        "writable folder");
}

CLI::Validator not_negative() {
  return CLI::Validator(
      [](const std::string& text) { return !text.empty() && text.front() == '-' ? "must not be negative" : ""; }, "",
      "not negative");
}

CLI::Validator parsed_by(std::function<void(const std::string&)> parse, const std::string& name) {
  return CLI::Validator(
      [parse = std::move(parse)](const std::string& text) -> std::string {
        try {
          parse(text);
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
        return {};
      },
      name, name);
}

}  // namespace fogbot::cli
