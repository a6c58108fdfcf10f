// The C++ SDK in-process (servosim/sdk.hpp): Context's typed parameters and
// host services, the Eigen views of the ABI buffers, the exception-to-status
// mapping and a descriptor made by the registration macro. The same code
// across a dlopen boundary: plugin_instance_test.
#include "servosim/sdk.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "servosim/math/se3.hpp"
#include "servosim/testkit.hpp"

namespace servosim::sdk {
namespace {

const servosim_param_spec kSpecs[] = {
    SERVOSIM_PARAM_NUMBER("gain", "0.5", "a gain"),
    SERVOSIM_PARAM_INTEGER("count", "3", "a count"),
    SERVOSIM_PARAM_BOOL("flag", "false", "a flag"),
    SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "a target"),
    SERVOSIM_PARAM_NUMBER_LIST("offsets", "[1, 2]", "numbers"),
    SERVOSIM_PARAM_STRING_LIST("names", "[a, 'b c']", "strings"),
    SERVOSIM_PARAM_CHOICE("mode", "fast", "fast|exact|off", "a choice"),
    SERVOSIM_PARAM_NUMBER("rate", "1", "a bounded number").above(0.0).max(10.0),
    SERVOSIM_PARAM_INTEGER_LIST("ids", "[1, 2, 3]", "integers").min(0.0).items(1, 4),
};
constexpr int32_t kSpecCount = sizeof(kSpecs) / sizeof(kSpecs[0]);

using Params = std::vector<std::pair<std::string, std::string>>;

// `defaults`: keys whose values the host filled in from the declaration (given = 0).
Context make(const Params& given, const servosim_host* host = nullptr, uint64_t seed = 0,
             const std::vector<std::string>& defaults = {}) {
  std::vector<servosim_param> params;
  for (const auto& [k, v] : given) {
    const bool filled = std::find(defaults.begin(), defaults.end(), k) != defaults.end();
    params.push_back(servosim_param{static_cast<uint32_t>(sizeof(servosim_param)), k.c_str(), v.c_str(), filled ? 0 : 1});
  }
  return Context(host, "unit", "u0", kSpecs, kSpecCount, params.data(), static_cast<int32_t>(params.size()), seed);
}

// The message and status of the Error f throws.
template <typename F>
std::pair<servosim_status, std::string> error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return {e.status(), e.what()};
  }
  ADD_FAILURE() << "no servosim::sdk::Error thrown";
  return {SERVOSIM_OK, ""};
}

