# compass-top: its frames, keys and snapshots without a terminal (unit), and the real program under
# tmux against compassd --simulate (integration).
compass_gtest(NAME test_top_view SOURCES test_top_view.cpp LIBS compass_top nlohmann_json::nlohmann_json LABELS unit)
compass_gtest(NAME test_top_e2e SOURCES test_top_e2e.cpp LIBS compass_fleet_readers nlohmann_json::nlohmann_json
              LABELS integration TIMEOUT 180)
add_dependencies(test_top_e2e compass-top compassd compass-sim)
