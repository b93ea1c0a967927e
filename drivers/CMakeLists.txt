# vantage_drivers: hardware parsers and sources (Ouster, camera, odometry, detections, base).
# Depends on core (types) and scheduler (channels). Fuzz harnesses build separately (clang).
vantage_sources(drivers_srcs ${CMAKE_CURRENT_SOURCE_DIR} "/fuzz/")
add_library(vantage_drivers STATIC ${drivers_srcs})
target_link_libraries(vantage_drivers PUBLIC vantage_core vantage_scheduler
                      nlohmann_json::nlohmann_json PkgConfig::PCAP opencv_videoio opencv_imgcodecs
                      spdlog::spdlog)
vantage_warnings(vantage_drivers)
