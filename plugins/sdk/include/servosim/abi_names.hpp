// Names of the plugin ABI's enum values, for messages and listings.
// Header-only; shared by the SDK (inside plugins) and the host's loader.
#pragma once

#include <cstdint>

#include "servosim/plugin_abi.h"

namespace servosim::sdk {

inline const char* status_name(int32_t status) {
  switch (status) {
    case SERVOSIM_OK: return "OK";
    case SERVOSIM_ERROR: return "ERROR";
    case SERVOSIM_BAD_PARAMETER: return "BAD_PARAMETER";
    case SERVOSIM_FEATURE_LOST: return "FEATURE_LOST";
    case SERVOSIM_SINGULAR: return "SINGULAR";
    default: return "UNKNOWN_STATUS";
  }
}

inline const char* kind_name(int32_t kind) {
  switch (kind) {
    case SERVOSIM_KIND_SENSOR: return "sensor";
    case SERVOSIM_KIND_CONTROLLER: return "controller";
    default: return "unknown";
  }
}

inline const char* param_type_name(int32_t type) {
  switch (type) {
    case SERVOSIM_PARAM_NUMBER: return "number";
    case SERVOSIM_PARAM_INTEGER: return "integer";
    case SERVOSIM_PARAM_BOOL: return "bool";
    case SERVOSIM_PARAM_STRING: return "string";
    case SERVOSIM_PARAM_NUMBER_LIST: return "number list";
    case SERVOSIM_PARAM_STRING_LIST: return "string list";
    case SERVOSIM_PARAM_INTEGER_LIST: return "integer list";
    case SERVOSIM_PARAM_CHOICE: return "choice";
    default: return "unknown";
  }
}

inline bool is_known_param_type(int32_t type) {
  return type >= SERVOSIM_PARAM_NUMBER && type <= SERVOSIM_PARAM_CHOICE;
}

}  // namespace servosim::sdk
