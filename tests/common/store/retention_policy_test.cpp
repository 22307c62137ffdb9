// The store's retention as a pure function (retention_policy.hpp): cases worked out by hand, no SQLite.
#include "store/retention_policy.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace pam::store {
namespace {

using Deletes = std::vector<std::pair<std::int64_t, std::uint32_t>>;

TEST(RetentionPolicy, TheLatestAndEveryKthAreKeptWhateverTheSize) {
  EXPECT_TRUE(always_kept({2, 0, 0}, 9, 1));
  EXPECT_FALSE(always_kept({2, 0, 0}, 8, 2));
  EXPECT_TRUE(always_kept({2, 4, 0}, 8, 7));
  EXPECT_FALSE(always_kept({2, 4, 0}, 9, 7));
}

// Lineage 1 holds iterations 5..1 (newest first), 100 bytes each, committed in order; lineage 2
// holds 2 and 1, committed between them. 1 commits its 6th (100 bytes): 800 bytes in all.
std::vector<StoredRow> two_lineages() {
  return {{1, 5, 100, "2026-12-24 10:05:00"}, {1, 4, 100, "2026-12-24 10:04:00"}, {1, 3, 100, "2026-12-24 10:03:00"},
          {1, 2, 100, "2026-12-24 10:02:00"}, {1, 1, 100, "2026-12-24 10:01:00"}, {2, 2, 100, "2026-12-24 10:02:30"},
          {2, 1, 100, "2026-12-24 10:01:30"}};
}

TEST(RetentionPolicy, TheOldestOthersGoUntilEverythingFits) {
  // keep 2 per lineage: lineage 1's incoming 6th and its 5 (rank 1) stay, 4..1 may go; lineage 2's
  // 2 and 1 stay (ranks 0 and 1). 800 bytes for a limit of 550: 3 deletions, oldest first
  // (1:1 at 10:01, 1:2 at 10:02, 1:3 at 10:03), leaving 500.
  EXPECT_EQ(retention_deletes(two_lineages(), {2, 0, 550}, 1, 100), (Deletes{{1, 1}, {1, 2}, {1, 3}}));
  // Every 2nd kept too: 1:4 and 1:2 stay; 1:1 and 1:3 go and 600 bytes are left, over the limit:
  // what is kept whatever the size is kept.
  EXPECT_EQ(retention_deletes(two_lineages(), {2, 2, 550}, 1, 100), (Deletes{{1, 1}, {1, 3}}));
  // Room for everything: nothing.
  EXPECT_EQ(retention_deletes(two_lineages(), {2, 0, 800}, 1, 100), Deletes{});
  // No limit: nothing, whatever is stored.
  EXPECT_EQ(retention_deletes(two_lineages(), {2, 0, 0}, 1, 1000000), Deletes{});
}

TEST(RetentionPolicy, TheIncomingIterationCountsAsItsLineagesLatest) {
  // Lineage 2 commits its 3rd: its 2 is now rank 1 (kept), its 1 rank 2 (may go); lineage 1's 5 and
  // 4 are its ranks 0 and 1. Limit 600 of 800: the two oldest others, 1:1 (10:01) then 2:1 (10:01:30).
  EXPECT_EQ(retention_deletes(two_lineages(), {2, 0, 600}, 2, 100), (Deletes{{1, 1}, {2, 1}}));
  // A lineage's first commit (nothing stored of it): every stored lineage keeps its 2 latest.
  EXPECT_EQ(retention_deletes(two_lineages(), {2, 0, 700}, 3, 100), (Deletes{{1, 1}}));
}

}  // namespace
}  // namespace pam::store
