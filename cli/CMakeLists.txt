# The lockworm command-line program (build/bin/lockworm).
add_executable(lockworm main.cpp)
target_link_libraries(lockworm PRIVATE lockworm_run lockworm_report lockworm_study lockworm_sweep CLI11::CLI11 lockworm_warnings)
# lockworm --version prints the project version.
target_compile_definitions(lockworm PRIVATE LOCKWORM_VERSION="${PROJECT_VERSION}")

# make install (cmake --install build --prefix PREFIX): the program, the
# shipped scenes, network files and sweep files, the documentation and, when the build found them, the
# published connectome tables (into the installed data folder that
# neural/connectome_tables.hpp looks in, so the installed program finds them
# wherever it is moved with its prefix; the project itself never holds a copy).
include(GNUInstallDirs)
if(EXISTS "${LOCKWORM_CONNECTOME_DIR}/neurons.csv")
  install(DIRECTORY ${LOCKWORM_CONNECTOME_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lockworm/connectome)
endif()
install(TARGETS lockworm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lockworm/scenes)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/networks/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lockworm/networks)
# Beside the scenes, which the sweep files name relative to themselves.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/sweeps/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lockworm/sweeps)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
