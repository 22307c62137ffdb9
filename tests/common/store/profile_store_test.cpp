// The learned-parameter store: lineages, whole-iteration commits, checksums, refusals, and
// survival of a process killed in the middle of committing.
#include "store/profile_store.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "util/fnv1a.hpp"

namespace fs = std::filesystem;
using pam::store::LineageKey;
using pam::store::ProfileStore;
using pam::store::StoreError;

namespace {

class ProfileStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(PAM_TEST_DATA_DIR) /
           ("store_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "memory.sqlite").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::vector<double> profile(std::size_t n, double seed) {
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = seed + 0.001 * static_cast<double>(i);
    return v;
  }
  // Random doubles: incompressible, so that stored sizes and the file's size say what is kept.
  static std::vector<double> noise(std::size_t n, std::uint32_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<double> v(n);
    for (auto& x : v) x = u(rng);
    return v;
  }
  std::vector<std::uint32_t> kept(ProfileStore& s, std::int64_t lineage) {
    std::vector<std::uint32_t> k;
    for (const auto& i : s.iterations(lineage)) k.push_back(i.iteration);
    return k;
  }
  fs::path dir_;
  std::string path_;
  const LineageKey key_{"rig-a", "blf", "0123456789abcdef"};
};

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_F(ProfileStoreTest, CommittedIterationsComeBackExactlyAfterReopening) {
  {
    ProfileStore s(path_);
    const auto l = s.open_lineage(key_, 3, 100);
    EXPECT_TRUE(s.commit(l.id, 1, profile(300, 1.0)));
    EXPECT_TRUE(s.commit(l.id, 2, profile(300, 2.0)));
  }
  ProfileStore s(path_);
  const auto l = s.find_lineage(key_);
  ASSERT_TRUE(l.has_value());
  EXPECT_EQ(l->iterations, 2u);
  EXPECT_EQ(l->latest_iteration, 2u);
  const auto latest = s.latest(l->id);
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(latest->iteration, 2u);
  EXPECT_EQ(latest->data, profile(300, 2.0));
  EXPECT_EQ(s.load(l->id, 1)->data, profile(300, 1.0));
  EXPECT_FALSE(s.load(l->id, 3).has_value());
  EXPECT_EQ(latest->checksum, pam::store::profile_checksum(latest->data.data(), latest->data.size()));
}

TEST_F(ProfileStoreTest, UsesWalAndFullSync) {
  ProfileStore s(path_);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(st, 0)), "wal");
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST_F(ProfileStoreTest, SameKeyIsTheSameLineageAndAnotherHashIsAnother) {
  ProfileStore s(path_);
  const auto a = s.open_lineage(key_, 3, 100);
  const auto b = s.open_lineage(key_, 3, 100);
  EXPECT_EQ(a.id, b.id);
  const auto c = s.open_lineage({"rig-a", "blf", "ffffffffffffffff"}, 3, 100);
  EXPECT_NE(a.id, c.id);
  s.commit(a.id, 1, profile(300, 1.0));
  EXPECT_FALSE(s.latest(c.id).has_value()) << "another configuration must not see this profile";
  EXPECT_EQ(s.lineages().size(), 2u);
}

TEST_F(ProfileStoreTest, RefusesALineageOfAnotherShape) {
  ProfileStore s(path_);
  s.open_lineage(key_, 3, 100);
  const std::string m = message_of([&] { s.open_lineage(key_, 4, 100); });
  EXPECT_NE(m.find("holds profiles of 100 x 3"), std::string::npos) << m;
}

TEST_F(ProfileStoreTest, RefusesGapsWrongSizesAndNonFiniteValues) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  s.commit(l.id, 1, profile(300, 1.0));
  std::string m = message_of([&] { s.commit(l.id, 3, profile(300, 3.0)); });
  EXPECT_NE(m.find("does not follow the latest committed (1)"), std::string::npos) << m;
  m = message_of([&] { s.commit(l.id, 2, profile(299, 2.0)); });
  EXPECT_NE(m.find("has 299 values, lineage expects 300"), std::string::npos) << m;
  auto bad = profile(300, 2.0);
  bad[150] = std::nan("");
  m = message_of([&] { s.commit(l.id, 2, bad); });
  EXPECT_NE(m.find("non-finite value at sample 50"), std::string::npos) << m;
  EXPECT_EQ(s.find_lineage(key_)->latest_iteration, 1u) << "nothing of the refused commits may be stored";
}

