#include "worker/replay.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "common/build_info.h"
#include "common/body_plan.h"
#include "common/job.h"
#include "common/os/file.h"
#include "common/os/subprocess.h"
#include "common/perturbation.h"
#include "common/status.h"
#include "common/task.h"
#include "proto/job_file.h"
#include "proto/wire_codec.h"
#include "worker/evaluate.h"
#include "worker/gait_still.h"
#include "worker/gltf_export.h"
#include "worker/job_runner.h"

namespace ercs {
namespace {

// The flags: the job file, or the ledger and what `ercs-query job` should
// pick from it; and where the files go.
struct ReplayFlags {
  std::string job;                 // --job FILE ("-": stdin)
  std::string db;                  // --db FILE: ask ercs-query job for the file
  std::vector<std::string> query;  // the flags naming the job, for ercs-query job
  std::string query_binary;        // --query-binary (default: ercs-query beside this binary)
  double fps = 30;
  std::string out;
  std::string viewer_script;       // empty: the page carries its own copy of the viewer
};

Status Bad(std::string message) { return Status::InvalidArgument(std::move(message)); }

constexpr std::string_view kDataMarker = "@@ERCS_REPLAY_DATA@@";
constexpr std::string_view kScriptMarker = "<!--ERCS_VIEWER_SCRIPT-->";

// Where the files go: PATH.gltf + PATH.html, or PATH itself when it already
// ends in .gltf or .glb (the page then replaces that suffix).
struct OutputPaths {
  std::filesystem::path model;
  std::filesystem::path html;
  std::filesystem::path still;  // the top-view SVG (worker/gait_still.h)
  GltfFormat format = GltfFormat::kGltf;
};

std::string G17(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

std::string Quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

OutputPaths ResolveOutputs(const std::string& out) {
  OutputPaths paths;
  std::filesystem::path p(out);
  const std::string ext = p.extension().string();
  if (ext == ".gltf" || ext == ".glb") {
    paths.model = p;
    paths.format = ext == ".glb" ? GltfFormat::kGlb : GltfFormat::kGltf;
    paths.html = std::filesystem::path(p).replace_extension(".html");
    paths.still = std::filesystem::path(p).replace_extension(".svg");
  } else {
    paths.model = std::filesystem::path(out + ".gltf");
    paths.html = std::filesystem::path(out + ".html");
    paths.still = std::filesystem::path(out + ".svg");
  }
  return paths;
}

// Fails unless `file` can be created or overwritten: checked before the
// simulation so that a typo in --out costs nothing.
std::optional<std::string> CheckWritable(const std::filesystem::path& file) {
  std::error_code ec;
  std::filesystem::path dir = file.parent_path();
  if (dir.empty()) dir = ".";
  if (!std::filesystem::is_directory(dir, ec))
    return "cannot write " + Quoted(file) + ": directory " + Quoted(dir) + " does not exist";
  if (std::filesystem::exists(file, ec)) {
    if (std::filesystem::is_directory(file, ec))
      return "cannot write " + Quoted(file) + ": it is a directory";
    if (access(file.c_str(), W_OK) != 0) return "cannot write " + Quoted(file) + ": " + std::strerror(errno);
  } else if (access(dir.c_str(), W_OK | X_OK) != 0) {
    return "cannot write " + Quoted(file) + ": " + std::strerror(errno);
  }
  return std::nullopt;
}

Status WriteFile(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (out) out.close();
  if (!out) return Status::IOError("cannot write " + Quoted(path) + ": " + std::strerror(errno));
  return OkStatus();
}

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint32_t(uint8_t(bytes[i])) << 16) | (uint32_t(uint8_t(bytes[i + 1])) << 8) |
                       uint32_t(uint8_t(bytes[i + 2]));
    for (int shift : {18, 12, 6, 0}) out += kAlphabet[(v >> shift) & 63];
  }
  if (i < bytes.size()) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// `target` as a relative URL from the directory `from` (both made absolute):
// percent-encoded, so that it is safe in a double-quoted attribute.
std::string RelativeUrl(const std::filesystem::path& target, const std::filesystem::path& from) {
  namespace fs = std::filesystem;
  const fs::path base = fs::absolute(from.empty() ? fs::path(".") : from).lexically_normal();
  const fs::path rel = fs::absolute(target).lexically_normal().lexically_relative(base);
  std::string url;
  for (unsigned char c : rel.generic_string()) {
    if (std::isalnum(c) || std::strchr("-._~/", c) != nullptr) {
      url += static_cast<char>(c);
    } else {
      char hex[4];
      std::snprintf(hex, sizeof hex, "%%%02X", c);
      url += hex;
    }
  }
  return url;
}

// The viewer's script element: the bundle inline, or a link to the shared
// copy that shows an error in the page when the file is missing.
std::string ScriptElement(std::string_view script, const std::string& shared_url) {
  if (shared_url.empty()) return "<script>" + std::string(script) + "</script>";
  return "<script src=\"" + shared_url +
         "\" onerror=\"document.title='error: cannot load the viewer script';var e=document.getElementById("
         "'error');e.textContent='Replay viewer: cannot load its script " +
         shared_url + " (relative to this page: copy it along)';e.style.display='block'\"></script>";
}

// The viewer's script as a file shared by many pages. Replays may run in
// parallel: the file is replaced atomically, and left alone when it is
// already the same.
Status WriteSharedScript(const std::filesystem::path& path, std::string_view script) {
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      std::string have((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (have == script) return OkStatus();
    }
  }
  std::filesystem::path tmp = path;
  tmp += ".tmp" + std::to_string(getpid());
  if (Status s = WriteFile(tmp, script); !s.ok()) return s;
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return Status::IOError("cannot write " + Quoted(path) + ": " + ec.message());
  }
  return OkStatus();
}

