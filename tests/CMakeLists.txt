# Tests mirror the source tree: tests/unit/<area>/ builds test_<area>, linked to that area.
# tests/integration/ runs whole missions; tests/bench/ is vantage_microbench (not in ctest).
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

set(VANTAGE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH
    "Folder with the shared recordings (data/ouster/...); tests skip where it is absent")

function(vantage_test_binary name dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             VANTAGE_SHARED_DIR="${VANTAGE_SHARED_DIR}")
  vantage_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

if(VANTAGE_BUILD_TESTS)
  vantage_test_binary(test_scheduler ${CMAKE_CURRENT_SOURCE_DIR}/unit/scheduler vantage_scheduler)
  vantage_test_binary(test_core ${CMAKE_CURRENT_SOURCE_DIR}/unit/core vantage_core)
  vantage_test_binary(test_drivers ${CMAKE_CURRENT_SOURCE_DIR}/unit/drivers vantage_drivers)
  if(TARGET vantage_sim)
    vantage_test_binary(test_sim ${CMAKE_CURRENT_SOURCE_DIR}/unit/sim vantage_sim)
    target_compile_definitions(test_sim PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
  vantage_test_binary(test_firmware ${CMAKE_CURRENT_SOURCE_DIR}/unit/firmware vantage_firmware)
  vantage_test_binary(test_integration ${CMAKE_CURRENT_SOURCE_DIR}/integration vantage_firmware)

  # An area may add further tests (fuzz runs, scripted checks) in tests/unit/<area>/tests.cmake.
  file(GLOB extra_test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*/tests.cmake
       ${CMAKE_CURRENT_SOURCE_DIR}/integration/tests.cmake)
  list(SORT extra_test_files)
  foreach(f IN LISTS extra_test_files)
    include(${f})
  endforeach()

  # The dependency direction of DESIGN.md, checked on the includes as well as the link graph.
  add_test(NAME layering COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering.sh ${PROJECT_SOURCE_DIR})
endif()

if(VANTAGE_BUILD_BENCH)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(bench_srcs)
    add_executable(vantage_microbench ${bench_srcs})
    target_link_libraries(vantage_microbench PRIVATE vantage_firmware benchmark::benchmark
                          benchmark::benchmark_main)
    target_compile_definitions(vantage_microbench PRIVATE VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                               VANTAGE_SHARED_DIR="${VANTAGE_SHARED_DIR}")
    vantage_warnings(vantage_microbench)
  endif()
endif()
