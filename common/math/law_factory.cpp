#include "math/law_factory.hpp"

namespace pam::math {

const std::vector<std::string>& law_names() {
  static const std::vector<std::string> names = {law_name(LawKind::Blf), law_name(LawKind::Unconstrained),
                                                 law_name(LawKind::FixedLayer), law_name(LawKind::PdIlc)};
  return names;
}

const std::vector<std::string>& paper_law_names() {
  static const std::vector<std::string> names(law_names().begin(), law_names().begin() + 3);
  return names;
}

std::optional<LawKind> law_kind_from_name(const std::string& name) {
  if (name == "blf") return LawKind::Blf;
  if (name == "unconstrained") return LawKind::Unconstrained;
  if (name == "fixed-layer") return LawKind::FixedLayer;
  if (name == "pd-ilc") return LawKind::PdIlc;
  return std::nullopt;
}

const char* law_name(LawKind kind) noexcept {
  switch (kind) {
    case LawKind::Blf: return "blf";
    case LawKind::Unconstrained: return "unconstrained";
    case LawKind::FixedLayer: return "fixed-layer";
    case LawKind::PdIlc: return "pd-ilc";
  }
  return "?";
}

std::unique_ptr<ControlLaw> make_law(const LawParams& params) {
  switch (params.kind) {
    case LawKind::Blf:
      return std::make_unique<AdaptiveIlcLaw>(AdaptiveVariant::Barrier, params.adaptive);
    case LawKind::Unconstrained:
      return std::make_unique<AdaptiveIlcLaw>(AdaptiveVariant::Unconstrained, params.adaptive);
    case LawKind::FixedLayer:
      return std::make_unique<AdaptiveIlcLaw>(AdaptiveVariant::FixedLayer, params.adaptive);
    case LawKind::PdIlc:
      return std::make_unique<PdIlcLaw>(params.pd);
  }
  return nullptr;
}

}  // namespace pam::math
