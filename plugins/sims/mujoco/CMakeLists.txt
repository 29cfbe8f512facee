# Simulator plugin `mujoco`: MuJoCo (Debian's libmujoco-dev, 2.2.2), headless. Skipped when it is
# not installed. Debian's mujoco CMake config is unusable here (a missing qhull include directory,
# OpenGL dev packages), so the header and library are found directly.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  if(NOT TARGET romopt_mujoco_lib)
    add_library(romopt_mujoco_lib INTERFACE)
    target_include_directories(romopt_mujoco_lib SYSTEM INTERFACE ${MUJOCO_INCLUDE_DIR})
    target_link_libraries(romopt_mujoco_lib INTERFACE ${MUJOCO_LIBRARY})
  endif()
  romopt_add_plugin(NAME mujoco KIND simulator
    SOURCES mujoco_plugin.cpp mujoco_simulator.cpp mujoco_mjcf.cpp
    LIBS romopt_mujoco_lib)
else()
  message(STATUS "MuJoCo not found: the mujoco simulator plugin is not built (apt-get install libmujoco-dev)")
endif()
