# Simulator plugin `bullet`: Bullet's Featherstone btMultiBody in double precision (Debian's
# libbullet-dev, pkg-config bullet-float64). Skipped when that is not installed (reported, and a
# configure error with ROMOPT_REQUIRE_ALL, in cmake/RomoptDependencies.cmake).
if(TARGET PkgConfig::BULLET)
  romopt_add_plugin(NAME bullet KIND simulator
    SOURCES bullet_plugin.cpp bullet_simulator.cpp bullet_model.cpp distance_constraint.cpp
    LIBS PkgConfig::BULLET)
endif()