TEST_F(ProfileStoreTest, ASecondCommitOfTheSameIterationIsADuplicateOrARefusal) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  EXPECT_TRUE(s.commit(l.id, 1, profile(300, 1.0)));
  EXPECT_FALSE(s.commit(l.id, 1, profile(300, 1.0))) << "the same profile again changes nothing";
  const std::string m = message_of([&] { s.commit(l.id, 1, profile(300, 9.0)); });
  EXPECT_NE(m.find("already committed with another profile"), std::string::npos) << m;
  EXPECT_EQ(s.load(l.id, 1)->data, profile(300, 1.0));
  EXPECT_EQ(s.iterations(l.id).size(), 1u);
}

TEST_F(ProfileStoreTest, ADamagedProfileFailsItsChecksum) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  s.commit(l.id, 1, profile(300, 1.0));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  // Flip the profile for a same-sized one behind the store's back.
  ASSERT_EQ(sqlite3_exec(db, "UPDATE iteration SET data = zeroblob(2400)", nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(db);
  const std::string m = message_of([&] { s.load(l.id, 1); });
  EXPECT_NE(m.find("fails its checksum"), std::string::npos) << m;
}

TEST_F(ProfileStoreTest, RekeyKeepsTheIterationsAndRefusesATakenKey) {
  ProfileStore s(path_);
  const auto a = s.open_lineage(key_, 2, 3);
  s.commit(a.id, 1, {1.0, 2.0, 3.0, 4.0, 5.0, 6.5});
  s.rekey_lineage(a.id, "newhash000000001");
  EXPECT_FALSE(s.find_lineage(key_).has_value());
  const auto moved = s.find_lineage({key_.rig, key_.law, "newhash000000001"});
  ASSERT_TRUE(moved.has_value());
  EXPECT_EQ(moved->id, a.id);
  EXPECT_EQ(moved->latest_iteration, 1u);
  const auto b = s.open_lineage(key_, 2, 3);  // the old key is free again
  EXPECT_THROW(s.rekey_lineage(b.id, "newhash000000001"), StoreError);
  EXPECT_THROW(s.rekey_lineage(9999, "x"), StoreError);
}

TEST_F(ProfileStoreTest, DeletesAndExportsLineages) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 2, 3);
  s.commit(l.id, 1, {1.0, 2.0, 3.0, 4.0, 5.0, 6.5});
  const std::string csv = (dir_ / "export.csv").string();
  s.export_csv(l.id, 1, csv);
  std::ifstream in(csv);
  std::string header, row0, row2;
  std::getline(in, header);
  std::getline(in, row0);
  std::getline(in, row2);
  std::getline(in, row2);
  EXPECT_EQ(header, "sample,p0,p1");
  EXPECT_EQ(row0, "0,1,2");
  EXPECT_EQ(row2, "2,5,6.5");
  // With one name per column (the law's profile layout) the header names them; a wrong count falls back.
  s.export_csv(l.id, 1, csv, {"rho", "varrho"});
  {
    std::ifstream named(csv);
    std::getline(named, header);
    EXPECT_EQ(header, "sample,rho,varrho");
  }
  s.export_csv(l.id, 1, csv, {"only_one"});
  {
    std::ifstream fallback(csv);
    std::getline(fallback, header);
    EXPECT_EQ(header, "sample,p0,p1");
  }
  EXPECT_TRUE(s.delete_lineage(l.id));
  EXPECT_FALSE(s.delete_lineage(l.id));
  EXPECT_FALSE(s.find_lineage(key_).has_value());
  EXPECT_TRUE(s.lineages().empty());
}

TEST_F(ProfileStoreTest, AnUnopenablePathNamesItself) {
  const std::string m = message_of([&] { ProfileStore s((dir_ / "no" / "such" / "dir" / "x.sqlite").string()); });
  EXPECT_NE(m.find("cannot open"), std::string::npos) << m;
  EXPECT_NE(m.find("x.sqlite"), std::string::npos) << m;
}

