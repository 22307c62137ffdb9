// The law registry's table and its look-ups (law_factory.hpp).
#include "math/law_factory.hpp"

#include <stdexcept>

#include "math/adaptive_ilc_law.hpp"
#include "math/pd_ilc_law.hpp"

namespace pam::math {

namespace {

std::string joined_names() {
  std::string text;
  for (const auto& name : law_names()) text += (text.empty() ? "" : ", ") + name;
  return text;
}

// Every law, in the order of law_names().
const LawEntry kLaws[] = {
    {LawKind::Blf, "blf", "(22)-(28)", true,
     [](const LawParams& p) -> std::unique_ptr<ControlLaw> {
       return std::make_unique<AdaptiveIlcLaw>(AdaptiveVariant::Barrier, p.adaptive);
     },
     adaptive_layout_of_width},
    {LawKind::Unconstrained, "unconstrained", "(59)-(65)", true,
     [](const LawParams& p) -> std::unique_ptr<ControlLaw> {
       return std::make_unique<AdaptiveIlcLaw>(AdaptiveVariant::Unconstrained, p.adaptive);
     },
     adaptive_layout_of_width},
    {LawKind::FixedLayer, "fixed-layer", "(66)-(72)", true,
     [](const LawParams& p) -> std::unique_ptr<ControlLaw> {
       return std::make_unique<AdaptiveIlcLaw>(AdaptiveVariant::FixedLayer, p.adaptive);
     },
     adaptive_layout_of_width},
    {LawKind::PdIlc, "pd-ilc", "baseline", false,
     [](const LawParams& p) -> std::unique_ptr<ControlLaw> { return std::make_unique<PdIlcLaw>(p.pd_ilc); },
     pd_ilc_layout_of_width},
};

}  // namespace

LawTable law_table() noexcept { return {kLaws, sizeof kLaws / sizeof kLaws[0]}; }

const LawEntry* find_law(const std::string& name) noexcept {
  for (const LawEntry& l : law_table())
    if (name == l.name) return &l;
  return nullptr;
}

const LawEntry& law_entry(const std::string& name) {
  if (const LawEntry* l = find_law(name)) return *l;
  throw std::invalid_argument("unknown law '" + name + "' (the laws: " + joined_names() + ")");
}

const LawEntry& law_entry(LawKind kind) {
  for (const LawEntry& l : law_table())
    if (l.kind == kind) return l;
  throw std::invalid_argument("law kind " + std::to_string(static_cast<int>(kind)) +
                              " has no row in the law registry (the laws: " + joined_names() + ")");
}

const std::vector<std::string>& law_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const LawEntry& l : law_table()) n.emplace_back(l.name);
    return n;
  }();
  return names;
}

const std::vector<std::string>& paper_law_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const LawEntry& l : law_table())
      if (l.paper) n.emplace_back(l.name);
    return n;
  }();
  return names;
}

std::optional<LawKind> law_kind_from_name(const std::string& name) {
  if (const LawEntry* l = find_law(name)) return l->kind;
  return std::nullopt;
}

const char* law_name(LawKind kind) noexcept {
  for (const LawEntry& l : law_table())
    if (l.kind == kind) return l.name;
  return "?";
}

std::unique_ptr<ControlLaw> make_law(const LawParams& params) { return law_entry(params.kind).make(params); }

}  // namespace pam::math
