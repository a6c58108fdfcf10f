// Malformed variants of the shipped scenes, deterministic from a seed: what
// the scene fuzz tests feed the loader (in process) and `servosim check` (in
// child processes). A variant is a small file tree: every seed scene at its
// path, one of them (the one checked) or a file it includes mutated, and the
// extra files, directories, FIFOs and sparse files a mutation needs.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace servosim::fuzz {

// splitmix64: the same numbers on every platform and standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  std::size_t below(std::size_t n);  // uniform enough in [0, n); 0 when n == 0
  bool percent(int p) { return below(100) < static_cast<std::size_t>(p); }

 private:
  std::uint64_t state_;
};

struct SeedScene {
  std::string path;  // relative to the tree's root: "scenes/square_ibvs_mean.yaml"
  std::string text;
  bool top_level = true;  // a scene to check (false: only included, scenes/common/)
};

// The shipped scenes: scenes/*.yaml, scenes/common/*.yaml, tests/host/scenes/*.yaml.
std::vector<SeedScene> load_seed_scenes(const std::filesystem::path& source_dir);

struct Variant {
  std::uint64_t index = 0;
  std::string scene;        // the file to check, relative to the root
  std::string description;  // the seed and the mutations, for failure messages
  std::map<std::string, std::string> files;  // relative path -> contents (every file of the tree)
  std::vector<std::string> directories;
  std::vector<std::string> fifos;
  std::map<std::string, std::uintmax_t> sparse_files;  // relative path -> size, never written (a hole)
};

// Variant `index` of the run seeded by `seed`: a seed scene and 1 to 3 mutations.
Variant make_variant(const std::vector<SeedScene>& seeds, std::uint64_t seed, std::uint64_t index);

// Writes the variant's tree under `root` (created).
void write_variant(const Variant& variant, const std::filesystem::path& root);

// At most `max` bytes of `text`, control bytes escaped: a variant in a message.
std::string excerpt(const std::string& text, std::size_t max = 400);

}  // namespace servosim::fuzz
