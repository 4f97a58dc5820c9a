// Perturbation draws: one random stream per perturbation, keyed by the
// scenario's identity, so that every draw is reproducible on its own.
#include "common/perturbation.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "common/check.h"
#include "common/rng.h"

namespace ercs {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Salts of the two draw families ("TRAIN", "PANEL"): distinct, so no panel
// draw is a training draw.
constexpr uint64_t kTrainingSalt = 0x545241494eULL;
constexpr uint64_t kPanelSalt = 0x50414e454cULL;

// The streams, one per perturbation (their numbers never change meaning).
enum Stream : uint64_t {
  kFriction = 1,
  kMass = 2,
  kMotor = 3,
  kMotorFailure = 4,
  kHeading = 5,
  kOffset = 6,
  kRamps = 7,
  kBlocks = 8,
  kServoNoise = 9,
};

// `base` identifies the scenario; each stream gets its own generator.
ScenarioDraw Draw(const PerturbationSettings& p, uint64_t base) {
  auto rng = [base](Stream s) { return Rng(MixSeed({base, static_cast<uint64_t>(s)})); };
  auto symmetric = [&](Stream s, double range) { return range > 0 ? rng(s).Uniform(-range, range) : 0.0; };
  ScenarioDraw d;
  d.friction_scale = 1 + symmetric(kFriction, p.friction);
  d.mass_scale = 1 + symmetric(kMass, p.mass);
  d.motor_scale = 1 + symmetric(kMotor, p.motor);
  if (p.motor_failure > 0) {
    Rng r = rng(kMotorFailure);
    const double u = r.Uniform();
    const double which = r.Uniform();
    if (u < p.motor_failure) d.disabled_joint = which;
  }
  d.heading_rad = symmetric(kHeading, p.heading_degrees) * kPi / 180;
  if (p.offset > 0) {
    Rng r = rng(kOffset);
    const double radius = r.Uniform(0, p.offset);
    const double angle = r.Uniform(-kPi, kPi);
    d.offset_x = radius * std::cos(angle);
    d.offset_y = radius * std::sin(angle);
  }
  if (p.ramp_degrees > 0) {
    Rng r = rng(kRamps);
    for (double& x : d.terrain.ramp_delta_degrees) x = r.Uniform(-p.ramp_degrees, p.ramp_degrees);
  }
  if (p.block_shift > 0 || p.block_height > 0) {
    Rng r = rng(kBlocks);
    for (int i = 0; i < kRoughBlocks; ++i) {
      // three numbers per block whatever is switched on, so that one range
      // does not move the other's values
      const double dx = r.Uniform(-1, 1), dy = r.Uniform(-1, 1), h = r.Uniform(-1, 1);
      d.terrain.block_dx[i] = p.block_shift * dx;
      d.terrain.block_dy[i] = p.block_shift * dy;
      d.terrain.block_height_scale[i] = 1 + p.block_height * h;
    }
  }
  if (p.servo_noise_degrees > 0) {
    d.servo_noise_degrees = p.servo_noise_degrees;
    d.noise_seed = rng(kServoNoise).Next();
  }
  return d;
}

std::string Number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

template <size_t N>
std::string Array(const std::array<double, N>& a) {
  std::string s = "[";
  for (size_t i = 0; i < N; ++i) s += (i ? "," : "") + Number(a[i]);
  return s + "]";
}

}  // namespace

bool PerturbationSettings::any() const {
  return friction > 0 || mass > 0 || motor > 0 || motor_failure > 0 || heading_degrees > 0 || offset > 0 ||
         ramp_degrees > 0 || block_shift > 0 || block_height > 0 || servo_noise_degrees > 0;
}

bool ScenarioDraw::nominal() const { return *this == ScenarioDraw{}; }

ScenarioDraw DrawTrainingScenario(const PerturbationSettings& settings, uint64_t sweep_seed,
                                  uint64_t experiment_key, int generation, int scenario) {
  ERCS_CHECK(generation >= 0 && scenario >= 0);
  return Draw(settings, MixSeed({sweep_seed, experiment_key, static_cast<uint64_t>(generation),
                                 static_cast<uint64_t>(scenario), kTrainingSalt}));
}

