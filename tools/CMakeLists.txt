# Tools: the simulator (tools/sim, a platform backend), vantage-ouster, vantage-atsp,
# vantage-mon, the bench runner. Each folder with a CMakeLists.txt is one tool.
file(GLOB tool_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT tool_dirs)
foreach(dir IN LISTS tool_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
