cmake_minimum_required(VERSION 3.22)
project(discsim VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
# Keep assertions in optimised test builds (RelWithDebInfo defines NDEBUG otherwise).
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
string(REPLACE "-O2" "-O3" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")

option(DISCSIM_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(DISCSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DISCSIM_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)
option(DISCSIM_FUZZ "libFuzzer targets in fuzz/ with ASan and UBSan (clang only; scripts/fuzz.sh)"
       OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
# sqrt needs no errno: without this GCC checks every square root's argument and branches to libm.
add_compile_options(-fno-math-errno)
# No fused multiply-adds: the vectorised pair law (contact_model/pair_batch.cpp) is built for
# several instruction sets and must give the same bits on each, and the same as the scalar law.
add_compile_options(-ffp-contract=off)
if(DISCSIM_WERROR)
  add_compile_options(-Werror)
endif()
if(DISCSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC 12 reports false "maybe-uninitialized" in libstdc++ (std::function, Eigen) once ASan
  # instruments it; the optimised non-sanitized build keeps the warning as an error.
  add_compile_options(-Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
  # One code path under the sanitizers: no per-CPU function versions (their ifunc resolvers run
  # at load time, before the sanitizer runtime is set up).
  add_compile_definitions(DISCSIM_NO_CLONES)
endif()
if(DISCSIM_NATIVE)
  add_compile_options(-march=native)
endif()
if(DISCSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DISCSIM_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++ cmake ...")
  endif()
  # Coverage instrumentation and the sanitizers on every library; fuzz/ links libFuzzer itself.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
# Double-precision Bullet (Debian's libbullet-dev ships both builds; the float64 one is ours).
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)

# contact_model: pure force laws, no dependency but Eigen.
add_library(discsim_contact STATIC
  contact_model/materials.cpp
  contact_model/contact_law.cpp
  contact_model/pair_batch.cpp
  contact_model/registry.cpp)
target_include_directories(discsim_contact PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The pair law's selects (Coulomb sliding, rolling limits) become vector blends only when GCC
# may evaluate both sides of a comparison without caring for floating-point traps; no value
# changes (no reassociation, no fast-math).
set_source_files_properties(contact_model/pair_batch.cpp physics/verlet_kernels.cpp
                            PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
target_link_libraries(discsim_contact PUBLIC Eigen3::Eigen)

# physics: particles, integrator, pan, Bullet broadphase (Bullet is private to it).
add_library(discsim_physics STATIC
  physics/particle_store.cpp
  physics/disc_geometry.cpp
  physics/neighbor_list.cpp
  physics/displacement_cells.cpp
  physics/pair_set.cpp
  physics/force_blocks.cpp
  physics/broadphase_bullet.cpp
  physics/time_step.cpp
  physics/filling.cpp
  physics/thread_pool.cpp
  physics/verlet_kernels.cpp
  physics/world.cpp
  physics/disc_setup.cpp
  physics/calibration.cpp
  physics/health_check.cpp)
target_link_libraries(discsim_physics PUBLIC discsim_contact PRIVATE PkgConfig::BULLET Threads::Threads)

find_package(tomlplusplus REQUIRED)
find_package(ZLIB REQUIRED)  # CRC-32 of the checkpoints
find_package(nlohmann_json 3.10 REQUIRED)

# regimes: analysis of simulation state and images (reads state, never the integrator).
file(GLOB REGIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/regimes/*.cpp)
add_library(discsim_regimes STATIC ${REGIME_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/physics/disc_geometry.h)
# OpenCV (core, imgproc, imgcodecs) for the image classifier (regimes/image_*, disc_detect,
# bed_mask, mask_compare). Debian ships OpenCVConfig.cmake only in the libopencv-dev
# metapackage (all modules); with just the three -dev packages of scripts/install-deps.sh the
# libraries are found directly and wrapped in the same imported targets.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
if(NOT OpenCV_FOUND)
  find_path(DISCSIM_OPENCV_INCLUDE opencv2/imgproc.hpp PATH_SUFFIXES opencv4 REQUIRED)
  set(OpenCV_LIBS)
  foreach(module core imgproc imgcodecs)
    find_library(DISCSIM_OPENCV_${module} opencv_${module} REQUIRED)
    add_library(opencv_${module} UNKNOWN IMPORTED)
    set_target_properties(opencv_${module} PROPERTIES IMPORTED_LOCATION ${DISCSIM_OPENCV_${module}}
                          INTERFACE_INCLUDE_DIRECTORIES ${DISCSIM_OPENCV_INCLUDE})
    list(APPEND OpenCV_LIBS opencv_${module})
  endforeach()
  message(STATUS "OpenCV: no OpenCVConfig.cmake, using ${DISCSIM_OPENCV_INCLUDE} and ${OpenCV_LIBS}")
endif()
target_link_libraries(discsim_regimes PUBLIC discsim_physics nlohmann_json::nlohmann_json ${OpenCV_LIBS})
set_target_properties(discsim_regimes PROPERTIES LINKER_LANGUAGE CXX)

# render: PNG files (libpng), plots (PLplot, its own library so that a plot does not pull in
# OSMesa) and images (OSMesa). They take plain data and never see the simulator.
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
add_library(discsim_png STATIC render/png_io.cpp)
target_include_directories(discsim_png PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(discsim_png PRIVATE PkgConfig::PNG)
add_library(discsim_plot STATIC render/plot.cpp)
target_include_directories(discsim_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(discsim_plot PRIVATE PkgConfig::PLPLOT)

pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
add_library(discsim_render STATIC
  render/gl_context.cpp
  render/scene.cpp
  render/camera.cpp
  render/coloring.cpp
  render/renderer.cpp
  render/overlay.cpp)
target_include_directories(discsim_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(discsim_render PUBLIC discsim_png Eigen3::Eigen PRIVATE PkgConfig::OSMESA PkgConfig::CAIRO)

# app: case files, runs, outputs, the command line's pieces (everything in app/ but main.cpp).
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
list(REMOVE_ITEM APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/app/large_pages.cpp)
add_library(discsim_app STATIC ${APP_SOURCES})
target_include_directories(discsim_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(discsim_app PUBLIC discsim_regimes discsim_physics discsim_render discsim_plot CLI11::CLI11 nlohmann_json::nlohmann_json)
target_link_libraries(discsim_app PUBLIC tomlplusplus::tomlplusplus PRIVATE ZLIB::ZLIB)

# doe: designs of experiments, campaigns (local and Slurm), response-surface fits, reports.
find_package(Boost 1.74 REQUIRED)  # Boost.Math (header-only): t and F distributions
file(GLOB DOE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/doe/*.cpp)
add_library(discsim_doe STATIC ${DOE_SOURCES})
target_link_libraries(discsim_doe PUBLIC discsim_app discsim_plot Boost::headers)

# Large blocks on huge pages (app/large_pages.cpp replaces operator new): only in the programs
# that step beds, never in the libraries.
add_library(discsim_large_pages OBJECT app/large_pages.cpp)
target_include_directories(discsim_large_pages PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/app)

add_executable(discsim app/main.cpp)
target_link_libraries(discsim PRIVATE discsim_large_pages discsim_app discsim_doe)

add_executable(bench_disc bench/bench_disc.cpp)
target_link_libraries(bench_disc PRIVATE discsim_large_pages discsim_app)
add_executable(bench_scaling bench/bench_scaling.cpp)
target_link_libraries(bench_scaling PRIVATE discsim_large_pages discsim_app)

add_executable(bench_render bench/bench_render.cpp)
target_link_libraries(bench_render PRIVATE discsim_app)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(DISCSIM_FUZZ)
  add_subdirectory(fuzz)
endif()
