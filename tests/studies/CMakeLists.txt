# The study engine: designs (Philox, Latin hypercube, scrambled Sobol), one sample, the
# parallel resumable runner, proportions, and the table of sample columns against the docs; every test links softpinch::studies only.
foreach(t sampling statistics study_run study_file study_design design_record sample_columns sensitivity_design
          sensitivity_indices sensitivity_study)
  softpinch_add_test(test_${t} softpinch::studies test_${t}.cpp)
endforeach()
# The docs' table of samples.csv's columns is read from the source tree.
target_compile_definitions(test_sample_columns PRIVATE SOFTPINCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
