# viewer: the result viewer page (three.js, every body's pose from forward kinematics; docs/viewer.md).
# The page's template is embedded into romopt_core as a header written at configure time (an edit
# of viewer_page.html reconfigures); three.min.js (Debian's libjs-three) is read when a page is
# written, from ROMOPT_THREE_JS (found in cmake/RomoptDependencies.cmake).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer_page.html)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/viewer_page.html _viewer_page)
string(FIND "${_viewer_page}" ")romopt_embed\"" _bad)
if(NOT _bad EQUAL -1)
  message(FATAL_ERROR "viewer_page.html contains the raw-string delimiter )romopt_embed\"")
endif()
set(_viewer_page_h ${PROJECT_BINARY_DIR}/core/generated/romopt/viewer/viewer_page.h)
file(WRITE ${_viewer_page_h}.tmp "// Generated from core/romopt/viewer/viewer_page.html - do not edit.\n#pragma once\n\nnamespace romopt_embedded {\ninline constexpr const char kViewerPage[] = R\"romopt_embed(${_viewer_page})romopt_embed\";\n}  // namespace romopt_embedded\n")
file(COPY_FILE ${_viewer_page_h}.tmp ${_viewer_page_h} ONLY_IF_DIFFERENT)
target_sources(romopt_core PRIVATE viewer.cpp)
target_compile_definitions(romopt_core PRIVATE ROMOPT_THREE_JS="${ROMOPT_THREE_JS}")
