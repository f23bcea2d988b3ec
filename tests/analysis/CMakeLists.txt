# Equilibria (minimising movement with Ipopt and NLopt, Newton polish, exact derivatives,
# Ipopt from several threads at once), linearised stability, equilibrium branches,
# continuation of equilibrium families (analytic problems), and the Hopf point of the spin
# mode; every test links softpinch::analysis only.
foreach(t equilibrium ipopt_threads stability equilibrium_branch continuation continuation_ends continuation_path_error
          hopf hopf_normal_form stop_request
          family_member spin_windows section_return spin_envelope family_track paper_claims
          orbit_shooting closed_loop_orbit orbit_continuation)
  softpinch_add_test(test_${t} softpinch::analysis test_${t}.cpp)
endforeach()
