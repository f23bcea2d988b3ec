// Uses one piece of each installed library: a scenario file read by softpinch::studies,
// the desired compression (MODEL.md §11) and the initial pose (§15) from softpinch::core,
// and the balance residual of that pose from softpinch::analysis. Exits non-zero unless
// the numbers are the documented ones.
#include <cmath>
#include <cstdio>
#include <exception>

#include "softpinch/analysis/equilibrium.hpp"
#include "softpinch/desired_compression.hpp"
#include "softpinch/pose.hpp"
#include "softpinch/io/scenario.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer SCENARIO.toml\n");
    return 2;
  }
  try {
    const softpinch::io::Scenario s = softpinch::io::load_scenario(argv[1]);
    const softpinch::DesiredCompression dxd = softpinch::desired_compression(s.params);
    const softpinch::Pose pose = softpinch::build_initial_pose(s.params, softpinch::io::resolved_pose(s));
    const softpinch::Model model(s.params, pose.X.q);
    const double balance = softpinch::analysis::balance_residual(model, pose.X);
    std::printf("F = %.6f N, dx_d = (%.6e, %.6e) m, pose residual %.2e m, balance residual %.3e\n", dxd.F, dxd.dx1,
                dxd.dx2, pose.residual, balance);
    // MODEL.md §11: F ≈ 2.2275 N, Δx_d1 = Δx_d2 ≈ 2.7249e-3 m; the pose is solved to
    // rounding; it is not a rest point, so the balance residual is not small.
    const bool ok = std::abs(dxd.F - 2.2275) < 1e-4 && std::abs(dxd.dx1 - 2.7249e-3) < 1e-7 &&
                    dxd.dx2 == dxd.dx1 && pose.residual < 1e-12 && std::isfinite(balance) && balance > 1e-6;
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
