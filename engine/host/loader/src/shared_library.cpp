#include "servosim/loader/shared_library.hpp"

#include <dlfcn.h>

#include <utility>

#include "servosim/loader/plugin_error.hpp"

namespace servosim::loader {

SharedLibrary SharedLibrary::open(const std::string& path) {
  dlerror();  // clear a stale message
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw PluginError(path + ": cannot load: " + (why ? why : "unknown dlopen error"));
  }
  return SharedLibrary(handle, path);
}

SharedLibrary::~SharedLibrary() { close(); }

SharedLibrary::SharedLibrary(SharedLibrary&& other) noexcept
    : handle_(std::exchange(other.handle_, nullptr)), path_(std::move(other.path_)) {}

SharedLibrary& SharedLibrary::operator=(SharedLibrary&& other) noexcept {
  if (this != &other) {
    close();
    handle_ = std::exchange(other.handle_, nullptr);
    path_ = std::move(other.path_);
  }
  return *this;
}

void* SharedLibrary::symbol(const char* name) const {
  if (!handle_) return nullptr;
  return dlsym(handle_, name);
}

void SharedLibrary::close() noexcept {
  if (handle_) dlclose(handle_);
  handle_ = nullptr;
}

}  // namespace servosim::loader
