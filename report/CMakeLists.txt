# The run report (report.html): the C++ side reads a run folder and embeds
# its data; the page's JavaScript (web/) is bundled by esbuild at build time
# and compiled in as a generated source, so the program needs nothing beside
# it at run time.
#
# npm installs into a copy of web/package.json and package-lock.json in the
# build tree (npm ci, re-run when the lock file changes), so the source tree
# stays clean and two build trees never share a node_modules.
find_program(LOCKWORM_NODE node REQUIRED)
find_program(LOCKWORM_NPM npm REQUIRED)

set(LOCKWORM_WEB_DIR ${PROJECT_SOURCE_DIR}/web)
set(LOCKWORM_NPM_DIR ${CMAKE_CURRENT_BINARY_DIR}/npm CACHE INTERNAL "npm ci of web/ (node_modules for the bundle and the browser test)")
file(MAKE_DIRECTORY ${LOCKWORM_NPM_DIR})

set(npm_stamp ${LOCKWORM_NPM_DIR}/npm-ci.stamp)
add_custom_command(
  OUTPUT ${npm_stamp}
  COMMAND ${CMAKE_COMMAND} -E copy ${LOCKWORM_WEB_DIR}/package.json ${LOCKWORM_WEB_DIR}/package-lock.json ${LOCKWORM_NPM_DIR}
  COMMAND ${LOCKWORM_NPM} ci --no-audit --no-fund --loglevel=error
  COMMAND ${CMAKE_COMMAND} -E touch ${npm_stamp}
  DEPENDS ${LOCKWORM_WEB_DIR}/package.json ${LOCKWORM_WEB_DIR}/package-lock.json
  WORKING_DIRECTORY ${LOCKWORM_NPM_DIR}
  COMMENT "npm ci for the report page (web/package-lock.json)"
  VERBATIM)
add_custom_target(lockworm_npm DEPENDS ${npm_stamp})

file(GLOB_RECURSE web_sources CONFIGURE_DEPENDS ${LOCKWORM_WEB_DIR}/src/*.js ${LOCKWORM_WEB_DIR}/src/*.css)
set(bundle_js ${CMAKE_CURRENT_BINARY_DIR}/report_bundle.js)
set(bundle_cpp ${CMAKE_CURRENT_BINARY_DIR}/report_bundle.cpp)
add_custom_command(
  OUTPUT ${bundle_cpp} ${bundle_js}
  COMMAND ${LOCKWORM_NODE} ${LOCKWORM_WEB_DIR}/build.mjs --node-modules ${LOCKWORM_NPM_DIR}/node_modules
          --out ${bundle_js} --cpp ${bundle_cpp}
  DEPENDS ${npm_stamp} ${LOCKWORM_WEB_DIR}/build.mjs ${web_sources}
  COMMENT "esbuild: the report page's script, as a C++ source"
  VERBATIM)

add_library(lockworm_report STATIC report.cpp ${bundle_cpp})
target_include_directories(lockworm_report PUBLIC ${PROJECT_SOURCE_DIR})
# scene: the scene parser; analysis: the kymograph's curvature; neural: its
# CSV reader (stimuli.csv); atomic_file: the page is written, then renamed
# (run/atomic_file.hpp); tables: the HDF5 reader (run.h5).
target_link_libraries(lockworm_report PUBLIC lockworm_scene PRIVATE lockworm_analysis lockworm_neural lockworm_physics
                      lockworm_anatomy lockworm_atomic_file lockworm_tables nlohmann_json::nlohmann_json lockworm_warnings)
