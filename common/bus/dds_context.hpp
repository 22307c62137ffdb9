// One DDS participant of a pam-ilc process, created from the project's XML profiles (loopback
// only), with typed writers and readers made by profile name. Every creation that fails throws
// DdsError naming what failed: a process never runs on Fast DDS's built-in defaults (which would
// announce by multicast on every interface).
#pragma once

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bus/network.hpp"
#include "bus/security.hpp"
#include "bus/topic_table.hpp"

namespace pam::bus {

namespace fdds = eprosima::fastdds::dds;

class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// $PAM_DDS_PARTICIPANT if set, else "pam_loopback".
std::string default_participant_profile();

struct DdsOptions {
  std::string profiles_file;  // empty: default_profiles_file()
  std::string participant_profile = default_participant_profile();
  int domain = 0;            // 0..232
  SecurityOptions security;  // off unless set (services: security.enabled)
  // This host's address, peers or discovery servers (LAN profiles only; network.hpp). None set:
  // $PAM_DDS_ADDRESS, $PAM_DDS_PEERS and $PAM_DDS_SERVERS (network_from_env) when the participant is made.
  NetworkOptions network;
  // Told of every endpoint discovered from the start (topic tools count writers and readers).
  fdds::DomainParticipantListener* listener = nullptr;
};

// $PAM_DDS_PROFILES if set, else deploy/profiles/pam_loopback.xml of this source tree. It may name
// several files, separated by ':', loaded in that order (the LAN participant profiles after the
// loopback file that holds the topics' QoS).
std::string default_profiles_file();
// The UDP ports of domain D where a LAN profile's per-sample readers (Transport::OwnPort) take a port of
// their own: 7400 + 250 D + 100 ... + 199, above the ports of participant ids 0..44 (RTPS: discovery
// 7400 + 250 D + 10 + 2 P, user data + 11 + 2 P). What a firewall between the hosts must let through.
std::pair<std::uint32_t, std::uint32_t> own_port_range(int domain);
// What DdsContext would check before it makes a participant of `options`, without making one:
// the profile files load, the participant profile is there, and its network settings fit
// (apply_network; a LAN address is this host's). DdsError saying what does not (services: exit 2).
void check_participant(const DdsOptions& options);
// The files of such a list, in order; DdsError when there is none.
std::vector<std::string> profile_files(const std::string& list);
// $PAM_DDS_DOMAIN if set (checked), else 0.
int default_domain();

// Whether discovery carries the complete TypeObject of this type, from which a generic Fast DDS
// subscriber builds a DynamicType (tests/examples/dynamic_subscriber.cpp). Never the XTypes 1.3
// TypeInformation: Fast DDS 2.9.1 encodes it in a way Cyclone DDS 0.10 rejects ("pid 75
// (TYPE_INFORMATION) invalid"), and Cyclone then drops the whole endpoint, so it matched nothing
// (issue 13). Cyclone ignores the TypeObject. False for pam::msg::ControllerTelemetry: Fast DDS 2.9
// crashes (SIGSEGV) any participant that builds a DynamicType from a TypeObject holding an array of
// structs; its rows are on controller/telemetry_sample as a flat type too.
bool announce_type_object(const std::string& type_name);

// Which transport a reader asks its writers to use.
// Writers and readers of this profile (memory/upload, memory/download) are in the partition
// kTransferPartition: only pam's own transfer endpoints match them.
inline constexpr const char* kTransferProfile = "chunks";
// The data_reader profile of the loop's two readers (pam-plant's valve/command, pam-controller's
// plant/loop_state) in real time: best effort (deploy/profiles/pam_loopback.xml says why).
inline constexpr const char* kRealtimeLoopReaderProfile = "per_sample_realtime";
// The profile of a loop reader: kRealtimeLoopReaderProfile in real time, the row's (reliable) in lockstep.
inline std::string loop_reader_profile(const TopicRow& row, bool realtime) {
  return realtime ? kRealtimeLoopReaderProfile : row.profile;
}
inline constexpr const char* kTransferPartition = "pam.transfer";

// How much history an endpoint keeps: its profile's, or all of it (the recorder's readers and the
// replay's writers: reliable, keep all, so that nothing is dropped on the way).
enum class History { Profile, KeepAll };

enum class Transport {
  Profile,  // whatever the participant profile offers (shared memory and UDP on loopback)
  OwnPort,  // UDP on a port of its own: on 127.0.0.1 (loopback profile), or this host's PAM_DDS_ADDRESS (LAN profiles)
};

template <typename T>
class Writer {
 public:
  explicit Writer(fdds::DataWriter* w = nullptr) : w_(w) {}
  bool write(const T& sample) { return w_->write(const_cast<T*>(&sample)); }
  // Blocks until every matched reliable reader acknowledged all samples written (or timeout).
  bool wait_acknowledged(double timeout_s) {
    const auto secs = static_cast<int32_t>(timeout_s);
    const eprosima::fastrtps::Duration_t t(secs, static_cast<uint32_t>((timeout_s - secs) * 1e9));
    return w_->wait_for_acknowledgments(t) == ReturnCode_t::RETCODE_OK;
  }
  fdds::DataWriter* get() const { return w_; }
  std::size_t matched() const {
    fdds::PublicationMatchedStatus s;
    w_->get_publication_matched_status(s);
    return static_cast<std::size_t>(s.current_count);
  }

