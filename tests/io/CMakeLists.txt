# Checked all-or-nothing output files, the number grammar and formatter, JSON and trajectory writers,
# scenarios (TOML), progress, run limits and interrupts; every test links softpinch::io only.
foreach(t output_file output_folder input_text json_output number_format trajectory_csv scenario progress run_limits interrupt
          csv)
  softpinch_add_test(test_${t} softpinch::io test_${t}.cpp)
endforeach()
