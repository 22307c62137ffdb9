// pam-memory's message handler (services/memory/memory_service.hpp): MemoryService::poll over a
// fake MemoryPort, on a fresh SQLite store in memory (":memory:") per input, sometimes capped in
// size (the full-disk path). The fuzzer's bytes are a script of at most 48 steps: open, upload (a
// real profile cut by wire::fill_chunk, then one chunk dropped, doubled, swapped or with one field
// changed), commit, load, a request of any kind, a chunk of any content, a download writer that
// refuses for a while, poll with time passing.
//
// Properties (beside ASan/UBSan): one reply per request taken, in order; a request id seen again
// (among the last 64) gets the very reply it got the first time; a fresh open, load or commit
// agrees with a model of what was committed (the latest iteration, its checksum); a download that
// went out whole re-assembles into the profile its reply announced.
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "services/common/profile_assembly.hpp"
#include "services/common/wire.hpp"
#include "services/memory/memory_service.hpp"
#include "store/profile_store.hpp"
#include "util/fnv1a.hpp"

namespace {

using namespace pam;
using services::Reply;

// PAM_FUZZ_TRACE=1: each request and its reply on stderr (replaying a reproducer).
bool trace() {
  static const bool on = std::getenv("PAM_FUZZ_TRACE") != nullptr;
  return on;
}

bool same(const msg::MemoryReply& a, const msg::MemoryReply& b) {
  return a.request_id() == b.request_id() && a.ok() == b.ok() && a.error() == b.error() &&
         a.lineage_id() == b.lineage_id() && a.iteration() == b.iteration() && a.transfer_id() == b.transfer_id() &&
         a.checksum() == b.checksum() && a.fatal() == b.fatal();
}

struct Download {
  msg::MemoryReply reply;
  std::vector<msg::ProfileChunk> chunks;
  std::uint64_t refusals = 0;
};

class Port final : public services::MemoryPort, public services::HealthSink {
 public:
  std::deque<msg::MemoryRequest> requests;
  std::deque<msg::ProfileChunk> uploads;
  std::vector<msg::MemoryRequest> taken;  // requests taken since the last check, in order
  std::vector<msg::MemoryReply> replies;  // replies since the last check, in order
  std::vector<Download> downloads;        // one per reply, the chunks sent after it
  std::uint64_t refuse_downloads = 0;

  // The port speaks the domain; the fake keeps the wire's messages (through services/common/wire,
  // as pam-memory's app does).
  void send(std::uint64_t request_id, const Reply& r) override {
    const msg::MemoryReply m = services::wire::to_wire(request_id, r);
    replies.push_back(m);
    downloads.push_back({m, {}, 0});
  }
  void send(const services::StoreView&) override {}
  bool send(const services::Chunk& c) override {
    PAM_FUZZ_CHECK(!downloads.empty());  // a download follows its reply
    if (refuse_downloads > 0) {
      --refuse_downloads;
      ++downloads.back().refusals;
      return false;
    }
    downloads.back().chunks.emplace_back();
    services::wire::to_wire(c, downloads.back().chunks.back());
    return true;
  }
  bool take(services::MemoryRequestView& r) override {
    if (requests.empty()) return false;
    const msg::MemoryRequest m = requests.front();
    requests.pop_front();
    taken.push_back(m);
    r = services::wire::from_wire(m);
    return true;
  }
  bool take(services::Chunk& c) override {
    if (uploads.empty()) return false;
    upload = uploads.front();
    uploads.pop_front();
    c = services::wire::view(upload);  // valid until the next take
    return true;
  }
  msg::ProfileChunk upload;  // the upload taken last
  void sleep(double) override {}
  HealthSink& health() override { return *this; }
  void tick(std::uint32_t) override {}
  void event(std::uint32_t, const std::string&) override {}
  void fault(std::uint32_t, const std::string&) override {}
};

// What the harness knows was committed: per lineage its shape and iteration -> checksum.
struct LineageModel {
  std::uint64_t size = 0;  // samples x width
  std::map<std::uint32_t, std::uint64_t> committed;
  std::uint32_t latest() const { return committed.empty() ? 0 : committed.rbegin()->first; }
};

struct Upload {
  std::uint64_t lineage = 0;
  std::uint32_t iteration = 0;
  std::uint64_t transfer = 0;
  std::uint64_t checksum = 0;
};

class Harness {
 public:
  explicit Harness(fuzz::Input& in) : in_(in) {
    if (in_.pick(8) == 0) store_.limit_size(in_.in<std::uint64_t>(4096, 1u << 16));
    service_.start(0.0);
  }