 private:
  fdds::DataWriter* w_;
};

template <typename T>
class Reader {
 public:
  explicit Reader(fdds::DataReader* r = nullptr) : r_(r) {}
  // Takes the next valid sample; false when none is left.
  // The next valid sample; `source`, when given, gets a 64-bit hash of its writer's GUID (which
  // participant and writer sent it).
  // `sequence`, when given, gets the writer's sequence number of it (consecutive per writer: a gap is
  // what the reader's history did not keep).
  bool take(T& out, std::uint64_t* source = nullptr, std::uint64_t* sequence = nullptr) {
    fdds::SampleInfo info;
    while (r_->take_next_sample(&out, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (sequence) *sequence = static_cast<std::uint64_t>(info.sample_identity.sequence_number().to64long());
      if (source) {
        const auto& g = info.sample_identity.writer_guid();
        std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the 16 bytes of the GUID
        for (auto b : g.guidPrefix.value) h = (h ^ b) * 1099511628211ULL;
        for (auto b : g.entityId.value) h = (h ^ b) * 1099511628211ULL;
        *source = h;
      }
      return true;
    }
    return false;
  }
  fdds::DataReader* get() const { return r_; }
  std::size_t matched() const {
    fdds::SubscriptionMatchedStatus s;
    r_->get_subscription_matched_status(s);
    return static_cast<std::size_t>(s.current_count);
  }

 private:
  fdds::DataReader* r_;
};

class DdsContext {
 public:
  // `name` is the participant's name in discovery (what ReaderRoster and DDS tools see) and in errors.
  DdsContext(const DdsOptions& options, const std::string& name);
  ~DdsContext();
  DdsContext(const DdsContext&) = delete;
  DdsContext& operator=(const DdsContext&) = delete;

  // A writer/reader of a row's topic for `rig` (common/bus/topic_table.hpp), with the row's profile:
  // what every service uses. DdsError when PubSubType is not the row's type.
  // `listener`, when given, hears the writer's matches from its creation on (ReaderRoster).
  template <typename PubSubType>
  Writer<typename PubSubType::type> writer(const TopicRow& row, const std::string& rig,
                                           History history = History::Profile,
                                           fdds::DataWriterListener* listener = nullptr) {
    check_type(row, PubSubType().getName());
    return writer<PubSubType>(row.name(rig), row.profile, history, listener);
  }
  template <typename PubSubType>
  Reader<typename PubSubType::type> reader(const TopicRow& row, const std::string& rig,
                                           Transport transport = Transport::Profile,
                                           History history = History::Profile) {
    check_type(row, PubSubType().getName());
    return reader<PubSubType>(row.name(rig), row.profile, transport, history);
  }
  // The same with another data_reader profile than the row's (kRealtimeLoopReaderProfile).
  template <typename PubSubType>
  Reader<typename PubSubType::type> reader(const TopicRow& row, const std::string& rig, const std::string& profile,
                                           Transport transport) {
    check_type(row, PubSubType().getName());
    return reader<PubSubType>(row.name(rig), profile, transport, History::Profile);
  }

