# Simulator plugin `bullet`: Bullet's Featherstone btMultiBody in double precision (Debian's
# libbullet-dev, pkg-config bullet-float64). Skipped when that is not installed.
if(TARGET PkgConfig::BULLET)
  romopt_add_plugin(NAME bullet KIND simulator
    SOURCES bullet_plugin.cpp bullet_simulator.cpp bullet_model.cpp distance_constraint.cpp
    LIBS PkgConfig::BULLET)
else()
  message(STATUS "bullet-float64 not found: the bullet simulator plugin is not built (apt-get install libbullet-dev)")
endif()
