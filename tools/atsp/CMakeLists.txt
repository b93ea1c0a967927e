# vantage-atsp: our ATSP solver (core/planning/atsp.h) on a TSPLIB file, result as JSON.
add_executable(vantage-atsp main.cpp)
target_link_libraries(vantage-atsp PRIVATE vantage_core CLI11::CLI11 nlohmann_json::nlohmann_json)
vantage_warnings(vantage-atsp)

