#include "bus/reader_roster.hpp"

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>

namespace pam::bus {

namespace rtps = eprosima::fastrtps::rtps;

bool ReaderRoster::matched_reader_of(const std::string& participant_name) const {
  std::lock_guard<std::mutex> lock(m_);
  for (const auto& g : matched_) {
    const auto it = names_.find(g.guidPrefix);
    if (it != names_.end() && it->second == participant_name) return true;
  }
  return false;
}

std::string ReaderRoster::describe() const {
  std::lock_guard<std::mutex> lock(m_);
  std::string out;
  for (const auto& g : matched_) {
    const auto it = names_.find(g.guidPrefix);
    out += (out.empty() ? "" : ", ") + (it == names_.end() ? std::string("?") : it->second);
  }
  return out.empty() ? "none" : out;
}

void ReaderRoster::participant(const Prefix& prefix, const std::string& name, bool gone) {
  std::lock_guard<std::mutex> lock(m_);
  if (gone)
    names_.erase(prefix);
  else
    names_[prefix] = name;
}

void ReaderRoster::reader(const Guid& guid, int change) {
  std::lock_guard<std::mutex> lock(m_);
  if (change > 0)
    matched_.insert(guid);
  else if (change < 0)
    matched_.erase(guid);
}

void ReaderRoster::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                            rtps::ParticipantDiscoveryInfo&& info) {
  using S = rtps::ParticipantDiscoveryInfo;
  const bool gone = info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT;
  participant(info.info.m_guid.guidPrefix, info.info.m_participantName.to_string(), gone);
}

void ReaderRoster::on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                          const eprosima::fastdds::dds::PublicationMatchedStatus& info) {
  reader(rtps::iHandle2GUID(info.last_subscription_handle), info.current_count_change);
}

}  // namespace pam::bus
