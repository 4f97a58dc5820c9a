#include "proto/wire_codec.h"

#include <climits>
#include <cmath>
#include <cstddef>
#include <utility>

namespace ercs {

std::string_view BodyName(const wire::Envelope& envelope) {
  switch (envelope.body_case()) {
    case wire::Envelope::kHello: return "hello";
    case wire::Envelope::kReady: return "ready";
    case wire::Envelope::kJob: return "job";
    case wire::Envelope::kResult: return "result";
    case wire::Envelope::kHeartbeat: return "heartbeat";
    case wire::Envelope::kError: return "error";
    case wire::Envelope::kBye: return "bye";
    case wire::Envelope::kTimeout: return "timeout";
    case wire::Envelope::BODY_NOT_SET: break;
  }
  return "none";
}

StatusOr<wire::Envelope> DecodeFrame(std::string_view frame) {
  if (frame.empty()) return Status::InvalidArgument("empty frame (expected one serialized Envelope)");
  if (frame.size() > static_cast<size_t>(INT_MAX)) {
    return Status::InvalidArgument("frame of " + std::to_string(frame.size()) + " bytes is too large");
  }
  wire::Envelope envelope;
  if (!envelope.ParseFromArray(frame.data(), static_cast<int>(frame.size()))) {
    return Status::InvalidArgument("frame of " + std::to_string(frame.size()) +
                         " bytes is not a valid Envelope protobuf");
  }
  if (envelope.protocol_version() == wire::VERSION_UNSPECIFIED) {
    return Status::InvalidArgument("protocol_version missing (expected " +
                         std::to_string(wire::VERSION_CURRENT) + ")");
  }
  if (envelope.protocol_version() != wire::VERSION_CURRENT) {
    return Status::InvalidArgument("protocol_version " + std::to_string(envelope.protocol_version()) +
                         " not supported (expected " + std::to_string(wire::VERSION_CURRENT) + ")");
  }
  if (envelope.body_case() == wire::Envelope::BODY_NOT_SET) {
    return Status::InvalidArgument("Envelope has no body");
  }
  return envelope;
}

StatusOr<wire::Envelope> DecodeMessage(std::span<const std::string_view> frames) {
  if (frames.size() != 1) {
    return Status::InvalidArgument("message has " + std::to_string(frames.size()) +
                         " frames; expected exactly 1");
  }
  return DecodeFrame(frames[0]);
}

std::string EncodeEnvelope(wire::Envelope envelope) {
  envelope.set_protocol_version(wire::VERSION_CURRENT);
  std::string out;
  envelope.SerializeToString(&out);
  return out;
}

std::string EncodeHeartbeat() {
  wire::Envelope e;
  e.mutable_heartbeat();
  return EncodeEnvelope(std::move(e));
}
std::string EncodeBye() {
  wire::Envelope e;
  e.mutable_bye();
  return EncodeEnvelope(std::move(e));
}
std::string EncodeReady(uint32_t credits) {
  wire::Envelope e;
  e.mutable_ready()->set_credits(credits);
  return EncodeEnvelope(std::move(e));
}
std::string EncodeError(uint64_t job_id, uint32_t attempt, std::string_view message) {
  wire::Envelope e;
  wire::Error* error = e.mutable_error();
  error->set_job_id(job_id);
  error->set_attempt(attempt);
  error->set_message(std::string(message));
  return EncodeEnvelope(std::move(e));
}

Status ValidateResult(const wire::Result& result) {
  const auto check = [&](const char* field, double v) -> Status {
    if (std::isfinite(v)) return OkStatus();
    return Status::InvalidArgument("result for job " + std::to_string(result.job_id()) + " attempt " +
                         std::to_string(result.attempt()) + " has non-finite " + field + " (" +
                         std::to_string(v) + ")");
  };
  if (Status s = check("fitness", result.fitness()); !s.ok()) return s;
  if (Status s = check("energy", result.energy()); !s.ok()) return s;
  return check("wall_s", result.wall_s());
}

wire::SimulationSettings ToWire(const SimulationSettings& s) {
  wire::SimulationSettings w;
  w.set_physics_hz(s.physics_hz);
  w.set_solver_iterations(s.solver_iterations);
  w.set_control_hz(s.control_hz);
  w.set_locomotion_seconds(s.locomotion_seconds);
  w.set_rotation_seconds(s.rotation_seconds);
  w.set_box_distance(s.box_distance);
  w.set_alpha(s.alpha);
  w.set_beta(s.beta);
  w.set_ground_friction(s.ground_friction);
  w.set_slippery_friction(s.slippery_friction);
  w.set_spawn_jitter(s.spawn_jitter);
  w.set_scene_version(kSceneVersion);
  w.set_measured_point(static_cast<int32_t>(s.measured_point));
  w.set_rotation_metric(static_cast<int32_t>(s.rotation_metric));
  w.set_weight_mass(s.weight_mass);
  w.set_weight_edge(s.weight_edge);
  w.set_ramp_degrees(s.ramp_degrees);
  w.set_block_scale(s.block_scale);
  w.set_density(s.density);
  w.set_torque_per_force(s.torque_per_force);
  w.set_servo_speed(s.servo_speed);
  if (s.drive != Drive::kServo) {
    w.set_drive(static_cast<int32_t>(s.drive));
    w.set_drive_ratio(s.drive_ratio);
    w.set_spring_damping(s.spring_damping);
    w.set_spring_force_limit(s.spring_force_limit);
  }
  return w;
}
SimulationSettings FromWire(const wire::SimulationSettings& w) {
  SimulationSettings s;
  s.physics_hz = w.physics_hz();
  s.solver_iterations = w.solver_iterations();
  s.control_hz = w.control_hz();
  s.locomotion_seconds = w.locomotion_seconds();
  s.rotation_seconds = w.rotation_seconds();
  s.box_distance = w.box_distance();
  s.alpha = w.alpha();
  s.beta = w.beta();
  s.ground_friction = w.ground_friction();
  s.slippery_friction = w.slippery_friction();
  s.spawn_jitter = w.spawn_jitter();
  s.measured_point = static_cast<MeasuredPoint>(w.measured_point());
  s.rotation_metric = static_cast<RotationMetric>(w.rotation_metric());
  s.weight_mass = w.weight_mass();
  s.weight_edge = w.weight_edge();
  s.ramp_degrees = w.ramp_degrees();
  s.block_scale = w.block_scale();
  s.density = w.density();
  s.torque_per_force = w.torque_per_force();
  s.servo_speed = w.servo_speed();
  s.drive = static_cast<Drive>(w.drive());
  if (s.drive != Drive::kServo) {
    s.drive_ratio = w.drive_ratio();
    s.spring_damping = w.spring_damping();
    s.spring_force_limit = w.spring_force_limit();
  }
  return s;
}
wire::ControllerSettings ToWire(const ControllerSettings& c) {
  wire::ControllerSettings w;
  w.set_raise_amount(c.raise_amount);
  w.set_swing_amount(c.swing_amount);
  w.set_spring(c.spring);
  w.set_max_frequency(c.max_frequency);
  return w;
}
ControllerSettings FromWire(const wire::ControllerSettings& w) {
  ControllerSettings c;
  c.raise_amount = w.raise_amount();
  c.swing_amount = w.swing_amount();
  c.spring = w.spring();
  c.max_frequency = w.max_frequency();
  return c;
}

wire::Perturbation ToWire(const ScenarioDraw& d) {
  wire::Perturbation w;
  w.set_friction_scale(d.friction_scale);
  w.set_mass_scale(d.mass_scale);
  w.set_motor_scale(d.motor_scale);
  w.set_disabled_joint(d.disabled_joint);
  w.set_heading_rad(d.heading_rad);
  w.set_offset_x(d.offset_x);
  w.set_offset_y(d.offset_y);
  for (double x : d.terrain.ramp_delta_degrees) w.add_ramp_delta_degrees(x);
  for (double x : d.terrain.block_dx) w.add_block_dx(x);
  for (double x : d.terrain.block_dy) w.add_block_dy(x);
  for (double x : d.terrain.block_height_scale) w.add_block_height_scale(x);
  w.set_servo_noise_degrees(d.servo_noise_degrees);
  w.set_noise_seed(d.noise_seed);
  return w;
}

StatusOr<ScenarioDraw> FromWire(const wire::Perturbation& w) {
  if (w.ramp_delta_degrees_size() != kRamps || w.block_dx_size() != kRoughBlocks ||
      w.block_dy_size() != kRoughBlocks || w.block_height_scale_size() != kRoughBlocks) {
    return Status::InvalidArgument("perturbation needs " + std::to_string(kRamps) + " ramp and " +
                                   std::to_string(kRoughBlocks) + " block values");
  }
  ScenarioDraw d;
  d.friction_scale = w.friction_scale();
  d.mass_scale = w.mass_scale();
  d.motor_scale = w.motor_scale();
  d.disabled_joint = w.disabled_joint();
  d.heading_rad = w.heading_rad();
  d.offset_x = w.offset_x();
  d.offset_y = w.offset_y();
  for (int i = 0; i < kRamps; ++i) d.terrain.ramp_delta_degrees[i] = w.ramp_delta_degrees(i);
  for (int i = 0; i < kRoughBlocks; ++i) {
    d.terrain.block_dx[i] = w.block_dx(i);
    d.terrain.block_dy[i] = w.block_dy(i);
    d.terrain.block_height_scale[i] = w.block_height_scale(i);
  }
  d.servo_noise_degrees = w.servo_noise_degrees();
  d.noise_seed = w.noise_seed();
  return d;
}

wire::Job JobToWire(const Job& job) {
  wire::Job w;
  w.set_job_id(job.id);
  w.set_attempt(job.attempt);
  w.set_morphology_text(job.morphology_text);
  w.set_task(job.task);
  for (double g : job.genes) w.add_genes(g);
  w.set_seed(job.seed);
  *w.mutable_simulation() = ToWire(job.simulation);
  *w.mutable_controller() = ToWire(job.controller);
  if (!job.fault.empty()) w.set_fault(job.fault);
  if (job.time_limit_s > 0) w.set_time_limit_s(job.time_limit_s);
  if (job.perturbation) *w.mutable_perturbation() = ToWire(*job.perturbation);
  return w;
}

StatusOr<Job> JobFromWire(const wire::Job& w) {
  Job job;
  job.id = w.job_id();
  job.attempt = w.attempt();
  job.morphology_text = w.morphology_text();
  job.task = w.task();
  job.genes.assign(w.genes().begin(), w.genes().end());
  job.seed = w.seed();
  job.simulation = FromWire(w.simulation());
  job.controller = FromWire(w.controller());
  job.fault = w.fault();
  job.time_limit_s = w.time_limit_s();
  if (w.has_perturbation()) {
    StatusOr<ScenarioDraw> draw = FromWire(w.perturbation());
    if (!draw.ok()) return draw.status();
    job.perturbation = *draw;
  }
  return job;
}

JobResult JobResultFromWire(const wire::Result& result) {
  JobResult r;
  r.job_id = result.job_id();
  r.attempt = result.attempt();
  r.fitness = result.fitness();
  r.valid = result.valid();
  r.energy = result.energy();
  r.steps = result.steps();
  r.wall_s = result.wall_s();
  r.host = result.host();
  r.invalid_reason = result.invalid_reason();
  return r;
}

wire::Result JobResultToWire(const JobResult& r) {
  wire::Result w;
  w.set_job_id(r.job_id);
  w.set_attempt(r.attempt);
  w.set_fitness(r.fitness);
  w.set_valid(r.valid);
  w.set_energy(r.energy);
  w.set_steps(r.steps);
  w.set_wall_s(r.wall_s);
  w.set_host(r.host);
  w.set_invalid_reason(r.invalid_reason);
  return w;
}

}  // namespace ercs
