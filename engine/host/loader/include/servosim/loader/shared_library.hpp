// RAII owner of a dlopen() handle.
#pragma once

#include <string>

namespace servosim::loader {

class SharedLibrary {
 public:
  // Loads `path` with RTLD_NOW | RTLD_LOCAL: every symbol resolved now, none
  // made visible to other libraries. Throws PluginError "path: cannot load:
  // <dlerror>" on failure.
  static SharedLibrary open(const std::string& path);

  SharedLibrary() = default;
  ~SharedLibrary();
  SharedLibrary(SharedLibrary&& other) noexcept;
  SharedLibrary& operator=(SharedLibrary&& other) noexcept;
  SharedLibrary(const SharedLibrary&) = delete;
  SharedLibrary& operator=(const SharedLibrary&) = delete;

  // The address of `name` in this library (or its dependencies), or nullptr.
  void* symbol(const char* name) const;
  const std::string& path() const { return path_; }
  bool is_open() const { return handle_ != nullptr; }

 private:
  SharedLibrary(void* handle, std::string path) : handle_(handle), path_(std::move(path)) {}
  void close() noexcept;

  void* handle_ = nullptr;
  std::string path_;
};

}  // namespace servosim::loader
