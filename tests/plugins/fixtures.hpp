// Paths of the fixture plugins tests/plugins/CMakeLists.txt builds.
#pragma once

#include <string>

namespace servosim::test {

// The directory of one fixture: <fixture dir>/<name>/ holds <name>.so
// (duplicate/ holds duplicate_a.so and duplicate_b.so).
inline std::string fixture_dir(const std::string& name) { return std::string(SERVOSIM_TEST_FIXTURE_DIR) + "/" + name; }
inline std::string fixture_file(const std::string& name) { return fixture_dir(name) + "/" + name + ".so"; }

}  // namespace servosim::test
