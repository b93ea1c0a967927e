# Extra drivers tests: the vantage-ouster tool on the shared recording, and bounded libFuzzer
# runs (clang, ASan + UBSan) of the packet and metadata parsers.
set(_drv_test_dir ${CMAKE_CURRENT_LIST_DIR})
set(_ouster_data ${VANTAGE_SHARED_DIR}/data/ouster)

if(TARGET vantage-ouster)
  add_test(NAME drivers_ouster_tool
           COMMAND ${_drv_test_dir}/ouster_tool_test.sh $<TARGET_FILE:vantage-ouster>
                   ${_ouster_data} ${CMAKE_CURRENT_BINARY_DIR}/ouster_tool_test)
  set_tests_properties(drivers_ouster_tool PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()

# The harnesses are compiled by clang directly (the project compiler may be GCC), from the same
# sources vantage_drivers uses.
set(VANTAGE_FUZZ_SECONDS 20 CACHE STRING "Seconds each ctest fuzz run lasts")
find_program(VANTAGE_CLANGXX NAMES clang++ clang++-14)
if(VANTAGE_CLANGXX)
  set(_ouster_dir ${PROJECT_SOURCE_DIR}/drivers/ouster)
  get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  file(GLOB _ouster_headers CONFIGURE_DEPENDS ${_ouster_dir}/*.h ${PROJECT_SOURCE_DIR}/core/*/*.h)
  set(_fuzz_flags -std=c++20 -O1 -g -fno-omit-frame-pointer
      -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
      -I${PROJECT_SOURCE_DIR})
  foreach(inc IN LISTS _eigen_inc)
    list(APPEND _fuzz_flags -isystem ${inc})
  endforeach()

  set(_fuzz_packet_srcs ${_ouster_dir}/fuzz/fuzz_packet.cpp ${_ouster_dir}/packet.cpp
      ${_ouster_dir}/metadata.cpp ${_ouster_dir}/scan_assembler.cpp ${_ouster_dir}/xyz_lut.cpp)
  set(_fuzz_metadata_srcs ${_ouster_dir}/fuzz/fuzz_metadata.cpp ${_ouster_dir}/metadata.cpp
      ${_ouster_dir}/packet.cpp ${_ouster_dir}/xyz_lut.cpp)
  set(_fuzz_bins)
  foreach(name packet metadata)
    set(_out ${CMAKE_BINARY_DIR}/bin/fuzz_ouster_${name})
    add_custom_command(
      OUTPUT ${_out}
      COMMAND ${VANTAGE_CLANGXX} ${_fuzz_flags} ${_fuzz_${name}_srcs} -o ${_out}
      DEPENDS ${_fuzz_${name}_srcs} ${_ouster_headers}
      COMMENT "clang libFuzzer harness fuzz_ouster_${name} (ASan, UBSan)"
      VERBATIM)
    list(APPEND _fuzz_bins ${_out})
    add_test(NAME drivers_fuzz_ouster_${name}
             COMMAND ${_ouster_dir}/fuzz/run_fuzzer.sh ${_out} ${VANTAGE_FUZZ_SECONDS}
                     ${CMAKE_CURRENT_BINARY_DIR}/fuzz_ouster_${name}
                     ${_ouster_dir}/fuzz/seeds/metadata_nested.json
                     ${_ouster_dir}/fuzz/seeds/metadata_flat.json
                     ${_ouster_data}/OS-1-64_sensor_config_reduced.json)
    set_tests_properties(drivers_fuzz_ouster_${name} PROPERTIES TIMEOUT 300 LABELS fuzz)
  endforeach()
  add_custom_target(drivers_fuzzers ALL DEPENDS ${_fuzz_bins})
else()
  message(STATUS "clang++ not found: the Ouster fuzz tests are not registered")
endif()
