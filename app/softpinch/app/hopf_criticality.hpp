// The criticality of the Hopf point c_φ* (analysis/hopf_normal_form.hpp): the "criticality"
// block of stability.json's "hopf" (docs/outputs.md), for the command and Python alike.
#pragma once

#include <nlohmann/json.hpp>

#include "softpinch/analysis/hopf.hpp"
#include "softpinch/analysis/hopf_normal_form.hpp"

namespace softpinch::app {

// The normal form of the spin mode at c_φ* on the equilibrium X of m, where H is located;
// null otherwise.
nlohmann::json hopf_criticality_json(const Model& m, const Configuration<double>& X, const analysis::DampingHopf& h);

// From a normal form already computed (h for c_φ*'s derivative dRe λ/dc).
nlohmann::json criticality_json(const analysis::HopfNormalForm& f, const analysis::DampingHopf& h);

}  // namespace softpinch::app