ScenarioDraw DrawPanelScenario(const PerturbationSettings& settings, uint64_t panel_seed, Task task, int scenario) {
  ERCS_CHECK(scenario >= 0);
  return Draw(settings, MixSeed({panel_seed, static_cast<uint64_t>(task), static_cast<uint64_t>(scenario), kPanelSalt}));
}

SimulationSettings PerturbedSettings(const SimulationSettings& settings, const ScenarioDraw& draw) {
  SimulationSettings s = settings;
  s.ground_friction *= draw.friction_scale;
  s.slippery_friction *= draw.friction_scale;
  s.density *= draw.mass_scale;
  s.torque_per_force *= draw.motor_scale;
  s.drive_ratio *= draw.motor_scale;  // the spring's stiffness (a servo job carries no ratio)
  return s;
}

SimulationSettings BoundingSettings(const SimulationSettings& settings, const ScenarioDraw& draw) {
  SimulationSettings s = PerturbedSettings(settings, draw);
  double steepest = 0;
  for (double delta : draw.terrain.ramp_delta_degrees) steepest = std::max(steepest, delta);
  s.ramp_degrees = std::clamp(settings.ramp_degrees + steepest, 0.0, 30.0);
  return s;
}

int DisabledJoint(const ScenarioDraw& draw, int num_joints) {
  if (!(draw.disabled_joint >= 0) || num_joints <= 0) return -1;
  return std::min(num_joints - 1, static_cast<int>(std::floor(draw.disabled_joint * num_joints)));
}

std::string DescribeDraw(const ScenarioDraw& d) {
  std::string s = "{\"nominal\":" + std::string(d.nominal() ? "true" : "false");
  s += ",\"friction_scale\":" + Number(d.friction_scale);
  s += ",\"mass_scale\":" + Number(d.mass_scale);
  s += ",\"motor_scale\":" + Number(d.motor_scale);
  s += ",\"disabled_joint_u\":" + Number(d.disabled_joint);
  s += ",\"heading_degrees\":" + Number(d.heading_rad * 180 / kPi);
  s += ",\"offset_m\":[" + Number(d.offset_x) + "," + Number(d.offset_y) + "]";
  s += ",\"ramp_delta_degrees\":" + Array(d.terrain.ramp_delta_degrees);
  s += ",\"block_dx\":" + Array(d.terrain.block_dx);
  s += ",\"block_dy\":" + Array(d.terrain.block_dy);
  s += ",\"block_height_scale\":" + Array(d.terrain.block_height_scale);
  s += ",\"servo_noise_degrees\":" + Number(d.servo_noise_degrees);
  s += ",\"noise_seed\":" + std::to_string(d.noise_seed) + "}";
  return s;
}

StatusOr<Aggregate> ParseAggregate(const std::string& text) {
  Aggregate a;
  if (text == "mean") return a;
  if (text == "median") {
    a.kind = Aggregate::Kind::kMedian;
    return a;
  }
  if (text == "min") {
    a.kind = Aggregate::Kind::kMin;
    return a;
  }
  if (text.rfind("cvar:", 0) == 0) {
    const std::string number = text.substr(5);
    double alpha = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), alpha);
    if (ec == std::errc() && end == number.data() + number.size() && alpha > 0 && alpha <= 1) {
      a.kind = Aggregate::Kind::kCvar;
      a.alpha = alpha;
      return a;
    }
  }
  return Status::InvalidArgument("unknown aggregate \"" + text +
                                 "\" (expected \"mean\", \"median\", \"min\" or \"cvar:ALPHA\" with ALPHA in (0, 1])");
}

std::string AggregateName(const Aggregate& a) {
  switch (a.kind) {
    case Aggregate::Kind::kMean:
      return "mean";
    case Aggregate::Kind::kMedian:
      return "median";
    case Aggregate::Kind::kMin:
      return "min";
    case Aggregate::Kind::kCvar:
      return "cvar:" + Number(a.alpha);
  }
  return "mean";
}

