#include "worker/gltf_export.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <sstream>

// The one translation unit with tinygltf's implementation (Debian's
// libtinygltf-dev is header-only for us). No images: no stb, no image I/O.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>

namespace ercs {
namespace {

constexpr double kSqrtHalf = 0.70710678118654752440;

struct Rgb {
  double r, g, b;
};

// Materials, in the order AddMaterials creates them.
enum Material : int { kGround, kGroundSlippery, kHead, kProbe, kWall, kRamp, kBlock, kWeight, kFirstSpine };
constexpr std::array<Rgb, 6> kSpineColours = {{{0.18, 0.45, 0.80},
                                               {0.20, 0.62, 0.35},
                                               {0.55, 0.35, 0.75},
                                               {0.10, 0.60, 0.65},
                                               {0.75, 0.55, 0.15},
                                               {0.70, 0.30, 0.45}}};

// Appends raw data to buffer 0 and returns a bufferView over it (4-byte aligned).
int AddView(tinygltf::Model& model, const void* data, size_t bytes, int target) {
  std::vector<unsigned char>& buf = model.buffers[0].data;
  while (buf.size() % 4 != 0) buf.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.size();
  view.byteLength = bytes;
  view.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  model.bufferViews.push_back(std::move(view));
  return static_cast<int>(model.bufferViews.size()) - 1;
}

// A float accessor of `count` elements of `components` floats each.
int AddFloats(tinygltf::Model& model, const std::vector<float>& values, int components, int type, int target,
              bool with_bounds) {
  tinygltf::Accessor a;
  a.bufferView = AddView(model, values.data(), values.size() * sizeof(float), target);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  a.count = values.size() / components;
  if (with_bounds) {
    a.minValues.assign(components, INFINITY);
    a.maxValues.assign(components, -INFINITY);
    for (size_t i = 0; i < values.size(); ++i) {
      const size_t c = i % components;
      a.minValues[c] = std::min<double>(a.minValues[c], values[i]);
      a.maxValues[c] = std::max<double>(a.maxValues[c], values[i]);
    }
  }
  model.accessors.push_back(std::move(a));
  return static_cast<int>(model.accessors.size()) - 1;
}

// A box mesh with the given half extents: 4 vertices per face (flat normals).
int AddBoxMesh(tinygltf::Model& model, const Eigen::Vector3d& half, int material, const std::string& name) {
  std::vector<float> positions, normals;
  std::vector<uint16_t> indices;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {1, -1}) {
      // face perpendicular to `axis`; u, v span it counter-clockwise seen from outside
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const auto base = static_cast<uint16_t>(positions.size() / 3);
      const std::array<std::array<int, 2>, 4> corners = {{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
      for (const auto& [cu, cv] : corners) {
        Eigen::Vector3d p;
        p[axis] = sign * half[axis];
        p[u] = cu * half[u] * sign;  // mirrored on the negative face keeps the winding outward
        p[v] = cv * half[v];
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[axis] = sign;
        for (int k = 0; k < 3; ++k) {
          positions.push_back(static_cast<float>(p[k]));
          normals.push_back(static_cast<float>(n[k]));
        }
      }
      for (int k : {0, 1, 2, 0, 2, 3}) indices.push_back(static_cast<uint16_t>(base + k));
    }
  }
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] =
      AddFloats(model, positions, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  prim.attributes["NORMAL"] =
      AddFloats(model, normals, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  tinygltf::Accessor idx;
  idx.bufferView =
      AddView(model, indices.data(), indices.size() * sizeof(uint16_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  idx.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  idx.type = TINYGLTF_TYPE_SCALAR;
  idx.count = indices.size();
  model.accessors.push_back(std::move(idx));
  prim.indices = static_cast<int>(model.accessors.size()) - 1;
  prim.material = material;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(std::move(prim));
  model.meshes.push_back(std::move(mesh));
  return static_cast<int>(model.meshes.size()) - 1;
}

void AddMaterial(tinygltf::Model& model, const std::string& name, Rgb c, double roughness) {
  tinygltf::Material m;
  m.name = name;
  m.pbrMetallicRoughness.baseColorFactor = {c.r, c.g, c.b, 1.0};
  m.pbrMetallicRoughness.metallicFactor = 0.0;
  m.pbrMetallicRoughness.roughnessFactor = roughness;
  model.materials.push_back(std::move(m));
}

void AddMaterials(tinygltf::Model& model) {
  AddMaterial(model, "ground", {0.62, 0.66, 0.58}, 1.0);
  AddMaterial(model, "ground (slippery)", {0.70, 0.82, 0.92}, 0.3);
  AddMaterial(model, "head", {0.85, 0.30, 0.15}, 0.6);
  AddMaterial(model, "probe", {0.95, 0.78, 0.10}, 0.7);
  AddMaterial(model, "wall", {0.55, 0.58, 0.64}, 0.9);
  AddMaterial(model, "ramp", {0.60, 0.52, 0.42}, 0.9);
  AddMaterial(model, "block", {0.50, 0.38, 0.28}, 0.9);
  AddMaterial(model, "weight", {0.25, 0.25, 0.28}, 0.5);
  for (size_t i = 0; i < kSpineColours.size(); ++i)
    AddMaterial(model, "spine " + std::to_string(i), kSpineColours[i], 0.6);
}

tinygltf::Value Extras(const std::string& kind, int index) {
  tinygltf::Value::Object o;
  o["kind"] = tinygltf::Value(kind);
  if (index >= 0) o["index"] = tinygltf::Value(index);
  return tinygltf::Value(std::move(o));
}

// What a scene box is, from SceneForTask's layout: probes are flagged, the
// four pen walls follow them, then the task's ramps or rough blocks.
std::string BoxKind(const TaskScene& scene, size_t i) {
  if (scene.boxes[i].probe) return "probe";
  size_t probes = 0;
  for (const SceneBox& b : scene.boxes) probes += b.probe ? 1 : 0;
  if (i < probes + 4) return "wall";
  if (scene.task == Task::kUnlevel) return "ramp";
  if (scene.task == Task::kRough) return "block";
  return "wall";
}

int KindMaterial(const std::string& kind) {
  if (kind == "probe") return kProbe;
  if (kind == "ramp") return kRamp;
  if (kind == "block") return kBlock;
  return kWall;
}

// Spine of each part (the spine of the joint that attaches it; the head: -1).
std::vector<int> PartSpines(const BodyPlan& plan) {
  std::vector<int> spine(plan.parts.size(), -1);
  for (const Joint& j : plan.joints) {
    if (j.child >= 0 && j.child < static_cast<int>(spine.size())) spine[j.child] = j.spine;
  }
  return spine;
}

// Quaternions as glTF wants them (x, y, z, w), each on the same hemisphere as
// the previous one so that LINEAR interpolation takes the short way.
void AppendRotation(std::vector<float>& out, const Eigen::Quaterniond& q_in, Eigen::Quaterniond& previous) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.dot(previous) < 0) q.coeffs() = -q.coeffs();
  previous = q;
  for (double c : {q.x(), q.y(), q.z(), q.w()}) out.push_back(static_cast<float>(c));
}

Status CheckReplay(const GltfReplay& r) {
  if (r.plan == nullptr || r.scene == nullptr) return Status::InvalidArgument("glTF export: no body plan or scene");
  if (r.plan->parts.empty()) return Status::InvalidArgument("glTF export: the body plan has no parts");
  if (r.frames.empty()) return Status::InvalidArgument("glTF export: no frames");
  const size_t parts = r.plan->parts.size();
  for (size_t f = 0; f < r.frames.size(); ++f) {
    const Frame& frame = r.frames[f];
    if (frame.positions.size() != parts || frame.rotations.size() != parts)
      return Status::InvalidArgument("glTF export: frame " + std::to_string(f) + " has " +
                           std::to_string(frame.positions.size()) + " poses, the plan " +
                           std::to_string(parts) + " parts");
    if (r.scene->weighted && !frame.weight_position)
      return Status::InvalidArgument("glTF export: frame " + std::to_string(f) + " has no weight pose");
    if (!std::isfinite(frame.t) || (f > 0 && !(frame.t > r.frames[f - 1].t)))
      return Status::InvalidArgument("glTF export: frame times are not strictly increasing at frame " +
                           std::to_string(f));
    for (size_t p = 0; p < parts; ++p) {
      if (!frame.positions[p].allFinite() || !frame.rotations[p].coeffs().allFinite())
        return Status::InvalidArgument("glTF export: frame " + std::to_string(f) + " part " + std::to_string(p) +
                             " has a non-finite pose");
    }
  }
  return OkStatus();
}

void AddSampler(tinygltf::Animation& anim, int node, const std::string& path, int input, int output) {
  tinygltf::AnimationSampler s;
  s.input = input;
  s.output = output;
  s.interpolation = "LINEAR";
  anim.samplers.push_back(std::move(s));
  tinygltf::AnimationChannel ch;
  ch.sampler = static_cast<int>(anim.samplers.size()) - 1;
  ch.target_node = node;
  ch.target_path = path;
  anim.channels.push_back(std::move(ch));
}

std::vector<double> Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
std::vector<double> Quat(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond n = q.normalized();
  return {n.x(), n.y(), n.z(), n.w()};
}

// An empty model: the asset header, buffer 0, the materials, and node 0
// that turns ERCS's world (Z up) into glTF's (Y up): -90 degrees about X.
tinygltf::Model NewModel(const std::string& title) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = std::string("ercs-worker replay ") + ERCS_VERSION;
  tinygltf::Value::Object extras;
  extras["title"] = tinygltf::Value(title);
  extras["up"] = tinygltf::Value(std::string("ERCS is Z-up; node 0 turns it Y-up"));
  model.asset.extras = tinygltf::Value(std::move(extras));
  model.buffers.emplace_back();
  AddMaterials(model);

  tinygltf::Node root;
  root.name = "ercs";
  root.rotation = {-kSqrtHalf, 0, 0, kSqrtHalf};
  root.extras = Extras("root", -1);
  model.nodes.push_back(std::move(root));
  return model;
}

// Adds `node` under node 0 and returns its index.
int AddChild(tinygltf::Model& model, tinygltf::Node node) {
  model.nodes.push_back(std::move(node));
  const int id = static_cast<int>(model.nodes.size()) - 1;
  model.nodes[0].children.push_back(id);
  return id;
}

// The ground: a thin slab whose top is z = 0, covering the scene with a margin.
void AddGround(tinygltf::Model& model, const TaskScene& scene) {
  double reach = 10;
  for (const SceneBox& b : scene.boxes) {
    const Eigen::Vector3d r = b.rotation.normalized().toRotationMatrix().cwiseAbs() * b.half_extents;
    reach = std::max({reach, std::abs(b.center.x()) + r.x(), std::abs(b.center.y()) + r.y()});
  }
  reach += 2;
  tinygltf::Node ground;
  ground.name = "ground";
  const bool slippery = scene.task == Task::kSlippery;
  ground.mesh =
      AddBoxMesh(model, Eigen::Vector3d(reach, reach, 0.01), slippery ? kGroundSlippery : kGround, "ground");
  ground.translation = {0, 0, -0.01};
  ground.extras = Extras("ground", -1);
  AddChild(model, std::move(ground));
}

// The body's parts, placed at their first recorded pose; returns their nodes.
std::vector<int> AddParts(tinygltf::Model& model, const BodyPlan& plan, const Frame& first) {
  const std::vector<int> spines = PartSpines(plan);
  std::vector<int> part_nodes;
  for (size_t i = 0; i < plan.parts.size(); ++i) {
    const Part& part = plan.parts[i];
    const double length = (part.end - part.start).norm();
    const int material =
        i == 0 ? kHead
               : kFirstSpine + (spines[i] < 0 ? 0 : spines[i] % static_cast<int>(kSpineColours.size()));
    tinygltf::Node node;
    node.name = "part " + std::to_string(i);
    node.mesh = AddBoxMesh(model, Eigen::Vector3d(0.5 * length, 0.5 * part.thickness, 0.5 * part.thickness),
                           material, node.name);
    node.translation = Vec(first.positions[i]);
    node.rotation = Quat(first.rotations[i]);
    node.extras = Extras("part", static_cast<int>(i));
    part_nodes.push_back(AddChild(model, std::move(node)));
  }
  return part_nodes;
}

// The weight of a weighted task at its first pose; -1 when there is none.
int AddWeight(tinygltf::Model& model, const TaskScene& scene, const Frame& first) {
  if (!scene.weighted) return -1;
  tinygltf::Node node;
  node.name = "weight";
  const double h = 0.5 * scene.weight_edge;
  node.mesh = AddBoxMesh(model, Eigen::Vector3d(h, h, h), kWeight, "weight");
  node.translation = Vec(*first.weight_position);
  node.rotation = Quat(first.weight_rotation);
  node.extras = Extras("weight", -1);
  return AddChild(model, std::move(node));
}

// The scene's static boxes; extras say what each is and its friction.
void AddSceneBoxes(tinygltf::Model& model, const TaskScene& scene) {
  for (size_t i = 0; i < scene.boxes.size(); ++i) {
    const SceneBox& b = scene.boxes[i];
    const std::string kind = BoxKind(scene, i);
    tinygltf::Node node;
    node.name = "box " + std::to_string(i);
    node.mesh = AddBoxMesh(model, b.half_extents, KindMaterial(kind), node.name + " (" + kind + ")");
    node.translation = Vec(b.center);
    node.rotation = Quat(b.rotation);
    tinygltf::Value::Object extras;
    extras["kind"] = tinygltf::Value(kind);
    extras["index"] = tinygltf::Value(static_cast<int>(i));
    extras["friction"] = tinygltf::Value(b.friction);
    node.extras = tinygltf::Value(std::move(extras));
    AddChild(model, std::move(node));
  }
}

// The time accessor all samplers share, from 0. Times strictly increasing
// in double (CheckReplay) may still collapse once they are floats.
StatusOr<int> AddTimes(tinygltf::Model& model, const std::vector<Frame>& frames) {
  std::vector<float> times;
  times.reserve(frames.size());
  const double t0 = frames.front().t;
  for (const Frame& f : frames) times.push_back(static_cast<float>(f.t - t0));
  for (size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1]))
      return Status::InvalidArgument("glTF export: frame times collapse in single precision at frame " +
                           std::to_string(i));
  }
  return AddFloats(model, times, 1, TINYGLTF_TYPE_SCALAR, 0, true);
}

