# Physics of the core model, one file per stage; every test links softpinch::core only.
foreach(t kinematics contact constraints dynamics controller energy desired_compression parameter_derivatives
          pose integrator dop853 rodas4 ros34pw2 stiffness_switching closed_loop_jacobian stable_step simulator simulator_checks bracketed_root number_text)
  softpinch_add_test(test_${t} softpinch::core test_${t}.cpp)
endforeach()

# The hot path allocates nothing: Eigen's own malloc check is armed in this test only
# (it needs assertions on, hence -UNDEBUG), and the test also counts every malloc.
softpinch_add_test(test_allocation softpinch::core test_allocation.cpp)
target_compile_definitions(test_allocation PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(test_allocation PRIVATE -UNDEBUG)
