// The loader in process, on many more variants than the command can afford:
// every variant gives a Scene or a SceneError (no other exception, no crash,
// no hang), and every SceneError has a line and a column, our words only,
// escaped values and well-formed include notes.
//
// SERVOSIM_FUZZ_SEED and SERVOSIM_FUZZ_LOADER_VARIANTS override seed and size;
// SERVOSIM_FUZZ_KEEP_GOING=1 reports every failing variant, not the first.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <typeinfo>

#include "fuzz_checks.hpp"
#include "scene_mutator.hpp"
#include "servosim/scene/scene_loader.hpp"
#include "servosim/scene/sweep.hpp"

namespace servosim::fuzz {
namespace {

namespace fs = std::filesystem;

std::uint64_t env_number(const char* name, std::uint64_t fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? std::strtoull(value, nullptr, 10) : fallback;
}

struct Counts {
  int loaded = 0, refused = 0;
};

// Variants 0..count-1 of `seeds`, each written to a directory and given to
// `load` (the file to load): it loads or throws a SceneError with a line, a
// column and our words; anything else fails the test.
template <typename Load>
Counts run_variants(const std::vector<SeedScene>& seeds, std::uint64_t seed, std::size_t count, const std::string& name,
                    bool keep_going, Load load) {
  const fs::path root = fs::temp_directory_path() /
                        ("servosim_" + name + "_fuzz_" + std::to_string(::getpid()) + "_" +
                         std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  Counts counts;
  for (std::size_t i = 0; i < count; ++i) {
    const Variant v = make_variant(seeds, seed, i);
    const fs::path dir = root / ("v" + std::to_string(i));
    write_variant(v, dir);
    SCOPED_TRACE(v.description + "\n--- " + name + ":\n" + excerpt(v.files.at(v.scene)));
    try {
      load((dir / v.scene).string());
      ++counts.loaded;
    } catch (const scene::SceneError& e) {
      ++counts.refused;
      for (const std::string& p : scene_error_problems(e.what(), e.mark().line, e.mark().column))
        ADD_FAILURE() << p << "\n" << excerpt(e.what(), 1000);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "threw " << typeid(e).name() << ": " << excerpt(e.what(), 500);
    } catch (...) {
      ADD_FAILURE() << "threw something that is not a std::exception";
    }
    std::error_code ec;
    fs::remove_all(dir, ec);
    if (::testing::Test::HasFailure() && !keep_going) break;  // one variant's report is enough to act on
  }
  std::error_code ec;
  fs::remove_all(root, ec);
  std::cout << name << " variants: " << count << ", loaded: " << counts.loaded << ", refused: " << counts.refused << "\n";
  return counts;
}

TEST(SceneLoaderFuzz, EveryVariantGivesASceneOrAMarkedSceneError) {
  const std::vector<SeedScene> seeds = load_seed_scenes(SERVOSIM_SOURCE_DIR);
  const std::uint64_t seed = env_number("SERVOSIM_FUZZ_SEED", 20240611) + 1;
  const std::size_t count = env_number("SERVOSIM_FUZZ_LOADER_VARIANTS", 1000);
  const bool keep_going = env_number("SERVOSIM_FUZZ_KEEP_GOING", 0) != 0;
  const Counts c = run_variants(seeds, seed, count, "scene", keep_going,
                                [](const std::string& file) { scene::load_scene(file); });
  EXPECT_GT(c.refused, static_cast<int>(count / 2));
}

// The same for sweep files: the shipped sweeps (scenes/sweeps/) mutated, the
// scenes they name beside them; every variant gives a Sweep or a marked SceneError.
TEST(SweepLoaderFuzz, EveryVariantGivesASweepOrAMarkedSceneError) {
  std::vector<SeedScene> seeds = load_seed_scenes(SERVOSIM_SOURCE_DIR);
  for (SeedScene& s : seeds) s.top_level = false;  // named by the sweeps, not checked themselves
  std::vector<fs::path> sweeps;
  for (const auto& entry : fs::directory_iterator(fs::path(SERVOSIM_SOURCE_DIR) / "scenes/sweeps"))
    if (entry.path().extension() == ".yaml") sweeps.push_back(entry.path());
  std::sort(sweeps.begin(), sweeps.end());
  ASSERT_GE(sweeps.size(), 3u);
  for (const fs::path& f : sweeps) {
    std::ifstream in(f, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    seeds.push_back({"scenes/sweeps/" + f.filename().string(), text.str(), true});
  }
  const std::uint64_t seed = env_number("SERVOSIM_FUZZ_SEED", 20240611) + 2;
  const std::size_t count = env_number("SERVOSIM_FUZZ_LOADER_VARIANTS", 1000) / 2;
  const bool keep_going = env_number("SERVOSIM_FUZZ_KEEP_GOING", 0) != 0;
  const Counts c = run_variants(seeds, seed, count, "sweep", keep_going,
                                [](const std::string& file) { scene::load_sweep(file); });
  EXPECT_GT(c.refused, static_cast<int>(count / 4));
  EXPECT_GT(c.loaded, 0);
}

}  // namespace
}  // namespace servosim::fuzz
