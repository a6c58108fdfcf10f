// The per-run state of a Simulation (simulation.hpp), for the host's own
// files that work on it (simulation.cpp, jacobian_check.cpp). Not installed.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>

#include "servosim/host/camera_images.hpp"
#include "servosim/host/host_services.hpp"
#include "servosim/host/plant.hpp"
#include "servosim/host/sensor_stack.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/host/stop_rules.hpp"
#include "servosim/host/diagnostics.hpp"
#include "servosim/output/file_io.hpp"
#include "servosim/world/world.hpp"

namespace servosim::host {

struct Simulation::Impl {
  std::shared_ptr<const Model> model;
  const scene::Scene& scene;
  RunResult result;
  double time = 0.0;  // iteration x control period
  world::World world;
  CameraImages images;  // rendered when a sensor or the run's frames ask
  std::unique_ptr<Plant> plant_owner;  // the arm carrying the camera, or the free-flying camera
  Plant& plant;
  ServiceWorld services;
  SensorStack sensors;
  std::unique_ptr<InstanceServices> controller_services;
  std::optional<loader::PluginInstance> controller;
  StopRules stop_rules;

  servosim_gain gain{};  // the scene's gain law, as controllers get it
  RowMajorD D;
  Vector6 v = Vector6::Zero();
  Vector6 v_applied = Vector6::Zero();
  // The plant's command in its joint space: the controller's buffer, the last
  // applied one, and an arm's limits (ABI 2.2 controller input).
  Eigen::VectorXd q_dot, q_dot_applied, q_min, q_max;
  Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor> J_rows;  // the plant's model J now, as the input passes it
  Eigen::VectorXd q_previous;  // an arm's joints at the previous iteration (empty at the first)
  // An arm's events over the run, for summary.json: the smallest sigma_min
  // of J, the iterations whose q_dot was damped (sigma_min below
  // ArmPlant::kSingularSigma), the joint stops at a limit.
  double arm_sigma_min = std::numeric_limits<double>::infinity();
  std::int64_t arm_damped_iterations = 0, arm_limit_stops = 0;
  std::int64_t arm_velocity_scaled = 0;  // iterations whose q_dot was scaled down to the velocity limits
  std::int64_t contact_iterations = 0;  // iterations that began with a link touching a body
  int64_t iteration = 0;
  std::vector<double> row;  // the iteration's log row
  bool row_kept = true;     // the last row is in result.log (a row-limited log keeps some only)
  output::LogStream* stream = nullptr;
  std::function<void(std::int64_t, bool)> observer;  // called once an iteration is logged

  explicit Impl(std::shared_ptr<const Model> m);
  ServiceWorld make_services();
  void create_controller();
  void make_log();
  void stop(const StopRequest& request);
  bool step();
  bool iterate();  // step()'s work; step() turns an exception into a stop
  // Calls the controller on the sensors' stacked task and the plant now, as
  // an iteration does (its input from these members; D and q_dot receive its
  // matrix and joint command). Also for `servosim analyze` (analysis.cpp).
  servosim_status call_controller(double lambda, std::int64_t at_iteration, servosim_controller_output& out);
  // log.csv's stability_min_eig for the controller's D (NaN without L_true):
  // the symmetric part of D L_true, or, with a model error of the arm (the
  // command q_dot = J-hat+ v moves the control frame by J J-hat+ v), of
  // (J J-hat+ D) L_true, J-hat the J_rows of the last call_controller.
  double stability(const RowMajorD& D) const;
  void log_row();
};

}  // namespace servosim::host