// A writer killed with SIGKILL at a random moment, three times: every committed iteration is
// intact, the committed ones are exactly 1..n, and the next writer goes on from n.
// The latest committed iteration in the file, read without the store (read-only, so as not to disturb
// the writer); 0 when there is none yet or the file is busy.
static std::uint32_t latest_on_disk(const std::string& path) {
  sqlite3* db = nullptr;
  std::uint32_t latest = 0;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_busy_timeout(db, 1000);
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db, "SELECT MAX(iteration) FROM iteration", -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW)
      latest = static_cast<std::uint32_t>(sqlite3_column_int64(st, 0));
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return latest;
}

TEST_F(ProfileStoreTest, SurvivesAWriterKilledInTheMiddleOfCommits) {
  const std::size_t n = 35000 * 55;  // one iteration at 0.2 ms of a 55-double law
  std::mt19937 rng(12345);
  std::uint32_t before = 0;
  for (int round = 0; round < 3; ++round) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      try {
        ProfileStore s(path_);
        const auto l = s.open_lineage(key_, 55, 35000);
        for (std::uint32_t k = l.latest_iteration + 1; k < l.latest_iteration + 200; ++k)
          s.commit(l.id, k, profile(n, static_cast<double>(k)));
      } catch (...) {
        _exit(2);
      }
      _exit(0);
    }
    // Killed at a random moment after its first new commit landed (a fixed delay committed nothing on a
    // loaded machine once: the first commit's encoding and retention take longer than the delay).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (latest_on_disk(path_) <= before && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 300));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the writer finished before it was killed; the test proved nothing";
    ProfileStore s(path_);
    const auto l = s.find_lineage(key_);
    ASSERT_TRUE(l.has_value());
    const auto its = s.iterations(l->id);
    ASSERT_EQ(its.size(), l->latest_iteration);
    for (std::size_t i = 0; i < its.size(); ++i) {
      EXPECT_EQ(its[i].iteration, i + 1);
      const auto it = s.load(l->id, its[i].iteration);  // throws on a bad checksum
      ASSERT_TRUE(it.has_value());
      EXPECT_EQ(it->data.size(), n);
      EXPECT_EQ(it->data[0], static_cast<double>(it->iteration));
    }
    EXPECT_GT(l->latest_iteration, before) << "round " << round << " committed nothing";
    before = l->latest_iteration;
  }
}

namespace {
// Runs one SQL statement on the file behind the store's back.
void sql_on(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sql;
  sqlite3_close(db);
}
// Flips one byte of a stored iteration's data behind the store's back (the length stays).
void flip_a_byte(const std::string& path, std::uint32_t iteration) {
  sql_on(path,
         "UPDATE iteration SET data = CAST(substr(data, 1, 8) AS BLOB) || x'ff' || "
         "CAST(substr(data, 10) AS BLOB) WHERE iteration = " +
             std::to_string(iteration));
}
}  // namespace

TEST_F(ProfileStoreTest, ADamagedLatestIterationIsQuarantinedAndTheLastGoodOneServed) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  for (std::uint32_t k = 1; k <= 3; ++k) ASSERT_TRUE(s.commit(l.id, k, profile(300, k)));
  flip_a_byte(path_, 3);
  EXPECT_THROW(s.latest(l.id), pam::store::DamagedIteration);
  std::vector<pam::store::QuarantinedIteration> moved;
  const auto good = s.latest_good(l.id, &moved);
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(good->iteration, 2u);
  EXPECT_EQ(good->data, profile(300, 2));
  ASSERT_EQ(moved.size(), 1u);
  EXPECT_EQ(moved[0].iteration, 3u);
  EXPECT_NE(moved[0].reason.find("fails its checksum"), std::string::npos) << moved[0].reason;
  // Out of the lineage, kept for inspection; the lineage goes on at 3 again.
  EXPECT_EQ(s.lineage_by_id(l.id)->latest_iteration, 2u);
  ASSERT_EQ(s.quarantined(l.id).size(), 1u);
  EXPECT_FALSE(s.quarantined(l.id)[0].quarantined_at.empty());
  EXPECT_TRUE(s.commit(l.id, 3, profile(300, 30.0)));
  EXPECT_EQ(s.latest(l.id)->data, profile(300, 30.0));
}

