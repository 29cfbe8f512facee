# One folder per plugin kind, one subfolder per plugin: plugins/<kind-folder>/<name>/CMakeLists.txt
# calls romopt_add_plugin(). Any subfolder with a CMakeLists.txt is built.
foreach(kind solvers bases robots sims controllers executors)
  file(GLOB children LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*)
  list(SORT children)
  foreach(child IN LISTS children)
    if(EXISTS ${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endforeach()
