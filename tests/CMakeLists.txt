find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per source folder; each test file mirrors the file it tests.
file(GLOB CONTACT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/contact_model/*_test.cpp)
file(GLOB PHYSICS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/physics/*_test.cpp)

add_executable(contact_model_tests ${CONTACT_TESTS})
target_link_libraries(contact_model_tests PRIVATE discsim_physics GTest::gtest_main)
gtest_discover_tests(contact_model_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT DISCSIM_THREADS=1)

add_executable(physics_tests ${PHYSICS_TESTS})
target_link_libraries(physics_tests PRIVATE discsim_physics GTest::gtest_main)
gtest_discover_tests(physics_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 ENVIRONMENT DISCSIM_THREADS=1)

foreach(suite regimes app doe)
  file(GLOB SUITE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/*_test.cpp)
  if(SUITE_TESTS)
    add_executable(${suite}_tests ${SUITE_TESTS})
    target_link_libraries(${suite}_tests PRIVATE discsim_app discsim_doe GTest::gtest_main)
    target_compile_definitions(${suite}_tests PRIVATE DISCSIM_BINARY="$<TARGET_FILE:discsim>"
                               DISCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${suite}_tests discsim)
    gtest_discover_tests(${suite}_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 ENVIRONMENT DISCSIM_THREADS=1)
  endif()
endforeach()

# render: plots, PNG files and images (no display needed).
file(GLOB RENDER_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render/*_test.cpp)
add_executable(render_tests ${RENDER_TESTS})
target_link_libraries(render_tests PRIVATE discsim_render discsim_plot discsim_png GTest::gtest_main)
target_compile_definitions(render_tests PRIVATE DISCSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# app/large_pages.cpp replaces operator new, so it is tested in an executable of its own.
add_executable(large_pages_tests large_pages/large_pages_test.cpp)
target_link_libraries(large_pages_tests PRIVATE discsim_large_pages GTest::gtest_main)
gtest_discover_tests(large_pages_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
