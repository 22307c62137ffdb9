#pragma once
// pam-topic's DDS shell (topic_app.cpp and the verbs' topic_*.cpp): discovery counts, readers of any pam type
// as JSON, and readers and writers of raw CDR bytes (record and replay). The catalogue, JSON and
// pacing it uses are in topic_tool.hpp and recording.hpp (DDS-free, tested).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "bus/dds_context.hpp"
#include "pam_healthPubSubTypes.h"
#include "pam_memoryPubSubTypes.h"
#include "pam_plantPubSubTypes.h"
#include "pam_telemetryPubSubTypes.h"
#include "pam_trialPubSubTypes.h"
#include "services/topic/cdr_json.hpp"
#include "services/topic/topic_tool.hpp"
#include "util/clock.hpp"

namespace pam::services::topic {

inline double now_s() { return util::monotonic_seconds(); }

inline uint64_t wall_ns() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
}

// The writers and readers per topic, as discovery reports them (the tool's own are dropped when
// counted: count() takes the participant's GUID prefix).
struct Discovery : bus::fdds::DomainParticipantListener {
  using Guid = eprosima::fastrtps::rtps::GUID_t;
  std::mutex m;
  std::map<std::string, std::set<Guid>> writers, readers;
  void on_publisher_discovery(bus::fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& i) override {
    using W = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    track(writers, i.info.topicName().to_string(), i.info.guid(), i.status == W::DISCOVERED_WRITER,
          i.status == W::REMOVED_WRITER);
  }
  void on_subscriber_discovery(bus::fdds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& i) override {
    using R = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    track(readers, i.info.topicName().to_string(), i.info.guid(), i.status == R::DISCOVERED_READER,
          i.status == R::REMOVED_READER);
  }
  // One endpoint found or gone (other statuses, such as a changed QoS, change nothing).
  void track(std::map<std::string, std::set<Guid>>& by_topic, const std::string& topic, const Guid& guid,
             bool discovered, bool removed) {
    std::lock_guard<std::mutex> l(m);
    auto& set = by_topic[topic];
    if (discovered)
      set.insert(guid);
    else if (removed)
      set.erase(guid);
  }
  static std::size_t count(const std::set<Guid>& s, const eprosima::fastrtps::rtps::GuidPrefix_t& own) {
    std::size_t n = 0;
    for (const auto& g : s) n += g.guidPrefix != own ? 1 : 0;
    return n;
  }
};

// What the writers of a topic published, from the sequence numbers of the samples taken: per writer
// the first and the last seen, so that the samples a reader's history overwrote still count.
struct Published {
  std::map<std::uint64_t, std::pair<std::uint64_t, std::uint64_t>> by_writer;  // source -> (first, last)
  void saw(std::uint64_t source, std::uint64_t sequence) {
    auto [it, fresh] = by_writer.try_emplace(source, sequence, sequence);
    if (!fresh && sequence > it->second.second) it->second.second = sequence;
  }
  std::uint64_t count() const {
    std::uint64_t n = 0;
    for (const auto& [source, range] : by_writer) n += range.second - range.first + 1;
    return n;
  }
};

// A reader of one topic whose samples go, as JSON, to `sink`; drain() takes what came and returns
// how many; writers() is how many writers it is matched with; published() how many samples they
// published since the first one this reader took (Published).
struct AnyReader {
  std::function<std::size_t(const std::function<void(const std::string&)>&)> drain;
  std::function<std::size_t()> writers;
  std::function<std::uint64_t()> published;
};

template <typename PubSub>
AnyReader make_reader(bus::DdsContext& ctx, const std::string& topic, const std::string& profile) {
  auto r = ctx.reader<PubSub>(topic, profile);
  auto seen = std::make_shared<Published>();
  // The JSON from the sample's CDR bytes and its idl/ description (cdr_json.hpp); the type support
  // and the payload made once per reader, not per drain.
  // (Made in place: a fastddsgen PubSubType owns a buffer it frees, so it must not be copied.)
  struct Printer {
    Printer() : print(json_printer(type.getName())) {}
    Printer(const Printer&) = delete;
    Printer& operator=(const Printer&) = delete;
    PubSub type;
    CdrJson print;
    eprosima::fastrtps::rtps::SerializedPayload_t payload;
  };
  auto p = std::make_shared<Printer>();
  return {[r, seen, p](const std::function<void(const std::string&)>& sink) mutable {
            typename PubSub::type s;
            std::size_t n = 0;
            std::uint64_t source = 0, sequence = 0;
            while (r.take(s, &source, &sequence)) {
              ++n;
              seen->saw(source, sequence);
              if (!sink) continue;
              p->payload.reserve(p->type.getSerializedSizeProvider(&s)());
              if (!p->type.serialize(&s, &p->payload))
                throw std::runtime_error("cannot serialize a " + p->print.type());
              sink(p->print(p->payload.data, p->payload.length));
            }
            return n;
          },
          [r] { return r.matched(); }, [seen] { return seen->count(); }};
}

