// servosim: the command line. `servosim --help` lists the commands.
//
// Exit codes (README "Exit codes"): 0 the task converged (or the command
// succeeded), 1 the task did not converge, 2 bad input (scene, plugin,
// parameters, arguments, output directory), 4 run: an output could not be
// written (disk full, I/O error), 130 / 143 run: interrupted by SIGINT /
// SIGTERM, the outputs written; check --jacobian: 1 an interaction matrix is
// wrong, 3 it could not check them all.
#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <iostream>

#include "analyze_command.hpp"
#include "output_dir.hpp"
#include "run_frames.hpp"
#include "run_outputs.hpp"
#include "sweep_command.hpp"
#include "servosim/host/jacobian_check.hpp"
#include "servosim/host/model.hpp"
#include "servosim/host/camera_images.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/loader/plugin_error.hpp"
#include "servosim/loader/plugin_list.hpp"
#include "servosim/output/file_io.hpp"
#include "servosim/render/renderer.hpp"
#include "servosim/scene/scene_error.hpp"
#include "servosim/scene/scene_loader.hpp"
#include "servosim/world/world.hpp"

namespace {

using namespace servosim;

constexpr int kConverged = 0;
constexpr int kNotConverged = 1;
constexpr int kBadInput = 2;
constexpr int kOutputFailed = 4;
// 128 + the signal's number, the shells' and batch schedulers' convention.
constexpr int kInterruptedBase = 128;

// A keep-the-rows row limit for the plots of a long run (log.csv has them all).
constexpr std::size_t kPlotRows = 20000;

// The first SIGINT / SIGTERM asks the run to stop at the next iteration
// boundary; a second one ends the process at once (the outputs are written
// atomically, so none is left half-written).
std::atomic<int> g_interrupt{0};

extern "C" void on_interrupt(int signo) {
  if (g_interrupt.exchange(signo) != 0) {
    ::signal(signo, SIG_DFL);
    ::raise(signo);
  }
}

void catch_interrupts() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  for (int signo : {SIGINT, SIGTERM}) ::sigaction(signo, &action, nullptr);
}

struct Options {
  std::string scene;
  std::string out;
  bool out_given = false;  // --out was given (perhaps empty, which is refused)
  std::vector<std::string> plugin_path;
  bool quiet = false;
  bool no_plots = false;
  bool jacobian = false;  // check --jacobian
  double tolerance = host::JacobianOptions{}.tolerance;
  bool verbose = false;
  std::string frames;         // run --frames: "every:N"
  bool depth_frames = false;  // run --depth-frames
  bool video = false;         // run --video
};

// --frames every:N (or N): a PNG of each camera every N iterations; -1 for
// anything else (refused when the arguments are parsed), 0 when not given.
int frames_every(const std::string& text) {
  if (text.empty()) return 0;
  const std::string digits = text.rfind("every:", 0) == 0 ? text.substr(6) : text;
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  const int n = std::stoi(digits);
  return n >= 1 ? n : -1;
}

// check --jacobian: 0 every check passes, 1 a Jacobian beyond the tolerance,
// 2 bad input, 3 some rows or sensors could not be checked (the rest pass).
constexpr int kJacobianFails = 1;
constexpr int kJacobianIncomplete = 3;

void print_progress(const host::RunResult& r, long max_iterations, double period) {
  const auto n = r.log.rows_offered();
  if (n == 0) return;
  std::fprintf(stderr, "\r  iteration %6zu / %ld   t = %8.2f s   |s - s*| = %.3e  ", n, max_iterations,
               static_cast<double>(n) * period, r.summary.final_error_norm);
  std::fflush(stderr);
}

