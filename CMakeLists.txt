# vantage — onboard semantic exploration and dense mapping controller.
# One library per area; the link graph enforces DESIGN.md's dependency direction:
#   core, scheduler, config: nothing of ours · drivers: core + scheduler
#   tools/sim: core + drivers + config · firmware: everything.
cmake_minimum_required(VERSION 3.25)
project(vantage VERSION 0.1.0 LANGUAGES C CXX)  # C: idlc generates .c files

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

set(VANTAGE_SANITIZE "" CACHE STRING "Sanitizers: '' | 'address,undefined' | 'thread'")
option(VANTAGE_BUILD_TESTS "Build the unit and integration tests" ON)
option(VANTAGE_BUILD_BENCH "Build vantage_microbench (Google Benchmark)" ON)

if(VANTAGE_SANITIZE)
  if(NOT VANTAGE_SANITIZE MATCHES "^(address,undefined|undefined,address|address|undefined|thread)$")
    message(FATAL_ERROR "VANTAGE_SANITIZE='${VANTAGE_SANITIZE}': use 'address,undefined' or 'thread'")
  endif()
  add_compile_options(-fsanitize=${VANTAGE_SANITIZE} -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${VANTAGE_SANITIZE})
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(octomap REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(CycloneDDS REQUIRED)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

# Our code builds with every warning as an error; third-party headers are included as SYSTEM.
function(vantage_warnings target)
  # -Wno-restrict: GCC 12 reports false positives in std::string concatenation at -O3
  # (GCC PR 105329).
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror -Wno-restrict)
endfunction()

# Sources of an area: every .cpp below DIR except those under EXCLUDE folders (mains, tests).
function(vantage_sources out dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*.cpp ${dir}/*.c)
  foreach(ex IN LISTS ARGN)
    list(FILTER srcs EXCLUDE REGEX "${ex}")
  endforeach()
  set(${out} ${srcs} PARENT_SCOPE)
endfunction()

add_subdirectory(scheduler)
add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(tools)
add_subdirectory(firmware)
if(VANTAGE_BUILD_TESTS OR VANTAGE_BUILD_BENCH)
  enable_testing()
  add_subdirectory(tests)
endif()

# `cmake --install build --prefix /opt/vantage`: the programs, the shipped configuration and
# the systemd unit (copied into /etc/systemd/system by the operator, see README).
install(TARGETS vantage vantage-ouster vantage-atsp RUNTIME DESTINATION bin)
if(TARGET vantage-sim)
  install(TARGETS vantage-sim RUNTIME DESTINATION bin)
endif()
install(DIRECTORY config/ DESTINATION share/vantage/config)
install(FILES firmware/systemd/vantage.service DESTINATION share/vantage/systemd)
install(FILES README.md LICENSE DESTINATION .)