// The HTML page: the viewer template with the replay's data and the script
// element in place of the markers. '<' in the data is escaped so that no
// string can close the <script> element (nor look like the script marker).
std::string ViewerPage(std::string_view viewer, const std::string& script_element,
                       const nlohmann::ordered_json& meta, std::string_view glb) {
  std::string data = "{\"meta\":" + meta.dump() + ",\"glb\":\"" + Base64(glb) + "\"}";
  std::string escaped;
  escaped.reserve(data.size());
  for (char c : data) {
    if (c == '<')
      escaped += "\\u003c";
    else
      escaped += c;
  }
  std::string page(viewer);
  const size_t at = page.find(kDataMarker);
  page.replace(at, kDataMarker.size(), escaped);
  const size_t script_at = page.find(kScriptMarker);
  page.replace(script_at, kScriptMarker.size(), script_element);
  return page;
}

// Whether this build carries the HTML viewer (viewer/viewer.cmake leaves
// both empty when it was built without one).
bool HasHtmlViewer(std::string_view viewer, std::string_view script) {
  return !viewer.empty() && !script.empty() && viewer.find(kDataMarker) != std::string_view::npos &&
         viewer.find(kScriptMarker) != std::string_view::npos;
}

// The flag checks that need no job, so that a bad --out fails at once.
Status CheckFlags(const ReplayFlags& f, const OutputPaths& paths, bool with_html) {
  for (const std::filesystem::path& p : {paths.model, paths.html}) {
    if (p == paths.html && !with_html) continue;
    if (auto bad = CheckWritable(p)) return Bad("--out: " + *bad);
  }
  if (with_html && !f.viewer_script.empty()) {
    if (auto bad = CheckWritable(f.viewer_script)) return Bad("--viewer-script: " + *bad);
  }
  if (!(f.fps >= 0 && f.fps <= 1000)) return Bad("--fps " + G17(f.fps) + " is outside [0, 1000]");
  return OkStatus();
}

// A private directory for ercs-query's answer, removed with what is in it.
class TempDir {
 public:
  static StatusOr<TempDir> Make() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/ercs-replay-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      return Status::IOError("cannot create a directory like " + pattern + ": " + std::strerror(errno));
    }
    return TempDir(pattern);
  }
  TempDir(TempDir&& other) noexcept : path_(std::exchange(other.path_, {})) {}
  TempDir& operator=(TempDir&&) = delete;
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  explicit TempDir(std::filesystem::path path) : path_(std::move(path)) {}
  std::filesystem::path path_;
};