  void step() {
    switch (in_.pick(11)) {
      case 9:  // the whole happy path from one byte: open, upload, commit, load, each polled
        open();
        poll();
        upload();
        commit(true);
        poll();
        load();
        poll();
        break;
      case 0: open(); break;
      case 1: upload(); break;
      case 2: commit(false); break;
      case 3: load(); break;
      case 4: any_request(); break;
      case 5: any_chunk(); break;
      case 6: port_.refuse_downloads = in_.in<std::uint64_t>(0, 600); break;
      default: poll(); break;
    }
  }
  void poll() {
    now_ += static_cast<double>(in_.in<int>(0, 3000)) / 1000.0;
    service_.poll(now_);
    check();
  }

 private:
  std::uint64_t request_id() {
    return next_id_ > 0 && in_.pick(4) == 0 ? in_.in<std::uint64_t>(1, next_id_) : ++next_id_;
  }
  std::uint64_t some_lineage() {
    if (!model_.empty() && in_.pick(4) != 0) {
      auto it = model_.begin();
      std::advance(it, in_.in<std::size_t>(0, model_.size() - 1));
      return it->first;
    }
    return in_.near<std::uint64_t>(1);
  }
  msg::MemoryRequest request(std::uint32_t kind) {
    msg::MemoryRequest r;
    r.request_id(request_id());
    r.kind(kind);
    return r;
  }

  void open() {
    msg::MemoryRequest r = request(msg::MEM_OPEN);
    static const char* const laws[] = {"blf", "pd-ilc", "fixed-layer", "robust"};
    static const char* const hashes[] = {"0123456789abcdef", "fedcba9876543210", "00000000deadbeef"};
    r.law(in_.pick(8) == 0 ? in_.text(80) : laws[in_.pick(4)]);
    r.config_hash(in_.pick(8) == 0 ? in_.text(40) : hashes[in_.pick(3)]);
    if (in_.boolean()) r.former_config_hash(in_.pick(8) == 0 ? in_.text(40) : hashes[in_.pick(3)]);
    const std::uint32_t width = in_.near<std::uint32_t>(in_.pick(2) ? 55 : 3);
    const std::uint64_t samples = in_.near<std::uint64_t>(in_.in<std::uint64_t>(0, 200));
    shape(r, width, samples);
    const unsigned __int128 n = static_cast<unsigned __int128>(r.width()) * r.samples();
    last_shape_ = n <= store::kMaxProfileDoubles ? static_cast<std::uint64_t>(n) : 0;
    port_.requests.push_back(r);
  }

  // Shapes the store accepts but that are large (up to 2^25 doubles, 256 MiB, four transfers of
  // them at once by design) make an input slow and big, not interesting: cut to a few thousand
  // values. The absurd ones (beyond the store's bound, or overflowing samples x width) go through.
  static void shape(msg::MemoryRequest& r, std::uint32_t width, std::uint64_t samples) {
    const unsigned __int128 n = static_cast<unsigned __int128>(width) * samples;
    if (n > (1u << 14) && n <= store::kMaxProfileDoubles) {
      samples %= 64;
      width %= 256;
    }
    r.width(width);
    r.samples(samples);
  }

  void upload() {
    Upload u;
    u.lineage = some_lineage();
    const auto m = model_.find(u.lineage);
    const std::uint64_t size = m != model_.end() ? m->second.size
                               : in_.pick(4)     ? last_shape_
                                                 : in_.in<std::uint64_t>(0, 5000);
    u.iteration = in_.near<std::uint32_t>(m != model_.end() ? m->second.latest() + 1 : 1);
    u.transfer = in_.near<std::uint64_t>(++next_transfer_);
    std::vector<double> data(size);
    const double base = in_.real_near(1.0, 1e3), step = in_.real_near(0.25);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = base + step * static_cast<double>(i);
    u.checksum = util::profile_checksum(data.data(), data.size());
    std::vector<msg::ProfileChunk> chunks(services::wire::chunk_count(data.size()));
    for (std::size_t i = 0; i < chunks.size(); ++i)
      services::wire::fill_chunk(chunks[i], u.lineage, u.iteration, u.transfer, data, i);
    switch (in_.pick(6)) {
      case 0:
        chunks.erase(chunks.begin() + static_cast<std::ptrdiff_t>(in_.in<std::size_t>(0, chunks.size() - 1)));
        break;
      case 1: chunks.push_back(chunks[in_.in<std::size_t>(0, chunks.size() - 1)]); break;
      case 2:
        if (chunks.size() > 1) std::swap(chunks.front(), chunks.back());
        break;
      case 3: mutate(chunks[in_.in<std::size_t>(0, chunks.size() - 1)]); break;
      default: break;  // whole
    }
    for (auto& c : chunks) port_.uploads.push_back(c);
    uploads_.push_back(u);
  }

