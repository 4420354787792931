// SPDX-License-Identifier: MIT
// Images of a Scene: beads as true spheres (ray-cast impostors: each bead is a camera-facing
// quad whose fragments intersect the view ray with the exact sphere and write its depth, so
// silhouettes, occlusion and intersections are exact at every pixel centre), lit with two
// lights and a specular highlight, in the brushed-stainless pan (base, inner rim, rounded lip,
// outer rim, underside). OpenGL 3.3 core in an OffscreenContext (no display).
//
// Shading is done in linear light and written as sRGB (gamma 2.2). Overlays (render/overlay.h)
// add the caption, the colour bar with its scale (speed, contacts) or the legend (layer).
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "render/camera.h"
#include "render/coloring.h"
#include "render/png_io.h"
#include "render/scene.h"

namespace discsim::render {

struct RenderOptions {
  CameraOptions camera;
  Coloring coloring = Coloring::Photo;
  int width = 1024, height = 1024;  ///< (unit: pixels), 16 .. 8192
  double speedMax = 0.0;  ///< top of the speed scale (unit: m/s); 0 = automatic (speedScale)
  bool overlays = true;   ///< caption, colour bar / legend
  bool drawPan = true;    ///< false: beads only (tests)
  bool drawBeads = true;  ///< false: the pan only (tests)
};

/// Throws std::invalid_argument naming the option for sizes out of range.
void validate(const RenderOptions& options);

/// Owns the GL context and its objects: make one and render many images with it (the context
/// takes ~0.1 s to create). Not thread-safe; one per thread.
class Renderer {
 public:
  /// Throws ContextError (render/gl_context.h) when no GL 3.3 context can be made.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders the scene; throws std::invalid_argument for a bad scene or options, ContextError
  /// on a GL failure.
  Image render(const Scene& scene, const RenderOptions& options);
  /// The GL version and renderer, for logs.
  std::string description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The PNG text chunks of an image of `scene`: "Software", "Title", "discsim.time_s",
/// "discsim.view", "discsim.coloring", the scale when there is one, then scene.metadata.
std::vector<TextChunk> imageMetadata(const Scene& scene, const RenderOptions& options);

/// render() + writePng() with imageMetadata().
void renderToPng(Renderer& renderer, const Scene& scene, const RenderOptions& options,
                 const std::filesystem::path& path);

}  // namespace discsim::render
