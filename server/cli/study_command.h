#pragma once
// `rollout study SPEC.json [--csv members.csv] [--jobs N] [--json]`: a study (api/study_spec.h)
// run without the server, its members on N threads (default: every core).
#include <cstdint>
#include <string>

namespace rollout::cli {

struct StudyCommandOptions {
  std::string spec_path;
  std::string csv_path;       // members table (api/study_table.h), "" = none
  int jobs = 0;               // 0 = std::thread::hardware_concurrency()
  bool json = false;          // print {scenario, members, counts, varied, summary} on stdout
  std::int64_t max_members = 100'000;
};

// Exit status: 0 every member succeeded, 1 some did not, 2 bad spec or file.
int RunStudyCommand(const StudyCommandOptions& options);

}  // namespace rollout::cli