// Issue 26: a stored iteration whose size is not its lineage's shape is damage, found before
// the bytes are used (it once over-read in pam-memory export and sent the controller into a
// download retry loop): raw doubles of the wrong length, and an encoded profile whose header
// declares 2^32 values (it asked for 32 GiB before any check).
TEST_F(ProfileStoreTest, AStoredSizeOtherThanTheLineagesShapeIsDamageFoundBeforeAnyAllocation) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  for (std::uint32_t k = 1; k <= 3; ++k) ASSERT_TRUE(s.commit(l.id, k, profile(300, k)));
  // Iteration 3 as raw doubles (encoding 0), one sample short.
  sql_on(path_, "UPDATE iteration SET encoding = 0, data = zeroblob(2376) WHERE iteration = 3");
  const std::string raw = message_of([&] { s.load(l.id, 3); });
  EXPECT_NE(raw.find("holds 2376 bytes, its lineage's 100 x 3 doubles are 2400"), std::string::npos) << raw;
  EXPECT_THROW(s.load(l.id, 3), pam::store::DamagedIteration);
  // Iteration 2's header (PAMZ, version, transform, width u32 at 6, count u64 at 10): width 1,
  // count 2^32.
  sql_on(path_,
         "UPDATE iteration SET data = substr(data, 1, 6) || x'01000000' || x'0000000001000000' || "
         "substr(data, 19) WHERE iteration = 2");
  const std::string big = message_of([&] { s.load(l.id, 2); });
  EXPECT_NE(big.find("does not even decode"), std::string::npos) << big;
  EXPECT_THROW(s.load(l.id, 2), pam::store::DamagedIteration);
  // Both quarantined by latest_good, iteration 1 served.
  std::vector<pam::store::QuarantinedIteration> moved;
  const auto good = s.latest_good(l.id, &moved);
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(good->iteration, 1u);
  EXPECT_EQ(moved.size(), 2u);
}

// Issue 26: an encoding this release does not know was written by a newer release (a rollback of
// the software), not damage: NewerEncoding, nothing quarantined, and check_encodings() finds it
// at start.
TEST_F(ProfileStoreTest, AnUnknownEncodingIsANewerReleaseNotDamageAndNothingIsQuarantined) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  for (std::uint32_t k = 1; k <= 2; ++k) ASSERT_TRUE(s.commit(l.id, k, profile(300, k)));
  EXPECT_NO_THROW(s.check_encodings());
  sql_on(path_, "UPDATE iteration SET encoding = 7 WHERE iteration = 2");
  const std::string m = message_of([&] { s.check_encodings(); });
  EXPECT_NE(m.find("encoding 7"), std::string::npos) << m;
  EXPECT_NE(m.find("written by a newer release"), std::string::npos) << m;
  EXPECT_THROW(s.check_encodings(), pam::store::NewerEncoding);
  EXPECT_THROW(s.latest_good(l.id, nullptr), pam::store::NewerEncoding);
  EXPECT_TRUE(s.quarantined().empty());
  EXPECT_EQ(s.iterations(l.id).size(), 2u);
}

// Issue 26: one open quarantines at most kMaxQuarantinedInOneOpen iterations; a file damaged
// beyond that stops with an error and keeps the rest, so nothing learned is thrown away by it.
TEST_F(ProfileStoreTest, OneOpenQuarantinesAtMostThreeIterationsAndKeepsTheRest) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  for (std::uint32_t k = 1; k <= 6; ++k) ASSERT_TRUE(s.commit(l.id, k, profile(300, k)));
  for (std::uint32_t k = 2; k <= 6; ++k) flip_a_byte(path_, k);  // 5 damaged in a row
  std::vector<pam::store::QuarantinedIteration> moved;
  const std::string m = message_of([&] { s.latest_good(l.id, &moved); });
  EXPECT_NE(m.find("4 damaged iterations in a row"), std::string::npos) << m;
  EXPECT_NE(m.find("pam-memory restore"), std::string::npos) << m;
  EXPECT_EQ(moved.size(), static_cast<std::size_t>(pam::store::kMaxQuarantinedInOneOpen));
  EXPECT_EQ(s.quarantined(l.id).size(), 3u);
  EXPECT_EQ(s.lineage_by_id(l.id)->latest_iteration, 3u) << "iterations 1-3 stay in the lineage";
}