  // A writer/reader of topic `topic_name` with the data_writer/data_reader profile `profile`.
  template <typename PubSubType>
  Writer<typename PubSubType::type> writer(const std::string& topic_name, const std::string& profile,
                                           History history = History::Profile,
                                           fdds::DataWriterListener* listener = nullptr) {
    return Writer<typename PubSubType::type>(make_writer(topic<PubSubType>(topic_name), profile, history, listener));
  }
  template <typename PubSubType>
  Reader<typename PubSubType::type> reader(const std::string& topic_name, const std::string& profile,
                                           Transport transport = Transport::Profile,
                                           History history = History::Profile) {
    auto* r = make_reader(topic<PubSubType>(topic_name), profile, transport, history);
    waitset_.attach_condition(r->get_statuscondition());
    return Reader<typename PubSubType::type>(r);
  }

  // Hands a reader over to a listener (its callbacks run on Fast DDS's receive thread) and stops
  // wait() from waking on its data, which would cost a second wake-up per sample. nullptr undoes it.
  void listen(fdds::DataReader* reader, fdds::DataReaderListener* listener) {
    if (listener) waitset_.detach_condition(reader->get_statuscondition());
    reader->set_listener(listener);
    if (!listener) waitset_.attach_condition(reader->get_statuscondition());
  }

  // Deletes a reader made by reader() (pam-foxglove reads a topic only while a client subscribes).
  void drop_reader(fdds::DataReader* reader);

  // Blocks until a reader of this context has data, wake() was called, or the timeout passed.
  // A reader that still holds every sample it held when the last wait() returned was not taken
  // from in between (its topic is another phase's: the latched trial status while the controller
  // waits for pam-memory); waiting on it would return at once again, a busy loop that under
  // SCHED_FIFO starves every thread of its priority on the CPU. Then wait() sleeps at most 2 ms.
  void wait(double timeout_s);
  // Wakes wait() from another thread or a signal-safe flag poller.
  void wake() { guard_.set_trigger_value(true); }

  fdds::DomainParticipant* participant() const { return participant_; }

  // The topic of that name, created with its type on first use.
  template <typename PubSubType>
  fdds::Topic* topic(const std::string& name) {
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::TypeSupport type(new PubSubType());
    // What discovery says of the type (announce_type_object): the TypeObject, never the
    // TypeInformation, which other vendors reject.
    type->auto_fill_type_information(false);
    type->auto_fill_type_object(announce_type_object(type.get_type_name()));
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK)
      throw DdsError("dds: cannot register type " + std::string(type.get_type_name()));
    auto* t = participant_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw DdsError("dds: cannot create topic " + name);
    topics_[name] = t;
    return t;
  }

 private:
  static void check_type(const TopicRow& row, const char* type);
  fdds::DataWriter* make_writer(fdds::Topic* topic, const std::string& profile, History history,
                                fdds::DataWriterListener* listener);
  fdds::DataReader* make_reader(fdds::Topic* topic, const std::string& profile, Transport transport, History history);

  fdds::DomainParticipant* participant_ = nullptr;
  std::string address_;  // this host's address on a LAN profile (OwnPort readers bind there); empty on loopback
  int domain_ = 0;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Publisher* transfer_publisher_ = nullptr;
  fdds::Subscriber* transfer_subscriber_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  fdds::WaitSet waitset_;
  fdds::GuardCondition guard_;
  // The readers whose data ended the last wait(), with their unread samples then (see wait()).
  std::vector<std::pair<fdds::DataReader*, std::uint64_t>> unread_at_return_;
};

}  // namespace pam::bus
