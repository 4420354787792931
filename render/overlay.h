// SPDX-License-Identifier: MIT
// What is drawn over a rendered image (cairo, the 2D library PLplot's driver uses too): the
// caption, the colour bar with its scale, the layer legend; and the labelled sheet of images.
#pragma once

#include <string>
#include <vector>

#include "render/coloring.h"
#include "render/png_io.h"
#include "render/scene.h"

namespace discsim::render {

/// Caption (scene.caption, top left) and, by colouring: speed and contacts a colour bar with
/// its scale and label (top right), layer a legend (top right); photo nothing more.
void drawOverlays(Image& image, const Scene& scene, Coloring coloring, const ColorScale& scale);

/// One tile of a sheet: an image and the lines of text under it.
struct SheetTile {
  Image image;
  std::vector<std::string> lines;
};

/// A labelled grid like the study's figures: a title on top, then the tiles in rows of
/// `columns`, each scaled to tileSize x tileSize pixels with its lines of text under it.
/// Throws std::invalid_argument for no tiles, columns < 1 or tileSize < 32.
Image composeSheet(const std::string& title, const std::vector<SheetTile>& tiles, int columns,
                   int tileSize);

}  // namespace discsim::render
