// The register map of the rig's I/O module (gateway.* of the experiment): valve setpoints in
// holding registers, the angle (and a sequence counter) in input registers. One codec for both
// ends, so the gateway and the rig emulator cannot disagree on scaling. Pure, no I/O.
#pragma once

#include <cstdint>

#include "config/specs.hpp"

namespace pam::rig {

enum class AngleEncoding { Int16, Uint16, Int32, Float32 };

AngleEncoding angle_encoding(const config::GatewaySpec& g);  // throws std::invalid_argument
int angle_register_count(AngleEncoding e) noexcept;          // 1 or 2

// Volts -> output counts: offset + v * counts_per_volt, rounded, clamped to 0..65535.
std::uint16_t volts_to_counts(double volts, const config::GatewaySpec& g) noexcept;
double counts_to_volts(std::uint16_t counts, const config::GatewaySpec& g) noexcept;

struct DecodedAngle {
  double angle = 0.0;     // [rad]; NaN when the module reports no valid value
  std::uint32_t raw = 0;  // the register bits (for the stuck check)
};
// Registers -> radians: offset + direction * radians_per_count * counts. int16/int32 at their most
// negative value (0x8000, 0x80000000) are the "no valid value" code of many modules (wire break,
// overrange) and decode to NaN, as does a float32 NaN.
DecodedAngle decode_angle(const std::uint16_t* regs, const config::GatewaySpec& g) noexcept;
// Radians -> registers (the emulator): rounded to whole counts, saturated to the encoding's range
// (one count short of the "no valid value" code). A NaN angle writes that code.
void encode_angle(double angle, const config::GatewaySpec& g, std::uint16_t* regs) noexcept;

}  // namespace pam::rig
