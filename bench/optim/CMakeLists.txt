# Optimization benchmarks: one subfolder per group (qp/, nlp/, ...), each with a CMakeLists.txt
# calling romopt_add_bench().
file(GLOB children LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT children)
foreach(child IN LISTS children)
  if(IS_DIRECTORY ${child} AND EXISTS ${child}/CMakeLists.txt)
    add_subdirectory(${child})
  endif()
endforeach()