// A file's text (the project's ReadFile), or standard input for "-".
StatusOr<std::string> ReadText(const std::string& path, const std::string& what) {
  if (path != "-") {
    StatusOr<std::string> text = ReadFile(path);
    if (!text.ok()) return text.status().WithContext(what);
    return text;
  }
  std::string text((std::istreambuf_iterator<char>(std::cin)), std::istreambuf_iterator<char>());
  if (std::cin.bad()) return Bad(what + ": cannot read standard input");
  return text;
}

// --db: `ercs-query --db DB job FLAGS --out TMP` writes the job file (the
// worker never opens a ledger); its error becomes ours.
StatusOr<std::string> AskQueryForJob(const ReplayFlags& f) {
  StatusOr<TempDir> dir = TempDir::Make();
  if (!dir.ok()) return dir.status();
  const std::string file = (dir->path() / "job.txt").string();
  SubprocessOptions child;
  child.argv = {f.query_binary.empty() ? ExecutableBeside("ercs-query") : f.query_binary, "--db", f.db, "job"};
  child.argv.insert(child.argv.end(), f.query.begin(), f.query.end());
  child.argv.insert(child.argv.end(), {"--out", file});
  child.null_stdin = true;
  child.log = (dir->path() / "log").string();
  StatusOr<Subprocess> started = Subprocess::Start(child);
  if (!started.ok()) {
    return Bad("--db needs ercs-query, which reads the ledger: cannot run " + child.argv[0] + ": " +
               started.status().message() + " (or write the job elsewhere with ercs-query job and pass --job FILE)");
  }
  const ExitStatus status = started->Wait();
  if (!status.Success()) {
    StatusOr<std::string> log = ReadText(child.log, "ercs-query's output");
    std::string line = log.ok() ? log->substr(0, log->find('\n')) : std::string();
    for (std::string_view prefix : {"ercs-query job: ", "ercs-query: "}) {
      if (line.rfind(prefix, 0) == 0) line.erase(0, prefix.size());
    }
    if (line.empty()) line = child.argv[0] + " " + status.ToString();
    return Bad(line);
  }
  return ReadText(file, "the job file ercs-query wrote");
}

StatusOr<JobFile> LoadJobFile(const ReplayFlags& f) {
  StatusOr<std::string> text = f.job.empty() ? AskQueryForJob(f) : ReadText(f.job, "--job");
  if (!text.ok()) return text.status();
  const std::string name = f.job.empty() ? "the job of " + f.db : f.job == "-" ? "stdin" : f.job;
  StatusOr<JobFile> file = ParseJobFile(*text, name);
  if (!file.ok()) return Bad("--job: " + file.status().message());
  return file;
}

// Re-runs the job, recording every frame the evaluation reports.
EvaluationResult Resimulate(const PreparedJob& job, std::vector<Frame>& frames) {
  return Evaluate(job.input, [&](const Frame& frame) { frames.push_back(frame); });
}

// What the replay found: the page's metadata and the report lines need it.
struct Outcome {
  const JobFile& file;
  const PreparedJob& job;
  const EvaluationResult& result;
  bool same;  // fitness and validity bit for bit as the ledger holds them
};

void PrintJob(std::ostream& out, const JobFile& file) {
  const JobOrigin& o = file.origin;
  const Task task = static_cast<Task>(file.job.task);
  out << "replay: sweep '" << o.sweep << "', experiment " << o.experiment << " (" << o.morphology << ", "
      << TaskName(task) << ", replicate " << o.replicate << "): generation " << o.generation << ", individual "
      << o.index << ", job " << file.job.id << " (first needed in generation " << o.first_generation << "), seed "
      << file.job.seed << "\n";
  const std::optional<ScenarioDraw>& draw = file.job.perturbation;
  if (o.panel != 0) {
    out << "panel " << o.panel << " (seed " << o.panel_seed << "): "
        << (draw ? "held-out scenario " + std::to_string(o.scenario) : std::string("nominal evaluation")) << " on "
        << TaskName(task) << (draw ? ": " + DescribeDraw(*draw) : std::string()) << "\n";
    if (o.earlier_champion) out << "(the panel scored an earlier champion: its genes are replayed)\n";
  } else if (draw) {
    out << "scenario " << o.scenario << " of generation " << o.draw_generation << ": " << DescribeDraw(*draw)
        << "\n";
  }
  out.flush();
}

