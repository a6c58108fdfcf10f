#include "analyze_command.hpp"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <stdexcept>

#include "servosim/host/analysis.hpp"
#include "servosim/host/model.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/output/file_io.hpp"
#include "servosim/scene/scene_loader.hpp"

namespace servosim::cli {

namespace {

constexpr int kBadInput = 2;
constexpr int kOutputFailed = 4;

// "x,y,z": three finite numbers, or nullopt.
std::optional<Vector3> parse_point(const std::string& text) {
  Vector3 p;
  std::size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = text.find(',', start);
    if ((i < 2) != (end != std::string::npos)) return std::nullopt;
    const std::string part = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (part.empty()) return std::nullopt;
    char* stop = nullptr;
    p(i) = std::strtod(part.c_str(), &stop);
    if (stop == part.c_str() || *stop != '\0' || !std::isfinite(p(i))) return std::nullopt;
    start = end + 1;
  }
  return p;
}

}  // namespace

CLI::App* add_analyze_command(CLI::App& app, AnalyzeOptions& opt) {
  CLI::App* cmd = app.add_subcommand(
      "analyze", "The task at the initial and the desired configuration: L, its kernel and virtual link, stability");
  cmd->add_option("scene", opt.scene, "Scene file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("-P,--plugin-path", opt.plugin_path, "Extra plugin directory (searched first)");
  cmd->add_option("--at", opt.at,
                  "x,y,z: the point where the kernel's twists are expressed, in m, in the body frame of the "
                  "scene's first target (the control frame if it has none); default 0,0,0")
      ->check([](const std::string& text) {
        return parse_point(text) ? std::string()
                                 : "expected x,y,z: three numbers in metres separated by commas (e.g. --at "
                                   "0,0,0.1), got '" + text + "'";
      });
  cmd->add_option("--along", opt.along, "A run's log.csv: also analyse every logged iteration's pose")
      ->check(CLI::ExistingFile);
  cmd->add_option("--json", opt.json, "Also write the whole analysis as JSON to this file");
  cmd->footer("The printout and the JSON keys: docs/analyze.md.");
  return cmd;
}

int analyze_command(const AnalyzeOptions& opt) {
  const scene::Scene scene = scene::load_scene(opt.scene);
  host::Simulation sim(host::make_model(scene, opt.plugin_path));
  host::AnalysisReport report;
  try {
    const std::vector<host::AnalysisPose> along =
        opt.along.empty() ? std::vector<host::AnalysisPose>{} : host::poses_from_log(opt.along, sim);
    report = host::analyze(sim, opt.at.empty() ? std::nullopt : parse_point(opt.at), along);
  } catch (const host::AnalysisError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  }
  std::cout << opt.scene << ": " << host::format_analysis(report);
  if (!opt.json.empty()) {
    try {
      output::write_file_atomically(opt.json, host::analysis_json(report));
    } catch (const std::runtime_error& e) {  // "cannot write '<path>': <the system's reason>"
      std::cerr << "error: --json: " << e.what() << "\n";
      return kOutputFailed;
    }
    std::cout << "wrote " << opt.json << "\n";
  }
  return 0;
}

}  // namespace servosim::cli
