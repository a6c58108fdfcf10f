// servosim_plugin_check: loads plugin libraries through the registry and
// exercises one with the test kit's fake host (servosim/testkit.hpp). Used by the
// out-of-tree test; handy by hand too.
//
//   servosim_plugin_check [--dir D]... [--list] [--expect NAME [--param k=v]... [--expect-s a,b,...]]
//
// Without --dir the default search path is used. The fake world: a camera
// "camera" at the world origin (desired: 0.05 m along x), a target "square"
// of 4 points (+-0.1, +-0.1, 0) on body "target" 1 m in front of it.
// Exit code 0 when NAME loads, creates, measures (or computes) and matches
// --expect-s; 1 otherwise.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "servosim/abi_names.hpp"
#include "servosim/loader/param_validation.hpp"
#include "servosim/loader/plugin_error.hpp"
#include "servosim/loader/plugin_instance.hpp"
#include "servosim/loader/plugin_list.hpp"
#include "servosim/loader/plugin_registry.hpp"
#include "servosim/sdk_params.hpp"
#include "servosim/testkit.hpp"

namespace {

using namespace servosim;

int usage() {
  std::cerr << "usage: servosim_plugin_check [--dir D]... [--list] [--expect NAME [--param k=v]... "
               "[--expect-s a,b,...]]\n";
  return 2;
}

void setup_world(testkit::FakeHost& host) {
  host.time = 0.0;
  host.current["camera"] = Pose::Identity();
  Pose desired = Pose::Identity();
  desired.translation() = Vector3(0.05, 0.0, 0.0);
  host.desired["camera"] = desired;
  Pose wMt = Pose::Identity();
  wMt.translation() = Vector3(0.0, 0.0, 1.0);
  host.place("target", wMt);
  host.set_target("square", SERVOSIM_GEOMETRY_POINTS,
                  {Vector3(-0.1, -0.1, 0), Vector3(0.1, -0.1, 0), Vector3(0.1, 0.1, 0), Vector3(-0.1, 0.1, 0)}, 0.0,
                  "target");
  host.set_camera("camera", sdk::CameraModel{800, 800, 320, 240, 640, 480});
}

std::string row(const double* v, int n) {
  std::ostringstream out;
  for (int i = 0; i < n; ++i) out << (i ? " " : "") << v[i];
  return out.str();
}

int check_sensor(const loader::PluginInstance& sensor, const std::vector<double>* expect_s) {
  const int k = sensor.dimension();
  const auto rows = sensor.feature_rows();
  std::cout << "dimension: " << k << "\nfeatures:";
  for (const auto& r : rows) std::cout << " " << r.name;
  std::cout << "\n";
  std::vector<double> s(k), L(6 * k), L_true(6 * k);
  std::vector<uint8_t> valid(k);
  for (int32_t at : {SERVOSIM_AT_CURRENT, SERVOSIM_AT_DESIRED}) {
    servosim_sensor_output out{};
    out.struct_size = sizeof out;
    out.k = k;
    out.s = s.data();
    out.L_hat = L.data();
    out.L_true = L_true.data();
    out.valid = valid.data();
    servosim_measure_request request{};
    request.struct_size = sizeof request;
    request.at = at;
    request.purpose = at == SERVOSIM_AT_DESIRED ? SERVOSIM_FOR_S_STAR : SERVOSIM_FOR_S;
    sensor.check(sensor.measure(request, out), at == SERVOSIM_AT_CURRENT ? "measure(current)" : "measure(desired)");
    std::cout << (at == SERVOSIM_AT_CURRENT ? "s:  " : "s*: ") << row(s.data(), k) << "\n";
    for (int i = 0; i < k; ++i) std::cout << "  L_hat[" << i << "]: " << row(&L[6 * i], 6) << "\n";
    if (at == SERVOSIM_AT_CURRENT && expect_s) {
      if (static_cast<int>(expect_s->size()) != k) {
        std::cerr << "expected " << expect_s->size() << " features, the sensor has " << k << "\n";
        return 1;
      }
      for (int i = 0; i < k; ++i)
        if (std::abs(s[i] - (*expect_s)[i]) > 1e-9) {
          std::cerr << "s[" << i << "] = " << s[i] << ", expected " << (*expect_s)[i] << "\n";
          return 1;
        }
    }
  }
  std::cout << "measure: ok\n";
  return 0;
}

int check_controller(const loader::PluginInstance& controller) {
  const int k = 2;
  const double s[k] = {0.1, -0.2}, s_star[k] = {0, 0}, e[k] = {0.1, -0.2};
  const double L[6 * k] = {-1, 0, 0.1, 0.02, -1.01, -0.2, 0, -1, -0.2, 1.04, -0.02, -0.1};
  const uint8_t valid[k] = {1, 1};
  const double v0[6] = {0, 0, 0, 0, 0, 0};
  servosim_controller_input in{};
  in.struct_size = sizeof in;
  in.k = k;
  in.s = s;
  in.s_star = s_star;
  in.e = e;
  in.L_hat = L;
  in.L_star = L;
  in.valid = valid;
  in.lambda = 0.5;
  in.dt = 0.04;
  in.v_applied = v0;
  double D[6 * k];
  servosim_controller_output out{};
  out.struct_size = sizeof out;
  out.D = D;
  controller.check(controller.compute(in, out), "compute");
  std::cout << "v: " << row(out.v, 6) << "\ncompute: ok\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> dirs;
  std::vector<scene::PluginParam> params;
  std::string expect;
  bool list = false;
  std::vector<double> expect_s;
  bool has_expect_s = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--dir" && has_value) {
      dirs.push_back(argv[++i]);
    } else if (a == "--expect" && has_value) {
      expect = argv[++i];
    } else if (a == "--param" && has_value) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) return usage();
      params.push_back(scene::PluginParam{kv.substr(0, eq), kv.substr(eq + 1), scene::SourceMark{"command line", 0, 0}});
    } else if (a == "--expect-s" && has_value) {
      const auto values = sdk::parse_number_list("[" + std::string(argv[++i]) + "]");
      if (!values) return usage();
      expect_s = *values;
      has_expect_s = true;
    } else if (a == "--list") {
      list = true;
    } else {
      return usage();
    }
  }

  const loader::PluginRegistry registry(dirs.empty() ? loader::PluginRegistry::default_search_path() : dirs);
  if (list || expect.empty()) std::cout << loader::format_plugin_list(registry);
  for (const auto& r : registry.refusals()) std::cerr << "refused: " << r.message() << "\n";
  if (expect.empty()) return 0;

  try {
    const loader::Plugin& plugin = registry.get(expect);
    std::cout << loader::format_plugin(plugin);
    const loader::ParamSet set =
        loader::validate_params(plugin, params, loader::ParamOwner{"check", "plugin '" + expect + "'", {}});
    testkit::FakeHost host;
    setup_world(host);
    const loader::PluginInstance instance(plugin, host.table(), "check", set);
    const int rc = plugin.kind == SERVOSIM_KIND_SENSOR ? check_sensor(instance, has_expect_s ? &expect_s : nullptr)
                                                       : check_controller(instance);
    for (const auto& line : host.logs) std::cout << "log " << line << "\n";
    return rc;
  } catch (const std::exception& e) {
    std::cerr << "servosim_plugin_check: " << e.what() << "\n";
    return 1;
  }
}
