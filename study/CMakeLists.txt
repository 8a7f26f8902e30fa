# Measured studies of the simulator: `lockworm bench tradeoffs`, the
# speed/accuracy trade-off of every knob (docs/tradeoffs.md), `lockworm
# bench gait`, the gait from water to agar (docs/locomotion.md), and
# `lockworm bench speed`, the closed loop's speed (docs/performance.md), and
# `lockworm bench chemotaxis` and `thermotaxis`, the plate assays, and
# `lockworm bench habituation`, tap trains (docs/navigation.md).
add_library(lockworm_study STATIC tradeoffs.cpp gait.cpp plate_assay.cpp chemotaxis.cpp thermotaxis.cpp habituation.cpp
                                  speed.cpp study_files.cpp bench_command.cpp)
target_include_directories(lockworm_study PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_study PUBLIC lockworm_run CLI11::CLI11
                      PRIVATE lockworm_engine lockworm_warnings)