void PrintFitness(std::ostream& out, const Outcome& o) {
  const JobResult& stored = o.file.stored;
  out << "stored fitness:   " << G17(stored.fitness) << (stored.valid ? "" : " (invalid)") << "\n";
  out << "replayed fitness: " << G17(o.result.fitness)
      << (o.result.valid ? "" : " (invalid: " + o.result.invalid_reason + ")") << "\n";
  if (o.same) out << "fitness reproduced bit for bit\n";
  out.flush();
}

std::string ReplayTitle(const JobFile& file) {
  const JobOrigin& o = file.origin;
  return "ERCS replay: " + o.sweep + " experiment " + std::to_string(o.experiment) + " (" + o.morphology + ", " +
         std::string(TaskName(static_cast<Task>(file.job.task))) + ") generation " + std::to_string(o.generation) +
         " individual " + std::to_string(o.index) +
         (o.panel != 0 ? ", panel " + std::to_string(o.panel) +
                             (file.job.perturbation ? " scenario " + std::to_string(o.scenario) : std::string(" nominal"))
                       : std::string());
}

nlohmann::ordered_json ReplayMeta(const Outcome& o, const GltfReplay& replay) {
  const JobOrigin& origin = o.file.origin;
  nlohmann::ordered_json meta;
  meta["title"] = replay.title;
  meta["sweep"] = origin.sweep;
  meta["experiment"] = origin.experiment;
  meta["morphology"] = origin.morphology;
  meta["task"] = TaskName(static_cast<Task>(o.file.job.task));
  meta["replicate"] = origin.replicate;
  meta["generation"] = origin.generation;
  meta["index"] = origin.index;
  meta["job"] = o.file.job.id;
  if (origin.panel != 0) {
    meta["panel"] = origin.panel;
    meta["panel_scenario"] = origin.scenario;
  }
  meta["seed"] = std::to_string(o.file.job.seed);
  meta["stored_fitness"] = G17(o.file.stored.fitness);
  meta["replayed_fitness"] = G17(o.result.fitness);
  meta["deterministic"] = o.same;
  meta["valid"] = o.result.valid;
  meta["parts"] = o.job.plan->parts.size();
  meta["frames"] = replay.frames.size();
  meta["duration_s"] = replay.frames.back().t - replay.frames.front().t;
  return meta;
}

// The model, then (with the viewer) the shared script and the page; stops
// at the first file that cannot be written.
Status WriteReplayFiles(const ReplayFlags& f, const OutputPaths& paths, bool with_html, const Outcome& o,
                        const GltfReplay& replay) {
  StatusOr<std::string> model = ExportGltf(replay, paths.format);
  if (!model.ok()) return model.status().WithContext("glTF");
  if (Status s = WriteFile(paths.model, *model); !s.ok()) return s;
  StatusOr<std::string> still = GaitStillSvg(replay);
  if (!still.ok()) return still.status().WithContext("gait still");
  if (Status s = WriteFile(paths.still, *still); !s.ok()) return s;
  if (!with_html) return OkStatus();
  const nlohmann::ordered_json meta = ReplayMeta(o, replay);
  StatusOr<std::string> glb =
      paths.format == GltfFormat::kGlb ? StatusOr<std::string>(*model) : ExportGltf(replay, GltfFormat::kGlb);
  if (!glb.ok()) return glb.status().WithContext("glTF");
  const std::string_view script = ReplayViewerScript();
  std::string shared_url;
  if (!f.viewer_script.empty()) {
    shared_url = RelativeUrl(f.viewer_script, paths.html.parent_path());
    if (Status s = WriteSharedScript(f.viewer_script, script); !s.ok()) return s;
  }
  return WriteFile(paths.html, ViewerPage(ReplayViewerTemplate(), ScriptElement(script, shared_url), meta, *glb));
}

