# vantage_core: pure algorithms — no threads, clocks, I/O or DDS. Depends on nothing of ours.
vantage_sources(core_srcs ${CMAKE_CURRENT_SOURCE_DIR})
add_library(vantage_core STATIC ${core_srcs})
target_include_directories(vantage_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(vantage_core SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(vantage_core PUBLIC Eigen3::Eigen opencv_core opencv_imgproc
                                          ${OCTOMAP_LIBRARIES} PkgConfig::CCD)
vantage_warnings(vantage_core)
