// Sweep files (servosim/scene/sweep.hpp, docs/sweeps.md), read with the
// scene loader's YAML tree and typed reads: every error names the file, the
// line, the key and what was expected.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>

#include "field_reader.hpp"
#include "scene_file.hpp"
#include "servosim/scene/limits.hpp"
#include "servosim/scene/scene_error.hpp"
#include "servosim/scene/sweep.hpp"
#include "yaml_tree.hpp"

namespace servosim::scene {
namespace {

using detail::fail;
using detail::fail_expected;
using detail::MapView;
using detail::YamlNode;

// The most samples one sweep may have (scenes x grid points x draws).
constexpr double kMaxSweepSamples = 10'000'000;
// The most values of one grid axis.
constexpr long kMaxGridValues = 100'000;

// A number within [low, high], or {uniform: [a, b]}, {grid: [a, b, n]}, {values: [...]}.
Varied read_varied(const YamlNode& node, const std::string& path, double low, double high, const std::string& unit) {
  Varied v;
  v.mark = node.mark;
  if (node.kind != YamlNode::Kind::Map) {
    if (node.kind != YamlNode::Kind::Scalar)
      fail_expected(node, path, "a number or a map {uniform: [a, b]}, {grid: [a, b, n]} or {values: [...]}");
    v.kind = Varied::Kind::Fixed;
    v.low = v.high = detail::read_number_in(node, path, low, high, unit);
    return v;
  }
  const MapView map(node, path, {"uniform", "grid", "values"});
  if (node.entries.size() != 1)
    fail(node.mark, path, "expected exactly one of uniform, grid or values, got " + std::to_string(node.entries.size()) +
                              " keys");
  const detail::YamlEntry& e = node.entries.front();
  const std::string key = map.path_of(e.key);
  const auto& items = detail::read_list(e.value, key, e.key == "values" ? "a list of numbers" : "a list");
  if (e.key == "uniform") {
    if (items.size() != 2) fail(e.value.mark, key, "expected [low, high], got " + std::to_string(items.size()) + " values");
    v.kind = Varied::Kind::Uniform;
    v.low = detail::read_number_in(items[0], detail::index_path(key, 0), low, high, unit);
    v.high = detail::read_number_in(items[1], detail::index_path(key, 1), low, high, unit);
    if (!(v.low <= v.high)) fail(e.value.mark, key, "expected low <= high, got [" + detail::format_bound(v.low) + ", " +
                                                        detail::format_bound(v.high) + "]");
    return v;
  }
  v.kind = Varied::Kind::Grid;
  if (e.key == "grid") {
    if (items.size() != 3)
      fail(e.value.mark, key, "expected [first, last, count], got " + std::to_string(items.size()) + " values");
    const double first = detail::read_number_in(items[0], detail::index_path(key, 0), low, high, unit);
    const double last = detail::read_number_in(items[1], detail::index_path(key, 1), low, high, unit);
    const long n = detail::read_integer(items[2], detail::index_path(key, 2), 1, kMaxGridValues);
    if (n == 1 && first != last)
      fail(items[2].mark, detail::index_path(key, 2), "a grid of 1 value needs first = last (or use a number)");
    for (long i = 0; i < n; ++i) {
      const double x = n == 1 ? first : first + (last - first) * double(i) / double(n - 1);
      char text[32];  // 12 significant digits: 0.9, not 0.8999999999999999
      std::snprintf(text, sizeof text, "%.12g", x);
      v.values.push_back(std::strtod(text, nullptr));
    }
    v.values.back() = last;  // exactly the written end
  } else {
    if (items.empty()) fail(e.value.mark, key, "expected at least one value");
    if (static_cast<long>(items.size()) > kMaxGridValues)
      fail(e.value.mark, key, "expected at most " + std::to_string(kMaxGridValues) + " values");
    for (std::size_t i = 0; i < items.size(); ++i)
      v.values.push_back(detail::read_number_in(items[i], detail::index_path(key, i), low, high, unit));
  }
  v.low = v.values.front();
  v.high = v.values.back();
  return v;
}

Sweep build_sweep(const YamlNode& root, const std::string& file) {
  if (root.kind != YamlNode::Kind::Map) fail_expected(root, "", "a sweep: a map with at least 'scenes'");
  const MapView map(root, "",
                    {"name", "seed", "scenes", "samples", "initial_pose", "gain", "model_errors", "noise_seeds",
                     "max_iterations"});
  Sweep sw;
  sw.file = file;
  sw.name = std::filesystem::path(file).stem().string();
  if (const YamlNode* n = map.find("name")) sw.name = detail::read_name(*n, "name");
  if (const YamlNode* n = map.find("seed"))
    sw.seed = static_cast<std::uint64_t>(detail::read_integer(*n, "seed", 0, std::numeric_limits<long>::max()));

  const YamlNode& scenes = map.require("scenes");
  const auto& items = detail::read_list(scenes, "scenes", "a list of scene files");
  if (items.empty()) fail(scenes.mark, "scenes", "expected at least one scene file");
  for (std::size_t i = 0; i < items.size(); ++i) {
    sw.scenes.push_back(
        detail::read_file_name(items[i], detail::index_path("scenes", i), limits::kMaxSceneFileBytes, "scene file"));
    sw.scene_marks.push_back(items[i].mark);
  }

  bool random = false;
  double grid_points = 1.0;
  const auto count = [&](const Varied& v) {
    random = random || v.random();
    if (v.grid()) grid_points *= static_cast<double>(v.values.size());
  };
  if (const YamlNode* n = map.find("initial_pose")) {
    auto& ip = sw.initial_pose;
    ip.given = true;
    ip.mark = n->mark;
    const MapView pose(*n, "initial_pose", {"about", "axis", "angle_deg", "translation"});
    if (const YamlNode* about = pose.find("about")) {
      const std::string a = detail::read_string(*about, "initial_pose.about");
      if (a != "camera" && a != "target") fail_expected(*about, "initial_pose.about", "camera or target");
      ip.about_target = a == "target";
    }
    if (const YamlNode* axis = pose.find("axis")) {
      if (axis->kind == YamlNode::Kind::Scalar && axis->scalar == "random") {
        ip.random_axis = true;
        random = true;
      } else {
        if (axis->kind != YamlNode::Kind::Sequence)
          fail_expected(*axis, "initial_pose.axis", "a direction [x, y, z] or 'random'");
        const Vector3 a = detail::read_vector3_in(*axis, "initial_pose.axis", 1e6, "");
        if (!(a.norm() > 1e-12)) fail(axis->mark, "initial_pose.axis", "expected a non-zero direction, got [0, 0, 0]");
        ip.axis = a.normalized();
      }
    }
    ip.angle_deg = Varied{};
    if (const YamlNode* angle = pose.find("angle_deg"))
      ip.angle_deg = read_varied(*angle, "initial_pose.angle_deg", -360.0, 360.0, "deg");
    count(ip.angle_deg);
    if (const YamlNode* t = pose.find("translation")) {
      const auto& xyz = detail::read_list(*t, "initial_pose.translation", "a list [x, y, z] of numbers or distributions");
      if (xyz.size() != 3)
        fail(t->mark, "initial_pose.translation", "expected 3 values [x, y, z], got " + std::to_string(xyz.size()));
      for (int k = 0; k < 3; ++k) {
        ip.translation[k] = read_varied(xyz[static_cast<std::size_t>(k)], detail::index_path("initial_pose.translation", k),
                                        -1e3, 1e3, "m");
        count(ip.translation[k]);
      }
    }
  }
  if (const YamlNode* n = map.find("gain")) {
    sw.gain = read_varied(*n, "gain", 0.0, 1e6, "");
    count(*sw.gain);
  }
  if (const YamlNode* n = map.find("model_errors")) {
    const MapView errors(*n, "model_errors", {"focal_scale", "principal_offset_px"});
    if (const YamlNode* f = errors.find("focal_scale")) {
      sw.focal_scale = read_varied(*f, "model_errors.focal_scale", 1e-3, 1e3, "");
      count(*sw.focal_scale);
    }
    if (const YamlNode* c = errors.find("principal_offset_px")) {
      sw.principal_offset_px = read_varied(*c, "model_errors.principal_offset_px", -1e5, 1e5, "px");
      count(*sw.principal_offset_px);
    }
  }
  if (const YamlNode* n = map.find("noise_seeds")) sw.noise_seeds = detail::read_bool(*n, "noise_seeds");
  if (const YamlNode* n = map.find("max_iterations"))
    sw.max_iterations = detail::read_integer(*n, "max_iterations", 1, 1'000'000'000);

  const YamlNode* samples = map.find("samples");
  if (samples != nullptr) {
    sw.samples = detail::read_integer(*samples, "samples", 1, 10'000'000);
    sw.samples_mark = samples->mark;
    if (!random && !sw.noise_seeds && sw.samples > 1)
      fail(samples->mark, "samples",
           "nothing is random (no uniform value, random axis or noise_seeds): " + std::to_string(sw.samples) +
               " draws would be the same run; use 1 or make something vary");
  } else if (random || sw.noise_seeds) {
    fail(root.mark, "samples", "missing: something is random, say how many draws per grid point (samples: N)");
  }
  const double total = static_cast<double>(sw.scenes.size()) * grid_points * static_cast<double>(sw.samples);
  if (total > kMaxSweepSamples)
    fail(root.mark, "", "the sweep has " + detail::format_bound(total) + " samples (scenes x grid points x samples); " +
                            "at most " + detail::format_bound(kMaxSweepSamples));
  return sw;
}

}  // namespace

Sweep load_sweep_from_string(const std::string& yaml, const std::string& virtual_path) {
  const YamlNode root = detail::load_tree(yaml, virtual_path);
  return build_sweep(root, virtual_path);
}

Sweep load_sweep(const std::string& path) {
  const detail::FileRead read = detail::read_regular_file(path, limits::kMaxSceneFileBytes, "a sweep file");
  if (!read.problem.empty()) throw SceneError(SourceMark{path, 0, 0}, "", "cannot read the sweep file: " + read.problem);
  return load_sweep_from_string(read.contents, path);
}

}  // namespace servosim::scene
