// Which participants' readers a writer is matched with, by participant name: the controller waits for
// pam-monitor's reader of controller/telemetry itself before its first iteration, not for whichever
// reader matches first (a Foxglove client's reader in pam-foxglove could, and the monitor then missed
// the start of iteration 1). A participant's name is the one its DdsContext was made with.
//
// One roster is both the participant's listener (DdsOptions::listener: the names of the participants
// discovered) and the writer's (DdsContext::writer(..., listener): the readers matched), so that no
// match is missed between the writer's creation and its listener.
#pragma once

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <map>
#include <mutex>
#include <set>
#include <string>

namespace pam::bus {

class ReaderRoster final : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  using Guid = eprosima::fastrtps::rtps::GUID_t;
  using Prefix = eprosima::fastrtps::rtps::GuidPrefix_t;

  // A reader of a participant of that name is matched with the writer this roster listens to.
  bool matched_reader_of(const std::string& participant_name) const;
  // Matched readers, and the names of the participants they belong to ("?" when not yet discovered).
  std::string describe() const;

  // What Fast DDS tells (also what a test calls): a participant found, renamed or gone; a reader
  // matched (+1) or unmatched (-1).
  void participant(const Prefix& prefix, const std::string& name, bool gone);
  void reader(const Guid& guid, int change);

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& info) override;

 private:
  mutable std::mutex m_;
  std::map<Prefix, std::string> names_;
  std::set<Guid> matched_;
};

}  // namespace pam::bus