int run(const Options& opt) {
  scene::Scene scene = scene::load_scene(opt.scene);
  if (opt.no_plots) scene.output.plots = false;
  host::Simulation sim(host::make_model(scene, opt.plugin_path));
  // The directory is checked, locked and cleared before the run starts.
  const cli::OutputDir out(opt.out_given ? opt.out : "out/" + scene.name);
  std::unique_ptr<output::LogStream> stream;
  if (scene.output.log) {
    try {
      stream = std::make_unique<output::LogStream>(out.file("log.csv"), sim.result().log.columns());
    } catch (const std::exception& e) {
      throw cli::OutputError(e.what());
    }
  }
  sim.stream_rows_to(stream.get(), kPlotRows);
  output::FrameOptions frame_options;
  frame_options.every = frames_every(opt.frames);
  frame_options.depth = opt.depth_frames;
  frame_options.video = opt.video;
  frame_options.fps = 1.0 / scene.timing.control_period;
  std::optional<cli::RunFrames> frames;
  try {
    frames.emplace(sim, out.path(), frame_options);
  } catch (const std::runtime_error& e) {  // a stale frame that cannot be removed, or no EGL
    throw cli::OutputError(e.what());
  }
  if (frames->active()) sim.on_iteration([&](std::int64_t it, bool last) { frames->observe(it, last); });
  if (!opt.quiet) std::cout << "servosim: running " << scene.name << " (" << opt.scene << ")\n";
  const bool tty = !opt.quiet && isatty(STDERR_FILENO);
  const auto progress = [&](const host::RunResult& r) {
    print_progress(r, scene.stop.max_iterations, scene.timing.control_period);
  };
  catch_interrupts();
  const host::RunResult& result = sim.run(tty ? progress : std::function<void(const host::RunResult&)>(), &g_interrupt);
  if (tty) std::fprintf(stderr, "\r%80s\r", "");
  cli::WrittenOutputs written = cli::write_run_outputs(sim, out, stream.get());
  for (const std::string& f : frames->finish()) written.written.push_back(f);
  for (const std::string& w : frames->warnings()) written.warnings.push_back(w);
  const output::Summary& s = result.summary;
  if (!opt.quiet) {
    std::cout << (s.converged ? "converged" : "NOT converged (" + s.reason + ")") << " after " << s.iterations
              << " iterations, t = " << s.time_s << " s\n"
              << "  final |s - s*| = " << s.final_error_norm << ", pose error " << s.final_translation_error_m * 1000.0
              << " mm, " << s.final_rotation_error_deg << " deg\n";
    if (!s.message.empty()) std::cout << "  " << s.message << "\n";
    for (const auto& m : result.messages) std::cout << "  plugin: " << m << "\n";
    if (result.dropped_messages > 0)
      std::cout << "  plugin: (" << result.dropped_messages << " more messages not kept)\n";
    std::cout << "wrote:\n";
    for (const auto& w : written.written) std::cout << "  " << w << "\n";
  }
  for (const auto& w : written.warnings) std::cerr << "servosim: warning: " << w << "\n";
  for (const auto& e : written.errors) std::cerr << "error: " << e << "\n";
  if (!written.errors.empty()) return kOutputFailed;
  if (s.reason == output::stop_reason::interrupted && g_interrupt.load() != 0)
    return kInterruptedBase + g_interrupt.load();
  return s.converged ? kConverged : kNotConverged;
}

int check(const Options& opt) {
  const scene::Scene scene = scene::load_scene(opt.scene);
  // Building the simulation resolves every plugin, validates its parameters,
  // creates the instances and measures s*: everything but the run.
  host::Simulation sim(host::make_model(scene, opt.plugin_path));
  if (opt.jacobian) {
    host::JacobianOptions options;
    options.tolerance = opt.tolerance;
    const host::JacobianReport report = host::check_jacobians(sim, options);
    std::cout << opt.scene << ": scene OK; checking the interaction matrices\n"
              << host::format_jacobian_report(report, opt.verbose);
    return report.failed() ? kJacobianFails : report.complete() ? 0 : kJacobianIncomplete;
  }
  std::cout << opt.scene << ": OK (" << scene.sensors.size() << " sensor(s), " << sim.s_star().size()
            << " features, controller " << scene.controller.plugin << ")\n";
  for (const scene::Robot& r : scene.robots)
    std::cout << "  robot " << r.name << ": " << r.urdf_file << ", "
              << (r.actuation == scene::Robot::Actuation::Dynamic ? "dynamic" : "kinematic") << " actuation\n";
  return 0;
}

// preview: every camera's picture at the initial and at the desired
// configuration (the free camera at its desired pose, the robots at their
// q_desired), rendered headless (engine/render), as DIR/preview/<camera>_initial.png
// and <camera>_desired.png, for a scene author to see what the cameras see.
int preview(const Options& opt) {
  const scene::Scene scene = scene::load_scene(opt.scene);
  const auto model = host::make_model(scene, opt.plugin_path);
  const std::string out = opt.out_given ? opt.out : "out/" + scene.name;
  const cli::OutputDir dir(out + "/preview");
  try {
    host::thread_renderer();
  } catch (const render::RenderError& e) {
    throw cli::OutputError(std::string("preview: ") + e.what());
  }
  const world::World world(model->world());
  host::CameraImages images(scene, world);
  std::vector<std::string> written;
  for (const char* at : {"initial", "desired"}) {
    const auto configuration = std::string(at) == "desired" ? host::Configuration::Desired : host::Configuration::Current;
    for (std::size_t c = 0; c < scene.cameras.size(); ++c) {
      const scene::Camera& camera = scene.cameras[c];
      const render::Frame& frame = images.frame(c, configuration);
      const cv::Mat rgb(frame.colour.height, frame.colour.width, CV_8UC3,
                        const_cast<std::uint8_t*>(frame.colour.pixels.data()), frame.colour.stride);  // read only
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      std::vector<unsigned char> png;
      const std::string file = dir.file(camera.name + "_" + at + ".png");
      try {
        if (!cv::imencode(".png", bgr, png)) throw std::runtime_error("cannot encode '" + file + "' as PNG");
        output::write_file_atomically(file, std::string(png.begin(), png.end()));
      } catch (const std::runtime_error& e) {  // our words: the file and the system's reason
        std::cerr << "error: preview: " << e.what() << "\n";
        return kOutputFailed;
      }
      written.push_back(file);
    }
  }
  std::cout << "preview of " << scene.name << " (" << opt.scene << "):\n";
  for (const auto& f : written) std::cout << "  " << f << "\n";
  return 0;
}

