// SweepBoard over a real ledger in a temporary folder: how LeaseJob honours
// a JobChoice (the broker's suspects, PROTOCOL.md "Crash attribution").
#include "master/sweep_board.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <set>
#include <string>

#include "db/ledger.h"

namespace ercs {
namespace {

constexpr char kSweep[] = R"(name = "choice"
seed = 3
morphologies = ["snake-0"]
tasks = ["rotation"]
replicates = 1

[ga]
population = 4
generations = 1
elitism = 1
)";

class SweepBoardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "ercs-board-test-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    auto sweep = ResolveSweep(kSweep, "choice.toml", [](const std::string& path) -> StatusOr<std::string> {
      return Status::InvalidArgument("no files here: " + path);
    });
    ASSERT_TRUE(sweep.ok()) << sweep.status().message();
    sweep_ = std::move(sweep).value();
    auto ledger = Ledger::Open((dir_ / "sweep.db").string(), OpenMode::kMaster);
    ASSERT_TRUE(ledger.ok()) << ledger.status().message();
    ledger_ = std::move(ledger).value();
    auto board = SweepBoard::Open(*ledger_, sweep_);
    ASSERT_TRUE(board.ok()) << board.status().message();
    board_ = std::move(board).value();
  }
  void TearDown() override {
    board_.reset();
    ledger_.reset();
    std::filesystem::remove_all(dir_);
  }

  std::optional<wire::Job> Lease(const JobChoice& choice = {}) { return board_->LeaseJob("w:1", 100, choice); }

  std::filesystem::path dir_;
  ResolvedSweep sweep_;
  std::unique_ptr<Ledger> ledger_;
  std::unique_ptr<SweepBoard> board_;
};

TEST_F(SweepBoardTest, SkippedJobsStayPendingInPlace) {
  const std::optional<wire::Job> first = Lease();
  ASSERT_TRUE(first);
  board_->ReleaseJob(first->job_id(), first->attempt(), "test", false);  // back at the front
  const std::set<uint64_t> skip = {first->job_id()};
  const std::optional<wire::Job> other = Lease({std::nullopt, &skip});
  ASSERT_TRUE(other);
  EXPECT_NE(other->job_id(), first->job_id());
  const std::optional<wire::Job> again = Lease();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->job_id(), first->job_id());  // still first in line
  EXPECT_EQ(again->attempt(), 2u);
}

TEST_F(SweepBoardTest, OnlyLeasesThatJobAndOnlyWhilePending) {
  const std::optional<wire::Job> a = Lease();
  const std::optional<wire::Job> b = Lease();
  ASSERT_TRUE(a && b);
  EXPECT_FALSE(Lease({a->job_id()}));  // leased, not pending
  board_->ReleaseJob(a->job_id(), a->attempt(), "test", false);
  const std::optional<wire::Job> alone = Lease({a->job_id()});
  ASSERT_TRUE(alone);
  EXPECT_EQ(alone->job_id(), a->job_id());
  wire::Result result;
  result.set_job_id(alone->job_id());
  result.set_attempt(alone->attempt());
  result.set_fitness(1.5);
  result.set_valid(true);
  ASSERT_EQ(board_->CommitResult(result, "w:1"), ResultDisposition::kAccepted);
  board_->ReleaseJob(alone->job_id(), alone->attempt(), "late", true);  // done: ignored
  EXPECT_FALSE(Lease({a->job_id()}));                                   // done, not pending
  EXPECT_FALSE(Lease({999999}));                                        // no such job
  // the rest are still there for an unfiltered lease, each once: with a and
  // b, the whole (one-generation) population
  std::set<uint64_t> seen = {a->job_id(), b->job_id()};
  while (std::optional<wire::Job> job = Lease()) EXPECT_TRUE(seen.insert(job->job_id()).second);
  EXPECT_EQ(seen.size(), static_cast<size_t>(sweep_.config.ga.population));
}

}  // namespace
}  // namespace ercs
