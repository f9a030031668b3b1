# Example programs: every examples/*.cpp is one program. examples/downstream/ is a separate CMake
# project (built by .ci/run against the installed package), not part of this build.
file(GLOB MOTH_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source IN LISTS MOTH_EXAMPLES)
  get_filename_component(name ${source} NAME_WE)
  add_executable(example_${name} ${source})
  set_target_properties(example_${name} PROPERTIES OUTPUT_NAME ${name})
  target_link_libraries(example_${name} PRIVATE moth_all)
  if(TARGET moth_opencv)
    target_compile_definitions(example_${name} PRIVATE MOTH_HAVE_OPENCV=1)
  endif()
  moth_set_warnings(example_${name})
endforeach()
