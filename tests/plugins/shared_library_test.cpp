// RAII dlopen handle (servosim/loader/shared_library.hpp).
#include "servosim/loader/shared_library.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "fixtures.hpp"
#include "servosim/loader/plugin_error.hpp"
#include "servosim/plugin_abi.h"

namespace servosim::loader {
namespace {

TEST(SharedLibrary, OpensFindsSymbolsAndMoves) {
  SharedLibrary lib = SharedLibrary::open(test::fixture_file("good_sensor"));
  EXPECT_TRUE(lib.is_open());
  EXPECT_NE(lib.symbol(SERVOSIM_ENTRY_POINT), nullptr);
  EXPECT_EQ(lib.symbol("no_such_symbol"), nullptr);
  SharedLibrary moved = std::move(lib);
  EXPECT_FALSE(lib.is_open());  // NOLINT(bugprone-use-after-move): moved-from is empty by contract
  EXPECT_TRUE(moved.is_open());
  EXPECT_EQ(moved.path(), test::fixture_file("good_sensor"));
}

TEST(SharedLibrary, HiddenSymbolsStayHidden) {
  // The SDK's inline functions and servosim_vs inside a plugin are not exported.
  const SharedLibrary lib = SharedLibrary::open(test::fixture_file("good_sensor"));
  EXPECT_EQ(lib.symbol("_ZN8servosim3sdk6detail11check_hostEPK13servosim_hostPKc"), nullptr);
}

TEST(SharedLibrary, FailureNamesTheFileAndTheReason) {
  const auto dir = std::filesystem::temp_directory_path() / "servosim_shared_library_test";
  std::filesystem::create_directories(dir);
  const auto fake = dir / "fake.so";
  std::ofstream(fake) << "not an ELF file\n";
  try {
    SharedLibrary::open(fake.string());
    FAIL() << "no PluginError";
  } catch (const PluginError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(fake.string() + ": cannot load: ", 0), 0u) << m;
  }
  EXPECT_THROW(SharedLibrary::open((dir / "missing.so").string()), PluginError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace servosim::loader
