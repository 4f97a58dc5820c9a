#include "db/report_gaits.h"

#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>

#include "common/os/subprocess.h"

namespace ercs {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kGaitDir = "gaits";
constexpr const char* kViewerScript = "viewer.js";
constexpr auto kPollInterval = std::chrono::milliseconds(20);

int UsableCpus() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return std::max(1u, std::thread::hardware_concurrency());
}

std::vector<std::string> Lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", s);
  return text;
}

std::string DescribeStatus(int status) {
  if (status < 0) return "could not be waited for";
  if (status > 128) return "was killed by signal " + std::to_string(status - 128);
  return "exited with status " + std::to_string(status);
}

// Checks that `worker` runs and has the replay command; why not, otherwise.
std::string ProbeWorker(const std::string& worker, const fs::path& gait_dir) {
  const std::string hint = " (build ercs-worker, pass --worker-binary PATH, or --no-gaits to skip them)";
  if (access(worker.c_str(), X_OK) != 0) return "gaits were skipped: no executable ercs-worker at " + worker + hint;
  SubprocessOptions probe;
  probe.argv = {worker, "replay", "--help"};
  probe.null_stdin = true;
  probe.log = (gait_dir / "ercs-worker-probe.log").string();
  StatusOr<Subprocess> child = Subprocess::Start(probe);
  if (!child.ok()) return "gaits were skipped: cannot run " + worker + ": " + child.status().message() + hint;
  const int status = child->Wait().ShellCode();
  if (status != 0) {
    const std::vector<std::string> lines = Lines(probe.log);
    return "gaits were skipped: `" + worker + " replay --help` " + DescribeStatus(status) +
           (lines.empty() ? std::string() : ": " + lines.back()) + hint;
  }
  std::error_code ec;
  fs::remove(probe.log, ec);
  return "";
}

// What a finished replay left behind.
void Classify(Gait& gait, int status, const fs::path& report_dir) {
  std::error_code ec;
  const bool page = fs::exists(report_dir / gait.page, ec), model = fs::exists(report_dir / gait.model, ec);
  if (!fs::exists(report_dir / gait.still, ec)) gait.still.clear();
  const std::vector<std::string> lines = Lines(report_dir / gait.log);
  if (!page) gait.page.clear();
  if (!model) gait.model.clear();
  if ((status == 0 || status == 1) && model) {
    gait.check = status == 0 ? GaitCheck::kReproduced : GaitCheck::kNotReproduced;
    for (const std::string& line : lines) {
      if (status == 1 && line.rfind("DETERMINISM FAILURE", 0) == 0) gait.message = line;
    }
    if (status == 1 && gait.message.empty()) gait.message = "DETERMINISM FAILURE (see " + gait.log + ")";
    return;
  }
  gait.check = GaitCheck::kFailed;
  gait.page.clear();
  gait.model.clear();
  gait.still.clear();
  std::string last;
  for (const std::string& line : lines) {
    if (line.rfind("ercs-worker", 0) == 0) last = line;
  }
  if (last.empty() && !lines.empty()) last = lines.back();
  gait.message = "ercs-worker replay " + DescribeStatus(status) + (last.empty() ? "" : ": " + last);
}

// Runs the replays, at most `jobs` at a time, polling for the ones that end.
class GaitRenderer {
 public:
  GaitRenderer(const fs::path& root, const std::vector<GaitRequest>& requests, const GaitOptions& options,
               GaitRun& run)
      : root_(root), dir_(root / kGaitDir), requests_(requests), options_(options), run_(run),
        jobs_(static_cast<size_t>(options.jobs > 0 ? options.jobs : UsableCpus())) {}

  void Run() {
    if (std::ostream* progress = options_.progress) {
      *progress << "ercs-query: rendering " << requests_.size() << (requests_.size() == 1 ? " gait" : " gaits")
                << " into " << dir_.string() << " with " << run_.worker << ", " << std::min(jobs_, requests_.size())
                << " at a time\n";
      progress->flush();
    }
    run_.gaits.resize(requests_.size());
    while (next_ < requests_.size() || !running_.empty()) {
      // start replays while there are free slots
      while (next_ < requests_.size() && running_.size() < jobs_) Start(next_++);
      if (!ReapEnded() && !running_.empty()) std::this_thread::sleep_for(kPollInterval);
    }
  }

 private:
  struct Running {
    Subprocess child;
    size_t slot;
    Clock::time_point start;
  };