double AggregateFitness(const Aggregate& a, std::vector<double> values) {
  ERCS_CHECK(!values.empty());
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  auto mean_of_first = [&](size_t k) {
    double sum = 0;  // in sorted order: the same bits whatever order the results came in
    for (size_t i = 0; i < k; ++i) sum += values[i];
    return sum / static_cast<double>(k);
  };
  switch (a.kind) {
    case Aggregate::Kind::kMean:
      return mean_of_first(n);
    case Aggregate::Kind::kMedian:
      return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
    case Aggregate::Kind::kMin:
      return values.front();
    case Aggregate::Kind::kCvar: {
      const size_t k = std::clamp<size_t>(static_cast<size_t>(std::ceil(a.alpha * static_cast<double>(n) - 1e-9)), 1, n);
      return mean_of_first(k);
    }
  }
  return mean_of_first(n);
}

namespace {

std::string Exact(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The fields in canonical order.
const std::vector<std::pair<const char*, double PerturbationSettings::*>>& CanonicalFields() {
  static const std::vector<std::pair<const char*, double PerturbationSettings::*>> fields = {
      {"friction", &PerturbationSettings::friction},
      {"mass", &PerturbationSettings::mass},
      {"motor", &PerturbationSettings::motor},
      {"motor_failure", &PerturbationSettings::motor_failure},
      {"heading_degrees", &PerturbationSettings::heading_degrees},
      {"offset", &PerturbationSettings::offset},
      {"ramp_degrees", &PerturbationSettings::ramp_degrees},
      {"block_shift", &PerturbationSettings::block_shift},
      {"block_height", &PerturbationSettings::block_height},
      {"servo_noise_degrees", &PerturbationSettings::servo_noise_degrees}};
  return fields;
}

}  // namespace

std::string CanonicalPerturbation(const PerturbationSettings& p) {
  std::string out;
  for (const auto& [name, field] : CanonicalFields()) out += (out.empty() ? "" : ",") + std::string(name) + "=" + Exact(p.*field);
  return out;
}

StatusOr<PerturbationSettings> ParseCanonicalPerturbation(std::string_view text) {
  PerturbationSettings p;
  const auto& fields = CanonicalFields();
  size_t at = 0;
  for (size_t i = 0; i < fields.size(); ++i) {
    const size_t end = std::min(text.find(',', at), text.size());
    const std::string_view item = text.substr(at, end - at);
    const std::string key = std::string(fields[i].first) + "=";
    double v = 0;
    const char* first = item.data() + std::min(key.size(), item.size());
    const auto [ptr, ec] = std::from_chars(first, item.data() + item.size(), v);
    if (item.substr(0, key.size()) != key || ec != std::errc() || ptr != item.data() + item.size()) {
      return Status::InvalidArgument("perturbation ranges '" + std::string(text) + "': item " + std::to_string(i + 1) +
                                     " is '" + std::string(item) + "', expected " + key + "NUMBER");
    }
    p.*fields[i].second = v;
    at = end + 1;
  }
  if (at < text.size()) {
    return Status::InvalidArgument("perturbation ranges '" + std::string(text) + "': unexpected '" +
                                   std::string(text.substr(at)) + "' after the last field");
  }
  return p;
}

ScenarioSummary SummarizeScenarios(std::vector<double> values) {
  ScenarioSummary out;
  out.scenarios = static_cast<int>(values.size());
  if (values.empty()) return out;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  auto mean_of = [&](size_t from, size_t to) {
    double sum = 0;
    for (size_t i = from; i < to; ++i) sum += values[i];
    return sum / static_cast<double>(to - from);
  };
  out.mean = mean_of(0, n);
  out.worst = values.front();
  const size_t cut = n / 4;
  out.iqm = mean_of(cut, n - cut);
  out.cvar10 = mean_of(0, std::max<size_t>(1, static_cast<size_t>(std::ceil(0.1 * static_cast<double>(n) - 1e-9))));
  Rng rng(MixSeed({0x626f6f74ULL /* "boot" */, n}));
  std::vector<double> means(kBootstrapResamples);
  for (double& m : means) {
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += values[static_cast<size_t>(rng.UniformInt(static_cast<int>(n)))];
    m = sum / static_cast<double>(n);
  }
  std::sort(means.begin(), means.end());
  out.ci_low = means[static_cast<size_t>(0.025 * (kBootstrapResamples - 1))];
  out.ci_high = means[static_cast<size_t>(std::ceil(0.975 * (kBootstrapResamples - 1)))];
  return out;
}

}  // namespace ercs
