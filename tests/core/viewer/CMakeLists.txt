romopt_add_test(NAME test_viewer SOURCES viewer_test.cpp LABELS viewer)
add_dependencies(test_viewer romopt romopt_plugin_cassie romopt_plugin_five_link)
# Real results in headless Chromium (page_check.py): a five-link stride, the first 2 s of the quick
# track (Cassie, Bullet), a short model optimization and an evaluate grid point.
romopt_add_test(NAME test_viewer_browser SOURCES viewer_browser_test.cpp LABELS viewer)
add_dependencies(test_viewer_browser romopt romopt_plugin_five_link romopt_plugin_cassie romopt_plugin_ipopt
  romopt_plugin_processes romopt_plugin_monomial romopt_plugin_lip_dynamics romopt_plugin_composite
  romopt_plugin_rom_mpc romopt_plugin_active_set_qp romopt_plugin_sqp)
if(TARGET romopt_plugin_bullet)
  add_dependencies(test_viewer_browser romopt_plugin_bullet)
endif()
if(ROMOPT_CHROMIUM)
  target_compile_definitions(test_viewer_browser PRIVATE ROMOPT_CHROMIUM_PATH="${ROMOPT_CHROMIUM}")
endif()
