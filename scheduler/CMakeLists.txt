#vantage_scheduler : clocks, task table, channels, perf counters.No robot code.
vantage_sources(sched_srcs ${CMAKE_CURRENT_SOURCE_DIR})
    add_library(vantage_scheduler STATIC ${sched_srcs})
        target_include_directories(vantage_scheduler PUBLIC ${PROJECT_SOURCE_DIR})
            target_link_libraries(vantage_scheduler PUBLIC
                                      Threads::Threads nlohmann_json::nlohmann_json spdlog::spdlog)
                vantage_warnings(vantage_scheduler)
