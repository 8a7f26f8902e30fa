# The three neural backends behind one interface (rtl: the Verilator model
# of rtl/ through its host port; hls: the C++ twin; float: the double
# precision reference) and the factory that builds them by name.
add_library(lockworm_engine STATIC backend.cpp float_backend.cpp rtl_host_port.cpp factory.cpp)
target_include_directories(lockworm_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(lockworm_engine SYSTEM PRIVATE ${VERILATOR_ROOT}/include)
target_link_libraries(lockworm_engine PUBLIC lockworm_hls lockworm_neural PRIVATE lockworm_rtl_model lockworm_warnings)