TEST(SdkContext, DefaultsFillWhatTheSceneOmits) {
  const Context ctx = make({{"target", "square"}});
  EXPECT_EQ(ctx.number("gain"), 0.5);
  EXPECT_EQ(ctx.integer("count"), 3);
  EXPECT_EQ(ctx.number("count"), 3.0);  // an integer reads as a number
  EXPECT_FALSE(ctx.boolean("flag"));
  EXPECT_EQ(ctx.string("target"), "square");
  EXPECT_EQ(ctx.numbers("offsets"), (std::vector<double>{1, 2}));
  EXPECT_EQ(ctx.strings("names"), (std::vector<std::string>{"a", "b c"}));
  EXPECT_TRUE(ctx.given("target"));
  EXPECT_FALSE(ctx.given("gain"));
  EXPECT_EQ(ctx.plugin_name(), "unit");
  EXPECT_EQ(ctx.instance_name(), "u0");
  EXPECT_EQ(ctx.string("mode"), "fast");
  EXPECT_EQ(ctx.choice("mode"), 0);
  EXPECT_EQ(ctx.integers("ids"), (std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(ctx.seed(), 0u);
}

TEST(SdkContext, ChoicesBoundsAndListLengthsAreChecked) {
  const Context ctx = make({{"target", "t"}, {"mode", "off"}, {"rate", "10"}, {"ids", "[0]"}}, nullptr, 77);
  EXPECT_EQ(ctx.choice("mode"), 2);
  EXPECT_EQ(ctx.number("rate"), 10.0);  // max is inclusive
  EXPECT_EQ(ctx.seed(), 77u);
  const std::vector<std::pair<Params, std::string>> bad = {
      {{{"target", "t"}, {"mode", "slow"}}, "parameter 'mode' of plugin 'unit': expected one of: fast, exact, off, "
                                            "got 'slow'"},
      {{{"target", "t"}, {"rate", "0"}}, "parameter 'rate' of plugin 'unit': expected a number > 0 and <= 10, got '0'"},
      {{{"target", "t"}, {"rate", "10.5"}}, "expected a number > 0 and <= 10, got '10.5'"},
      {{{"target", "t"}, {"ids", "[]"}}, "expected a list of 1 to 4 integers [a, b, ...] (each >= 0), got 0 items"},
      {{{"target", "t"}, {"ids", "[1, -2]"}}, "item 1 (-2) must be >= 0, got '[1, -2]'"},
      {{{"target", "t"}, {"ids", "[1.5]"}}, "expected a list of 1 to 4 integers"},
  };
  for (const auto& [params, message] : bad) {
    const auto [status, what] = error_of([&] { make(params); });
    EXPECT_EQ(status, SERVOSIM_BAD_PARAMETER) << what;
    EXPECT_NE(what.find(message), std::string::npos) << what;
  }
}

// The host passes every declared parameter, the defaults filled in and
// marked: given() still tells what the scene gave.
TEST(SdkContext, DefaultsTheHostFilledInAreNotGiven) {
  const Context ctx = make({{"target", "t"}, {"gain", "0.5"}, {"mode", "exact"}}, nullptr, 0, {"gain", "mode"});
  EXPECT_TRUE(ctx.given("target"));
  EXPECT_FALSE(ctx.given("gain"));
  EXPECT_FALSE(ctx.given("mode"));
  EXPECT_EQ(ctx.string("mode"), "exact");  // the value passed is used
}

TEST(SdkContext, GivenValuesOverrideDefaults) {
  const Context ctx = make({{"target", "t"}, {"gain", "-2e-1"}, {"flag", "yes"}, {"offsets", "[]"}});
  EXPECT_EQ(ctx.number("gain"), -0.2);
  EXPECT_TRUE(ctx.boolean("flag"));
  EXPECT_TRUE(ctx.numbers("offsets").empty());
  EXPECT_TRUE(ctx.given("gain"));
}

TEST(SdkContext, BadValueNamesParameterTypeAndValue) {
  const auto [status, message] = error_of([] { make({{"target", "t"}, {"gain", "fast"}}); });
  EXPECT_EQ(status, SERVOSIM_BAD_PARAMETER);
  EXPECT_EQ(message, "parameter 'gain' of plugin 'unit': expected a number, got 'fast'");

  const auto [s2, m2] = error_of([] { make({{"target", "t"}, {"count", "2.5"}}); });
  EXPECT_EQ(s2, SERVOSIM_BAD_PARAMETER);
  EXPECT_NE(m2.find("'count'"), std::string::npos) << m2;
  EXPECT_NE(m2.find("an integer"), std::string::npos) << m2;
  EXPECT_NE(m2.find("'2.5'"), std::string::npos) << m2;

  const auto [s3, m3] = error_of([] { make({{"target", "t"}, {"offsets", "1, 2"}}); });
  EXPECT_EQ(s3, SERVOSIM_BAD_PARAMETER);
  EXPECT_NE(m3.find("a list of numbers"), std::string::npos) << m3;
}

TEST(SdkContext, UnknownDuplicateAndMissingParameters) {
  const auto [s1, m1] = error_of([] { make({{"target", "t"}, {"gainn", "1"}}); });
  EXPECT_EQ(s1, SERVOSIM_BAD_PARAMETER);
  EXPECT_EQ(m1, "unknown parameter 'gainn' of plugin 'unit'; it takes: gain, count, flag, target, offsets, names, mode, rate, ids");

  const auto [s2, m2] = error_of([] { make({{"target", "t"}, {"target", "u"}}); });
  EXPECT_EQ(s2, SERVOSIM_BAD_PARAMETER);
  EXPECT_NE(m2.find("given twice"), std::string::npos) << m2;

  const auto [s3, m3] = error_of([] { make({}); });
  EXPECT_EQ(s3, SERVOSIM_BAD_PARAMETER);
  EXPECT_EQ(m3, "missing required parameter 'target' (string) of plugin 'unit'");
}

TEST(SdkContext, PluginBugsAreErrorsNotBadParameters) {
  const Context ctx = make({{"target", "t"}});
  const auto [s1, m1] = error_of([&] { ctx.number("nope"); });
  EXPECT_EQ(s1, SERVOSIM_ERROR);
  EXPECT_NE(m1.find("does not declare"), std::string::npos) << m1;
  const auto [s2, m2] = error_of([&] { ctx.integer("gain"); });
  EXPECT_EQ(s2, SERVOSIM_ERROR);
  EXPECT_NE(m2.find("(declared number) as integer"), std::string::npos) << m2;

  const servosim_param_spec bad_default[] = {SERVOSIM_PARAM_NUMBER("gain", "abc", "")};
  const auto [s3, m3] = error_of([&] { Context(nullptr, "p", "i", bad_default, 1, nullptr, 0); });
  EXPECT_EQ(s3, SERVOSIM_ERROR);
  EXPECT_EQ(m3, "parameter 'gain' of plugin 'p': its default is wrong: expected a number, got 'abc'");
}

class SdkHost : public ::testing::Test {
 protected:
  SdkHost() {
    Pose wMc = se3_exp((Vector6() << 0.1, -0.2, 0.3, 0.2, -0.1, 0.4).finished());
    host.current["camera"] = wMc;
    host.desired["camera"] = Pose::Identity();
    host.set_target("pair", SERVOSIM_GEOMETRY_POINTS, {Vector3(1, 2, 3), Vector3(4, 5, 6)}, 0.0, "target");
    host.set_camera("camera", CameraModel{800, 801, 320, 240, 640, 480}, CameraModel{700, 701, 300, 200, 640, 480});
    host.time = 1.25;
  }
  testkit::FakeHost host;
};

TEST_F(SdkHost, FramePoseIsTheRowMajor3x4) {
  const Context ctx = make({{"target", "t"}}, host.table());
  const Pose wMc = ctx.frame_pose("camera", At::Current);
  EXPECT_TRUE(wMc.isApprox(host.current["camera"], 1e-15));
  EXPECT_TRUE(ctx.frame_pose("", At::Current).isApprox(wMc, 1e-15));  // own frame: NULL
  EXPECT_TRUE(ctx.frame_pose("camera", At::Desired).isApprox(Pose::Identity(), 1e-15));
  const auto [status, message] = error_of([&] { ctx.frame_pose("nowhere"); });
  EXPECT_EQ(status, SERVOSIM_BAD_PARAMETER);
  EXPECT_EQ(message,
            "plugin 'unit', instance 'u0': host service frame_pose('nowhere', current) failed (BAD_PARAMETER)");
}

TEST_F(SdkHost, GeometryCamerasTimeRaysLog) {
  const Context ctx = make({{"target", "t"}}, host.table());
  const TargetGeometry g = ctx.target_geometry("pair");
  ASSERT_EQ(g.points.size(), 2u);
  EXPECT_EQ(g.points[1], Vector3(4, 5, 6));
  EXPECT_EQ(g.body, "target");
  EXPECT_EQ(g.kind, GeometryKind::Points);

  EXPECT_EQ(ctx.true_camera_model("camera").fy, 801);
  EXPECT_EQ(ctx.camera_model("camera").fy, 701);
  EXPECT_EQ(ctx.camera_model().fx, 700);  // own camera: NULL
  EXPECT_EQ(ctx.time(), 1.25);

  EXPECT_FALSE(ctx.cast_ray(Vector3::Zero(), Vector3::UnitZ(), 5.0).has_value());
  host.ray_caster = [](const Vector3&, const Vector3& d, double) { return RayHit{2.0, -d}; };
  const auto hit = ctx.cast_ray(Vector3::Zero(), 3.0 * Vector3::UnitZ(), 5.0);  // any length: the host normalizes
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->distance, 2.0);
  EXPECT_EQ(hit->normal, -Vector3::UnitZ());
  EXPECT_FALSE(ctx.cast_ray(Vector3::Zero(), Vector3::UnitZ(), 1.5).has_value());  // beyond max_distance
  const auto [status, message] = error_of([&] { ctx.cast_ray(Vector3::Zero(), Vector3::Zero(), 5.0); });
  EXPECT_EQ(status, SERVOSIM_BAD_PARAMETER) << message;

  ctx.log(LogLevel::Warning, "careful");
  ASSERT_EQ(host.logs.size(), 1u);
  EXPECT_EQ(host.logs[0], "2:careful");
}

// A host of an older revision has a shorter table: the services beyond its
// struct_size are absent, never read.
TEST_F(SdkHost, ServicesBeyondTheHostsTableAreAbsent) {
  host.raw().struct_size = static_cast<uint32_t>(offsetof(servosim_host, cast_ray));
  const Context ctx = make({{"target", "t"}}, host.table());
  EXPECT_EQ(ctx.time(), 1.25);
  const auto [status, message] = error_of([&] { ctx.cast_ray(Vector3::Zero(), Vector3::UnitZ(), 1.0); });
  EXPECT_EQ(status, SERVOSIM_ERROR);
  EXPECT_NE(message.find("the host offers no 'cast_ray' service"), std::string::npos) << message;
}

TEST(SdkContext, NoHostMeansNoServices) {
  const Context ctx = make({{"target", "t"}});
  const auto [status, message] = error_of([&] { ctx.time(); });
  EXPECT_EQ(status, SERVOSIM_ERROR);
  EXPECT_NE(message.find("no 'time' service"), std::string::npos) << message;
  ctx.log(LogLevel::Info, "dropped");  // logging without a host is a no-op
}

servosim_sensor_output sensor_output(int k, double* s, double* L, double* L_true, uint8_t* valid) {
  servosim_sensor_output raw{};
  raw.struct_size = sizeof raw;
  raw.k = k;
  raw.s = s;
  raw.L_hat = L;
  raw.L_true = L_true;
  raw.valid = valid;
  return raw;
}

TEST(SdkViews, SensorOutputIsRowMajor) {
  double s[2] = {}, L[12] = {};
  uint8_t valid[2] = {};
  servosim_sensor_output raw = sensor_output(2, s, L, nullptr, valid);
  SensorOutput out(raw);
  out.L_hat(0, 1) = 7.0;
  out.L_hat(1, 0) = 9.0;
  out.set_valid(1, true);
  EXPECT_EQ(L[1], 7.0);
  EXPECT_EQ(L[6], 9.0);
  EXPECT_EQ(valid[1], 1);
  EXPECT_FALSE(out.wants_L_true());
  EXPECT_THROW(out.L_true(), Error);
  EXPECT_FALSE(out.has_L_true());
}

// Presence of the exact matrix is explicit: writing it declares it.
TEST(SdkViews, WritingLTrueDeclaresIt) {
  double s[1] = {}, L[6] = {}, Lt[6] = {};
  uint8_t valid[1] = {};
  servosim_sensor_output raw = sensor_output(1, s, L, Lt, valid);
  SensorOutput out(raw);
  EXPECT_TRUE(out.wants_L_true());
  EXPECT_FALSE(out.has_L_true());
  EXPECT_EQ(raw.has_L_true, 0);
  out.L_true()(0, 3) = 2.0;
  EXPECT_EQ(Lt[3], 2.0);
  EXPECT_TRUE(out.has_L_true());
  EXPECT_EQ(raw.has_L_true, 1);
}

TEST(SdkViews, ControllerInputAndSetD) {
  const double s[2] = {1, 2}, e[2] = {0.5, -0.5};
  double L[12];
  for (int i = 0; i < 12; ++i) L[i] = i;
  const uint8_t valid[2] = {1, 1};
  servosim_controller_input raw{};
  raw.struct_size = sizeof raw;
  raw.k = 2;
  raw.s = raw.s_star = s;
  raw.e = e;
  raw.L_hat = raw.L_star = L;
  raw.valid = valid;
  const ControllerInput in(raw);
  EXPECT_EQ(in.L_hat(1, 0), 6.0);  // row-major: row 1 starts at L[6]
  EXPECT_EQ(in.L_hat(0, 5), 5.0);
  EXPECT_TRUE(in.v_applied.isZero());  // NULL reads as zero
  EXPECT_EQ(in.k2, 0);

  double D[12] = {};
  servosim_controller_output out_raw{};
  out_raw.struct_size = sizeof out_raw;
  out_raw.D = D;
  out_raw.rank = -1;
  ControllerOutput out(out_raw, 2);
  out.set_D(in.L_hat.transpose());
  EXPECT_TRUE(out.has_D());
  EXPECT_EQ(D[1], 6.0);  // D(0, 1) = L(1, 0), D is 6 x k row-major
  EXPECT_EQ(D[2], 1.0);  // D(1, 0)
  EXPECT_THROW(out.set_D(Eigen::MatrixXd::Zero(6, 3)), Error);
  out.set_rank(2, 3.5);
  EXPECT_EQ(out_raw.rank, 2);
  EXPECT_EQ(out_raw.cond, 3.5);
}

TEST(SdkTrampolines, ExceptionsBecomeStatusesWithMessages) {
  using detail::Phase;
  std::string message;
  EXPECT_EQ(detail::guarded(message, Phase::Call, [] {}), SERVOSIM_OK);
  EXPECT_EQ(message, "");
  EXPECT_EQ(detail::guarded(message, Phase::Call, [] { throw Error(SERVOSIM_FEATURE_LOST, "gone"); }),
            SERVOSIM_FEATURE_LOST);
  EXPECT_EQ(message, "gone");
  EXPECT_EQ(detail::guarded(message, Phase::Call, [] { throw Error(SERVOSIM_OK, "ok?"); }), SERVOSIM_ERROR);
  // std::invalid_argument is the scene's fault only while an instance is created.
  EXPECT_EQ(detail::guarded(message, Phase::Create, [] { throw std::invalid_argument("Z < 0"); }),
            SERVOSIM_BAD_PARAMETER);
  EXPECT_EQ(message, "Z < 0");
  EXPECT_EQ(detail::guarded(message, Phase::Call, [] { throw std::invalid_argument("Z < 0"); }), SERVOSIM_ERROR);
  EXPECT_EQ(message, "Z < 0");
  EXPECT_EQ(detail::guarded(message, Phase::Call, [] { throw std::runtime_error("boom"); }), SERVOSIM_ERROR);
  EXPECT_EQ(message, "boom");
  EXPECT_EQ(detail::guarded(message, Phase::Call, [] { throw 3; }), SERVOSIM_ERROR);
  EXPECT_NE(message.find("unknown exception"), std::string::npos);

  char buffer[5];
  detail::write_error(buffer, sizeof(buffer), "truncated");
  EXPECT_STREQ(buffer, "trun");
}

// A controller registered in this test binary, with no parameters.
class Null : public Controller {
 public:
  explicit Null(const Context&) {}
  void compute(const ControllerInput&, ControllerOutput& out) override { out.v(2) = 1.0; }
};

}  // namespace
}  // namespace servosim::sdk

