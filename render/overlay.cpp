// SPDX-License-Identifier: MIT
// cairo works on premultiplied native-endian ARGB32; our images are straight RGBA bytes, always
// opaque here, so the conversion is a byte shuffle each way.
#include "render/overlay.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <stdexcept>

namespace discsim::render {
namespace {

using SurfacePtr = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using CairoPtr = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

SurfacePtr toSurface(const Image& image) {
  SurfacePtr s(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, image.width, image.height),
               cairo_surface_destroy);
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("cairo could not make a surface");
  cairo_surface_flush(s.get());
  unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.at(x, y);
      const std::uint32_t a = p[3];
      // premultiply
      const std::uint32_t r = p[0] * a / 255, g = p[1] * a / 255, b = p[2] * a / 255;
      row[x] = (a << 24) | (r << 16) | (g << 8) | b;
    }
  }
  cairo_surface_mark_dirty(s.get());
  return s;
}

Image fromSurface(cairo_surface_t* s) {
  cairo_surface_flush(s);
  const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  Image image(w, h);
  for (int y = 0; y < h; ++y) {
    const auto* row =
        reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(y) * stride);
    for (int x = 0; x < w; ++x) {
      const std::uint32_t v = row[x];
      const std::uint32_t a = v >> 24;
      std::uint8_t* p = image.at(x, y);
      auto un = [a](std::uint32_t c) {
        return static_cast<std::uint8_t>(a == 0 ? 0 : std::min<std::uint32_t>(255, c * 255 / a));
      };
      p[0] = un((v >> 16) & 0xff), p[1] = un((v >> 8) & 0xff), p[2] = un(v & 0xff);
      p[3] = static_cast<std::uint8_t>(a);
    }
  }
  return image;
}

void setDisplayColor(cairo_t* cr, const Rgb& linear) {
  auto d = [](float c) { return std::pow(std::clamp(static_cast<double>(c), 0.0, 1.0), 1 / 2.2); };
  cairo_set_source_rgb(cr, d(linear[0]), d(linear[1]), d(linear[2]));
}

void setFont(cairo_t* cr, double size) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double textWidth(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  return e.x_advance;
}

/// A translucent dark box behind text.
void panel(cairo_t* cr, double x, double y, double w, double h) {
  cairo_set_source_rgba(cr, 0.0, 0.0, 0.0, 0.55);
  cairo_rectangle(cr, x, y, w, h);
  cairo_fill(cr);
}

void text(cairo_t* cr, double x, double baseline, const std::string& s) {
  cairo_move_to(cr, x, baseline);
  cairo_show_text(cr, s.c_str());
}

std::string tickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

void colorBar(cairo_t* cr, int width, int height, const ColorScale& scale) {
  const double font = std::max(9.0, height / 45.0);
  setFont(cr, font);
  const double margin = 0.012 * width, barW = std::max(8.0, 0.022 * width),
               barH = std::max(40.0, 0.30 * height);
  // Labels: 5 ticks on a continuous scale, every bin on a discrete one ("max+" for the last).
  std::vector<std::pair<double, std::string>> ticks;  // position 0..1 from the bottom, text
  if (scale.discrete) {
    const int bins = static_cast<int>(std::lround(scale.max - scale.min)) + 1;
    for (int k = 0; k < bins; ++k)
      ticks.emplace_back((k + 0.5) / bins, tickLabel(scale.min + k) + (k == bins - 1 ? "+" : ""));
  } else {
    for (int k = 0; k <= 4; ++k)
      ticks.emplace_back(k / 4.0, tickLabel(scale.min + (scale.max - scale.min) * k / 4.0));
  }
  double labelW = textWidth(cr, scale.label);
  double tickW = 0;
  for (const auto& t : ticks) tickW = std::max(tickW, textWidth(cr, t.second));
  const double boxW = std::max(labelW, tickW + 0.6 * font + barW) + 2 * margin;
  const double boxH = barH + 2.2 * font + 2 * margin;
  const double x0 = width - margin - boxW, y0 = margin;
  panel(cr, x0, y0, boxW, boxH);
  cairo_set_source_rgb(cr, 1, 1, 1);
  text(cr, x0 + margin, y0 + margin + font, scale.label);
  const double barX = x0 + boxW - margin - barW, barTop = y0 + margin + 1.8 * font;
  // The bar, bottom = min: thin slices (continuous) or one block per bin (discrete).
  const int slices = scale.discrete ? static_cast<int>(ticks.size()) : 128;
  for (int k = 0; k < slices; ++k) {
    const double f = (k + 0.5) / slices;
    const double v = scale.discrete ? scale.min + k : scale.min + f * (scale.max - scale.min);
    setDisplayColor(cr, scale.color(v));
    const double y1 = barTop + barH * (1.0 - static_cast<double>(k + 1) / slices);
    cairo_rectangle(cr, barX, y1, barW, barH / slices + 0.5);
    cairo_fill(cr);
  }
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, barX, barTop, barW, barH);
  cairo_stroke(cr);
  for (const auto& [pos, label] : ticks) {
    const double y = barTop + barH * (1.0 - pos);
    cairo_move_to(cr, barX - 0.3 * font, y);
    cairo_line_to(cr, barX, y);
    cairo_stroke(cr);
    text(cr, barX - 0.5 * font - textWidth(cr, label), y + 0.35 * font, label);
  }
}

