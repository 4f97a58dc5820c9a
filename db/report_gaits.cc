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
  std::string last;
  for (const std::string& line : lines) {
    if (line.rfind("ercs-worker", 0) == 0) last = line;
  }
  if (last.empty() && !lines.empty()) last = lines.back();
  gait.message = "ercs-worker replay " + DescribeStatus(status) + (last.empty() ? "" : ": " + last);
}

}  // namespace

std::string DefaultWorkerBinary() {
  char buf[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "ercs-worker";
  return (fs::path(std::string(buf, static_cast<size_t>(n))).parent_path() / "ercs-worker").string();
}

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

  const size_t jobs = static_cast<size_t>(options.jobs > 0 ? options.jobs : UsableCpus());
  std::ostream* progress = options.progress;
  if (progress) {
    *progress << "ercs-query: rendering " << requests.size() << (requests.size() == 1 ? " gait" : " gaits")
              << " into " << dir.string() << " with " << run.worker << ", " << std::min(jobs, requests.size())
              << " at a time\n";
    progress->flush();
  }

  run.gaits.resize(requests.size());
  struct Running {
    Subprocess child;
    size_t slot;
    Clock::time_point start;
  };
  std::vector<Running> running;
  size_t next = 0, finished = 0;
  auto report = [&](const Gait& g, const GaitRequest& r) {
    if (g.check == GaitCheck::kNotReproduced) ++run.not_reproduced;
    if (g.check == GaitCheck::kFailed) ++run.failed;
    if (!progress) return;
    *progress << "gait " << ++finished << "/" << requests.size() << ": experiment " << r.experiment << " ("
              << r.label << "): ";
    switch (g.check) {
      case GaitCheck::kReproduced:
        *progress << "reproduced bit for bit";
        break;
      case GaitCheck::kNotReproduced:
        *progress << "DETERMINISM FAILURE (see " << (root / g.log).string() << ")";
        break;
      case GaitCheck::kFailed:
        *progress << "FAILED: " << g.message;
        break;
    }
    *progress << ", " << Seconds(g.seconds) << "\n";
    progress->flush();
  };

  while (next < requests.size() || !running.empty()) {
    // start replays while there are free slots
    while (next < requests.size() && running.size() < jobs) {
      const GaitRequest& r = requests[next];
      Gait& g = run.gaits[next];
      const std::string stem = "experiment-" + std::to_string(r.experiment);
      g.experiment = r.experiment;
      g.page = std::string(kGaitDir) + "/" + stem + ".html";
      g.model = std::string(kGaitDir) + "/" + stem + ".gltf";
      g.log = std::string(kGaitDir) + "/" + stem + ".log";
      // files of an earlier report must not pass for this one's
      fs::remove(root / g.page, ec);
      fs::remove(root / g.model, ec);
      SubprocessOptions child;
      child.argv = {run.worker,     "replay",
                    "--db",         options.db_path,
                    "--sweep",      options.sweep,
                    "--experiment", std::to_string(r.experiment),
                    "--generation", std::to_string(r.generation),
                    "--index",      std::to_string(r.index),
                    "--out",        (dir / stem).string(),
                    "--viewer-script", (dir / kViewerScript).string()};
      child.null_stdin = true;
      child.log = (root / g.log).string();
      const Clock::time_point start = Clock::now();
      StatusOr<Subprocess> started = Subprocess::Start(child);
      if (started.ok()) {
        running.push_back({std::move(*started), next, start});
      } else {
        g.check = GaitCheck::kFailed;
        g.page.clear();
        g.model.clear();
        g.message = "cannot run " + run.worker + ": " + started.status().message();
        report(g, r);
      }
      ++next;
    }
    // reap whichever replays have ended
    bool reaped = false;
    for (size_t i = 0; i < running.size();) {
      std::optional<ExitStatus> status = running[i].child.Poll();
      if (!status) {
        ++i;
        continue;
      }
      Gait& g = run.gaits[running[i].slot];
      g.seconds = std::chrono::duration<double>(Clock::now() - running[i].start).count();
      Classify(g, status->ShellCode(), root);
      report(g, requests[running[i].slot]);
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
      reaped = true;
    }
    if (!reaped && !running.empty()) std::this_thread::sleep_for(kPollInterval);
  }
  return run;
}

}  // namespace ercs
