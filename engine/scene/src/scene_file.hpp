// Private to engine/scene: the file checks (servosim/scene/files.hpp) under
// the names the loader's sources use.
#pragma once

#include "servosim/scene/files.hpp"

namespace servosim::scene::detail {

using files::check_regular_file;
using files::FileCheck;
using files::FileRead;
using files::format_bytes;
using files::path_problem;
using files::read_regular_file;

}  // namespace servosim::scene::detail
