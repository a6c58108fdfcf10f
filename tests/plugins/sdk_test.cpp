// The C++ SDK in-process (servosim/sdk.hpp): Context's typed parameters and
// host services, the Eigen views of the ABI buffers, the exception-to-status
// mapping and a descriptor made by the registration macro. The same code
// across a dlopen boundary: plugin_instance_test.
#include "servosim/sdk.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "fake_host.hpp"
#include "servosim/math/se3.hpp"

namespace servosim::sdk {
namespace {

const servosim_param_spec kSpecs[] = {
    SERVOSIM_PARAM_NUMBER("gain", "0.5", "a gain"),
    SERVOSIM_PARAM_INTEGER("count", "3", "a count"),
    SERVOSIM_PARAM_BOOL("flag", "false", "a flag"),
    SERVOSIM_PARAM_STRING("target", SERVOSIM_REQUIRED, "a target"),
    SERVOSIM_PARAM_NUMBER_LIST("offsets", "[1, 2]", "numbers"),
    SERVOSIM_PARAM_STRING_LIST("names", "[a, 'b c']", "strings"),
};
constexpr int32_t kSpecCount = sizeof(kSpecs) / sizeof(kSpecs[0]);

Context make(std::vector<servosim_param> params, const servosim_host* host = nullptr) {
  return Context(host, "unit", "u0", kSpecs, kSpecCount, params.data(), static_cast<int32_t>(params.size()));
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
  EXPECT_EQ(m1, "unknown parameter 'gainn' of plugin 'unit'; it takes: gain, count, flag, target, offsets, names");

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
  EXPECT_EQ(m3, "parameter 'gain' of plugin 'p': its default 'abc' is not a number");
}

class SdkHost : public ::testing::Test {
 protected:
  SdkHost() {
    Pose wMc = se3_exp((Vector6() << 0.1, -0.2, 0.3, 0.2, -0.1, 0.4).finished());
    host.frames_current["camera"] = wMc;
    host.frames_desired["camera"] = Pose::Identity();
    test::FakeHost::Geometry g;
    g.body = "target";
    g.xyz = {1, 2, 3, 4, 5, 6};
    host.targets["pair"] = g;
    host.cameras_true["camera"] = servosim_camera_model{800, 801, 320, 240, 640, 480};
    host.cameras_model["camera"] = servosim_camera_model{700, 701, 300, 200, 640, 480};
    host.time = 1.25;
  }
  test::FakeHost host;
};

TEST_F(SdkHost, FramePoseIsTheRowMajor3x4) {
  const Context ctx = make({{"target", "t"}}, host.get());
  const Pose wMc = ctx.frame_pose("camera", At::Current);
  EXPECT_TRUE(wMc.isApprox(host.frames_current["camera"], 1e-15));
  EXPECT_TRUE(ctx.frame_pose("", At::Current).isApprox(wMc, 1e-15));  // own frame: NULL
  EXPECT_TRUE(ctx.frame_pose("camera", At::Desired).isApprox(Pose::Identity(), 1e-15));
  const auto [status, message] = error_of([&] { ctx.frame_pose("nowhere"); });
  EXPECT_EQ(status, SERVOSIM_ERROR);
  EXPECT_EQ(message, "plugin 'unit', instance 'u0': host service frame_pose('nowhere', current) failed (ERROR)");
}

TEST_F(SdkHost, GeometryCamerasTimeRaysLog) {
  const Context ctx = make({{"target", "t"}}, host.get());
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
  host.ray_distance = 2.0;
  const auto hit = ctx.cast_ray(Vector3::Zero(), Vector3::UnitZ(), 5.0);
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(hit->distance, 2.0);
  EXPECT_EQ(hit->normal, -Vector3::UnitZ());

  ctx.log(LogLevel::Warning, "careful");
  ASSERT_EQ(host.logs.size(), 1u);
  EXPECT_EQ(host.logs[0], "2:careful");
}

TEST(SdkContext, NoHostMeansNoServices) {
  const Context ctx = make({{"target", "t"}});
  const auto [status, message] = error_of([&] { ctx.time(); });
  EXPECT_EQ(status, SERVOSIM_ERROR);
  EXPECT_NE(message.find("no 'time' service"), std::string::npos) << message;
  ctx.log(LogLevel::Info, "dropped");  // logging without a host is a no-op
}

TEST(SdkViews, SensorOutputIsRowMajor) {
  double s[2] = {}, L[12] = {};
  uint8_t valid[2] = {};
  servosim_sensor_output raw{2, s, L, nullptr, valid};
  SensorOutput out(raw);
  out.L_hat(0, 1) = 7.0;
  out.L_hat(1, 0) = 9.0;
  out.set_valid(1, true);
  EXPECT_EQ(L[1], 7.0);
  EXPECT_EQ(L[6], 9.0);
  EXPECT_EQ(valid[1], 1);
  EXPECT_FALSE(out.wants_L_true());
  EXPECT_EQ(out.L_true.rows(), 0);
}

TEST(SdkViews, ControllerInputAndSetC) {
  const double s[2] = {1, 2}, e[2] = {0.5, -0.5};
  double L[12];
  for (int i = 0; i < 12; ++i) L[i] = i;
  const uint8_t valid[2] = {1, 1};
  servosim_controller_input raw{};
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

  double C[12] = {};
  servosim_controller_output out_raw{};
  out_raw.C = C;
  ControllerOutput out(out_raw, 2);
  out.set_C(in.L_hat.transpose());
  EXPECT_TRUE(out.has_C());
  EXPECT_EQ(C[1], 6.0);  // C(0, 1) = L(1, 0), C is 6 x k row-major
  EXPECT_EQ(C[2], 1.0);  // C(1, 0)
  EXPECT_THROW(out.set_C(Eigen::MatrixXd::Zero(6, 3)), Error);
}

TEST(SdkTrampolines, ExceptionsBecomeStatusesWithMessages) {
  std::string message;
  EXPECT_EQ(detail::guarded(message, [] {}), SERVOSIM_OK);
  EXPECT_EQ(message, "");
  EXPECT_EQ(detail::guarded(message, [] { throw Error(SERVOSIM_FEATURE_LOST, "gone"); }), SERVOSIM_FEATURE_LOST);
  EXPECT_EQ(message, "gone");
  EXPECT_EQ(detail::guarded(message, [] { throw Error(SERVOSIM_OK, "ok?"); }), SERVOSIM_ERROR);
  EXPECT_EQ(detail::guarded(message, [] { throw std::invalid_argument("Z < 0"); }), SERVOSIM_BAD_PARAMETER);
  EXPECT_EQ(message, "Z < 0");
  EXPECT_EQ(detail::guarded(message, [] { throw std::runtime_error("boom"); }), SERVOSIM_ERROR);
  EXPECT_EQ(message, "boom");
  EXPECT_EQ(detail::guarded(message, [] { throw 3; }), SERVOSIM_ERROR);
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
  EXPECT_EQ(d->sensor.measure, nullptr);
  ASSERT_NE(d->controller.compute, nullptr);

  test::FakeHost host;
  void* self = nullptr;
  char error[256] = "";
  const servosim_param unknown{"gain", "1"};
  EXPECT_EQ(d->create(host.get(), "n", &unknown, 1, &self, error, sizeof(error)), SERVOSIM_BAD_PARAMETER);
  EXPECT_EQ(self, nullptr);
  EXPECT_STREQ(error, "unknown parameter 'gain' of plugin 'null_controller'; it takes none");

  host.raw().abi_version = 2;
  EXPECT_EQ(d->create(host.get(), "n", nullptr, 0, &self, error, sizeof(error)), SERVOSIM_ERROR);
  EXPECT_STREQ(error, "plugin 'null_controller': host ABI version 2, the plugin was built for 1");
  host.raw().abi_version = SERVOSIM_ABI_VERSION;
  host.raw().struct_size = 8;
  EXPECT_EQ(d->create(host.get(), "n", nullptr, 0, &self, error, sizeof(error)), SERVOSIM_ERROR);
  EXPECT_NE(std::string(error).find("host services struct is 8 bytes"), std::string::npos) << error;
  host.raw().struct_size = sizeof(servosim_host);

  ASSERT_EQ(d->create(host.get(), "n", nullptr, 0, &self, error, sizeof(error)), SERVOSIM_OK);
  servosim_controller_input in{};
  servosim_controller_output out{};
  out.v[0] = 99.0;  // zeroed by the SDK before compute()
  EXPECT_EQ(d->controller.compute(self, &in, &out), SERVOSIM_OK);
  EXPECT_EQ(out.v[0], 0.0);
  EXPECT_EQ(out.v[2], 1.0);
  EXPECT_EQ(out.has_C, 0);
  EXPECT_STREQ(d->last_error(self), "");
  in.k = 2;  // and NULL arrays
  EXPECT_EQ(d->controller.compute(self, &in, &out), SERVOSIM_ERROR);
  EXPECT_STREQ(d->last_error(self), "compute: the host gave a NULL s");
  d->destroy(self);
}

}  // namespace
}  // namespace servosim::sdk
