// The double instantiations of the hot kernels, compiled once for every user.
#include "softpinch/closed_loop.hpp"

namespace softpinch {
template void compute_positions<double>(const Model&, const Configuration<double>&, Workspace<double>&);
template void compute_forward_dynamics<double>(const Model&, const Configuration<double>&, const Vec9<double>&,
                                               Workspace<double>&);
template void closed_loop_rhs<double>(const Model&, const StateVector<double>&, Workspace<double>&,
                                      StateVector<double>&);
}  // namespace softpinch