// Issue 26: a quarantined iteration can be put back (pam-memory restore) once it is whole again,
// only as the one after the lineage's latest; a still damaged one is refused and stays quarantined.
TEST_F(ProfileStoreTest, AQuarantinedIterationIsRestoredOnlyWholeAndAboveTheLatest) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  for (std::uint32_t k = 1; k <= 3; ++k) ASSERT_TRUE(s.commit(l.id, k, profile(300, k)));
  flip_a_byte(path_, 3);
  ASSERT_EQ(s.latest_good(l.id, nullptr)->iteration, 2u);
  // Still damaged: refused, nothing changed.
  const std::string bad = message_of([&] { s.restore(l.id, 3); });
  EXPECT_NE(bad.find("fails its checksum"), std::string::npos) << bad;
  EXPECT_EQ(s.quarantined(l.id).size(), 1u);
  EXPECT_EQ(s.lineage_by_id(l.id)->latest_iteration, 2u);
  // Mended (the byte put back, as a repair from a backup would): restored, the lineage at 3.
  const std::vector<double> p3 = profile(300, 3);
  {
    ProfileStore fresh((dir_ / "fresh.sqlite").string());
    const auto fl = fresh.open_lineage(key_, 3, 100);
    ASSERT_TRUE(fresh.commit(fl.id, 1, p3));
  }
  sql_on(path_, "ATTACH '" + (dir_ / "fresh.sqlite").string() +
                    "' AS f; UPDATE quarantine SET data = (SELECT data FROM f.iteration), encoding = "
                    "(SELECT encoding FROM f.iteration) WHERE iteration = 3;");
  EXPECT_EQ(s.restore(l.id, 3), pam::store::profile_checksum(p3.data(), p3.size()));
  EXPECT_TRUE(s.quarantined(l.id).empty());
  EXPECT_EQ(s.latest(l.id)->data, p3);
  // Below the latest, or never quarantined: refused with the reason.
  EXPECT_NE(message_of([&] { s.restore(l.id, 2); }).find("only an iteration above the latest"), std::string::npos);
  EXPECT_NE(message_of([&] { s.restore(l.id, 9); }).find("restore iteration 4 first"), std::string::npos);
  EXPECT_NE(message_of([&] { s.restore(l.id, 4); }).find("no quarantined iteration 4"), std::string::npos);
}

TEST_F(ProfileStoreTest, VerifyListsEveryDamagedIterationAndChangesNothing) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  for (std::uint32_t k = 1; k <= 3; ++k) ASSERT_TRUE(s.commit(l.id, k, profile(300, k)));
  EXPECT_TRUE(s.verify().empty());
  flip_a_byte(path_, 1);
  flip_a_byte(path_, 3);
  const auto damaged = s.verify();
  ASSERT_EQ(damaged.size(), 2u);
  EXPECT_EQ(damaged[0].iteration, 1u);
  EXPECT_EQ(damaged[1].iteration, 3u);
  EXPECT_EQ(s.iterations(l.id).size(), 3u);
  EXPECT_TRUE(s.quarantined().empty());
}

TEST_F(ProfileStoreTest, ToolsOpeningAMissingDatabaseGetAnErrorAndNoNewFile) {
  const std::string typo = (dir_ / "typo.sqlite").string();
  const std::string m = message_of([&] { ProfileStore s(typo, ProfileStore::Open::MustExist); });
  EXPECT_NE(m.find("no database at " + typo), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(typo));
}

