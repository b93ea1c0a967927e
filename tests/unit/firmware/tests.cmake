add_test(NAME firmware_cli COMMAND ${CMAKE_CURRENT_LIST_DIR}/cli_test.sh $<TARGET_FILE:vantage>
         ${PROJECT_SOURCE_DIR})