  void mutate(msg::ProfileChunk& c) {
    switch (in_.pick(8)) {
      case 0: c.lineage_id(in_.near<std::uint64_t>(c.lineage_id())); break;
      case 1: c.iteration(in_.near<std::uint32_t>(c.iteration())); break;
      case 2: c.chunk(in_.near<std::uint32_t>(c.chunk())); break;
      case 3: c.chunks(in_.near<std::uint32_t>(c.chunks())); break;
      case 4: c.count(in_.near<std::uint32_t>(c.count())); break;
      case 5: c.offset(in_.near<std::uint64_t>(c.offset())); break;
      case 6: c.checksum(in_.integral<std::uint64_t>()); break;
      default: c.data()[in_.in<std::size_t>(0, msg::CHUNK_DOUBLES - 1)] = in_.real(); break;
    }
  }

  void commit(bool last) {
    msg::MemoryRequest r = request(msg::MEM_COMMIT);
    if (!uploads_.empty() && (last || in_.pick(4) != 0)) {
      const Upload& u = last ? uploads_.back() : uploads_[in_.in<std::size_t>(0, uploads_.size() - 1)];
      r.lineage_id(in_.near<std::uint64_t>(u.lineage));
      r.iteration(in_.near<std::uint32_t>(u.iteration));
      r.transfer_id(in_.near<std::uint64_t>(u.transfer));
      r.checksum(in_.pick(8) == 0 ? in_.integral<std::uint64_t>() : u.checksum);
    } else {
      r.lineage_id(some_lineage());
      r.iteration(in_.integral<std::uint32_t>());
      r.transfer_id(in_.integral<std::uint64_t>());
      r.checksum(in_.integral<std::uint64_t>());
    }
    port_.requests.push_back(r);
  }

  void load() {
    const bool latest = in_.boolean();
    msg::MemoryRequest r = request(latest ? msg::MEM_LOAD_LATEST : msg::MEM_LOAD);
    r.lineage_id(some_lineage());
    const auto m = model_.find(r.lineage_id());
    r.iteration(in_.near<std::uint32_t>(m != model_.end() ? m->second.latest() : 1));
    port_.requests.push_back(r);
  }

  void any_request() {
    msg::MemoryRequest r;
    r.request_id(request_id());
    r.kind(in_.integral<std::uint32_t>());
    r.law(in_.text(80));
    r.config_hash(in_.text(40));
    const std::uint32_t width = in_.integral<std::uint32_t>();
    shape(r, width, in_.integral<std::uint64_t>());
    r.lineage_id(in_.integral<std::uint64_t>());
    r.iteration(in_.integral<std::uint32_t>());
    r.transfer_id(in_.integral<std::uint64_t>());
    r.checksum(in_.integral<std::uint64_t>());
    port_.requests.push_back(r);
  }

  void any_chunk() {
    msg::ProfileChunk c;
    c.lineage_id(some_lineage());
    c.iteration(in_.integral<std::uint32_t>());
    c.transfer_id(in_.near<std::uint64_t>(next_transfer_));
    c.chunk(in_.integral<std::uint32_t>());
    c.chunks(in_.integral<std::uint32_t>());
    c.count(in_.integral<std::uint32_t>());
    c.offset(in_.integral<std::uint64_t>());
    c.checksum(in_.integral<std::uint64_t>());
    for (int i = 0; i < 4; ++i) c.data()[static_cast<std::size_t>(i)] = in_.real();
    port_.uploads.push_back(c);
  }

  // The replies of the last poll, paired with the requests it took.
  void check() {
    PAM_FUZZ_CHECK(port_.replies.size() == port_.taken.size());
    for (std::size_t i = 0; i < port_.taken.size(); ++i) {
      const msg::MemoryRequest& q = port_.taken[i];
      const msg::MemoryReply& r = port_.replies[i];
      PAM_FUZZ_CHECK(r.request_id() == q.request_id());
      if (trace())
        std::fprintf(
            stderr,
            "request %llu kind %u lineage %llu iteration %u transfer %llu -> ok %d lineage %llu iteration %u: %s\n",
            static_cast<unsigned long long>(q.request_id()), q.kind(), static_cast<unsigned long long>(q.lineage_id()),
            q.iteration(), static_cast<unsigned long long>(q.transfer_id()), r.ok(),
            static_cast<unsigned long long>(r.lineage_id()), r.iteration(), r.error().to_string().c_str());
      if (const auto seen = cache_.find(q.request_id()); seen != cache_.end()) {
        PAM_FUZZ_CHECK(same(seen->second, r));  // a repeat: the first answer again, nothing served
        PAM_FUZZ_CHECK(port_.downloads[i].chunks.empty());
        continue;
      }
      cache_.emplace(q.request_id(), r);
      cache_order_.push_back(q.request_id());
      if (cache_order_.size() > 64) {
        cache_.erase(cache_order_.front());
        cache_order_.pop_front();
      }
      fresh(q, r, port_.downloads[i]);
    }
    port_.taken.clear();
    port_.replies.clear();
    port_.downloads.clear();
  }