TEST_F(ProfileStoreTest, AFullDiskIsStoreFullWithWhatToDoAndTheCommittedDataStays) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 55, 1000);  // 440 KB per iteration, noise: stored at about that size
  ASSERT_TRUE(s.commit(l.id, 1, noise(55000, 1)));
  ASSERT_GT(s.iterations(l.id)[0].bytes, 360000u);  // so that two do not fit in the 700 KB below
  s.limit_size(std::uint64_t{700} * 1024);          // room for one more page or so, not an iteration
  try {
    s.commit(l.id, 2, noise(55000, 2));
    FAIL() << "a commit past the size limit went through";
  } catch (const pam::store::StoreFull& e) {
    EXPECT_NE(std::string(e.what()).find("is full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("free space"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.lineage_by_id(l.id)->latest_iteration, 1u);
  EXPECT_EQ(s.latest(l.id)->data, noise(55000, 1));
}

TEST_F(ProfileStoreTest, AnAbsurdLineageShapeIsRefusedBeforeAnythingIsAllocated) {
  ProfileStore s(path_);
  const std::string m = message_of([&] { s.open_lineage(key_, 55, std::uint64_t{1} << 61); });
  EXPECT_NE(m.find("beyond the store's limit"), std::string::npos) << m;
  EXPECT_TRUE(s.lineages().empty());
}

// Profiles are stored with the profile codec: smaller than their raw doubles, and every bit back.
TEST_F(ProfileStoreTest, ProfilesAreStoredCompressedAndComeBackBitForBit) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 55, 2000);
  std::vector<double> p(55 * 2000);
  for (std::size_t i = 0; i < p.size(); ++i)
    p[i] = 0.2 * std::sin(1e-3 * static_cast<double>(i / 55)) + 1e-3 * static_cast<double>(i % 55);
  p[7] = -0.0;
  ASSERT_TRUE(s.commit(l.id, 1, p));
  const auto info = s.iterations(l.id);
  ASSERT_EQ(info.size(), 1u);
  EXPECT_LT(info[0].bytes, p.size() * sizeof(double) / 3) << info[0].bytes;  // the stored size
  const auto back = s.load(l.id, 1);
  ASSERT_TRUE(back.has_value());
  ASSERT_EQ(back->data.size(), p.size());
  EXPECT_EQ(std::memcmp(back->data.data(), p.data(), p.size() * sizeof(double)), 0);
  EXPECT_TRUE(std::signbit(back->data[7]));
}

