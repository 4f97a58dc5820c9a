// Job files: one stored evaluation as a self-contained text file, so that
// the worker replays a champion without opening the ledger. `ercs-query job`
// writes one (db/replay_job.h picks the job); `ercs-worker replay --job`
// reads it and runs its Job through the worker's own checks (PrepareJob).
//
// The text is protobuf's text format of wire::JobFile (proto/ercs.proto):
// readable, diffable, and exact (every double is written so that it parses
// back to the same bits). The API speaks the master's own types
// (common/job.h), so the query side never sees protobuf.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "common/job.h"
#include "common/status.h"

namespace ercs {

inline constexpr uint32_t kJobFileFormat = 1;

// Where the job sits in its sweep (wire::JobOrigin's fields).
struct JobOrigin {
  std::string sweep;
  int experiment = 0;
  std::string morphology;
  int replicate = 0;
  int generation = 0;        // the individual's
  int index = 0;
  int first_generation = 0;  // the generation that first needed the genes
  int scenario = -1;         // -1: nominal
  int draw_generation = -1;
  int64_t panel = 0;         // 0: none
  uint64_t panel_seed = 0;
  bool earlier_champion = false;
  std::string ercs_version, git_revision, bullet_version;
};

struct JobFile {
  Job job;            // as the master sent it (id: the ledger's job id)
  JobResult stored;   // what the ledger holds for it
  JobOrigin origin;
};

// The file's text; ends in a newline.
std::string FormatJobFile(const JobFile& file);

// Parses `text`, named `name` in errors ("FILE:LINE:COLUMN: ..." for a
// syntax error). InvalidArgument for text that is not a job file, another
// format version, or a job without a morphology.
[[nodiscard]] StatusOr<JobFile> ParseJobFile(std::string_view text, const std::string& name);

}  // namespace ercs
