# vantage-ouster: inspect, export and replay Ouster recordings (info | xyz | replay).
add_executable(vantage-ouster main.cpp)
target_link_libraries(vantage-ouster PRIVATE vantage_drivers CLI11::CLI11
                      nlohmann_json::nlohmann_json)
vantage_warnings(vantage-ouster)