void PrintWritten(std::ostream& out, std::ostream& err, const ReplayFlags& f, const OutputPaths& paths,
                  bool with_html, const Outcome& o, const TaskScene& scene, const GltfReplay& replay) {
  out << "wrote " << paths.model.string() << " (" << o.job.plan->parts.size() << " parts, " << scene.boxes.size()
      << " scene boxes, " << replay.frames.size() << " frames over " << G17(replay.frames.back().t) << " s)";
  if (with_html) out << " and " << paths.html.string();
  if (with_html && !f.viewer_script.empty()) out << " (viewer script " << f.viewer_script << ")";
  out << "; a still (top view) " << paths.still.string() << "\n";
  if (!with_html)
    err << "ercs-worker replay: this build has no HTML viewer (built without npm or with "
           "ERCS_BUILD_VIEWER=OFF); wrote the glTF only\n";
}

// Names both builds, since a differing fitness usually means a different
// ercs or Bullet from the one that ran the sweep.
void ReportNotReproduced(std::ostream& err, const Outcome& o) {
  const JobOrigin& origin = o.file.origin;
  const JobResult& stored = o.file.stored;
  err << "DETERMINISM FAILURE: the replay of job " << o.file.job.id << " (experiment " << origin.experiment
      << ", generation " << origin.generation << ", individual " << origin.index << ") gives fitness "
      << G17(o.result.fitness) << (o.result.valid ? "" : " (invalid)") << ", the ledger holds "
      << G17(stored.fitness) << (stored.valid ? "" : " (invalid)") << ". The sweep was run by ercs "
      << origin.ercs_version << " (git " << origin.git_revision << ", Bullet " << origin.bullet_version
      << "); this is ercs " << ERCS_VERSION << " (git " << GitRevision() << ")\n";
}

int Replay(const ReplayFlags& f, std::ostream& out, std::ostream& err) {
  auto bad = [&](const Status& s) {
    err << "ercs-worker replay: " << s.message() << "\n";
    return kReplayBadInput;
  };
  const OutputPaths paths = ResolveOutputs(f.out);
  const bool with_html = HasHtmlViewer(ReplayViewerTemplate(), ReplayViewerScript());
  if (Status s = CheckFlags(f, paths, with_html); !s.ok()) return bad(s);
  const StatusOr<JobFile> file = LoadJobFile(f);
  if (!file.ok()) return bad(file.status());
  // the job as a worker serving it would take it: the same checks, the same plan
  const StatusOr<PreparedJob> job = PrepareJob(JobToWire(file->job));
  if (!job.ok()) return bad(job.status().WithContext("job " + std::to_string(file->job.id)));

  PrintJob(out, *file);
  std::vector<Frame> frames;
  const EvaluationResult result = Resimulate(*job, frames);
  const bool same = std::bit_cast<uint64_t>(result.fitness) == std::bit_cast<uint64_t>(file->stored.fitness) &&
                    result.valid == file->stored.valid;
  const Outcome outcome{*file, *job, result, same};
  PrintFitness(out, outcome);

  // the files, whether or not the fitness matched: they show what happened
  const ScenarioDraw draw = file->job.perturbation.value_or(ScenarioDraw{});
  const TaskScene scene = SceneForTask(job->input.task, PerturbedSettings(job->input.simulation, draw), draw.terrain);
  GltfReplay replay;
  replay.plan = job->plan.get();
  replay.scene = &scene;
  replay.frames = SubsampleFrames(frames, f.fps);
  replay.title = ReplayTitle(*file);
  int status = kReplayOk;
  if (Status s = WriteReplayFiles(f, paths, with_html, outcome, replay); !s.ok()) {
    status = bad(s);
  } else {
    PrintWritten(out, err, f, paths, with_html, outcome, scene, replay);
  }
  if (!same) {
    ReportNotReproduced(err, outcome);
    if (status == kReplayOk) status = kReplayNotReproduced;
  }
  return status;
}

}  // namespace

