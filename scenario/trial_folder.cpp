#include "scenario/trial_folder.hpp"

#include <fstream>
#include <stdexcept>
#include <string>

namespace fogbot::scenario {

namespace fs = std::filesystem;

fs::path trial_folder(const fs::path& work_dir, int index) { return work_dir / ("trial-" + std::to_string(index)); }

fs::path prepare_trial_folder(const fs::path& work_dir, int index) {
  fs::create_directories(work_dir);
  const fs::path folder = trial_folder(work_dir, index);
  const fs::path mark = folder / kTrialFolderMark;
  // symlink_status, not status: a link named trial-N is judged as the link, never followed.
  const fs::file_status existing = fs::symlink_status(folder);
  if (fs::exists(existing)) {
    const std::string refusal = folder.string() + " exists and ";
    const std::string advice = ": not replacing it; remove it or choose another --work-dir";
    if (!fs::is_directory(existing)) throw std::runtime_error(refusal + "is not a directory" + advice);
    if (!fs::is_regular_file(fs::symlink_status(mark))) {
      throw std::runtime_error(refusal + "was not made by fogbot-scenario (no " + std::string(kTrialFolderMark) +
                               " in it)" + advice);
    }
    fs::remove_all(folder);  // does not follow links inside it
  }
  fs::create_directory(folder);
  std::ofstream out(mark);
  out << "A trial folder of fogbot-scenario: the next run with this work dir replaces it.\n";
  if (!out) throw std::runtime_error("cannot write " + mark.string());
  return folder;
}

}  // namespace fogbot::scenario
