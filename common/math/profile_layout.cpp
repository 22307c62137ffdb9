#include "math/profile_layout.hpp"

#include "math/law_factory.hpp"

namespace pam::math {

int ProfileLayout::index(const std::string& name) const noexcept {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

ProfileLayout adaptive_layout(int rules) {
  ProfileLayout l;
  for (int i = 0; i < 4; ++i) l.columns.push_back("w" + std::to_string(i));
  for (int i = 0; i < rules; ++i) l.columns.push_back("theta" + std::to_string(i));
  l.columns.push_back("rho");
  l.columns.push_back("varrho");
  return l;
}

ProfileLayout pd_ilc_layout() { return ProfileLayout{{"u_ff"}}; }

std::optional<ProfileLayout> adaptive_layout_of_width(int width) {
  if (width < 7) return std::nullopt;  // at least one rule
  return adaptive_layout(width - 6);
}

std::optional<ProfileLayout> pd_ilc_layout_of_width(int width) {
  if (width != 1) return std::nullopt;
  return pd_ilc_layout();
}

std::optional<ProfileLayout> layout_for(const std::string& law_name, int width) {
  const LawEntry* law = find_law(law_name);
  if (law == nullptr) return std::nullopt;
  return law->layout(width);
}

}  // namespace pam::math
