// SPDX-License-Identifier: MIT
// Benchmark of the renderer (not a test): the median time of a front view of a bed of beads,
// by colouring, and of writing it as PNG. The beads are the study's pan filled to --fd (9.3 %
// = 8 000 beads) as the run places them before settling, or a finished run's last snapshot.
//
//   bench_render [--fd 9.3] [--size 1024] [--repeat 7] [--run OUT]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "bench_util.h"
#include "case_file.h"
#include "command_line.h"
#include "render_outputs.h"

namespace {

using discsim::bench::median;

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_render - time discsim's renderer on a front view of the pan"};
  double fd = 9.3;
  int size = 1024, repeat = 7;
  std::string run;
  app.add_option("--fd", fd, "filling degree of the placed bed, %")->capture_default_str();
  app.add_option("--size", size, "image width and height, px")->capture_default_str();
  app.add_option("--repeat", repeat, "timed renders per colouring (median)")->capture_default_str();
  app.add_option("--run", run, "use this finished run's last snapshot instead");
  if (const auto code = discsim::parseCommandLine(app, argc, argv)) return *code;

  discsim::render::Scene scene;
  if (!run.empty()) {
    scene = discsim::sceneOfRun(run, std::nullopt);
  } else {
    discsim::CaseConfig config;
    config.set("run.fill_degree_percent", discsim::CaseValue(fd));
    const auto world = discsim::makeDiscWorld(config.toDiscCase());
    scene = discsim::sceneOf(*world, config, 0.0);
    // Rigid rotation at 20 rpm, so that the speed colouring has a range.
    scene.pan.angularSpeed = 2.0943951023931953;
    for (std::size_t i = 0; i < scene.size(); ++i)
      scene.velocity[i] = scene.pan.wallVelocity(scene.position[i]);
  }
  const auto start = Clock::now();
  discsim::render::Renderer renderer;
  const double contextTime = seconds(start);
  std::printf("# bench_render: %zu beads, %d x %d px, front view, median of %d (%s)\n",
              scene.size(), size, size, repeat, renderer.description().c_str());
  std::printf("context creation %.3f s\n", contextTime);
  std::printf("%-10s %10s %10s %10s\n", "coloring", "render_s", "min_s", "png_s");
  discsim::render::RenderOptions options;
  options.width = options.height = size;
  const auto tmp = std::filesystem::temp_directory_path() / "discsim-bench-render.png";
  for (const auto coloring :
       {discsim::render::Coloring::Photo, discsim::render::Coloring::Speed,
        discsim::render::Coloring::Layer, discsim::render::Coloring::Contacts}) {
    options.coloring = coloring;
    renderer.render(scene, options);  // warm-up: shader compilation, buffers
    std::vector<double> times, pngTimes;
    for (int k = 0; k < repeat; ++k) {
      const auto t0 = Clock::now();
      const discsim::render::Image image = renderer.render(scene, options);
      times.push_back(seconds(t0));
      const auto t1 = Clock::now();
      discsim::render::writePng(tmp, image, discsim::render::imageMetadata(scene, options));
      pngTimes.push_back(seconds(t1));
    }
    std::printf("%-10s %10.3f %10.3f %10.3f\n", discsim::render::coloringName(coloring),
                median(times), *std::min_element(times.begin(), times.end()), median(pngTimes));
  }
  std::filesystem::remove(tmp);
  return 0;
}