void layerLegend(cairo_t* cr, int width, int height) {
  const double font = std::max(9.0, height / 45.0);
  setFont(cr, font);
  const double margin = 0.012 * width;
  const std::vector<std::pair<Rgb, std::string>> entries = {
      {{0.05f, 0.20f, 0.65f}, "passive (moving with the wall)"},
      {{0.95f, 0.35f, 0.02f}, "active (flowing against it)"}};
  double w = 0;
  for (const auto& e : entries) w = std::max(w, textWidth(cr, e.second));
  const double boxW = w + 1.6 * font + 2 * margin, boxH = 2 * 1.5 * font + 2 * margin;
  const double x0 = width - margin - boxW, y0 = margin;
  panel(cr, x0, y0, boxW, boxH);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const double y = y0 + margin + 1.5 * font * k;
    setDisplayColor(cr, entries[k].first);
    cairo_arc(cr, x0 + margin + 0.5 * font, y + 0.75 * font, 0.45 * font, 0, 2 * std::numbers::pi);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    text(cr, x0 + margin + 1.4 * font, y + 1.1 * font, entries[k].second);
  }
}

}  // namespace

void drawOverlays(Image& image, const Scene& scene, Coloring coloring, const ColorScale& scale) {
  SurfacePtr surface = toSurface(image);
  CairoPtr cr(cairo_create(surface.get()), cairo_destroy);
  if (!scene.caption.empty()) {
    const double font = std::max(9.0, image.height / 45.0), margin = 0.012 * image.width;
    setFont(cr.get(), font);
    panel(cr.get(), margin, margin, textWidth(cr.get(), scene.caption) + 2 * margin,
          1.4 * font + margin);
    cairo_set_source_rgb(cr.get(), 1, 1, 1);
    text(cr.get(), 2 * margin, margin + 0.5 * margin + font, scene.caption);
  }
  if (coloring == Coloring::Speed || coloring == Coloring::Contacts)
    colorBar(cr.get(), image.width, image.height, scale);
  else if (coloring == Coloring::Layer)
    layerLegend(cr.get(), image.width, image.height);
  cr.reset();
  image = fromSurface(surface.get());
}

Image composeSheet(const std::string& title, const std::vector<SheetTile>& tiles, int columns,
                   int tileSize) {
  if (tiles.empty()) throw std::invalid_argument("sheet: no images");
  if (columns < 1) throw std::invalid_argument("sheet: columns must be >= 1");
  if (tileSize < 32 || tileSize > 4096)
    throw std::invalid_argument("sheet: tile size must be in 32..4096 px");
  const int n = static_cast<int>(tiles.size());
  const int cols = std::min(columns, n), rows = (n + cols - 1) / cols;
  std::size_t maxLines = 0;
  for (const auto& t : tiles) maxLines = std::max(maxLines, t.lines.size());
  const double font = std::max(10.0, tileSize / 22.0);
  const int gap = static_cast<int>(0.5 * font);
  const int titleH = static_cast<int>(2.2 * font);
  const int labelH = static_cast<int>((maxLines * 1.35 + 0.5) * font);
  const int cellW = tileSize + gap, cellH = tileSize + labelH + gap;
  const int width = cols * cellW + gap, height = titleH + rows * cellH + gap;
  SurfacePtr sheet(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height),
                   cairo_surface_destroy);
  CairoPtr cr(cairo_create(sheet.get()), cairo_destroy);
  cairo_set_source_rgb(cr.get(), 1, 1, 1);
  cairo_paint(cr.get());
  cairo_set_source_rgb(cr.get(), 0, 0, 0);
  setFont(cr.get(), 1.2 * font);
  text(cr.get(), 0.5 * (width - textWidth(cr.get(), title)), 1.5 * font, title);
  setFont(cr.get(), font);
  for (int k = 0; k < n; ++k) {
    const int col = k % cols, row = k / cols;
    const double x = gap + col * cellW, y = titleH + row * cellH;
    const Image& img = tiles[k].image;
    if (img.width > 0 && img.height > 0) {
      SurfacePtr tile = toSurface(img);
      const double s = static_cast<double>(tileSize) / std::max(img.width, img.height);
      cairo_save(cr.get());
      cairo_translate(cr.get(), x + 0.5 * (tileSize - s * img.width),
                      y + 0.5 * (tileSize - s * img.height));
      cairo_scale(cr.get(), s, s);
      cairo_set_source_surface(cr.get(), tile.get(), 0, 0);
      cairo_pattern_set_filter(cairo_get_source(cr.get()), CAIRO_FILTER_GOOD);
      cairo_paint(cr.get());
      cairo_restore(cr.get());
    }
    cairo_set_source_rgb(cr.get(), 0, 0, 0);
    for (std::size_t l = 0; l < tiles[k].lines.size(); ++l) {
      const std::string& s = tiles[k].lines[l];
      text(cr.get(), x + 0.5 * (tileSize - textWidth(cr.get(), s)),
           y + tileSize + (1.2 + 1.35 * l) * font, s);
    }
  }
  cr.reset();
  return fromSurface(sheet.get());
}

}  // namespace discsim::render