int RunReplayCommand(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CLI::App app(
      "Re-simulates a stored individual (by default the experiment's best), checks that it reproduces the "
      "stored fitness bit for bit, and writes an animated glTF plus a self-contained HTML viewer. The job "
      "comes from a job file (--job, written by ercs-query job) or, with --db, from ercs-query job run on "
      "the ledger: the worker never opens a ledger itself.",
      "ercs-worker replay");
  ReplayFlags f;
  auto* job_opt = app.add_option("--job", f.job, "FILE: the job file to replay (ercs-query job; -: stdin)");
  auto* db_opt = app.add_option("--db", f.db, "the sweep's ledger, read (read-only) by ercs-query job")
                     ->excludes(job_opt);
  std::string sweep, task;
  int experiment = -1, generation = -1, index = -1, scenario = -1;
  int64_t panel = 0;
  std::vector<CLI::Option*> selectors = {
      app.add_option("--sweep", sweep, "with --db: sweep name (needed when the ledger holds several)"),
      app.add_option("--experiment", experiment, "with --db: experiment index (ercs-query experiments)"),
      app.add_option("--generation", generation, "with --db: replay the best of this generation"),
      app.add_option("--index", index, "with --generation: replay this individual of it"),
      app.add_option("--scenario", scenario,
                     "with --db: a robust sweep's training scenario N of the individual's generation; with "
                     "--panel, the panel's held-out scenario N (default: its nominal evaluation)"),
      app.add_option("--panel", panel,
                     "with --db: a held-out panel's evaluation of the champion (ercs-query robustness names "
                     "the panel)"),
      app.add_option("--task", task, "with --panel: the task it scored (name or number)")};
  for (CLI::Option* o : selectors) o->excludes(job_opt);
  const std::vector<std::string> selector_names = {"--sweep",    "--experiment", "--generation", "--index",
                                                   "--scenario", "--panel",      "--task"};
  app.add_option("--query-binary", f.query_binary, "with --db: the ercs-query to run (default: the one beside "
                                                   "this binary)")
      ->excludes(job_opt);
  app.add_option("--fps", f.fps, "animation frames per second (0: every control tick)")->capture_default_str();
  app.add_option("--out", f.out, "PATH: writes PATH.gltf and PATH.html (or PATH if it ends in .gltf/.glb)")
      ->required();
  app.add_option("--viewer-script", f.viewer_script,
                 "FILE: the page loads the viewer's script from FILE (written there) instead of carrying "
                 "its own copy; for many pages in one folder");
  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend() - 1);  // CLI11 wants them reversed
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return kReplayOk;
  } catch (const CLI::ParseError& e) {
    err << "ercs-worker replay: " << e.what() << "\n";
    return kReplayBadInput;
  }
  if (!job_opt->count() && !db_opt->count()) {
    err << "ercs-worker replay: which job? --job FILE (ercs-query job writes one) or --db FILE --experiment ID\n";
    return kReplayBadInput;
  }
  if (db_opt->count()) {
    if (!app.count("--experiment")) {
      err << "ercs-worker replay: --db needs --experiment (ercs-query experiments lists them)\n";
      return kReplayBadInput;
    }
    if (app.count("--index") && !app.count("--generation")) {
      err << "ercs-worker replay: --index requires --generation\n";
      return kReplayBadInput;
    }
    if (app.count("--task") && !app.count("--panel")) {
      err << "ercs-worker replay: --task requires --panel\n";
      return kReplayBadInput;
    }
    // the same flags, for ercs-query job
    for (size_t i = 0; i < selectors.size(); ++i) {
      if (selectors[i]->count()) f.query.insert(f.query.end(), {selector_names[i], selectors[i]->as<std::string>()});
    }
  }
  try {
    return Replay(f, out, err);
  } catch (const std::exception& e) {
    err << "ercs-worker replay: internal error: " << e.what() << "\n";
    return kReplayBadInput;
  }
}

}  // namespace ercs