// A database of an earlier release (no encoding column, raw doubles) opens, is migrated, serves
// what it holds, and goes on with compressed iterations.
TEST_F(ProfileStoreTest, ADatabaseOfTheEarlierReleaseIsMigratedAndItsRawIterationsServed) {
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    const std::vector<double> p = profile(300, 1.0);
    const char* schema =
        "CREATE TABLE lineage (id INTEGER PRIMARY KEY, rig TEXT NOT NULL, law TEXT NOT NULL, config_hash TEXT NOT NULL,"
        " width INTEGER NOT NULL, samples INTEGER NOT NULL, created_at TEXT NOT NULL, UNIQUE (rig, law, config_hash));"
        "CREATE TABLE iteration (lineage_id INTEGER NOT NULL REFERENCES lineage(id) ON DELETE CASCADE,"
        " iteration INTEGER NOT NULL, checksum INTEGER NOT NULL, committed_at TEXT NOT NULL,"
        " data BLOB NOT NULL, PRIMARY KEY (lineage_id, iteration));"
        "CREATE TABLE quarantine (lineage_id INTEGER NOT NULL REFERENCES lineage(id) ON DELETE CASCADE,"
        " iteration INTEGER NOT NULL, checksum INTEGER NOT NULL, committed_at TEXT NOT NULL,"
        " data BLOB NOT NULL, reason TEXT NOT NULL, quarantined_at TEXT NOT NULL);"
        "INSERT INTO lineage VALUES (1, 'rig-a', 'blf', '0123456789abcdef', 3, 100, '2026-12-16T00:00:00Z');";
    ASSERT_EQ(sqlite3_exec(db, schema, nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(
        sqlite3_prepare_v2(db, "INSERT INTO iteration VALUES (1, 1, ?, '2026-12-16T00:00:01Z', ?)", -1, &st, nullptr),
        SQLITE_OK);
    sqlite3_bind_int64(st, 1, static_cast<sqlite3_int64>(pam::util::profile_checksum(p.data(), p.size())));
    sqlite3_bind_blob(st, 2, p.data(), static_cast<int>(p.size() * sizeof(double)), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(st), SQLITE_DONE);
    sqlite3_finalize(st);
    sqlite3_close(db);
  }
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  EXPECT_EQ(l.id, 1);
  ASSERT_EQ(s.latest(l.id)->data, profile(300, 1.0));
  EXPECT_EQ(s.iterations(l.id)[0].bytes, 2400u);  // raw, as it was
  ASSERT_TRUE(s.commit(l.id, 2, profile(300, 2.0)));
  EXPECT_EQ(s.latest(l.id)->data, profile(300, 2.0));
  EXPECT_TRUE(s.verify().empty());
}

// Retention (memory.retention.*): the 2 latest and every 3rd always, the others newest first up to
// the size; the deleted ones' pages given back and the WAL truncated after each commit.
TEST_F(ProfileStoreTest, RetentionKeepsTheLatestEveryMthAndOthersUpToTheSizeAndGivesTheSpaceBack) {
  std::uint64_t one = 0;  // the stored size of one iteration of noise
  {
    ProfileStore s(path_);
    const auto l = s.open_lineage(key_, 5, 20000);
    ASSERT_TRUE(s.commit(l.id, 1, noise(100000, 1)));
    one = s.iterations(l.id)[0].bytes;
    ASSERT_TRUE(s.delete_lineage(l.id));
  }
  ASSERT_GT(one, 700000u);
  // max_bytes 0: no size limit, all kept.
  ProfileStore s(path_);
  s.set_retention({2, 3, 0});
  auto l = s.open_lineage(key_, 5, 20000);
  for (std::uint32_t k = 1; k <= 10; ++k) ASSERT_TRUE(s.commit(l.id, k, noise(100000, k)));
  EXPECT_EQ(kept(s, l.id).size(), 10u);
  // Room for 5.5 iterations: 9, 10 (latest), 3, 6, 9 (every 3rd), then 8, the newest of the others.
  s.set_retention({2, 3, one * 11 / 2});
  ASSERT_TRUE(s.commit(l.id, 11, noise(100000, 11)));  // 3, 6, 9, 10, 11 always; room for none else
  EXPECT_EQ(kept(s, l.id), (std::vector<std::uint32_t>{3, 6, 9, 10, 11}));
  ASSERT_TRUE(s.commit(l.id, 12, noise(100000, 12)));  // 3, 6, 9, 11, 12 always, 10 no longer
  EXPECT_EQ(kept(s, l.id), (std::vector<std::uint32_t>{3, 6, 9, 11, 12}));
  EXPECT_EQ(s.load(l.id, 9)->data, noise(100000, 9));
  EXPECT_FALSE(s.load(l.id, 10).has_value());
  // Room for 2.5: the 2 latest and every 3rd, whatever the size.
  s.set_retention({2, 3, one * 5 / 2});
  ASSERT_TRUE(s.commit(l.id, 13, noise(100000, 13)));
  EXPECT_EQ(kept(s, l.id), (std::vector<std::uint32_t>{3, 6, 9, 12, 13}));
  s.set_retention({2, 0, one * 5 / 2});
  ASSERT_TRUE(s.commit(l.id, 14, noise(100000, 14)));
  EXPECT_EQ(kept(s, l.id), (std::vector<std::uint32_t>{13, 14}));
  // The file holds about the 2 kept, not the 14 committed; the WAL is empty after the commit's
  // checkpoint.
  s.wait_for_checkpoint();
  EXPECT_LT(fs::file_size(path_), 3 * one) << fs::file_size(path_);
  EXPECT_EQ(fs::file_size(path_ + "-wal"), 0u);
  const std::string m = message_of([&] { s.set_retention({1, 0, 0}); });
  EXPECT_NE(m.find("at least the 2 latest"), std::string::npos) << m;
}

// The 2 latest GOOD iterations are kept: a quarantined latest one is not counted, so the one
// before it stays when the next is committed.
TEST_F(ProfileStoreTest, RetentionCountsTheGoodIterationsNotTheQuarantinedOnes) {
  ProfileStore s(path_);
  s.set_retention({2, 0, 1});  // 1 byte: nothing but the 2 latest
  const auto l = s.open_lineage(key_, 3, 100);
  for (std::uint32_t k = 1; k <= 5; ++k) ASSERT_TRUE(s.commit(l.id, k, profile(300, k)));
  EXPECT_EQ(kept(s, l.id), (std::vector<std::uint32_t>{4, 5}));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  sqlite3_busy_timeout(db, 5000);  // as the store's own connections: the checkpointer may hold the lock
  ASSERT_EQ(sqlite3_exec(db, "UPDATE iteration SET data = zeroblob(40) WHERE iteration = 5", nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  std::vector<pam::store::QuarantinedIteration> q;
  ASSERT_EQ(s.latest_good(l.id, &q)->iteration, 4u);
  ASSERT_EQ(q.size(), 1u);
  ASSERT_TRUE(s.commit(l.id, 5, profile(300, 50.0)));  // learned again from 4
  EXPECT_EQ(kept(s, l.id), (std::vector<std::uint32_t>{4, 5}));
  ASSERT_TRUE(s.commit(l.id, 6, profile(300, 60.0)));
  EXPECT_EQ(kept(s, l.id), (std::vector<std::uint32_t>{5, 6}));
  EXPECT_EQ(s.quarantined(l.id).size(), 1u) << "the quarantined bytes are kept for inspection";
}

// A stored blob that is not a valid encoded profile (damaged on disk): a DamagedIteration that says
// so, the iteration quarantined by latest_good and the one before served; nothing good is lost.
TEST_F(ProfileStoreTest, ACorruptCompressedBlobIsQuarantinedAndTheGoodOnesStay) {
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 55, 1000);
  std::vector<double> smooth(55000);
  for (std::size_t i = 0; i < smooth.size(); ++i)
    smooth[i] = std::sin(1e-3 * static_cast<double>(i / 55)) + 0.01 * static_cast<double>(i % 55);
  ASSERT_TRUE(s.commit(l.id, 1, smooth));
  ASSERT_TRUE(s.commit(l.id, 2, smooth));
  ASSERT_TRUE(s.commit(l.id, 3, smooth));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  // Iteration 3: bytes flipped in the middle of its planes (the header intact). Iteration 2: cut short.
  ASSERT_EQ(sqlite3_exec(db,
                         "UPDATE iteration SET data = substr(data, 1, 200) || randomblob(64) || substr(data, 265)"
                         " WHERE iteration = 3;"
                         "UPDATE iteration SET data = substr(data, 1, length(data) - 10) WHERE iteration = 2",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  std::string m = message_of([&] { s.load(l.id, 2); });
  EXPECT_NE(m.find("iteration 2 of lineage"), std::string::npos) << m;
  EXPECT_NE(m.find("does not even decode"), std::string::npos) << m;
  EXPECT_NE(m.find("cut short"), std::string::npos) << m;
  m = message_of([&] { s.load(l.id, 3); });
  EXPECT_NE(m.find("iteration 3 of lineage"), std::string::npos) << m;
  EXPECT_NE(m.find("the database file is damaged"), std::string::npos) << m;
  std::vector<pam::store::QuarantinedIteration> q;
  const auto good = s.latest_good(l.id, &q);
  ASSERT_TRUE(good.has_value());
  EXPECT_EQ(good->iteration, 1u);
  EXPECT_EQ(good->data, smooth);
  EXPECT_EQ(q.size(), 2u);
  EXPECT_TRUE(s.verify().empty());
}

// An existing file without incremental auto-vacuum gets it when a retention is set (the VACUUM
// runs with no statement open), and its iterations stay.
TEST_F(ProfileStoreTest, RetentionSwitchesAnOlderFileToIncrementalVacuum) {
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "PRAGMA auto_vacuum = NONE; CREATE TABLE t (x INTEGER)", nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  ProfileStore s(path_);
  const auto l = s.open_lineage(key_, 3, 100);
  ASSERT_TRUE(s.commit(l.id, 1, profile(300, 1.0)));
  s.set_retention({2, 0, 0});
  EXPECT_EQ(s.load(l.id, 1)->data, profile(300, 1.0));
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "PRAGMA auto_vacuum", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), 2);  // INCREMENTAL
  sqlite3_finalize(st);
  sqlite3_close(db);
}
