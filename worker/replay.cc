#include "worker/replay.h"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "common/build_info.h"
#include "common/body_plan.h"
#include "common/genes.h"
#include "common/job.h"
#include "common/perturbation.h"
#include "common/morphology.h"
#include "common/simulation_limits.h"
#include "common/status.h"
#include "common/sweep_config.h"
#include "common/task.h"
#include "db/ledger.h"
#include "worker/evaluate.h"
#include "worker/gait_still.h"
#include "worker/gltf_export.h"
#include "worker/replay_target.h"

namespace ercs {
namespace {

using replay::BadInput;
using replay::ReplayFlags;
using replay::Target;
using replay::Unwrap;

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

// The flag checks that need no ledger, so that a bad --out fails at once.
void CheckFlags(const ReplayFlags& f, const OutputPaths& paths, bool with_html) {
  for (const std::filesystem::path& p : {paths.model, paths.html}) {
    if (p == paths.html && !with_html) continue;
    if (auto bad = CheckWritable(p)) throw BadInput{"--out: " + *bad};
  }
  if (with_html && !f.viewer_script.empty()) {
    if (auto bad = CheckWritable(f.viewer_script)) throw BadInput{"--viewer-script: " + *bad};
  }
  if (!(f.fps >= 0 && f.fps <= 1000)) throw BadInput{"--fps " + G17(f.fps) + " is outside [0, 1000]"};
}

// The job to re-run, rebuilt from the ledger's records.
struct ReplayJob {
  BodyPlan plan;
  Job sent;  // what the master sent (BuildJob), but id and attempt
  Task task() const { return static_cast<Task>(sent.task); }
  uint64_t seed() const { return sent.seed; }
};

// The job exactly as the master sent it: built by the function both boards
// build theirs with (common/job.h BuildJob; a panel's job names its task).
ReplayJob RebuildJob(const Target& t) {
  const ExperimentRecord& e = t.experiment;
  const int task = t.panel ? t.job.task : e.task;
  if (task < 0 || task >= kNumTasks)
    throw BadInput{"experiment " + std::to_string(e.index) + " has task " + std::to_string(task) +
                   ", not one of 0.." + std::to_string(kNumTasks - 1)};
  const Job sent = BuildJob(t.config, JobSpec{e.morphology_text, static_cast<Task>(task), replay::TargetSeedKey(t),
                                              t.job.generation, t.job.genes, t.draw});
  MorphologyGraph graph = Unwrap(ParseMorphology(sent.morphology_text, "experiment " + std::to_string(e.index) +
                                                                          " morphology (in the ledger)"),
                                 "morphology");
  ReplayJob job{Unwrap(BuildBodyPlan(graph), "morphology '" + e.morphology + "'"), sent};
  if (Status s = ValidateGenes(sent.genes, static_cast<int>(job.plan.spines.size())); !s.ok())
    throw BadInput{"genes of job " + std::to_string(t.job.id) + ": " + s.message()};
  if (Status s = CheckJobSettings(sent.simulation, sent.controller); !s.ok())
    throw BadInput{"settings of sweep '" + t.sweep.name + "': " + s.message()};
  return job;
}

// Re-runs the job, recording every frame the evaluation reports.
EvaluationResult Resimulate(const ReplayJob& job, std::vector<Frame>& frames) {
  EvaluationInput input;
  input.plan = &job.plan;
  input.task = job.task();
  input.genes = job.sent.genes;
  input.seed = job.seed();
  input.simulation = job.sent.simulation;
  input.controller = job.sent.controller;
  input.perturbation = job.sent.perturbation.value_or(ScenarioDraw{});
  return Evaluate(input, [&](const Frame& frame) { frames.push_back(frame); });
}

// What the replay found: the page's metadata and the report lines need it.
struct Outcome {
  const Target& target;
  const ReplayJob& job;
  const EvaluationResult& result;
  bool same;  // fitness and validity bit for bit as the ledger holds them
};

void PrintJob(std::ostream& out, const Target& t, const ReplayJob& job) {
  const ExperimentRecord& e = t.experiment;
  out << "replay: sweep '" << t.sweep.name << "', experiment " << e.index << " (" << e.morphology << ", "
      << TaskName(job.task()) << ", replicate " << e.replicate << "): generation " << t.individual.generation
      << ", individual " << t.individual.index << ", job " << t.job.id << " (first needed in generation "
      << t.job.generation << "), seed " << job.seed() << "\n";
  if (t.panel) {
    out << "panel " << t.panel->id << " (seed " << t.panel->seed << "): "
        << (t.draw ? "held-out scenario " + std::to_string(t.job.scenario) : std::string("nominal evaluation"))
        << " on " << TaskName(job.task()) << (t.draw ? ": " + DescribeDraw(*t.draw) : std::string()) << "\n";
    if (t.job.genes != t.individual.genes) out << "(the panel scored an earlier champion: its genes are replayed)\n";
  } else if (t.draw) {
    out << "scenario " << t.job.scenario << " of generation " << t.job.draw << ": " << DescribeDraw(*t.draw) << "\n";
  }
  out.flush();
}

void PrintFitness(std::ostream& out, const Outcome& o) {
  const EvaluationRecord& stored = o.target.stored;
  out << "stored fitness:   " << G17(stored.fitness) << (stored.valid ? "" : " (invalid)") << "\n";
  out << "replayed fitness: " << G17(o.result.fitness)
      << (o.result.valid ? "" : " (invalid: " + o.result.invalid_reason + ")") << "\n";
  if (o.same) out << "fitness reproduced bit for bit\n";
  out.flush();
}

std::string ReplayTitle(const Target& t, Task task) {
  return "ERCS replay: " + t.sweep.name + " experiment " + std::to_string(t.experiment.index) + " (" +
         t.experiment.morphology + ", " + std::string(TaskName(task)) + ") generation " +
         std::to_string(t.individual.generation) + " individual " + std::to_string(t.individual.index) +
         (t.panel ? ", panel " + std::to_string(t.panel->id) +
                        (t.draw ? " scenario " + std::to_string(t.job.scenario) : std::string(" nominal"))
                  : std::string());
}

nlohmann::ordered_json ReplayMeta(const Outcome& o, const GltfReplay& replay) {
  const Target& t = o.target;
  nlohmann::ordered_json meta;
  meta["title"] = replay.title;
  meta["sweep"] = t.sweep.name;
  meta["experiment"] = t.experiment.index;
  meta["morphology"] = t.experiment.morphology;
  meta["task"] = TaskName(o.job.task());
  meta["replicate"] = t.experiment.replicate;
  meta["generation"] = t.individual.generation;
  meta["index"] = t.individual.index;
  meta["job"] = t.job.id;
  if (t.panel) {
    meta["panel"] = t.panel->id;
    meta["panel_scenario"] = t.job.scenario;
  }
  meta["seed"] = std::to_string(o.job.seed());
  meta["stored_fitness"] = G17(t.stored.fitness);
  meta["replayed_fitness"] = G17(o.result.fitness);
  meta["deterministic"] = o.same;
  meta["valid"] = o.result.valid;
  meta["parts"] = o.job.plan.parts.size();
  meta["frames"] = replay.frames.size();
  meta["duration_s"] = replay.frames.back().t - replay.frames.front().t;
  return meta;
}

// Reports a write failure; the files are then incomplete, as for bad input.
int WriteFailed(std::ostream& err, const Status& s) {
  err << "ercs-worker replay: " << s.message() << "\n";
  return kReplayBadInput;
}

// The model, then (with the viewer) the shared script and the page; stops
// at the first file that cannot be written.
int WriteReplayFiles(const ReplayFlags& f, const OutputPaths& paths, bool with_html, const Outcome& o,
                     const GltfReplay& replay, std::ostream& err) {
  const std::string model = Unwrap(ExportGltf(replay, paths.format), "glTF");
  if (Status s = WriteFile(paths.model, model); !s.ok()) return WriteFailed(err, s);
  if (Status s = WriteFile(paths.still, Unwrap(GaitStillSvg(replay), "gait still")); !s.ok()) {
    return WriteFailed(err, s);
  }
  if (!with_html) return kReplayOk;
  const nlohmann::ordered_json meta = ReplayMeta(o, replay);
  const std::string glb =
      paths.format == GltfFormat::kGlb ? model : Unwrap(ExportGltf(replay, GltfFormat::kGlb), "glTF");
  const std::string_view script = ReplayViewerScript();
  std::string shared_url;
  if (!f.viewer_script.empty()) {
    shared_url = RelativeUrl(f.viewer_script, paths.html.parent_path());
    if (Status s = WriteSharedScript(f.viewer_script, script); !s.ok()) return WriteFailed(err, s);
  }
  const std::string page = ViewerPage(ReplayViewerTemplate(), ScriptElement(script, shared_url), meta, glb);
  if (Status s = WriteFile(paths.html, page); !s.ok()) return WriteFailed(err, s);
  return kReplayOk;
}

void PrintWritten(std::ostream& out, std::ostream& err, const ReplayFlags& f, const OutputPaths& paths,
                  bool with_html, const Outcome& o, const TaskScene& scene, const GltfReplay& replay) {
  out << "wrote " << paths.model.string() << " (" << o.job.plan.parts.size() << " parts, " << scene.boxes.size()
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
  const Target& t = o.target;
  err << "DETERMINISM FAILURE: the replay of job " << t.job.id << " (experiment " << t.experiment.index
      << ", generation " << t.individual.generation << ", individual " << t.individual.index
      << ") gives fitness " << G17(o.result.fitness) << (o.result.valid ? "" : " (invalid)")
      << ", the ledger holds " << G17(t.stored.fitness) << (t.stored.valid ? "" : " (invalid)")
      << ". The sweep was run by ercs " << t.sweep.ercs_version << " (git " << t.sweep.git_revision
      << ", Bullet " << t.sweep.bullet_version << "); this is ercs " << ERCS_VERSION << " (git "
      << GitRevision() << ")\n";
}

int Replay(const ReplayFlags& f, std::ostream& out, std::ostream& err) {
  const OutputPaths paths = ResolveOutputs(f.out);
  const bool with_html = HasHtmlViewer(ReplayViewerTemplate(), ReplayViewerScript());
  CheckFlags(f, paths, with_html);

  std::unique_ptr<Ledger> ledger = Unwrap(Ledger::Open(f.db, OpenMode::kReadOnly), "--db");
  const Target t = LoadTarget(*ledger, f);
  ledger.reset();

  const ReplayJob job = RebuildJob(t);
  PrintJob(out, t, job);
  std::vector<Frame> frames;
  const EvaluationResult result = Resimulate(job, frames);
  const bool same = std::bit_cast<uint64_t>(result.fitness) == std::bit_cast<uint64_t>(t.stored.fitness) &&
                    result.valid == t.stored.valid;
  const Outcome outcome{t, job, result, same};
  PrintFitness(out, outcome);

  // the files, whether or not the fitness matched: they show what happened
  const ScenarioDraw draw = t.draw.value_or(ScenarioDraw{});
  const TaskScene scene = SceneForTask(job.task(), PerturbedSettings(t.config.simulation, draw), draw.terrain);
  GltfReplay replay;
  replay.plan = &job.plan;
  replay.scene = &scene;
  replay.frames = SubsampleFrames(frames, f.fps);
  replay.title = ReplayTitle(t, job.task());
  int status = WriteReplayFiles(f, paths, with_html, outcome, replay, err);
  if (status == kReplayOk) PrintWritten(out, err, f, paths, with_html, outcome, scene, replay);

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
      "stored fitness bit for bit, and writes an animated glTF plus a self-contained HTML viewer.",
      "ercs-worker replay");
  ReplayFlags f;
  int generation = -1, index = -1;
  app.add_option("--db", f.db, "the sweep's SQLite ledger (opened read-only)")->required();
  app.add_option("--sweep", f.sweep, "sweep name (needed when the ledger holds several)");
  app.add_option("--experiment", f.experiment, "experiment index (ercs-query experiments)")->required();
  auto* gen_opt = app.add_option("--generation", generation, "replay the best of this generation");
  app.add_option("--index", index, "with --generation: replay this individual of it")->needs(gen_opt);
  int scenario = -1;
  app.add_option("--scenario", scenario,
                 "a robust sweep's training scenario N of the individual's generation; with --panel, the "
                 "panel's held-out scenario N (default: its nominal evaluation)");
  int64_t panel = 0;
  auto* panel_opt = app.add_option("--panel", panel, "a held-out panel's evaluation of the champion (ercs-query "
                                                      "robustness names the panel)");
  app.add_option("--task", f.task, "with --panel: the task it scored (name or number)")->needs(panel_opt);
  app.add_option("--fps", f.fps, "animation frames per second (0: every control tick)")
      ->capture_default_str();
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
  if (app.count("--generation")) f.generation = generation;
  if (app.count("--index")) f.index = index;
  if (app.count("--scenario")) f.scenario = scenario;
  if (app.count("--panel")) f.panel = panel;
  try {
    return Replay(f, out, err);
  } catch (const BadInput& bad) {
    err << "ercs-worker replay: " << bad.message << "\n";
    return kReplayBadInput;
  } catch (const std::exception& e) {
    err << "ercs-worker replay: internal error: " << e.what() << "\n";
    return kReplayBadInput;
  }
}

}  // namespace ercs
