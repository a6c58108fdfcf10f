// libFuzzer entry point: any bytes as a scene file. The loader must give a
// Scene or a SceneError whose message passes the checks of fuzz_checks.hpp
// (library text the input wrote itself, echoed, is no finding);
// anything else (another exception, a crash, a sanitizer report, a hang
// beyond -timeout) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_checks.hpp"
#include "servosim/scene/scene_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    servosim::scene::load_scene_from_string(text, "fuzz/scene.yaml");
  } catch (const servosim::scene::SceneError& e) {
    const auto problems = servosim::fuzz::scene_error_problems(e.what(), e.mark().line, e.mark().column, text);
    if (!problems.empty()) {
      std::fprintf(stderr, "%s\n  in: %s\n", problems.front().c_str(), e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a SceneError: %s\n", e.what());
    std::abort();
  }
  return 0;
}
