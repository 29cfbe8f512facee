# Simulator plugin `mujoco`: MuJoCo (Debian's libmujoco-dev, 2.2.2), headless. Skipped when it is
# not installed (a configure error with ROMOPT_REQUIRE_ALL). Debian's mujoco CMake config is
# unusable here (a missing qhull include directory, OpenGL dev packages), so the header and library
# are found directly; paths given by hand (-DMUJOCO_LIBRARY=...) must exist.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY AND EXISTS "${MUJOCO_INCLUDE_DIR}/mujoco/mujoco.h"
   AND EXISTS "${MUJOCO_LIBRARY}")
  if(NOT TARGET romopt_mujoco_lib)
    add_library(romopt_mujoco_lib INTERFACE)
    target_include_directories(romopt_mujoco_lib SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
    target_link_libraries(romopt_mujoco_lib INTERFACE ${MUJOCO_LIBRARY})
  endif()
  romopt_add_plugin(NAME mujoco KIND simulator
    SOURCES mujoco_plugin.cpp mujoco_simulator.cpp mujoco_mjcf.cpp
    LIBS romopt_mujoco_lib)
else()
  romopt_missing("MuJoCo (mujoco/mujoco.h: ${MUJOCO_INCLUDE_DIR}, libmujoco: ${MUJOCO_LIBRARY})" libmujoco-dev
    "the mujoco simulator plugin and the tests that use it are not built")
endif()
