# libFuzzer targets (DISCSIM_FUZZ=ON, clang): one per input format discsim reads. Run them with
# scripts/fuzz.sh; inputs they found live in fuzz/regressions/<target>/ and are replayed by
# tests/app/fuzz_regression_test.cpp in the normal build.

# The case file and its command-line options, without the rest of app/ (render, OSMesa, plots).
add_library(discsim_fuzz_case STATIC ${PROJECT_SOURCE_DIR}/app/case_file.cpp
                                     ${PROJECT_SOURCE_DIR}/app/case_options.cpp)
target_include_directories(discsim_fuzz_case PUBLIC ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(discsim_fuzz_case PUBLIC discsim_physics CLI11::CLI11
                                               tomlplusplus::tomlplusplus)
# The checkpoint container of `discsim run` (RunState and World state behind CRC-32s).
add_library(discsim_fuzz_checkpoint STATIC ${PROJECT_SOURCE_DIR}/app/checkpoint.cpp)
target_include_directories(discsim_fuzz_checkpoint PUBLIC ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(discsim_fuzz_checkpoint PUBLIC discsim_physics PRIVATE ZLIB::ZLIB)

function(discsim_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND DISCSIM_FUZZ_TARGETS ${name})
  set(DISCSIM_FUZZ_TARGETS ${DISCSIM_FUZZ_TARGETS} PARENT_SCOPE)
endfunction()

# Every target includes fuzz/harness.h (which the regression test shares), so links all of them.
foreach(target fuzz_case_file fuzz_cli_values fuzz_png fuzz_checkpoint fuzz_run_checkpoint)
  discsim_fuzz_target(${target} discsim_fuzz_case discsim_fuzz_checkpoint discsim_png)
endforeach()
# The image loader of classify/compare comes with regimes/image_io.h (branch images); its
# fuzz/image_harness.h includes fuzz/harness.h.
if(EXISTS ${PROJECT_SOURCE_DIR}/regimes/image_io.h)
  discsim_fuzz_target(fuzz_image_loader discsim_regimes discsim_fuzz_case discsim_fuzz_checkpoint
                      discsim_png)
endif()

add_custom_target(fuzz_targets)
add_dependencies(fuzz_targets ${DISCSIM_FUZZ_TARGETS})
