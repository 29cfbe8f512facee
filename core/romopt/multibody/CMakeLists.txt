# multibody: templated rigid-body dynamics (headers) + URDF model building and AD derivatives.
target_sources(romopt_core PRIVATE model.cpp derivatives.cpp)
target_link_libraries(romopt_core PRIVATE PkgConfig::URDFDOM)