int plugins(const Options& opt) {
  std::vector<std::string> first = opt.plugin_path;
  // Every library of the search path, each first loaded in a child process:
  // one that crashes when loaded is listed as refused, not fatal.
  const loader::PluginRegistry registry(loader::PluginRegistry::default_search_path(first), true);
  std::cout << loader::format_plugin_list(registry);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"servosim: a headless simulator for visual and multi-sensor servoing"};
  app.set_version_flag("--version", "servosim 0.1.0");
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 the task converged (or the command succeeded), 1 it did not converge, 2 bad input\n"
      "(scene, plugins, arguments, output directory), 4 an output could not be written, 130 / 143\n"
      "interrupted by SIGINT / SIGTERM (outputs written); check --jacobian: see servosim check --help.\n"
      "Example: servosim run scenes/square_ibvs_mean.yaml --out out/square_ibvs_mean\n"
      "Scene format: docs/scene-format.md; outputs: docs/outputs.md");
  Options opt;

  CLI::App* run_cmd = app.add_subcommand("run", "Run a scene headless; write log.csv, summary.json and plots");
  run_cmd->add_option("scene", opt.scene, "Scene file (YAML)")->required()->check(CLI::ExistingFile);
  CLI::Option* out_option = run_cmd->add_option("-o,--out", opt.out, "Output directory (default: out/<scene name>)");
  run_cmd->add_flag("-q,--quiet", opt.quiet, "Print nothing but errors");
  run_cmd->add_flag("--no-plots", opt.no_plots, "Do not write the PNG plots");
  run_cmd->add_option("-P,--plugin-path", opt.plugin_path, "Extra plugin directory (searched first)");
  CLI::Option* frames_option = run_cmd->add_option(
      "--frames", opt.frames,
      "every:N: a PNG of each camera every N iterations (and the first and the last), with the image points of s, "
      "s* and their trajectories, in DIR/frames/<camera>/")
      ->check([](const std::string& text) {
        return frames_every(text) > 0 ? std::string()
                                      : "expected every:N with N a whole number >= 1 (e.g. every:10), got '" + text + "'";
      });
  run_cmd->add_flag("--depth-frames", opt.depth_frames, "With --frames: also the depth images, in false colour")
      ->needs(frames_option);
  run_cmd->add_flag("--video", opt.video, "One video per camera (DIR/<camera>.avi, MJPEG) of every iteration");

  CLI::App* check_cmd = app.add_subcommand("check", "Validate a scene and its plugins without running it");
  check_cmd->add_option("scene", opt.scene, "Scene file (YAML)")->required()->check(CLI::ExistingFile);
  check_cmd->add_option("-P,--plugin-path", opt.plugin_path, "Extra plugin directory (searched first)");
  CLI::Option* jacobian =
      check_cmd->add_flag("--jacobian", opt.jacobian,
                          "Also check every sensor's interaction matrix against finite differences of its "
                          "features, at the initial and at the desired pose");
  check_cmd->add_option("--tolerance", opt.tolerance, "With --jacobian: largest relative error per row")
      ->capture_default_str()
      ->check(CLI::PositiveNumber)
      ->needs(jacobian);
  check_cmd->add_flag("--verbose", opt.verbose, "With --jacobian: print the full matrices")->needs(jacobian);
  check_cmd->footer(
      "Exit codes: 0 the scene is valid (--jacobian: every check passes),\n"
      "            1 (--jacobian) an interaction matrix is beyond the tolerance,\n"
      "            2 bad input (scene, plugin, parameters, arguments),\n"
      "            3 (--jacobian) some features could not be checked (invalid at a pose, or a measure\n"
      "              failed); every one that could be checked passes.\n"
      "--jacobian judges L_true, the plugin's exact matrix, when the plugin gives it, else L_hat. L_hat's\n"
      "deviation is always printed: with depth: desired or constant, or model_intrinsics, it differs by design.");

  CLI::App* preview_cmd =
      app.add_subcommand("preview", "Render every camera at the initial and the desired configuration (PNG)");
  preview_cmd->add_option("scene", opt.scene, "Scene file (YAML)")->required()->check(CLI::ExistingFile);
  CLI::Option* preview_out =
      preview_cmd->add_option("-o,--out", opt.out, "Output directory (default: out/<scene name>); writes DIR/preview/");
  preview_cmd->add_option("-P,--plugin-path", opt.plugin_path, "Extra plugin directory (searched first)");

  cli::AnalyzeOptions analyze_opt;
  CLI::App* analyze_cmd = cli::add_analyze_command(app, analyze_opt);

  CLI::App* plugins_cmd = app.add_subcommand("plugins", "List the plugins found, their kind, version and parameters");
  plugins_cmd->add_option("-P,--plugin-path", opt.plugin_path, "Extra plugin directory (searched first)");

  cli::SweepOptions sweep_opt;
  CLI::App* sweep_cmd =
      app.add_subcommand("sweep", "Run a sweep's samples (docs/sweeps.md) on every core; write results.csv, summary.json and plots");
  sweep_cmd->add_option("sweep", sweep_opt.file, "Sweep file (YAML)")->required()->check(CLI::ExistingFile);
  sweep_cmd->add_option("-o,--out", sweep_opt.out, "Output directory (default: out/sweeps/<sweep name>)");
  sweep_cmd->add_option("-j,--workers", sweep_opt.workers, "Samples run at once (default: every core)")
      ->check(CLI::NonNegativeNumber);
  sweep_cmd->add_option("--shard", sweep_opt.shard,
                        "i/N: only the samples whose index modulo N is i (0 <= i < N), for a batch job array; "
                        "join the shards with servosim merge");
  sweep_cmd->add_flag("-q,--quiet", sweep_opt.quiet, "Print nothing but errors");
  sweep_cmd->add_flag("--no-plots", sweep_opt.no_plots, "Do not write the PNG plots");
  sweep_cmd->add_option("-P,--plugin-path", sweep_opt.plugin_path, "Extra plugin directory (searched first)");
  sweep_cmd->footer("Exit codes: 0 every sample ran (whatever its outcome), 2 bad input, 4 an output could not be\n"
                    "written, 130 / 143 interrupted (the samples that ran are written).");

  cli::MergeOptions merge_opt;
  CLI::App* merge_cmd = app.add_subcommand("merge", "Join the outputs of a sweep's shards (--shard i/N) into the whole's");
  merge_cmd->add_option("shards", merge_opt.shard_dirs, "The shards' output directories")->required()
      ->check(CLI::ExistingDirectory);
  merge_cmd->add_option("-o,--out", merge_opt.out, "Output directory of the merged sweep")->required();
  merge_cmd->add_flag("-q,--quiet", merge_opt.quiet, "Print nothing but errors");
  merge_cmd->add_flag("--no-plots", merge_opt.no_plots, "Do not write the PNG plots");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kBadInput;
  }

  opt.out_given = out_option->count() > 0 || preview_out->count() > 0;
  try {
    if (*run_cmd) return run(opt);
    if (*check_cmd) return check(opt);
    if (*preview_cmd) return preview(opt);
    if (*analyze_cmd) return cli::analyze_command(analyze_opt);
    if (*plugins_cmd) return plugins(opt);
    if (*sweep_cmd) {
      catch_interrupts();
      return cli::sweep_command(sweep_opt, &g_interrupt);
    }
    if (*merge_cmd) return cli::merge_command(merge_opt);
  } catch (const scene::SceneError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  } catch (const host::SetupError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  } catch (const loader::PluginError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  } catch (const cli::OutputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "error: out of memory\n";
    return kBadInput;
  } catch (const std::exception& e) {
    // Every error servosim expects has its own type above, in our words; this
    // one is a bug of ours, not of the input. The library's own text is shown
    // only on request (it means nothing to a user).
    std::cerr << "error: servosim failed in a way it does not expect (a bug: please report it with the scene "
                 "and the command)";
    if (const char* debug = std::getenv("SERVOSIM_DEBUG"); debug != nullptr && *debug != '\0') {
      std::string what = std::string(e.what()).substr(0, 400);
      for (char& c : what)
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
      std::cerr << ": " << what;
    } else {
      std::cerr << "; SERVOSIM_DEBUG=1 shows what failed";
    }
    std::cerr << "\n";
    return kBadInput;
  }
  return kBadInput;
}
