// Plugin instances across the dlopen boundary (servosim/loader/plugin_instance.hpp):
// create/destroy, the SDK's trampolines, exceptions turned into statuses.
#include "servosim/loader/plugin_instance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "fixtures.hpp"
#include "servosim/abi_names.hpp"
#include "servosim/loader/plugin_error.hpp"
#include "servosim/testkit.hpp"

namespace servosim::loader {
namespace {

using test::fixture_dir;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class PluginInstanceTest : public ::testing::Test {
 protected:
  PluginInstanceTest()
      : registry_({fixture_dir("good_sensor"), fixture_dir("good_controller"), fixture_dir("throwing_sensor"),
                   fixture_dir("failing_create"), fixture_dir("c_sensor"), fixture_dir("declared_rows")}) {
    host_.set_target("square", SERVOSIM_GEOMETRY_POINTS, {Vector3(0, 0, 1)});
    host_.time = 10.0;
  }

  ParamSet params(const std::string& plugin, std::vector<scene::PluginParam> given) const {
    return validate_params(registry_.get(plugin), given, ParamOwner{"sensors[0]", "test", {}});
  }

  std::string create_error(const std::string& plugin, const ParamSet& set) {
    try {
      PluginInstance(registry_.get(plugin), host_.table(), "i0", set);
    } catch (const PluginError& e) {
      return e.what();
    }
    ADD_FAILURE() << "create did not fail";
    return "";
  }

  PluginRegistry registry_;
  testkit::FakeHost host_;
};

// Host-owned buffers for one measurement.
struct Buffers {
  explicit Buffers(int k, bool with_L_true = true)
      : s(k, -1.0), L(6 * k, -1.0), L_true(6 * k, -1.0), valid(k, 7) {
    raw = servosim_sensor_output{};
    raw.struct_size = sizeof raw;
    raw.k = k;
    raw.s = s.data();
    raw.L_hat = L.data();
    raw.L_true = with_L_true ? L_true.data() : nullptr;
    raw.valid = valid.data();
  }
  std::vector<double> s, L, L_true;
  std::vector<uint8_t> valid;
  servosim_sensor_output raw;
};

// A request to measure s at `at` (or s* with for_s_star).
servosim_measure_request at(int32_t where, bool for_s_star = false) {
  servosim_measure_request r{};
  r.struct_size = sizeof r;
  r.at = where;
  r.purpose = for_s_star ? SERVOSIM_FOR_S_STAR : SERVOSIM_FOR_S;
  r.iteration = 3;
  return r;
}

std::vector<std::string> names(const PluginInstance& sensor) {
  std::vector<std::string> out;
  for (const FeatureRow& r : sensor.feature_rows()) out.push_back(r.name);
  return out;
}

std::vector<double> periods(const PluginInstance& sensor) {
  std::vector<double> out;
  for (const FeatureRow& r : sensor.feature_rows()) out.push_back(r.period);
  return out;
}

TEST_F(PluginInstanceTest, SensorMeasuresIntoRowMajorBuffers) {
  const PluginInstance sensor(registry_.get("good_sensor"), host_.table(), "points",
                              params("good_sensor", {{"target", "square", {}}, {"count", "3", {}},
                                                     {"enabled", "false", {}}, {"gain", "2", {}}}));
  EXPECT_EQ(sensor.name(), "points");
  EXPECT_EQ(sensor.plugin_name(), "good_sensor");
  EXPECT_EQ(sensor.kind(), SERVOSIM_KIND_SENSOR);
  EXPECT_EQ(sensor.dimension(), 3);
  EXPECT_EQ(names(sensor), (std::vector<std::string>{"f0", "f1", "f2"}));
  EXPECT_EQ(periods(sensor), (std::vector<double>{6.283185307179586, 0.0, 0.0}));

  Buffers b(3);
  ASSERT_EQ(sensor.measure(at(SERVOSIM_AT_CURRENT), b.raw), SERVOSIM_OK) << sensor.last_error();
  EXPECT_EQ(b.s, (std::vector<double>{12.0, 14.0, 16.0}));  // gain (i + 1) + time
  // Row i = (i + 1) e_i, row-major; the SDK zeroed the rest.
  const std::vector<double> L = {1, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0};
  EXPECT_EQ(b.L, L);
  // L_true = 2 L_hat, element by element (row 1 is (0, 4, 0, 0, 0, 0): index 7, not 13).
  std::vector<double> twice_L(L.size());
  for (std::size_t i = 0; i < L.size(); ++i) twice_L[i] = 2.0 * L[i];
  EXPECT_EQ(b.L_true, twice_L);
  EXPECT_EQ(b.L_true[7], 4.0);
  EXPECT_EQ(b.valid, (std::vector<uint8_t>{1, 1, 0}));  // the SDK set 1, the sensor cleared the last

  ASSERT_EQ(sensor.measure(at(SERVOSIM_AT_DESIRED, true), b.raw), SERVOSIM_OK);
  EXPECT_EQ(b.s, (std::vector<double>{-1.0, -2.0, -3.0}));

  Buffers no_true(3, false);  // L_true is optional
  EXPECT_EQ(sensor.measure(at(SERVOSIM_AT_CURRENT), no_true.raw), SERVOSIM_OK);

  Buffers wrong(2);
  EXPECT_EQ(sensor.measure(at(SERVOSIM_AT_CURRENT), wrong.raw), SERVOSIM_ERROR);
  EXPECT_EQ(sensor.last_error(), "measure: the host's buffers hold k = 2 rows, the sensor's dimension is 3");
  EXPECT_EQ(sensor.measure(at(7), b.raw), SERVOSIM_ERROR);
  EXPECT_EQ(sensor.last_error(), "measure: unknown 'at' 7");
}

TEST_F(PluginInstanceTest, DestroyRunsAtScopeExitAndAfterMoves) {
  {
    PluginInstance a(registry_.get("good_sensor"), host_.table(), "a", params("good_sensor", {{"target", "square", {}}}));
    ASSERT_EQ(host_.logs.size(), 1u);
    EXPECT_EQ(host_.logs[0], "1:created a label=f offsets=2 names=0");
    PluginInstance b = std::move(a);
    EXPECT_EQ(b.dimension(), 2);
    EXPECT_EQ(host_.logs.size(), 1u);  // a move destroys nothing
  }
  ASSERT_EQ(host_.logs.size(), 2u);
  EXPECT_EQ(host_.logs[1], "0:destroyed a");  // exactly once
}

TEST_F(PluginInstanceTest, InstanceKeepsItsLibraryLoaded) {
  std::optional<PluginInstance> sensor;
  {
    const PluginRegistry own({fixture_dir("c_sensor")});
    sensor.emplace(own.get("c_sensor"), host_.table(), "c",
                   validate_params(own.get("c_sensor"), {{"value", "3.5", {}}}, ParamOwner{"s", "", {}}));
  }  // the registry is gone; the code must still be mapped
  Buffers b(1);
  ASSERT_EQ(sensor->measure(at(SERVOSIM_AT_CURRENT), b.raw), SERVOSIM_OK);
  EXPECT_EQ(b.s[0], 3.5);
  EXPECT_EQ(b.L, (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(names(*sensor), std::vector<std::string>{"c0"});
  EXPECT_EQ(periods(*sensor), std::vector<double>{0.0});  // a C plugin without feature_period()
}

TEST_F(PluginInstanceTest, ControllerComputesWithEigenViews) {
  const PluginInstance controller(registry_.get("good_controller"), host_.table(), "ctl",
                                  params("good_controller", {{"scale", "2", {}}}));
  const double s[2] = {0.3, -0.1}, e[2] = {1.0, -1.0};
  double L[12];
  for (int i = 0; i < 12; ++i) L[i] = i + 1.0;  // rows (1..6), (7..12)
  const uint8_t valid[2] = {1, 1};
  servosim_controller_input in{};
  in.struct_size = sizeof in;
  in.k = 2;
  in.s = in.s_star = s;
  in.e = e;
  in.L_hat = in.L_star = L;
  in.valid = valid;
  in.lambda = 0.5;
  double D[12] = {};
  servosim_controller_output out{};
  out.struct_size = sizeof out;
  out.D = D;
  ASSERT_EQ(controller.compute(in, out), SERVOSIM_OK) << controller.last_error();
  // v = -lambda scale L^T e = -(row0 - row1) = (6, 6, 6, 6, 6, 6)
  for (double v : out.v) EXPECT_EQ(v, 6.0);
  EXPECT_EQ(out.has_D, 1);
  EXPECT_EQ(D[0], 1.0);  // D = L^T, 6 x 2 row-major: D(0,0) = L(0,0), D(0,1) = L(1,0)
  EXPECT_EQ(D[1], 7.0);
  EXPECT_EQ(D[11], 12.0);

  Buffers b(1);
  EXPECT_THROW(controller.measure(at(SERVOSIM_AT_CURRENT), b.raw), std::logic_error);
}

struct ThrowCase {
  const char* mode;
  servosim_status status;
  const char* message;
};

class Throwing : public PluginInstanceTest, public ::testing::WithParamInterface<ThrowCase> {};

TEST_P(Throwing, ExceptionsBecomeAStatusAndAMessage) {
  const ThrowCase c = GetParam();
  const PluginInstance sensor(registry_.get("throwing_sensor"), host_.table(), "t",
                              params("throwing_sensor", {{"mode", c.mode, {}}}));
  Buffers b(1);
  const servosim_status status = sensor.measure(at(SERVOSIM_AT_CURRENT), b.raw);
  EXPECT_EQ(status, c.status);
  EXPECT_TRUE(contains(sensor.last_error(), c.message)) << sensor.last_error();
  if (status != SERVOSIM_OK) {
    try {
      sensor.check(status, "measure(current)");
      FAIL();
    } catch (const PluginError& e) {
      EXPECT_EQ(std::string(e.what()), "plugin 'throwing_sensor', instance 't': measure(current) failed (" +
                                           std::string(sdk::status_name(c.status)) + "): " + sensor.last_error());
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Modes, Throwing,
    ::testing::Values(ThrowCase{"runtime", SERVOSIM_ERROR, "boom in measure"},
                      // std::invalid_argument means a bad parameter only in create(): here a plain error.
                      ThrowCase{"invalid", SERVOSIM_ERROR, "depth Z must be > 0 (got -1)"},
                      ThrowCase{"lost", SERVOSIM_FEATURE_LOST, "the target left the image"},
                      ThrowCase{"singular", SERVOSIM_SINGULAR, "a singular sensor"},
                      ThrowCase{"int", SERVOSIM_ERROR, "unknown exception (not derived from std::exception)"},
                      ThrowCase{"vector", SERVOSIM_ERROR, "basic_string"},
                      ThrowCase{"ok", SERVOSIM_OK, ""}),
    [](const auto& param_info) { return std::string(param_info.param.mode); });

TEST_F(PluginInstanceTest, FailingDimensionAndNameThrowPluginErrors) {
  const PluginInstance dim(registry_.get("throwing_sensor"), host_.table(), "d",
                           params("throwing_sensor", {{"mode", "dimension", {}}}));
  EXPECT_EQ(dim.descriptor().sensor->dimension(dim.self()), -1);
  try {
    dim.dimension();
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()), "plugin 'throwing_sensor', instance 'd': dimension() failed (ERROR): boom in dimension");
  }
  const PluginInstance name(registry_.get("throwing_sensor"), host_.table(), "n",
                            params("throwing_sensor", {{"mode", "name", {}}}));
  servosim_feature_info info{};
  info.struct_size = sizeof info;
  EXPECT_EQ(name.descriptor().sensor->feature_info(name.self(), 0, &info), SERVOSIM_ERROR);
  EXPECT_EQ(name.descriptor().sensor->feature_info(name.self(), 5, &info), SERVOSIM_ERROR);
  EXPECT_EQ(name.last_error(), "feature_info: row 5 out of range [0, 1)");
  EXPECT_THROW(name.feature_rows(), PluginError);

  const PluginInstance period(registry_.get("throwing_sensor"), host_.table(), "p",
                              params("throwing_sensor", {{"mode", "period", {}}}));
  EXPECT_EQ(period.descriptor().sensor->feature_info(period.self(), 0, &info), SERVOSIM_ERROR);
  EXPECT_EQ(period.last_error(), "feature_info(0): period -1.000000, expected a finite value >= 0");
  EXPECT_THROW(period.feature_rows(), PluginError);
}

// ABI 2.4: image lines are declared as (rho, theta) pairs sharing a line
// index, and the loader checks the pairs as it checks the points' (x, y).
TEST_F(PluginInstanceTest, ImageLinesAreDeclaredAndChecked) {
  const auto rows = [&](const std::string& which) {
    const PluginInstance sensor(registry_.get("declared_rows"), host_.table(), "d",
                                params("declared_rows", {{"rows", which, {}}}));
    return sensor.feature_rows();
  };
  const std::vector<FeatureRow> lines = rows("lines");
  ASSERT_EQ(lines.size(), 4u);
  for (int r = 0; r < 4; ++r) {
    EXPECT_EQ(lines[r].kind, r % 2 ? SERVOSIM_FEATURE_LINE_THETA : SERVOSIM_FEATURE_LINE_RHO) << r;
    EXPECT_EQ(lines[r].line, r / 2) << r;
    EXPECT_EQ(lines[r].units, SERVOSIM_IMAGE_NORMALIZED) << r;
    EXPECT_EQ(lines[r].period, r % 2 ? 2.0 * M_PI : 0.0) << r;
  }
  const std::vector<FeatureRow> mixed = rows("point_line");
  EXPECT_EQ(mixed[0].kind, SERVOSIM_FEATURE_IMAGE_X);
  EXPECT_EQ(mixed[1].kind, SERVOSIM_FEATURE_IMAGE_Y);
  EXPECT_EQ(mixed[2].kind, SERVOSIM_FEATURE_LINE_RHO);
  EXPECT_EQ(mixed[3].kind, SERVOSIM_FEATURE_LINE_THETA);
  EXPECT_EQ(mixed[3].units, SERVOSIM_IMAGE_PIXELS);

  const auto refusal = [&](const std::string& which) {
    try {
      rows(which);
    } catch (const PluginError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(refusal("no_theta"), "plugin 'declared_rows', instance 'd': feature_info(0) declared image line 0 without its theta");
  EXPECT_EQ(refusal("second_rho"), "plugin 'declared_rows', instance 'd': feature_info(2) declared a second rho of image line 0");
  EXPECT_EQ(refusal("mixed_units"),
            "plugin 'declared_rows', instance 'd': feature_info(1) declared image line 0 with rho and theta in different units");
  EXPECT_EQ(refusal("no_index"),
            "plugin 'declared_rows', instance 'd': feature_info(0) declared an image line's row without its line index");
}

// A host of ABI 2.3 gives a feature_info struct without `line` and knows no
// line kind: the SDK declares the line's rows as generic ones to it.
TEST_F(PluginInstanceTest, LinesReachAnOlderHostAsGenericRows) {
  const PluginInstance sensor(registry_.get("declared_rows"), host_.table(), "d",
                              params("declared_rows", {{"rows", "point_line", {}}}));
  for (int32_t row = 0; row < 4; ++row) {
    servosim_feature_info info{};
    info.struct_size = SERVOSIM_FIELD_END(servosim_feature_info, units);  // the 2.3 struct
    info.line = 77;  // beyond the 2.3 struct: never written
    ASSERT_EQ(sensor.descriptor().sensor->feature_info(sensor.self(), row, &info), SERVOSIM_OK);
    EXPECT_EQ(info.kind, row < 2 ? (row ? SERVOSIM_FEATURE_IMAGE_Y : SERVOSIM_FEATURE_IMAGE_X) : SERVOSIM_FEATURE_GENERIC)
        << row;
    EXPECT_EQ(info.line, 77) << row;
  }
}

TEST_F(PluginInstanceTest, FailedCreateCarriesThePluginsMessage) {
  EXPECT_EQ(create_error("failing_create", params("failing_create", {})),
            "plugin 'failing_create' (" + test::fixture_file("failing_create") +
                "): cannot create instance 'i0' (ERROR): failing_create: camera 'nowhere' has no intrinsics");
  EXPECT_TRUE(contains(create_error("failing_create", params("failing_create", {{"how", "invalid", {}}})),
                       "(BAD_PARAMETER): failing_create: gain must be > 0 (got -1)"));
  EXPECT_TRUE(contains(create_error("failing_create", params("failing_create", {{"how", "runtime", {}}})),
                       "(ERROR): failing_create: out of luck"));
  // A host service failing during create().
  EXPECT_TRUE(contains(create_error("good_sensor", params("good_sensor", {{"target", "nowhere", {}}})),
                       "(BAD_PARAMETER): plugin 'good_sensor', instance 'i0': host service "
                       "target_geometry('nowhere') failed (BAD_PARAMETER)"));
}

TEST_F(PluginInstanceTest, TheSdkChecksParametersItselfToo) {
  // What a host that skipped validate_params() would pass.
  ParamSet unknown;
  unknown.add("target", "square", true);
  unknown.add("gainn", "1", true);
  EXPECT_TRUE(contains(create_error("good_sensor", unknown),
                       "(BAD_PARAMETER): unknown parameter 'gainn' of plugin 'good_sensor'; it takes: gain, count"));
  ParamSet wrong;
  wrong.add("target", "square", true);
  wrong.add("count", "three", true);
  EXPECT_TRUE(contains(create_error("good_sensor", wrong),
                       "(BAD_PARAMETER): parameter 'count' of plugin 'good_sensor': expected an integer, got 'three'"));
  ParamSet missing;
  EXPECT_TRUE(contains(create_error("good_sensor", missing),
                       "missing required parameter 'target' (string) of plugin 'good_sensor'"));
  ParamSet bad_count;
  bad_count.add("target", "square", true);
  bad_count.add("count", "0", true);
  EXPECT_TRUE(contains(create_error("good_sensor", bad_count), "(BAD_PARAMETER): good_sensor: count must be >= 1"));
}

TEST_F(PluginInstanceTest, HostOfAnotherAbiIsRefusedByThePlugin) {
  host_.raw().abi_version = SERVOSIM_ABI_VERSION + 1;
  EXPECT_TRUE(contains(create_error("good_controller", params("good_controller", {})),
                       "plugin 'good_controller': host ABI version 3, the plugin was built for 2"));
  EXPECT_TRUE(contains(create_error("good_controller", params("good_controller", {})), "(ERROR)"));
}

}  // namespace
}  // namespace servosim::loader
