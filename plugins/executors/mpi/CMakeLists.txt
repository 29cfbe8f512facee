# Needs an MPI (Debian: libopenmpi-dev); without one the plugin is skipped.
if(TARGET MPI::MPI_C)
  romopt_add_plugin(NAME mpi KIND executor SOURCES mpi_executor.cpp LIBS MPI::MPI_C ${CMAKE_DL_LIBS})
else()
  message(STATUS "romopt: no MPI found (install libopenmpi-dev); the mpi executor is not built")
endif()
