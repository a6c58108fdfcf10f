// Reading a struct that a plugin gives the host, by the size rule of
// plugin_abi.h ("Versions and sizes"): accepted from the 2.0 size up to the
// host's own, copied into a zero-filled host-sized struct so that the fields
// an older plugin does not have read as zero / NULL.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

namespace servosim::loader {

// Copies the plugin's struct at `in` (its first field is uint32_t
// struct_size) into `out`, zero-filled beyond the plugin's size. Returns ""
// or why it was refused: NULL, smaller than `min_size` (the size of revision
// 2.0), or larger than sizeof(T) (built against a newer plugin_abi.h).
// `what` names the struct in the message ("descriptor", "sensor table").
template <typename T>
std::string accept_struct(const T* in, std::size_t min_size, T& out, const char* what) {
  static_assert(std::is_trivially_copyable_v<T>, "ABI structs are plain C");
  std::memset(static_cast<void*>(&out), 0, sizeof(T));
  if (!in) return std::string(what) + " is NULL";
  uint32_t size = 0;
  std::memcpy(&size, in, sizeof size);
  if (size > sizeof(T))
    return std::string(what) + " of " + std::to_string(size) + " bytes, larger than this servosim's " +
           std::to_string(sizeof(T)) + ": the plugin was built against a newer plugin_abi.h (update servosim)";
  if (size < min_size)
    return std::string(what) + " of " + std::to_string(size) + " bytes, smaller than ABI revision 2.0's " +
           std::to_string(min_size) + " (built against another plugin_abi.h)";
  std::memcpy(static_cast<void*>(&out), in, size);
  return "";
}

}  // namespace servosim::loader
