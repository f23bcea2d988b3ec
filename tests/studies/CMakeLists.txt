# The study engine: designs (Philox, Latin hypercube, scrambled Sobol), one sample, the
# parallel resumable runner, and proportions; every test links softpinch::studies only.
foreach(t sampling statistics study)
  softpinch_add_test(test_${t} softpinch::studies test_${t}.cpp)
endforeach()
