#pragma once
// The folder of one trial, work-dir/trial-<index>: that trial's keys, scripts, logs, reports and
// traces, and nothing from an earlier run. A run replaces the folders of its trials, and removes
// only folders the harness made: each carries a mark file, written first.

#include <filesystem>
#include <string_view>

namespace fogbot::scenario {

/// The file that marks a trial folder as made by fogbot-scenario.
inline constexpr std::string_view kTrialFolderMark = ".fogbot-scenario-trial";

/// work_dir/trial-<index>.
std::filesystem::path trial_folder(const std::filesystem::path& work_dir, int index);

/// Makes trial_folder(work_dir, index) anew, holding only its mark, and returns it (work_dir is
/// created if needed). An earlier folder there is removed when it is a directory (not a symbolic
/// link) that carries the mark; anything else at that path (a folder of someone else's, a file, a
/// link) is left alone, and std::runtime_error names it and says what to do.
std::filesystem::path prepare_trial_folder(const std::filesystem::path& work_dir, int index);

}  // namespace fogbot::scenario
