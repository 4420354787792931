// SPDX-License-Identifier: MIT
// A headless OpenGL 3.3 core-profile context drawing into memory: no display, X server or GPU.
//
// This is the one place that knows how the context is made (OSMesa on Mesa's llvmpipe, see
// gl_context.cpp). OSMesa is gone from Mesa 25.1 on; an EGL surfaceless context (EGL_MESA_
// platform_surfaceless + an FBO) can replace this file without touching the renderer, which only
// needs a current context, its default framebuffer of the asked size and readPixels().
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "render/png_io.h"

namespace discsim::render {

/// No OpenGL context could be made, or it lacks what the renderer needs.
struct ContextError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class OffscreenContext {
 public:
  /// Makes a GL 3.3 core context; throws ContextError when it cannot.
  OffscreenContext();
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  /// Makes the context current on a framebuffer of width x height pixels (RGBA8 + 24-bit depth),
  /// keeping the previous one if the size is the same. Throws ContextError.
  void bind(int width, int height);
  /// The framebuffer's pixels after glFinish, rows from the top (an Image of the bound size).
  Image readPixels() const;
  /// "OpenGL <version> (<renderer>)", for logs.
  std::string description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace discsim::render
