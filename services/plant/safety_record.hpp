// The gateway's durable safety record (issue 24): one small file of pam-plant's own in the run
// folder, plant.safety (StateDirectory under systemd), so that what happened to the rig outlives
// the process. "armed" while the joint may move (homing, running): a start that finds it knows the
// last pam-plant died without writing the safe output, and latches "plant process lost". "fault"
// holds a latched rig fault, written before the fault is reported. No file: the rig was left in
// the safe output and nothing is latched. Each change is an atomic replace (write, fsync, rename,
// fsync of the folder); only `pamctl clear-fault` (PlantCore::clear_fault) removes a fault.
#pragma once

#include <cstdint>
#include <string>

namespace pam::services {

struct SafetyState {
  enum class Kind { Clear, Armed, Fault } kind = Kind::Clear;
  std::uint32_t iteration = 0;  // armed: the iteration that was moving
  std::uint32_t reason = 0;     // fault: the SafeReason on the wire (SAFE_RIG_FAULT, SAFE_PROCESS_LOST)
  std::string text;             // fault: what happened, for people
};

// What PlantCore records; the file below, or a test's record. Each returns false when the record
// could not be made durable (error() says why): the plant then does not move.
class SafetyStore {
 public:
  virtual ~SafetyStore() = default;
  // The record left by the last process.
  virtual SafetyState load() const = 0;
  virtual bool arm(std::uint32_t iteration) = 0;
  virtual bool latch(std::uint32_t reason, const std::string& text) = 0;
  virtual bool clear() = 0;
  virtual const std::string& error() const noexcept = 0;
};

class SafetyFile final : public SafetyStore {
 public:
  explicit SafetyFile(std::string path);
  // The record left by the last process. An unreadable or damaged file reads as a fault (the
  // conservative reading: an operator looks before anything moves).
  SafetyState load() const override;
  bool arm(std::uint32_t iteration) override;
  bool latch(std::uint32_t reason, const std::string& text) override;
  bool clear() override;
  const std::string& error() const noexcept override { return error_; }
  const std::string& path() const noexcept { return path_; }

 private:
  bool replace(const std::string& content);
  bool sync_folder();
  std::string path_;
  std::string error_;
  bool present_ = true;  // unknown at first: the first clear() removes and syncs
};

}  // namespace pam::services
