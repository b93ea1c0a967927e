# End-to-end: the construction mission (Spot, 5 m grid, 3.5 m range) run twice at once through
# the whole process — simulator packets through the Ouster decoder, fusion, object models,
# planner, safety task — checked against the acceptance figures and for determinism.
add_test(NAME mission_construction
         COMMAND python3 ${CMAKE_CURRENT_LIST_DIR}/mission_test.py --vantage $<TARGET_FILE:vantage>
                 --config ${PROJECT_SOURCE_DIR}/config/missions/construction.yaml
                 --work ${CMAKE_BINARY_DIR}/mission_construction
                 # Issue 7 asks for vp_completeness = 1.0: all 40 expected sectors (38 before
                 # the last sweep's goals deeper in, its turns checked for the box's corners and
                 # its paths planned from a standing robot; 37 before the sweep, 36 before Spot
                 # stepped sideways into strips it fits only lengthwise, 31 before abandoned
                 # sectors were tried again at the end). The run is deterministic for a build
                 # on one machine; no false-positive object model (the stud wall's studs made 9
                 # before fusion's mask-share test).
                 --min-vp 1.0 --max-false-positives 0)
set_tests_properties(mission_construction PROPERTIES TIMEOUT 1200 LABELS mission COST 10000)

# Stopped from outside: SIGTERM aborts with every output written, kill -9 leaves whole files.
add_test(NAME mission_signals
         COMMAND python3 ${CMAKE_CURRENT_LIST_DIR}/mission_signals_test.py
                 --vantage $<TARGET_FILE:vantage>
                 --config ${PROJECT_SOURCE_DIR}/config/missions/construction.yaml
                 --work ${CMAKE_BINARY_DIR}/mission_signals)
set_tests_properties(mission_signals PROPERTIES TIMEOUT 900 LABELS mission COST 5000)

# Hardware in the loop on one machine: vantage-sim hil (Ouster UDP, odometry and camera over
# DDS) against vantage with platform hil on the realtime clock, cmd_vel back over DDS.
add_test(NAME mission_hil
         COMMAND python3 ${CMAKE_CURRENT_LIST_DIR}/hil_test.py --vantage $<TARGET_FILE:vantage>
                 --sim $<TARGET_FILE:vantage-sim>
                 --config ${PROJECT_SOURCE_DIR}/config/missions/construction.yaml
                 --dds-config ${PROJECT_SOURCE_DIR}/config/dds/loopback.xml
                 --work ${CMAKE_BINARY_DIR}/mission_hil)
# Real time: run alone, so that a lockstep mission on the other core does not starve it.
set_tests_properties(mission_hil PROPERTIES TIMEOUT 300 LABELS mission COST 3000 RUN_SERIAL TRUE)

# The bench runner (tools/bench) on short capped construction runs of the real vantage.
add_test(NAME bench_runner
         COMMAND python3 ${CMAKE_CURRENT_LIST_DIR}/bench_test.py
                 --bench ${PROJECT_SOURCE_DIR}/tools/bench --vantage $<TARGET_FILE:vantage>
                 --work ${CMAKE_BINARY_DIR}/bench_runner)
set_tests_properties(bench_runner PROPERTIES TIMEOUT 600 LABELS mission COST 1000)
