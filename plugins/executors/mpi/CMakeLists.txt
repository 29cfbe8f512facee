# Needs an MPI (Debian: libopenmpi-dev); without one the plugin is skipped (reported, and a
# configure error with ROMOPT_REQUIRE_ALL, in cmake/RomoptDependencies.cmake).
if(TARGET MPI::MPI_C)
  romopt_add_plugin(NAME mpi KIND executor SOURCES mpi_executor.cpp LIBS MPI::MPI_C ${CMAKE_DL_LIBS})
endif()
