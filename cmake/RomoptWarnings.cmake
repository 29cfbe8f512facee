# Warnings for the project's own targets (not for third-party headers, included as SYSTEM).
add_library(romopt_warnings INTERFACE)
target_compile_options(romopt_warnings INTERFACE -Wall -Wextra)
if(ROMOPT_NATIVE)
  add_compile_options(-march=native)
endif()
