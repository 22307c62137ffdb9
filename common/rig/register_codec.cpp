#include "rig/register_codec.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace pam::rig {

AngleEncoding angle_encoding(const config::GatewaySpec& g) {
  if (g.angle_encoding == "int16") return AngleEncoding::Int16;
  if (g.angle_encoding == "uint16") return AngleEncoding::Uint16;
  if (g.angle_encoding == "int32") return AngleEncoding::Int32;
  if (g.angle_encoding == "float32") return AngleEncoding::Float32;
  throw std::invalid_argument("gateway.angle_encoding: unknown encoding '" + g.angle_encoding + "'");
}

int angle_register_count(AngleEncoding e) noexcept {
  return e == AngleEncoding::Int16 || e == AngleEncoding::Uint16 ? 1 : 2;
}

std::uint16_t volts_to_counts(double volts, const config::GatewaySpec& g) noexcept {
  double c = g.valve_offset_counts + volts * g.valve_counts_per_volt;
  if (!std::isfinite(c)) c = 0.0;
  c = std::round(c);
  if (c < 0.0) c = 0.0;
  if (c > 65535.0) c = 65535.0;
  return static_cast<std::uint16_t>(c);
}

double counts_to_volts(std::uint16_t counts, const config::GatewaySpec& g) noexcept {
  return (static_cast<double>(counts) - g.valve_offset_counts) / g.valve_counts_per_volt;
}

namespace {
double scale(double counts, const config::GatewaySpec& g) noexcept {
  return g.angle_offset + g.angle_direction * g.angle_radians_per_count * counts;
}
}  // namespace

DecodedAngle decode_angle(const std::uint16_t* regs, const config::GatewaySpec& g) noexcept {
  DecodedAngle d;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  switch (angle_encoding(g)) {
    case AngleEncoding::Int16: {
      d.raw = regs[0];
      const auto v = static_cast<std::int16_t>(regs[0]);
      d.angle = v == std::numeric_limits<std::int16_t>::min() ? nan : scale(v, g);
      break;
    }
    case AngleEncoding::Uint16:
      d.raw = regs[0];
      d.angle = scale(regs[0], g);
      break;
    case AngleEncoding::Int32: {
      d.raw = (static_cast<std::uint32_t>(regs[0]) << 16) | regs[1];
      std::int32_t v;
      std::memcpy(&v, &d.raw, sizeof v);
      d.angle = v == std::numeric_limits<std::int32_t>::min() ? nan : scale(v, g);
      break;
    }
    case AngleEncoding::Float32: {
      d.raw = (static_cast<std::uint32_t>(regs[0]) << 16) | regs[1];
      float v;
      std::memcpy(&v, &d.raw, sizeof v);
      d.angle = std::isfinite(v) ? scale(static_cast<double>(v), g) : nan;
      break;
    }
  }
  return d;
}

void encode_angle(double angle, const config::GatewaySpec& g, std::uint16_t* regs) noexcept {
  const AngleEncoding e = angle_encoding(g);
  const double counts = (angle - g.angle_offset) / (g.angle_direction * g.angle_radians_per_count);
  auto whole = [&](double lo, double hi) {
    const double c = std::round(counts);
    return c < lo ? lo : c > hi ? hi : c;
  };
  switch (e) {
    case AngleEncoding::Int16: {
      const std::int16_t v = std::isfinite(angle) ? static_cast<std::int16_t>(whole(-32767, 32767))
                                                  : std::numeric_limits<std::int16_t>::min();
      regs[0] = static_cast<std::uint16_t>(v);
      break;
    }
    case AngleEncoding::Uint16:
      regs[0] = static_cast<std::uint16_t>(std::isfinite(angle) ? whole(0, 65535) : 65535);
      break;
    case AngleEncoding::Int32: {
      const std::int32_t v = std::isfinite(angle) ? static_cast<std::int32_t>(whole(-2147483647.0, 2147483647.0))
                                                  : std::numeric_limits<std::int32_t>::min();
      std::uint32_t u;
      std::memcpy(&u, &v, sizeof u);
      regs[0] = static_cast<std::uint16_t>(u >> 16);
      regs[1] = static_cast<std::uint16_t>(u & 0xffffu);
      break;
    }
    case AngleEncoding::Float32: {
      // A float register carries the counts unrounded (a module that scales for you).
      const float v = std::isfinite(angle) ? static_cast<float>(counts) : std::numeric_limits<float>::quiet_NaN();
      std::uint32_t u;
      std::memcpy(&u, &v, sizeof u);
      regs[0] = static_cast<std::uint16_t>(u >> 16);
      regs[1] = static_cast<std::uint16_t>(u & 0xffffu);
      break;
    }
  }
}

}  // namespace pam::rig
