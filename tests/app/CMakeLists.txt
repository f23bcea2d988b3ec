# The commands' computations and outputs, called as a library: simulate, the continuation of
# X_d on the pinch, the Hopf curve's files, the study maps, the viewer's data; every test
# links softpinch::app only.
foreach(t simulate continuation_pinch hopf_curve_files hopf_criticality study_maps study view track orbit)
  softpinch_add_test(test_${t} softpinch::app test_${t}.cpp)
endforeach()
