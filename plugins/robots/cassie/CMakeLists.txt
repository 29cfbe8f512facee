# Robot plugin `cassie`: the fixed-spring Cassie and, as option springs "free", the springy plant
# (URDFs and specs embedded at build time).
include(${CMAKE_CURRENT_SOURCE_DIR}/../RobotEmbed.cmake)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/cassie_data.h)
romopt_robot_embed(OUT ${gen} SYMBOLS kCassieUrdf kCassieSpec kCassieSpringsUrdf kCassieSpringsSpec
                   FILES cassie.urdf cassie.spec.json cassie_springs.urdf cassie_springs.spec.json)
romopt_add_plugin(NAME cassie KIND robot SOURCES cassie.cpp ${gen})
target_include_directories(romopt_plugin_cassie PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
install(FILES cassie.urdf cassie.spec.json cassie_springs.urdf cassie_springs.spec.json DESTINATION ${CMAKE_INSTALL_DATADIR}/romopt/robots)