SERVOSIM_CONTROLLER_PLUGIN(servosim::sdk::Null, "null_controller", "0.1", "in-process");

namespace servosim::sdk {
namespace {

TEST(SdkMacro, DescriptorOfAPluginWithoutParameters) {
  const servosim_plugin* d = servosim_plugin_entry(SERVOSIM_ABI_VERSION);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d, servosim_plugin_entry(SERVOSIM_ABI_VERSION));  // static
  EXPECT_EQ(d->struct_size, sizeof(servosim_plugin));
  EXPECT_EQ(d->abi_version, SERVOSIM_ABI_VERSION);
  EXPECT_EQ(d->kind, SERVOSIM_KIND_CONTROLLER);
  EXPECT_STREQ(d->name, "null_controller");
  EXPECT_STREQ(d->version, "0.1");
  EXPECT_EQ(d->param_count, 0);
  EXPECT_EQ(d->params, nullptr);
  EXPECT_EQ(d->sensor, nullptr);
  ASSERT_NE(d->controller, nullptr);
  EXPECT_EQ(d->controller->struct_size, sizeof(servosim_controller_api));
  ASSERT_NE(d->controller->compute, nullptr);

  testkit::FakeHost host;
  void* self = nullptr;
  char error[256] = "";
  const servosim_param unknown{static_cast<uint32_t>(sizeof(servosim_param)), "gain", "1", 1};
  servosim_create_info info{};
  info.struct_size = sizeof info;
  info.host = host.table();
  info.instance_name = "n";
  info.params = &unknown;
  info.param_count = 1;
  EXPECT_EQ(d->create(&info, &self, error, sizeof(error)), SERVOSIM_BAD_PARAMETER);
  EXPECT_EQ(self, nullptr);
  EXPECT_STREQ(error, "unknown parameter 'gain' of plugin 'null_controller'; it takes none");
  info.params = nullptr;
  info.param_count = 0;