// A translation and a rotation sampler for `node`, read from each frame.
template <typename PositionOf, typename RotationOf>
void Animate(tinygltf::Model& model, tinygltf::Animation& anim, const std::vector<Frame>& frames, int input,
             int node, PositionOf position_of, RotationOf rotation_of) {
  std::vector<float> translation, rotation;
  translation.reserve(3 * frames.size());
  rotation.reserve(4 * frames.size());
  Eigen::Quaterniond previous = Eigen::Quaterniond::Identity();
  for (const Frame& f : frames) {
    const Eigen::Vector3d p = position_of(f);
    for (int k = 0; k < 3; ++k) translation.push_back(static_cast<float>(p[k]));
    AppendRotation(rotation, rotation_of(f), previous);
  }
  AddSampler(anim, node, "translation", input, AddFloats(model, translation, 3, TINYGLTF_TYPE_VEC3, 0, false));
  AddSampler(anim, node, "rotation", input, AddFloats(model, rotation, 4, TINYGLTF_TYPE_VEC4, 0, false));
}

// The replay's one animation: the parts in order, then the weight.
void AddAnimation(tinygltf::Model& model, const std::vector<Frame>& frames, int input,
                  const std::vector<int>& part_nodes, int weight_node) {
  tinygltf::Animation anim;
  anim.name = "replay";
  for (size_t i = 0; i < part_nodes.size(); ++i) {
    Animate(
        model, anim, frames, input, part_nodes[i], [i](const Frame& f) { return f.positions[i]; },
        [i](const Frame& f) { return f.rotations[i]; });
  }
  if (weight_node >= 0) {
    Animate(
        model, anim, frames, input, weight_node, [](const Frame& f) { return *f.weight_position; },
        [](const Frame& f) { return f.weight_rotation; });
  }
  model.animations.push_back(std::move(anim));
}

