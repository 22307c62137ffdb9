// Builds any law of the library from plain parameters, by name.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "math/adaptive_ilc_law.hpp"
#include "math/pd_ilc_law.hpp"

namespace pam::math {

enum class LawKind { Blf, Unconstrained, FixedLayer, PdIlc };

struct LawParams {
  LawKind kind = LawKind::Blf;
  AdaptiveLawParams adaptive;
  PdIlcParams pd;
};

// Every law's name, in this order: "blf", "unconstrained", "fixed-layer", "pd-ilc" (the one list: the
// schema's choices, pam-sim --law all); the first three are the paper's (pam-sim --law paper).
const std::vector<std::string>& law_names();
const std::vector<std::string>& paper_law_names();
std::optional<LawKind> law_kind_from_name(const std::string& name);
const char* law_name(LawKind kind) noexcept;
std::unique_ptr<ControlLaw> make_law(const LawParams& params);

}  // namespace pam::math
