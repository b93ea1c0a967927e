# tools/sim: the simulator. vantage_sim is the platform backend the firmware links for
# `platform: sim` (worlds, Embree sensors, robot, ground truth); vantage-sim is the CLI
# (render, topdown, gt, hil).
file(GLOB_RECURSE sim_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER sim_srcs EXCLUDE REGEX "/main\\.cpp$")
pkg_check_modules(LIBXML2 REQUIRED IMPORTED_TARGET libxml-2.0)
add_library(vantage_sim STATIC ${sim_srcs})
target_include_directories(vantage_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(vantage_sim PRIVATE
  VANTAGE_SIM_SCENE_DIR="${PROJECT_SOURCE_DIR}/config/scenes"
  VANTAGE_SIM_ROBOT_DIR="${PROJECT_SOURCE_DIR}/config/robots")
target_link_libraries(vantage_sim PUBLIC vantage_core vantage_drivers vantage_config vantage_dds embree
                      assimp::assimp ${OpenCV_LIBS} PkgConfig::CCD PkgConfig::LIBXML2
                      Threads::Threads)
vantage_warnings(vantage_sim)

add_executable(vantage-sim main.cpp)
target_link_libraries(vantage-sim PRIVATE vantage_sim CLI11::CLI11)
vantage_warnings(vantage-sim)
