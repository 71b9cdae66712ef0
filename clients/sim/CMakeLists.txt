# compass-sim: simulated compasses (firmware core over the register-level models) on pty/stdout/TCP.
add_executable(compass-sim main.cpp sim_options.cpp sim_device.cpp uart_model.cpp file_flash.cpp links.cpp
                           load_generator.cpp)
target_link_libraries(compass-sim PRIVATE compass_device compass_sim_models compass_wmm compass_version)
target_include_directories(compass-sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
compass_warnings(compass-sim)
# FileFlash derives from SimFlash, which the portable core builds without RTTI.
if(NOT COMPASS_SANITIZE)
  set_source_files_properties(file_flash.cpp PROPERTIES COMPILE_OPTIONS -fno-rtti)
endif()