  void Start(size_t slot) {
    const GaitRequest& r = requests_[slot];
    Gait& g = run_.gaits[slot];
    std::string stem = "experiment-" + std::to_string(r.experiment);
    if (r.panel) {
      stem += "-panel-" + std::to_string(r.panel->panel) + "-task-" + std::to_string(r.panel->task) + "-scenario-" +
              std::to_string(r.panel->scenario);
    }
    g.experiment = r.experiment;
    g.panel = r.panel;
    g.page = std::string(kGaitDir) + "/" + stem + ".html";
    g.model = std::string(kGaitDir) + "/" + stem + ".gltf";
    g.still = std::string(kGaitDir) + "/" + stem + ".svg";
    g.log = std::string(kGaitDir) + "/" + stem + ".log";
    // files of an earlier report must not pass for this one's
    std::error_code ec;
    fs::remove(root_ / g.page, ec);
    fs::remove(root_ / g.model, ec);
    fs::remove(root_ / g.still, ec);
    g.job = std::string(kGaitDir) + "/" + stem + ".job";
    fs::remove(root_ / g.job, ec);
    // the job the report shows, as a file the replay (and anyone later) runs
    StatusOr<std::string> job = options_.job_file(r);
    if (job.ok()) {
      std::ofstream out(root_ / g.job, std::ios::binary | std::ios::trunc);
      if (out) out << *job;
      if (out) out.close();
      if (!out) job = Status::IOError("cannot write " + (root_ / g.job).string());
    }
    if (!job.ok()) {
      NotStarted(g, r, "no job file: " + job.status().message());
      return;
    }
    SubprocessOptions child;
    child.argv = {run_.worker,
                  "replay",
                  "--job",
                  (root_ / g.job).string(),
                  "--out",
                  (dir_ / stem).string(),
                  "--viewer-script",
                  (dir_ / kViewerScript).string()};
    child.null_stdin = true;
    child.log = (root_ / g.log).string();
    const Clock::time_point start = Clock::now();
    StatusOr<Subprocess> started = Subprocess::Start(child);
    if (started.ok()) {
      running_.push_back({std::move(*started), slot, start});
      return;
    }
    NotStarted(g, r, "cannot run " + run_.worker + ": " + started.status().message());
  }

  void NotStarted(Gait& g, const GaitRequest& r, std::string why) {
    g.check = GaitCheck::kFailed;
    g.page.clear();
    g.model.clear();
    g.still.clear();
    g.message = std::move(why);
    Finished(g, r);
  }

  // Reaps whichever replays have ended; false if none had.
  bool ReapEnded() {
    bool reaped = false;
    for (size_t i = 0; i < running_.size();) {
      std::optional<ExitStatus> status = running_[i].child.Poll();
      if (!status) {
        ++i;
        continue;
      }
      Gait& g = run_.gaits[running_[i].slot];
      g.seconds = std::chrono::duration<double>(Clock::now() - running_[i].start).count();
      Classify(g, status->ShellCode(), root_);
      Finished(g, requests_[running_[i].slot]);
      running_.erase(running_.begin() + static_cast<std::ptrdiff_t>(i));
      reaped = true;
    }
    return reaped;
  }

  // Counts a finished gait and prints its progress line.
  void Finished(const Gait& g, const GaitRequest& r) {
    if (g.check == GaitCheck::kNotReproduced) ++run_.not_reproduced;
    if (g.check == GaitCheck::kFailed) ++run_.failed;
    std::ostream* progress = options_.progress;
    if (!progress) return;
    *progress << "gait " << ++finished_ << "/" << requests_.size() << ": experiment " << r.experiment << " ("
              << r.label << "): ";
    switch (g.check) {
      case GaitCheck::kReproduced:
        *progress << "reproduced bit for bit";
        break;
      case GaitCheck::kNotReproduced:
        *progress << "DETERMINISM FAILURE (see " << (root_ / g.log).string() << ")";
        break;
      case GaitCheck::kFailed:
        *progress << "FAILED: " << g.message;
        break;
    }
    *progress << ", " << Seconds(g.seconds) << "\n";
    progress->flush();
  }

  const fs::path root_, dir_;
  const std::vector<GaitRequest>& requests_;
  const GaitOptions& options_;
  GaitRun& run_;
  const size_t jobs_;
  std::vector<Running> running_;
  size_t next_ = 0, finished_ = 0;
};

}  // namespace

ReplayQuery ReplayQueryOf(const std::string& sweep, const GaitRequest& r) {
  ReplayQuery q;
  q.sweep = sweep;
  q.experiment = r.experiment;
  if (r.panel) {
    q.panel = r.panel->panel;
    q.task = std::to_string(r.panel->task);
    if (r.panel->scenario >= 0) q.scenario = r.panel->scenario;
  } else {
    q.generation = r.generation;
    q.index = r.index;
  }
  return q;
}

std::string DefaultWorkerBinary() { return ExecutableBeside("ercs-worker"); }

GaitRun RenderGaits(const std::string& report_dir, const std::vector<GaitRequest>& requests,
                    const GaitOptions& options) {
  GaitRun run;
  run.worker = options.worker_binary.empty() ? DefaultWorkerBinary() : options.worker_binary;
  const fs::path root = report_dir, dir = root / kGaitDir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    run.note = "gaits were skipped: cannot create " + dir.string() + (ec ? ": " + ec.message() : "");
    return run;
  }
  if (requests.empty()) return run;
  run.note = ProbeWorker(run.worker, dir);
  if (!run.note.empty()) return run;
  GaitRenderer(root, requests, options, run).Run();
  return run;
}

}  // namespace ercs