  host.raw().abi_version = 1;
  EXPECT_EQ(d->create(&info, &self, error, sizeof(error)), SERVOSIM_ERROR);
  EXPECT_STREQ(error, "plugin 'null_controller': host ABI version 1, the plugin was built for 2");
  host.raw().abi_version = SERVOSIM_ABI_VERSION;
  host.raw().struct_size = 8;
  EXPECT_EQ(d->create(&info, &self, error, sizeof(error)), SERVOSIM_ERROR);
  EXPECT_NE(std::string(error).find("host services struct of 8 bytes"), std::string::npos) << error;
  host.raw().struct_size = sizeof(servosim_host);
  info.struct_size = 4;
  EXPECT_EQ(d->create(&info, &self, error, sizeof(error)), SERVOSIM_ERROR);
  EXPECT_NE(std::string(error).find("too short servosim_create_info"), std::string::npos) << error;
  info.struct_size = sizeof info;

  ASSERT_EQ(d->create(&info, &self, error, sizeof(error)), SERVOSIM_OK);
  servosim_controller_input in{};
  in.struct_size = sizeof in;
  servosim_controller_output out{};
  out.struct_size = sizeof out;
  out.v[0] = 99.0;  // zeroed by the SDK before compute()
  out.has_D = 1;
  EXPECT_EQ(d->controller->compute(self, &in, &out), SERVOSIM_OK);
  EXPECT_EQ(out.v[0], 0.0);
  EXPECT_EQ(out.v[2], 1.0);
  EXPECT_EQ(out.has_D, 0);
  EXPECT_STREQ(d->last_error(self), "");
  in.k = 2;  // and NULL arrays
  EXPECT_EQ(d->controller->compute(self, &in, &out), SERVOSIM_ERROR);
  EXPECT_STREQ(d->last_error(self), "compute: the host gave a NULL s");
  in.k = 0;
  in.struct_size = 8;  // a host whose input struct is too short for 2.0
  EXPECT_EQ(d->controller->compute(self, &in, &out), SERVOSIM_ERROR);
  EXPECT_STREQ(d->last_error(self), "compute: no or too short input struct");
  d->destroy(self);
}

}  // namespace
}  // namespace servosim::sdk