// chunks are counted, not printed (4096 doubles each).
template <>
inline AnyReader make_reader<msg::ProfileChunkPubSubType>(bus::DdsContext& ctx, const std::string& topic,
                                                          const std::string& profile) {
  auto r = ctx.reader<msg::ProfileChunkPubSubType>(topic, profile);
  auto seen = std::make_shared<Published>();
  return {
      [r, seen](const std::function<void(const std::string&)>& sink) mutable {
        msg::ProfileChunk s;
        std::size_t n = 0;
        std::uint64_t source = 0, sequence = 0;
        while (r.take(s, &source, &sequence)) {
          ++n;
          seen->saw(source, sequence);
          if (sink) {
            char b[160];
            std::snprintf(
                b, sizeof b,
                "{\"lineage_id\":%llu,\"iteration\":%u,\"transfer_id\":%llu,\"chunk\":%u,\"chunks\":%u,\"count\":%u}",
                static_cast<unsigned long long>(s.lineage_id()), s.iteration(),
                static_cast<unsigned long long>(s.transfer_id()), s.chunk(), s.chunks(), s.count());
            sink(b);
          }
        }
        return n;
      },
      [r] { return r.matched(); }, [seen] { return seen->count(); }};
}

// Calls f(P{}) with the PubSubType P of the pam type named `type`.
template <typename F>
void with_type(const std::string& type, F&& f) {
  if (type == "pam::msg::PlantState") return f(msg::PlantStatePubSubType{});
  if (type == "pam::msg::ValveCommand") return f(msg::ValveCommandPubSubType{});
  if (type == "pam::msg::TrialCommand") return f(msg::TrialCommandPubSubType{});
  if (type == "pam::msg::TrialStatus") return f(msg::TrialStatusPubSubType{});
  if (type == "pam::msg::OperatorCommand") return f(msg::OperatorCommandPubSubType{});
  if (type == "pam::msg::ControllerTelemetry") return f(msg::ControllerTelemetryPubSubType{});
  if (type == "pam::msg::TelemetrySample") return f(msg::TelemetrySamplePubSubType{});
  if (type == "pam::msg::IterationSummary") return f(msg::IterationSummaryPubSubType{});
  if (type == "pam::msg::StoreStatus") return f(msg::StoreStatusPubSubType{});
  if (type == "pam::msg::Health") return f(msg::HealthPubSubType{});
  if (type == "pam::msg::MemoryRequest") return f(msg::MemoryRequestPubSubType{});
  if (type == "pam::msg::MemoryReply") return f(msg::MemoryReplyPubSubType{});
  if (type == "pam::msg::ProfileChunk") return f(msg::ProfileChunkPubSubType{});
  throw std::invalid_argument("no pam type " + type);
}

// A keep-all reader whose samples come out as CDR bytes (with the encapsulation header).
struct RawReader {
  // sink(bytes, size, source timestamp in ns); returns how many were taken.
  std::function<std::size_t(const std::function<void(const uint8_t*, std::size_t, uint64_t)>&)> drain;
  bus::fdds::DataReader* reader = nullptr;  // (DdsContext::drop_reader)
};

template <typename P>
RawReader raw_reader(bus::DdsContext& ctx, const std::string& topic, const std::string& profile) {
  auto r = ctx.reader<P>(topic, profile, bus::Transport::Profile, bus::History::KeepAll);
  auto type = std::make_shared<P>();
  auto sample = std::make_shared<typename P::type>();
  return {[r, type, sample](const std::function<void(const uint8_t*, std::size_t, uint64_t)>& sink) {
            bus::fdds::SampleInfo info;
            std::size_t n = 0;
            while (r.get()->take_next_sample(sample.get(), &info) == ReturnCode_t::RETCODE_OK) {
              if (!info.valid_data) continue;
              eprosima::fastrtps::rtps::SerializedPayload_t p(type->getSerializedSizeProvider(sample.get())());
              if (!type->serialize(sample.get(), &p)) continue;
              sink(p.data, p.length, static_cast<uint64_t>(info.source_timestamp.to_ns()));
              ++n;
            }
            return n;
          },
          r.get()};
}

// A keep-all writer of CDR bytes: write() is false for bytes that are not a sample of the type, or
// when readers did not take it within 10 s.
struct RawWriter {
  std::function<bool(const uint8_t*, std::size_t)> write;
  std::function<std::size_t()> matched;
  std::function<void(double)> wait_acknowledged;
};

template <typename P>
RawWriter raw_writer(bus::DdsContext& ctx, const std::string& topic, const std::string& profile) {
  auto w = ctx.writer<P>(topic, profile, bus::History::KeepAll);
  auto type = std::make_shared<P>();
  auto sample = std::make_shared<typename P::type>();
  RawWriter out;
  out.write = [w, type, sample](const uint8_t* data, std::size_t n) mutable {
    eprosima::fastrtps::rtps::SerializedPayload_t p(static_cast<uint32_t>(n));
    std::memcpy(p.data, data, n);
    p.length = static_cast<uint32_t>(n);
    if (!type->deserialize(&p, sample.get())) return false;
    for (int tries = 0; tries < 10; ++tries)  // each try blocks up to 1 s while readers catch up
      if (w.write(*sample)) return true;
    return false;
  };
  out.matched = [w] { return w.matched(); };
  out.wait_acknowledged = [w](double s) mutable { w.wait_acknowledged(s); };
  return out;
}

inline AnyReader reader_for(bus::DdsContext& ctx, const TopicInfo& t, const std::string& topic) {
  AnyReader r;
  with_type(t.type, [&](auto p) { r = make_reader<decltype(p)>(ctx, topic, t.profile); });
  return r;
}

}  // namespace pam::services::topic