  void fresh(const msg::MemoryRequest& q, const msg::MemoryReply& r, const Download& d) {
    if (!r.ok()) {
      PAM_FUZZ_CHECK(!r.error().to_string().empty());
      PAM_FUZZ_CHECK(d.chunks.empty());
      return;
    }
    switch (q.kind()) {
      case msg::MEM_OPEN: {
        auto [it, created] = model_.try_emplace(r.lineage_id());
        const unsigned __int128 shape = static_cast<unsigned __int128>(q.width()) * q.samples();
        PAM_FUZZ_CHECK(shape <= store::kMaxProfileDoubles);  // absurd shapes are refused
        if (created) it->second.size = static_cast<std::uint64_t>(shape);
        PAM_FUZZ_CHECK(it->second.size == shape);  // one lineage, one shape
        PAM_FUZZ_CHECK(r.iteration() == it->second.latest());
        if (r.iteration() > 0) PAM_FUZZ_CHECK(r.checksum() == it->second.committed.at(r.iteration()));
        break;
      }
      case msg::MEM_COMMIT: {
        auto it = model_.find(q.lineage_id());
        PAM_FUZZ_CHECK(it != model_.end());  // committed into a lineage that was opened
        PAM_FUZZ_CHECK(r.iteration() == q.iteration() && r.checksum() == q.checksum());
        const auto before = it->second.committed.find(q.iteration());
        if (before != it->second.committed.end())
          PAM_FUZZ_CHECK(before->second == q.checksum());  // a duplicate: the same profile only
        else
          PAM_FUZZ_CHECK(q.iteration() == it->second.latest() + 1);
        it->second.committed[q.iteration()] = q.checksum();
        break;
      }
      case msg::MEM_LOAD:
      case msg::MEM_LOAD_LATEST: {
        auto it = model_.find(q.lineage_id());
        PAM_FUZZ_CHECK(it != model_.end());
        // MEM_LOAD of iteration 0 is served as MEM_LOAD_LATEST (MemoryServer::load: 0 = the latest).
        const std::uint32_t want =
            q.kind() == msg::MEM_LOAD_LATEST || q.iteration() == 0 ? it->second.latest() : q.iteration();
        PAM_FUZZ_CHECK(r.iteration() == want);
        const auto c = it->second.committed.find(want);
        PAM_FUZZ_CHECK(c != it->second.committed.end() && c->second == r.checksum());
        if (d.refusals >= 500) break;  // a chunk was given up: the download is incomplete by design
        services::ProfileAssembler a;
        a.expect(r.transfer_id(), it->second.size, r.lineage_id(), r.iteration());
        for (const auto& chunk : d.chunks)
          PAM_FUZZ_CHECK(a.offer(services::wire::view(chunk)) == services::ChunkResult::Accepted);
        PAM_FUZZ_CHECK(a.complete());
        PAM_FUZZ_CHECK(util::profile_checksum(a.data().data(), a.data().size()) == r.checksum());
        break;
      }
      default: fuzz::fail("an unknown request kind was answered ok");
    }
  }

  fuzz::Input& in_;
  store::ProfileStore store_{":memory:"};
  Port port_;
  services::MemoryService service_{store_, "rig-a", ":memory:", port_};
  double now_ = 0.0;
  std::uint64_t next_id_ = 0, next_transfer_ = 0;
  std::uint64_t last_shape_ = 0;  // of the last open asked for
  std::map<std::uint64_t, LineageModel> model_;
  std::vector<Upload> uploads_;
  std::map<std::uint64_t, msg::MemoryReply> cache_;
  std::deque<std::uint64_t> cache_order_;
};

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  fuzz::quiet_logs();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  Harness h(in);
  for (int i = 0; i < 48 && !in.empty(); ++i) h.step();
  h.poll();
  return 0;
}
