// Tests that render skip, with the reason, only where EGL truly cannot
// start (CI installs Mesa, so there they run).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "servosim/host/camera_images.hpp"

namespace servosim::test {

// Why this thread's renderer cannot start, or "" when it can.
inline std::string renderer_unavailable() {
  try {
    host::thread_renderer();
    return "";
  } catch (const render::RenderError& e) {
    return e.what();
  }
}

}  // namespace servosim::test

#define SERVOSIM_SKIP_WITHOUT_RENDERER()                                                             \
  do {                                                                                               \
    if (const std::string why = ::servosim::test::renderer_unavailable(); !why.empty())              \
      GTEST_SKIP() << "no renderer (EGL cannot start): " << why;                                    \
  } while (0)
