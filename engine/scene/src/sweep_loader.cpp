// Sweep files (servosim/scene/sweep.hpp, docs/sweeps.md), read with the
// scene loader's YAML tree and typed reads: every error names the file, the
// line, the key and what was expected.
#include <algorithm>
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
using detail::YamlEntry;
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
                    {"name", "seed", "scenes", "samples", "params", "initial_pose", "gain", "adaptive_gain",
                     "model_errors", "noise_seeds", "max_iterations"});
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
  // axis, angle_deg and translation of a displacement (the map's other keys the caller's).
  const auto read_displacement = [&](const YamlNode& node, const MapView& m, VariedDisplacement& d) {
    d.mark = node.mark;
    if (const YamlNode* axis = m.find("axis")) {
      if (axis->kind == YamlNode::Kind::Scalar && axis->scalar == "random") {
        d.random_axis = true;
        random = true;
      } else {
        if (axis->kind != YamlNode::Kind::Sequence)
          fail_expected(*axis, m.path_of("axis"), "a direction [x, y, z] or 'random'");
        const Vector3 a = detail::read_vector3_in(*axis, m.path_of("axis"), 1e6, "");
        if (!(a.norm() > 1e-12)) fail(axis->mark, m.path_of("axis"), "expected a non-zero direction, got [0, 0, 0]");
        d.axis = a.normalized();
      }
    }
    if (const YamlNode* angle = m.find("angle_deg"))
      d.angle_deg = read_varied(*angle, m.path_of("angle_deg"), -360.0, 360.0, "deg");
    count(d.angle_deg);
    if (const YamlNode* t = m.find("translation")) {
      const std::string tpath = m.path_of("translation");
      const auto& xyz = detail::read_list(*t, tpath, "a list [x, y, z] of numbers or distributions");
      if (xyz.size() != 3) fail(t->mark, tpath, "expected 3 values [x, y, z], got " + std::to_string(xyz.size()));
      for (int k = 0; k < 3; ++k) {
        d.translation[k] = read_varied(xyz[static_cast<std::size_t>(k)], detail::index_path(tpath, k), -1e3, 1e3, "m");
        count(d.translation[k]);
      }
    }
  };
  if (const YamlNode* n = map.find("params")) {
    // owner.key: {values: [...]} or one scalar, the owner "controller" or a
    // sensor's name (checked against each scene when the sweep is set up).
    if (n->kind != YamlNode::Kind::Map)
      fail_expected(*n, "params", "a map of plugin parameters, e.g. {controller.combination: {values: [current, mean]}}");
    for (const detail::YamlEntry& e : n->entries) {
      const std::string key = "params." + e.key;
      const std::size_t dot = e.key.find('.');
      if (dot == std::string::npos || dot == 0 || dot + 1 == e.key.size() || e.key.find('.', dot + 1) != std::string::npos)
        fail(e.key_mark, key, "expected <owner>.<parameter>, the owner 'controller' or a sensor's name (e.g. "
                              "controller.combination, p.depth), got '" + e.key + "'");
      VariedParam p;
      p.owner = e.key.substr(0, dot);
      p.key = e.key.substr(dot + 1);
      p.mark = e.key_mark;
      for (const VariedParam& q : sw.params)
        if (q.column() == e.key) fail(e.key_mark, key, "given twice");
      if (e.value.kind == YamlNode::Kind::Scalar) {
        p.values.push_back(e.value.scalar);
        p.marks.push_back(e.value.mark);
      } else {
        if (e.value.kind != YamlNode::Kind::Map)
          fail_expected(e.value, key, "a value or {values: [...]}");
        const MapView vm(e.value, key, {"values"});
        const YamlNode& list = vm.require("values");
        const auto& listed = detail::read_list(list, key + ".values", "a list of the parameter's values");
        if (listed.empty()) fail(list.mark, key + ".values", "expected at least one value");
        if (static_cast<long>(listed.size()) > kMaxGridValues)
          fail(list.mark, key + ".values", "expected at most " + std::to_string(kMaxGridValues) + " values");
        for (std::size_t i = 0; i < listed.size(); ++i) {
          const std::string ipath = detail::index_path(key + ".values", i);
          if (listed[i].kind != YamlNode::Kind::Scalar) fail_expected(listed[i], ipath, "a scalar value");
          // The value is written in results.csv's column: no separator in it.
          if (listed[i].scalar.empty() || listed[i].scalar.find_first_of(",\"\n\r") != std::string::npos)
            fail(listed[i].mark, ipath, "expected a value without commas, quotes or line breaks, got '" +
                                           listed[i].scalar + "'");
          for (const std::string& earlier : p.values)
            if (earlier == listed[i].scalar) fail(listed[i].mark, ipath, "'" + earlier + "' is listed twice");
          p.values.push_back(listed[i].scalar);
          p.marks.push_back(listed[i].mark);
        }
      }
      grid_points *= static_cast<double>(p.values.size());
      sw.params.push_back(std::move(p));
    }
  }
  if (const YamlNode* n = map.find("initial_pose")) {
    auto& ip = sw.initial_pose;
    ip.given = true;
    const MapView pose(*n, "initial_pose", {"about", "axis", "angle_deg", "translation"});
    if (const YamlNode* about = pose.find("about")) {
      const std::string a = detail::read_string(*about, "initial_pose.about");
      if (a != "camera" && a != "target") fail_expected(*about, "initial_pose.about", "camera or target");
      ip.about_target = a == "target";
    }
    read_displacement(*n, pose, ip);
  }
  const YamlEntry* constant_gain = map.entry("gain");
  const YamlEntry* adaptive = map.entry("adaptive_gain");
  if (constant_gain != nullptr && adaptive != nullptr)
    fail(adaptive->key_mark, "adaptive_gain", "expected one of 'gain' or 'adaptive_gain', got both");
  if (constant_gain != nullptr) {
    sw.gain = read_varied(constant_gain->value, "gain", 0.0, 1e6, "");
    count(*sw.gain);
  }
  if (adaptive != nullptr) {
    const MapView a(adaptive->value, "adaptive_gain", {"l0", "linf", "slope0"});
    VariedAdaptiveGain g;
    g.mark = adaptive->value.mark;
    g.l0 = read_varied(a.require("l0"), "adaptive_gain.l0", 0.0, 1e6, "");
    g.linf = read_varied(a.require("linf"), "adaptive_gain.linf", 0.0, 1e6, "");
    g.slope0 = read_varied(a.require("slope0"), "adaptive_gain.slope0", 0.0, 1e9, "");
    // lambda(0) = l0 > lambda(inf) = linf, as the scene's adaptive gain (every draw checked when it is drawn).
    const auto largest = [](const Varied& v) {
      return v.grid() ? *std::max_element(v.values.begin(), v.values.end()) : v.high;
    };
    const auto least = [](const Varied& v) {
      return v.grid() ? *std::min_element(v.values.begin(), v.values.end()) : v.low;
    };
    if (!(least(g.l0) > largest(g.linf)))
      fail(adaptive->value.mark, "adaptive_gain",
           "expected every l0 above every linf (the gain falls from l0 at |e| = 0 to linf), got l0 from " +
               detail::format_bound(least(g.l0)) + " and linf up to " + detail::format_bound(largest(g.linf)));
    for (const Varied* v : {&g.l0, &g.linf, &g.slope0}) count(*v);
    sw.adaptive_gain = g;
  }
  if (const YamlNode* n = map.find("model_errors")) {
    const MapView errors(*n, "model_errors",
                         {"focal_scale", "principal_offset_px", "hand_eye", "link_length_scale", "joint_offset_deg"});
    if (const YamlNode* f = errors.find("focal_scale")) {
      sw.focal_scale = read_varied(*f, "model_errors.focal_scale", 1e-3, 1e3, "");
      count(*sw.focal_scale);
    }
    if (const YamlNode* c = errors.find("principal_offset_px")) {
      sw.principal_offset_px = read_varied(*c, "model_errors.principal_offset_px", -1e5, 1e5, "px");
      count(*sw.principal_offset_px);
    }
    if (const YamlNode* h = errors.find("hand_eye")) {
      const MapView he(*h, "model_errors.hand_eye", {"axis", "angle_deg", "translation"});
      VariedDisplacement d;
      read_displacement(*h, he, d);
      sw.hand_eye = d;
    }
    if (const YamlNode* l = errors.find("link_length_scale")) {
      sw.link_length_scale = read_varied(*l, "model_errors.link_length_scale", 1e-3, 1e3, "");
      count(*sw.link_length_scale);
    }
    if (const YamlNode* j = errors.find("joint_offset_deg")) {
      sw.joint_offset_deg = read_varied(*j, "model_errors.joint_offset_deg", -360.0, 360.0, "deg");
      count(*sw.joint_offset_deg);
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
