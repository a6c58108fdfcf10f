// Plugin instances across the dlopen boundary (servosim/loader/plugin_instance.hpp):
// create/destroy, the SDK's trampolines, exceptions turned into statuses.
#include "servosim/loader/plugin_instance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "fake_host.hpp"
#include "fixtures.hpp"
#include "servosim/abi_names.hpp"
#include "servosim/loader/plugin_error.hpp"

namespace servosim::loader {
namespace {

using test::fixture_dir;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class PluginInstanceTest : public ::testing::Test {
 protected:
  PluginInstanceTest()
      : registry_({fixture_dir("good_sensor"), fixture_dir("good_controller"), fixture_dir("throwing_sensor"),
                   fixture_dir("failing_create"), fixture_dir("c_sensor")}) {
    host_.targets["square"] = test::FakeHost::Geometry{SERVOSIM_GEOMETRY_POINTS, {0, 0, 1}, 0.0, "world"};
    host_.time = 10.0;
  }

  ParamSet params(const std::string& plugin, std::vector<scene::PluginParam> given) const {
    return validate_params(registry_.get(plugin), given, ParamOwner{"sensors[0]", "test", {}});
  }

  std::string create_error(const std::string& plugin, const ParamSet& set) {
    try {
      PluginInstance(registry_.get(plugin), host_.get(), "i0", set);
    } catch (const PluginError& e) {
      return e.what();
    }
    ADD_FAILURE() << "create did not fail";
    return "";
  }

  PluginRegistry registry_;
  test::FakeHost host_;
};

// Host-owned buffers for one measurement.
struct Buffers {
  explicit Buffers(int k, bool with_L_true = true)
      : s(k, -1.0), L(6 * k, -1.0), L_true(6 * k, -1.0), valid(k, 7) {
    raw = servosim_sensor_output{k, s.data(), L.data(), with_L_true ? L_true.data() : nullptr, valid.data()};
  }
  std::vector<double> s, L, L_true;
  std::vector<uint8_t> valid;
  servosim_sensor_output raw;
};

TEST_F(PluginInstanceTest, SensorMeasuresIntoRowMajorBuffers) {
  const PluginInstance sensor(registry_.get("good_sensor"), host_.get(), "points",
                              params("good_sensor", {{"target", "square", {}}, {"count", "3", {}},
                                                     {"enabled", "false", {}}, {"gain", "2", {}}}));
  EXPECT_EQ(sensor.name(), "points");
  EXPECT_EQ(sensor.plugin_name(), "good_sensor");
  EXPECT_EQ(sensor.kind(), SERVOSIM_KIND_SENSOR);
  EXPECT_EQ(sensor.dimension(), 3);
  EXPECT_EQ(sensor.feature_names(), (std::vector<std::string>{"f0", "f1", "f2"}));
  EXPECT_EQ(sensor.feature_periods(), (std::vector<double>{6.283185307179586, 0.0, 0.0}));

  Buffers b(3);
  ASSERT_EQ(sensor.measure(SERVOSIM_AT_CURRENT, b.raw), SERVOSIM_OK) << sensor.last_error();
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

  ASSERT_EQ(sensor.measure(SERVOSIM_AT_DESIRED, b.raw), SERVOSIM_OK);
  EXPECT_EQ(b.s, (std::vector<double>{-1.0, -2.0, -3.0}));

  Buffers no_true(3, false);  // L_true is optional
  EXPECT_EQ(sensor.measure(SERVOSIM_AT_CURRENT, no_true.raw), SERVOSIM_OK);

  Buffers wrong(2);
  EXPECT_EQ(sensor.measure(SERVOSIM_AT_CURRENT, wrong.raw), SERVOSIM_ERROR);
  EXPECT_EQ(sensor.last_error(), "measure: the host's buffers hold k = 2 rows, the sensor's dimension is 3");
  EXPECT_EQ(sensor.measure(7, b.raw), SERVOSIM_ERROR);
  EXPECT_EQ(sensor.last_error(), "measure: unknown 'at' 7");
}

TEST_F(PluginInstanceTest, DestroyRunsAtScopeExitAndAfterMoves) {
  {
    PluginInstance a(registry_.get("good_sensor"), host_.get(), "a", params("good_sensor", {{"target", "square", {}}}));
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
    sensor.emplace(own.get("c_sensor"), host_.get(), "c",
                   validate_params(own.get("c_sensor"), {{"value", "3.5", {}}}, ParamOwner{"s", "", {}}));
  }  // the registry is gone; the code must still be mapped
  Buffers b(1);
  ASSERT_EQ(sensor->measure(SERVOSIM_AT_CURRENT, b.raw), SERVOSIM_OK);
  EXPECT_EQ(b.s[0], 3.5);
  EXPECT_EQ(b.L, (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(sensor->feature_names(), std::vector<std::string>{"c0"});
  EXPECT_EQ(sensor->feature_periods(), std::vector<double>{0.0});  // a C plugin without feature_period()
}

TEST_F(PluginInstanceTest, ControllerComputesWithEigenViews) {
  const PluginInstance controller(registry_.get("good_controller"), host_.get(), "ctl",
                                  params("good_controller", {{"scale", "2", {}}}));
  const double s[2] = {0.3, -0.1}, e[2] = {1.0, -1.0};
  double L[12];
  for (int i = 0; i < 12; ++i) L[i] = i + 1.0;  // rows (1..6), (7..12)
  const uint8_t valid[2] = {1, 1};
  servosim_controller_input in{};
  in.k = 2;
  in.s = in.s_star = s;
  in.e = e;
  in.L_hat = in.L_star = L;
  in.valid = valid;
  in.lambda = 0.5;
  double C[12] = {};
  servosim_controller_output out{};
  out.C = C;
  ASSERT_EQ(controller.compute(in, out), SERVOSIM_OK) << controller.last_error();
  // v = -lambda scale L^T e = -(row0 - row1) = (6, 6, 6, 6, 6, 6)
  for (double v : out.v) EXPECT_EQ(v, 6.0);
  EXPECT_EQ(out.has_C, 1);
  EXPECT_EQ(C[0], 1.0);  // C = L^T, 6 x 2 row-major: C(0,0) = L(0,0), C(0,1) = L(1,0)
  EXPECT_EQ(C[1], 7.0);
  EXPECT_EQ(C[11], 12.0);

  Buffers b(1);
  EXPECT_THROW(controller.measure(SERVOSIM_AT_CURRENT, b.raw), std::logic_error);
}

struct ThrowCase {
  const char* mode;
  servosim_status status;
  const char* message;
};

class Throwing : public PluginInstanceTest, public ::testing::WithParamInterface<ThrowCase> {};

TEST_P(Throwing, ExceptionsBecomeAStatusAndAMessage) {
  const ThrowCase c = GetParam();
  const PluginInstance sensor(registry_.get("throwing_sensor"), host_.get(), "t",
                              params("throwing_sensor", {{"mode", c.mode, {}}}));
  Buffers b(1);
  const servosim_status status = sensor.measure(SERVOSIM_AT_CURRENT, b.raw);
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
                      ThrowCase{"invalid", SERVOSIM_BAD_PARAMETER, "depth Z must be > 0 (got -1)"},
                      ThrowCase{"lost", SERVOSIM_FEATURE_LOST, "the target left the image"},
                      ThrowCase{"singular", SERVOSIM_SINGULAR, "a singular sensor"},
                      ThrowCase{"int", SERVOSIM_ERROR, "unknown exception (not derived from std::exception)"},
                      ThrowCase{"vector", SERVOSIM_ERROR, "basic_string"},
                      ThrowCase{"ok", SERVOSIM_OK, ""}),
    [](const auto& param_info) { return std::string(param_info.param.mode); });

TEST_F(PluginInstanceTest, FailingDimensionAndNameThrowPluginErrors) {
  const PluginInstance dim(registry_.get("throwing_sensor"), host_.get(), "d",
                           params("throwing_sensor", {{"mode", "dimension", {}}}));
  EXPECT_EQ(dim.descriptor().sensor.dimension(dim.self()), -1);
  try {
    dim.dimension();
    FAIL();
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()), "plugin 'throwing_sensor', instance 'd': dimension() failed (ERROR): boom in dimension");
  }
  const PluginInstance name(registry_.get("throwing_sensor"), host_.get(), "n",
                            params("throwing_sensor", {{"mode", "name", {}}}));
  EXPECT_EQ(name.descriptor().sensor.feature_name(name.self(), 0), nullptr);
  EXPECT_EQ(name.descriptor().sensor.feature_name(name.self(), 5), nullptr);
  EXPECT_EQ(name.last_error(), "feature_name: row 5 out of range [0, 1)");
  EXPECT_THROW(name.feature_names(), PluginError);

  const PluginInstance period(registry_.get("throwing_sensor"), host_.get(), "p",
                              params("throwing_sensor", {{"mode", "period", {}}}));
  EXPECT_TRUE(std::isnan(period.descriptor().sensor.feature_period(period.self(), 0)));
  EXPECT_EQ(period.last_error(), "feature_period(0) returned -1.000000, expected a finite value >= 0");
  EXPECT_THROW(period.feature_periods(), PluginError);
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
                       "host service target_geometry('nowhere') failed (ERROR)"));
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
                       "plugin 'good_controller': host ABI version 2, the plugin was built for 1"));
  EXPECT_TRUE(contains(create_error("good_controller", params("good_controller", {})), "(ERROR)"));
}

}  // namespace
}  // namespace servosim::loader
