# Robot plugin `five_link`: the planar five-link walker (URDF and spec embedded at build time).
include(${CMAKE_CURRENT_SOURCE_DIR}/../RobotEmbed.cmake)
set(gen ${CMAKE_CURRENT_BINARY_DIR}/generated/five_link_data.h)
romopt_robot_embed(OUT ${gen} SYMBOLS kFiveLinkUrdf kFiveLinkSpec FILES five_link.urdf five_link.spec.json)
romopt_add_plugin(NAME five_link KIND robot SOURCES five_link.cpp ${gen})
target_include_directories(romopt_plugin_five_link PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
install(FILES five_link.urdf five_link.spec.json DESTINATION ${CMAKE_INSTALL_DATADIR}/romopt/robots)
