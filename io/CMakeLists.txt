# softpinch::io: what the commands read and write, on the core only. The checked writers
# (all-or-nothing files and folders), the one number formatter, JSON and CSV writing, the
# TOML scenario files, the gnuplot runner, progress lines, interrupts, run limits and exit
# codes.
softpinch_add_library(io SOURCES
  softpinch/io/output_file.cpp softpinch/io/input_text.cpp softpinch/io/number_format.cpp
  softpinch/io/json_output.cpp softpinch/io/trajectory_csv.cpp softpinch/io/scenario.cpp
  softpinch/io/toml_text.cpp softpinch/io/initial_state.cpp softpinch/io/gnuplot.cpp
  softpinch/io/progress.cpp softpinch/io/interrupt.cpp softpinch/io/run_limits.cpp
  softpinch/io/output_folder.cpp softpinch/io/csv.cpp)
# toml++ is public: the study file's reader (studies) shows values as io's toml_text does.
target_link_libraries(softpinch_io PUBLIC softpinch::core nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
target_compile_definitions(softpinch_io PRIVATE
  SOFTPINCH_SOURCE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/studies/scenarios"
  SOFTPINCH_INSTALL_SCENARIO_DIR="${CMAKE_INSTALL_FULL_DATADIR}/softpinch/scenarios")

