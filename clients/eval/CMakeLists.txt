# compass-eval: a dispatcher plus one cmd_<name>.cpp per subcommand (picked up automatically).
add_library(compass_eval_lib STATIC accuracy_parameters.cpp broad_trial.cpp in_run_parameters.cpp)
target_include_directories(compass_eval_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(compass_eval_lib PUBLIC compass_core_headers compass_fusion ZLIB::ZLIB)
compass_warnings(compass_eval_lib)

file(GLOB eval_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(compass-eval main.cpp command_registry.cpp ${eval_commands})
target_link_libraries(compass-eval PRIVATE compass_eval_lib compass_ahrs compass_thesis compass_wmm compass_baro compass_version
                      nlohmann_json::nlohmann_json)
compass_warnings(compass-eval)
# calibration and turntable subcommands (h-calib): the simulated unit and host fusion.
target_sources(compass-eval PRIVATE sim_pipeline.cpp turntable_pipelines.cpp device_loop.cpp)
target_sources(compass-eval PRIVATE calibration_recording.cpp)  # h-calfit: the user's calibration recording
set_source_files_properties(calibration_recording.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
target_link_libraries(compass-eval PRIVATE compass_fusion compass_sim_models compass_core_drivers compass_device)
# The sim models are built without RTTI: UBSan's vptr check must not look for their typeinfo.
set_source_files_properties(sim_pipeline.cpp device_loop.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
# Temperature calibration of the simulated unit (h-thermal); it reads the models' drawn errors.
target_sources(compass-eval PRIVATE thermal_calibration.cpp)
set_source_files_properties(thermal_calibration.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
# The simulator's named scenarios through the host fusion (cmd_scenarios); reads the models' drawn errors.
target_sources(compass-eval PRIVATE scenario_run.cpp)
set_source_files_properties(scenario_run.cpp cmd_scenarios.cpp PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
