#!/usr/bin/env bash
# Installs discsim's build and test dependencies from Debian 12 packages (run as root).
set -euo pipefail
packages=(
  cmake g++ make pkg-config
  libbullet-dev      # broadphase and the kinematic pan body (double build: pkg-config bullet-float64)
  libeigen3-dev      # vectors and matrices
  libgtest-dev       # tests
  libcli11-dev       # command line
  libtomlplusplus-dev  # case files
  nlohmann-json3-dev # results (summary.json)
  python3-vtk9       # tests only: read VTU snapshots back
  liggghts           # the peer code: runs the exported deck in a test and in benchmarks
  clang-format       # the checked-in .clang-format, checked by scripts/check-format.sh
  libpng-dev         # render/: PNG files with text chunks
  libplplot-dev plplot-driver-cairo fonts-dejavu-core  # render/plot: PLplot's pngcairo device and its font
  libosmesa6-dev     # render/: headless OpenGL 3.3 core (OSMesa on Mesa's llvmpipe), no display or GPU
  libcairo2-dev      # render/overlay: colour bars, legends, captions and sheets of images
  libboost-math-dev  # doe: t and F distributions of the response-surface fits (Boost.Math)
  libopencv-imgproc-dev libopencv-imgcodecs-dev  # regimes/: classify and compare images (OpenCV 4: thresholds, morphology, contours, Hough circles; PNG/JPEG)
  clang libclang-rt-14-dev  # scripts/fuzz.sh: the libFuzzer targets of fuzz/ (clang, libFuzzer runtime)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "dependencies installed: ${packages[*]}"
