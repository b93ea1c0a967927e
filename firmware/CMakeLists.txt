# firmware: the vantage process — task table, config, mission lifecycle, outputs, DDS, systemd.
# vantage_config (YAML into config structs) depends on nothing of ours, so tools can use it.
vantage_sources(config_srcs ${CMAKE_CURRENT_SOURCE_DIR}/config)
add_library(vantage_config STATIC ${config_srcs})
target_include_directories(vantage_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vantage_config PUBLIC yaml-cpp)
vantage_warnings(vantage_config)

vantage_sources(firmware_srcs ${CMAKE_CURRENT_SOURCE_DIR} "/config/" "/main\\.cpp$")
add_library(vantage_firmware STATIC ${firmware_srcs})
target_compile_definitions(vantage_firmware PUBLIC
  VANTAGE_VERSION="${PROJECT_VERSION}" VANTAGE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(vantage_firmware PUBLIC vantage_config vantage_core vantage_scheduler
                      vantage_drivers CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json
                      PkgConfig::SYSTEMD)
if(TARGET vantage_sim)
  target_link_libraries(vantage_firmware PUBLIC vantage_sim)
endif()
vantage_warnings(vantage_firmware)

add_executable(vantage main.cpp)
target_link_libraries(vantage PRIVATE vantage_firmware)
vantage_warnings(vantage)