// Adds the scene that holds node 0 and writes the model out.
StatusOr<std::string> Serialise(tinygltf::Model& model, const std::string& title, GltfFormat format) {
  tinygltf::Scene gscene;
  gscene.name = title;
  gscene.nodes = {0};
  model.scenes.push_back(std::move(gscene));
  model.defaultScene = 0;
  model.buffers[0].name = "replay";

  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  const bool binary = format == GltfFormat::kGlb;
  if (!writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/false, binary))
    return Status::InvalidArgument("glTF export: tinygltf could not serialise the model");
  return out.str();
}

}  // namespace

std::vector<Frame> SubsampleFrames(const std::vector<Frame>& frames, double fps) {
  if (!(fps > 0) || frames.size() <= 2) return frames;
  std::vector<Frame> kept;
  const double period = 1.0 / fps;
  const double t0 = frames.front().t;
  double next = t0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const bool last = i + 1 == frames.size();
    // a small tolerance: tick times are multiples of 1/physics_hz, not of 1/fps
    if (last || frames[i].t >= next - 1e-9) {
      kept.push_back(frames[i]);
      while (next <= frames[i].t + 1e-9) next += period;
    }
  }
  return kept;
}

StatusOr<std::string> ExportGltf(const GltfReplay& replay, GltfFormat format) {
  if (Status s = CheckReplay(replay); !s.ok()) return s;
  const TaskScene& scene = *replay.scene;
  const std::vector<Frame>& frames = replay.frames;

  // the static nodes first: their order fixes the node and buffer indices
  tinygltf::Model model = NewModel(replay.title);
  AddGround(model, scene);
  const std::vector<int> part_nodes = AddParts(model, *replay.plan, frames[0]);
  const int weight_node = AddWeight(model, scene, frames[0]);
  AddSceneBoxes(model, scene);

  StatusOr<int> input = AddTimes(model, frames);
  if (!input.ok()) return input.status();
  AddAnimation(model, frames, *input, part_nodes, weight_node);
  return Serialise(model, replay.title, format);
}

}  // namespace ercs
