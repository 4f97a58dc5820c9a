#include "proto/job_file.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include "proto/ercs.pb.h"
#include "proto/wire_codec.h"

namespace ercs {
namespace {

// The first syntax error, as "NAME:LINE:COLUMN: message" (1-based).
class FirstError : public google::protobuf::io::ErrorCollector {
 public:
  explicit FirstError(const std::string& name) : name_(name) {}
  void AddError(int line, int column, const std::string& message) override {
    if (!error_.empty()) return;
    error_ = name_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " + message;
  }
  const std::string& error() const { return error_; }

 private:
  const std::string& name_;
  std::string error_;
};

wire::JobOrigin OriginToWire(const JobOrigin& o) {
  wire::JobOrigin w;
  w.set_sweep(o.sweep);
  w.set_experiment(o.experiment);
  w.set_morphology(o.morphology);
  w.set_replicate(o.replicate);
  w.set_generation(o.generation);
  w.set_index(o.index);
  w.set_first_generation(o.first_generation);
  w.set_scenario(o.scenario);
  w.set_draw_generation(o.draw_generation);
  w.set_panel(o.panel);
  w.set_panel_seed(o.panel_seed);
  w.set_earlier_champion(o.earlier_champion);
  w.set_ercs_version(o.ercs_version);
  w.set_git_revision(o.git_revision);
  w.set_bullet_version(o.bullet_version);
  return w;
}

JobOrigin OriginFromWire(const wire::JobOrigin& w) {
  JobOrigin o;
  o.sweep = w.sweep();
  o.experiment = w.experiment();
  o.morphology = w.morphology();
  o.replicate = w.replicate();
  o.generation = w.generation();
  o.index = w.index();
  o.first_generation = w.first_generation();
  o.scenario = w.scenario();
  o.draw_generation = w.draw_generation();
  o.panel = w.panel();
  o.panel_seed = w.panel_seed();
  o.earlier_champion = w.earlier_champion();
  o.ercs_version = w.ercs_version();
  o.git_revision = w.git_revision();
  o.bullet_version = w.bullet_version();
  return o;
}

}  // namespace

std::string FormatJobFile(const JobFile& file) {
  wire::JobFile w;
  w.set_format(kJobFileFormat);
  *w.mutable_job() = JobToWire(file.job);
  *w.mutable_stored() = JobResultToWire(file.stored);
  *w.mutable_origin() = OriginToWire(file.origin);
  // the printer writes each double in the shortest form that parses back to
  // the same bits (protobuf's SimpleDtoa); UTF-8 (a morphology's comments)
  // stays readable
  google::protobuf::TextFormat::Printer printer;
  printer.SetUseUtf8StringEscaping(true);
  std::string body;
  printer.PrintToString(w, &body);
  return "# ERCS job file (proto/ercs.proto, message JobFile): ercs-worker replay --job FILE\n" + body;
}

StatusOr<JobFile> ParseJobFile(std::string_view text, const std::string& name) {
  wire::JobFile w;
  google::protobuf::TextFormat::Parser parser;
  FirstError errors(name);
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(std::string(text), &w)) {
    return Status::InvalidArgument(errors.error().empty() ? name + ": not a job file" : errors.error());
  }
  if (w.format() != kJobFileFormat) {
    return Status::InvalidArgument(name + ": job file format " + std::to_string(w.format()) + ", this build reads " +
                                   std::to_string(kJobFileFormat) + (w.format() == 0 ? " (format missing)" : ""));
  }
  if (!w.has_job() || w.job().morphology_text().empty()) {
    return Status::InvalidArgument(name + ": the job has no morphology_text");
  }
  StatusOr<Job> job = JobFromWire(w.job());
  if (!job.ok()) return Status::InvalidArgument(name + ": " + job.status().message());
  JobFile file;
  file.job = std::move(*job);
  file.stored = JobResultFromWire(w.stored());
  file.origin = OriginFromWire(w.origin());
  return file;
}

}  // namespace ercs
