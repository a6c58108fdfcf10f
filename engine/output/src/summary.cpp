#include "servosim/output/summary.hpp"

#include "servosim/output/file_io.hpp"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace servosim::output {

using Json = nlohmann::ordered_json;

namespace {

// NaN == NaN here: a summary read back equals the one written.
bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// nlohmann writes NaN and infinities as null; say so explicitly.
Json number(double d) { return std::isfinite(d) ? Json(d) : Json(nullptr); }

Json extra_to_json(const ExtraValue& x) {
  return std::visit(
      [](const auto& v) -> Json {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>)
          return number(v);
        else
          return Json(v);
      },
      x.value());
}

[[noreturn]] void json_error(const std::string& source, const std::string& what) {
  throw std::runtime_error(source + ": " + what);
}

const Json& field(const Json& j, const char* key, const std::string& source) {
  const auto it = j.find(key);
  if (it == j.end()) json_error(source, std::string("missing field '") + key + "'");
  return *it;
}

double read_number(const Json& j, const char* key, const std::string& source) {
  const Json& v = field(j, key, source);
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!v.is_number()) json_error(source, std::string("field '") + key + "' must be a number or null");
  return v.get<double>();
}

std::string read_string(const Json& j, const char* key, const std::string& source) {
  const Json& v = field(j, key, source);
  if (!v.is_string()) json_error(source, std::string("field '") + key + "' must be a string");
  return v.get<std::string>();
}

}  // namespace

bool ExtraValue::operator==(const ExtraValue& o) const {
  if (v_.index() != o.v_.index()) return false;
  if (const auto* d = std::get_if<double>(&v_)) return same(*d, std::get<double>(o.v_));
  return v_ == o.v_;
}

bool Summary::operator==(const Summary& o) const {
  return converged == o.converged && reason == o.reason && message == o.message && iterations == o.iterations &&
         same(time_s, o.time_s) && same(final_error_norm, o.final_error_norm) &&
         same(final_translation_error_m, o.final_translation_error_m) &&
         same(final_rotation_error_deg, o.final_rotation_error_deg) && scene == o.scene && seed == o.seed &&
         controller == o.controller && sensors == o.sensors && extra == o.extra;
}

std::string summary_to_json(const Summary& s) {
  if (s.reason.empty()) throw std::invalid_argument("summary_to_json: reason must not be empty");
  Json j;
  j["format"] = "servosim-summary";
  j["version"] = Summary::kFormatVersion;
  j["converged"] = s.converged;
  j["reason"] = s.reason;
  j["message"] = s.message;
  j["iterations"] = s.iterations;
  j["time_s"] = number(s.time_s);
  j["final_error_norm"] = number(s.final_error_norm);
  j["final_translation_error_m"] = number(s.final_translation_error_m);
  j["final_rotation_error_deg"] = number(s.final_rotation_error_deg);
  j["scene"] = s.scene;
  j["seed"] = s.seed;
  Json plugins;
  plugins["controller"] = s.controller;
  plugins["sensors"] = Json::array();
  for (const std::string& name : s.sensors) plugins["sensors"].push_back(name);
  j["plugins"] = plugins;
  Json extra = Json::object();
  for (const auto& [key, value] : s.extra) extra[key] = extra_to_json(value);  // std::map: sorted
  j["extra"] = extra;
  // Invalid UTF-8 (e.g. in a plugin's message) becomes U+FFFD instead of throwing.
  return j.dump(2, ' ', false, Json::error_handler_t::replace) + "\n";
}

void write_summary_json(const Summary& summary, const std::string& path) {
  write_file_atomically(path, summary_to_json(summary));
}

Summary parse_summary_json(const std::string& text, const std::string& source) {
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    json_error(source, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) json_error(source, "expected a JSON object");
  if (read_string(j, "format", source) != "servosim-summary")
    json_error(source, "field 'format' must be \"servosim-summary\"");
  const Json& version = field(j, "version", source);
  if (!version.is_number_integer() || version.get<int>() != Summary::kFormatVersion)
    json_error(source, "field 'version' must be " + std::to_string(Summary::kFormatVersion) + " (got " +
                           version.dump() + ")");

  Summary s;
  const Json& converged = field(j, "converged", source);
  if (!converged.is_boolean()) json_error(source, "field 'converged' must be true or false");
  s.converged = converged.get<bool>();
  s.reason = read_string(j, "reason", source);
  s.message = read_string(j, "message", source);
  const Json& iterations = field(j, "iterations", source);
  if (!iterations.is_number_integer()) json_error(source, "field 'iterations' must be an integer");
  s.iterations = iterations.get<std::int64_t>();
  s.time_s = read_number(j, "time_s", source);
  s.final_error_norm = read_number(j, "final_error_norm", source);
  s.final_translation_error_m = read_number(j, "final_translation_error_m", source);
  s.final_rotation_error_deg = read_number(j, "final_rotation_error_deg", source);
  s.scene = read_string(j, "scene", source);
  const Json& seed = field(j, "seed", source);
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<std::int64_t>() >= 0))
    json_error(source, "field 'seed' must be an integer >= 0");
  s.seed = seed.get<std::uint64_t>();

  const Json& plugins = field(j, "plugins", source);
  if (!plugins.is_object()) json_error(source, "field 'plugins' must be an object");
  s.controller = read_string(plugins, "controller", source);
  const Json& sensors = field(plugins, "sensors", source);
  if (!sensors.is_array()) json_error(source, "field 'plugins.sensors' must be an array of strings");
  for (const Json& name : sensors) {
    if (!name.is_string()) json_error(source, "field 'plugins.sensors' must be an array of strings");
    s.sensors.push_back(name.get<std::string>());
  }

  const Json& extra = field(j, "extra", source);
  if (!extra.is_object()) json_error(source, "field 'extra' must be an object");
  for (const auto& [key, value] : extra.items()) {
    if (value.is_null())
      s.extra[key] = std::numeric_limits<double>::quiet_NaN();
    else if (value.is_boolean())
      s.extra[key] = value.get<bool>();
    else if (value.is_number_unsigned() && value.get<std::uint64_t>() > std::uint64_t{INT64_MAX})
      s.extra[key] = value.get<std::uint64_t>();
    else if (value.is_number_integer())
      s.extra[key] = value.get<std::int64_t>();
    else if (value.is_number())
      s.extra[key] = value.get<double>();
    else if (value.is_string())
      s.extra[key] = value.get<std::string>();
    else
      json_error(source, "field 'extra." + key + "' must be a number, a boolean, a string or null");
  }
  return s;
}

Summary read_summary_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("read_summary_json: cannot open '" + path + "': " + std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse_summary_json(buf.str(), path);
}

}  // namespace servosim::output
