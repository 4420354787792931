// SPDX-License-Identifier: MIT
// The OSMesa context (Debian 12: Mesa 22.3, libosmesa6). OSMesaCreateContextAttribs asks for a
// 3.3 core profile, which the Gallium OSMesa state tracker provides on llvmpipe (the default
// software driver; GALLIUM_DRIVER=softpipe selects the slower reference one). The colour buffer
// is memory we own; OSMesa keeps row 0 at the bottom, so readPixels flips the rows.
#include "render/gl_context.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>

#include <cstdlib>
#include <cstring>
#include <vector>

namespace discsim::render {

struct OffscreenContext::Impl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> buffer;
  int width = 0, height = 0;
};

OffscreenContext::OffscreenContext() : impl_(std::make_unique<Impl>()) {
  // Mesa 22.3's OSMesa crashes (SIGSEGV in OSMesaCreateContextAttribs) when GALLIUM_DRIVER names
  // a driver it does not have, instead of failing: refuse such a name here.
  if (const char* driver = std::getenv("GALLIUM_DRIVER")) {
    const std::string name = driver;
    if (!name.empty() && name != "llvmpipe" && name != "softpipe")
      throw ContextError("GALLIUM_DRIVER=" + name +
                         " is not a software driver OSMesa has (llvmpipe or softpipe; unset = "
                         "llvmpipe)");
  }
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         24,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_ACCUM_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         3,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         3,
                         0};
  impl_->context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->context)
    throw ContextError(
        "OSMesa could not create an OpenGL 3.3 core context (is libosmesa6 installed, "
        "GALLIUM_DRIVER unset or llvmpipe?)");
}

OffscreenContext::~OffscreenContext() {
  if (impl_->context) OSMesaDestroyContext(impl_->context);
}

void OffscreenContext::bind(int width, int height) {
  if (width <= 0 || height <= 0 || width > 8192 || height > 8192)
    throw ContextError("image size " + std::to_string(width) + "x" + std::to_string(height) +
                       " out of range (1..8192)");
  if (width != impl_->width || height != impl_->height) {
    impl_->buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
    impl_->width = width;
    impl_->height = height;
  }
  if (!OSMesaMakeCurrent(impl_->context, impl_->buffer.data(), GL_UNSIGNED_BYTE, width, height))
    throw ContextError("OSMesaMakeCurrent failed for " + std::to_string(width) + "x" +
                       std::to_string(height));
}

Image OffscreenContext::readPixels() const {
  glFinish();
  Image image(impl_->width, impl_->height);
  const std::size_t row = static_cast<std::size_t>(impl_->width) * 4;
  for (int y = 0; y < impl_->height; ++y)
    std::memcpy(image.at(0, y), &impl_->buffer[(impl_->height - 1 - y) * row], row);
  return image;
}

std::string OffscreenContext::description() const {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string("OpenGL ") + (version ? version : "?") + " (" + (renderer ? renderer : "?") +
         ")";
}

}  // namespace discsim::render
