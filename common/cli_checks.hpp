#pragma once
// Checks of command-line values that several programs share, as CLI11 validators: output paths,
// checked while the command line is parsed so that a report or a folder that cannot be written is a
// bad value (exit 2, naming the flag) before a program runs rather than an error at its end; and
// unsigned integers, which CLI11 would otherwise read "-3" into as 2^64 - 3.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace fogbot::cli {

/// Why a file cannot be written at `path` (its folder is missing or not writable, the path is a
/// folder, or the file exists read-only), or "" when it can. Creates nothing.
std::string why_not_writable_file(const std::string& path);

/// Why `path` cannot be used as a folder to write into (it is a file, or it is missing and its nearest
/// existing ancestor is not a writable folder), or "" when it can. Creates nothing.
std::string why_not_writable_directory(const std::string& path);

/// The checks above as CLI11 validators: `app.add_option("--report", path)->check(writable_file())`.
CLI::Validator writable_file();
CLI::Validator writable_directory();

/// Refuses a value written with a leading minus sign, for unsigned options.
CLI::Validator not_negative();

/// A value that `parse` accepts: what it throws (std::invalid_argument) is the refusal's text, so a
/// value's owner checks it once and the command line refuses it with the owner's words. `name` is the
/// value's type in --help ("ID[,ID...]").
CLI::Validator parsed_by(std::function<void(const std::string&)> parse, const std::string& name);

}  // namespace fogbot::cli
