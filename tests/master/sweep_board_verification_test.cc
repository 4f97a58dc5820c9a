// SweepBoard's verification over a real ledger, with workers played by the
// test: a champion is verified on another worker before the sweep ends, a
// worker outvoted by two others is quarantined and its results replaced,
// and one worker alone leaves checks unverified and still finishes.
#include "master/sweep_board.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "common/eval_limit.h"
#include "common/fitness.h"
#include "db/ledger.h"

namespace ercs {
namespace {

std::string SweepText(double fraction) {
  return R"(name = "verify"
seed = 3
morphologies = ["snake-0"]
tasks = ["rotation"]
replicates = 1

[ga]
population = 4
generations = 2
elitism = 1

[verification]
fraction = )" + std::to_string(fraction) + "\n";
}

class SweepBoardVerificationTest : public ::testing::Test {
 protected:
  void Open(double fraction) { OpenText(SweepText(fraction)); }
  void OpenText(const std::string& text) {
    std::string pattern = (std::filesystem::temp_directory_path() / "ercs-verify-test-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    auto sweep = ResolveSweep(text, "verify.toml", [](const std::string& path) -> StatusOr<std::string> {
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
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }

  // The one true result of a job: a function of its genes, inside what the
  // rotation task can score.
  static JobResult Truth(const Job& job) {
    JobResult r;
    r.job_id = job.id;
    r.attempt = job.attempt;
    double sum = 0;
    for (double g : job.genes) sum += g * g;
    r.fitness = 80 / (1 + sum);
    r.valid = true;
    r.energy = sum;
    r.steps = static_cast<uint64_t>(ExpectedSteps(static_cast<Task>(job.task), job.simulation));
    return r;
  }

  // `worker` takes one job and answers it (one ulp off if `liar`); false if
  // it was offered nothing.
  bool Work(const std::string& worker, bool liar = false) {
    auto job = board_->LeaseJob(worker, 100, {});
    EXPECT_TRUE(job.ok()) << job.status().message();
    if (!job.ok() || !job->has_value()) return false;
    JobResult r = Truth(**job);
    if (liar) r.fitness = std::nextafter(r.fitness, std::numeric_limits<double>::infinity());
    leased_by_[(*job)->id].push_back(worker);
    auto d = board_->CommitResult(r, worker);
    EXPECT_TRUE(d.ok()) << d.status().message();
    EXPECT_EQ(*d, ResultDisposition::kAccepted) << board_->LastRejection();
    return true;
  }

  std::filesystem::path dir_;
  ResolvedSweep sweep_;
  std::unique_ptr<Ledger> ledger_;
  std::unique_ptr<SweepBoard> board_;
  std::map<uint64_t, std::vector<std::string>> leased_by_;
};

TEST_F(SweepBoardVerificationTest, ChampionIsVerifiedOnAnotherWorkerBeforeTheSweepFinishes) {
  Open(0);
  while (Work("w:1")) {
  }
  // every job is done, but the champion waits for a second worker
  EXPECT_FALSE(board_->Finished());
  ASSERT_TRUE(Work("w:2"));
  EXPECT_FALSE(Work("w:2"));
  EXPECT_TRUE(board_->Finished());
  auto v = ledger_->Verifications(board_->sweep_id());
  ASSERT_TRUE(v.ok());
  ASSERT_EQ(v->size(), 1u);
  EXPECT_EQ((*v)[0].purpose, "champion");
  EXPECT_EQ((*v)[0].outcome, "match");
  EXPECT_EQ((*v)[0].first_worker, "w:1");
  EXPECT_EQ((*v)[0].workers, "w:2");
  EXPECT_TRUE(ledger_->Sweeps()->front().finished);
}

TEST_F(SweepBoardVerificationTest, WorkerOutvotedByTwoOthersIsQuarantinedAndItsResultsReplaced) {
  Open(1);  // every job verified
  // the liar runs all of generation 0 first
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(Work("w:1", /*liar=*/true));
  // two honest workers do the rest; the first check each of them runs
  // disagrees with the liar, the second worker's agreement decides
  for (int round = 0; round < 200 && !board_->Finished(); ++round) {
    const bool a = Work("w:2");
    const bool b = Work("w:3");
    if (!a && !b) break;
  }
  ASSERT_TRUE(board_->Finished());
  EXPECT_EQ(board_->TakeQuarantinedWorkers(), std::vector<std::string>{"w:1"});
  EXPECT_TRUE(board_->TakeQuarantinedWorkers().empty());  // once
  EXPECT_EQ(*ledger_->QuarantinedWorkers(board_->sweep_id()), std::vector<std::string>{"w:1"});
  // every stored result is the true one, from an honest worker
  auto jobs = ledger_->Jobs(board_->sweep_id());
  ASSERT_TRUE(jobs.ok());
  for (const JobRecord& j : *jobs) {
    auto ev = ledger_->Evaluation(j.id);
    ASSERT_TRUE(ev.ok() && ev->has_value());
    Job job;
    job.genes = j.genes;
    job.task = static_cast<uint32_t>(Task::kRotation);
    job.simulation = sweep_.config.simulation;
    EXPECT_EQ((*ev)->fitness, Truth(job).fitness) << "job " << j.id;
    EXPECT_NE((*ev)->worker, "w:1");
  }
  auto st = ledger_->Stats(board_->sweep_id());
  EXPECT_GE(st->verification_mismatches, 1);
  EXPECT_EQ(st->results_corrected, 4);
  EXPECT_EQ(st->workers_quarantined, 1);
  // a quarantined worker gets nothing and its answers are refused
  EXPECT_FALSE(board_->LeaseJob("w:1", 100, {})->has_value());
  EXPECT_EQ(*board_->AdmitWorker("w:1", ""),
            "worker w:1 is quarantined for this sweep: a result it sent was not reproduced by other workers "
            "(ercs-query stats, verifications)");
}

TEST_F(SweepBoardVerificationTest, OneWorkerAloneLeavesChecksUnverifiedAndFinishes) {
  Open(0.5);
  while (Work("w:1")) {
  }
  EXPECT_FALSE(board_->Finished());
  // nobody may run them: after the grace they are recorded as unverified
  ASSERT_TRUE(board_->WorkersPresent({"w:1"}, 10).ok());
  EXPECT_FALSE(board_->Finished());
  ASSERT_TRUE(board_->WorkersPresent({"w:1"}, 11).ok());
  EXPECT_FALSE(board_->Finished());  // within the grace
  ASSERT_TRUE(board_->WorkersPresent({"w:1"}, 12.5).ok());
  // then the champion, checked once its experiment's other checks are done
  for (double t = 13; t < 30 && !board_->Finished(); t += 1) ASSERT_TRUE(board_->WorkersPresent({"w:1"}, t).ok());
  EXPECT_TRUE(board_->Finished());
  auto v = ledger_->Verifications(board_->sweep_id());
  ASSERT_TRUE(v.ok());
  ASSERT_FALSE(v->empty());
  for (const VerificationRecord& r : *v) EXPECT_EQ(r.outcome, "unverified");
  EXPECT_EQ(v->back().purpose, "champion");
  EXPECT_EQ(ledger_->Stats(board_->sweep_id())->unverified, static_cast<int64_t>(v->size()));
}

TEST_F(SweepBoardVerificationTest, ResumedBoardRunsTheOpenChecksAgain) {
  Open(1);
  while (Work("w:1")) {
  }
  const std::string db = (dir_ / "sweep.db").string();
  board_.reset();
  ledger_.reset();
  auto ledger = Ledger::Open(db, OpenMode::kMaster);
  ASSERT_TRUE(ledger.ok());
  ledger_ = std::move(ledger).value();
  auto board = SweepBoard::Open(*ledger_, sweep_);
  ASSERT_TRUE(board.ok()) << board.status().message();
  board_ = std::move(board).value();
  EXPECT_FALSE(board_->Finished());
  int checks = 0;
  while (Work("w:2")) ++checks;
  EXPECT_TRUE(board_->Finished());
  EXPECT_EQ(checks, static_cast<int>(ledger_->Jobs(board_->sweep_id())->size()));
  EXPECT_EQ(ledger_->Stats(board_->sweep_id())->verified, checks);
}

}  // namespace
}  // namespace ercs

namespace ercs {
namespace {

TEST_F(SweepBoardVerificationTest, CorrectedScenarioResultsRefreshTheStoredRobustFitness) {
  OpenText(SweepText(1) + "\n[robustness]\nscenarios = 2\n\n[perturbation]\nfriction = 0.2\n");
  // the liar runs all of generation 0 (4 individuals x 2 scenarios), whose
  // aggregates are stored before anyone can check it
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(Work("w:1", /*liar=*/true));
  for (int round = 0; round < 400 && !board_->Finished(); ++round) {
    const bool a = Work("w:2");
    const bool b = Work("w:3");
    if (!a && !b) break;
  }
  ASSERT_TRUE(board_->Finished());
  EXPECT_EQ(board_->TakeQuarantinedWorkers(), std::vector<std::string>{"w:1"});
  EXPECT_GE(ledger_->Stats(board_->sweep_id())->results_corrected, 8);
  // every individual's stored aggregate is the mean of its true results (the
  // truth depends on the genes only, so the mean is the truth itself)
  int robust = 0;
  Status s = ledger_->ForEachEvaluatedIndividual(board_->sweep_id(), [&](const EvaluatedIndividualRecord& r) {
    Job job;
    job.genes = r.genes;
    job.task = static_cast<uint32_t>(Task::kRotation);
    job.simulation = sweep_.config.simulation;
    EXPECT_TRUE(r.robust);
    EXPECT_EQ(r.fitness, Truth(job).fitness) << "generation " << r.generation << " individual " << r.index;
    ++robust;
    return OkStatus();
  });
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(robust, 8);  // 2 generations x 4
}

}  // namespace
}  // namespace ercs

namespace ercs {
namespace {

// What the export holds: one row per individual.
using ExportRow = std::tuple<int, int, int, std::vector<double>, double, bool>;

std::string LongSweepText(double fraction, const std::string& optimizers = "") {
  return R"(name = "verify"
seed = 5
)" + optimizers + R"(
morphologies = ["snake-0"]
tasks = ["rotation"]
replicates = 2

[ga]
population = 6
generations = 5
)" + (optimizers.find("cmaes") == std::string::npos ? "elitism = 2\n" : "\n[cmaes]\nlambda = 4\n") + R"(
[verification]
fraction = )" + std::to_string(fraction) + "\n";
}

class SweepBoardRebreedTest : public SweepBoardVerificationTest {
 protected:
  std::vector<ExportRow> Export() {
    std::vector<ExportRow> rows;
    Status s = ledger_->ForEachEvaluatedIndividual(board_->sweep_id(), [&](const EvaluatedIndividualRecord& r) {
      rows.emplace_back(r.experiment, r.generation, r.index, r.genes, r.fitness, r.valid);
      return OkStatus();
    });
    EXPECT_TRUE(s.ok()) << s.message();
    return rows;
  }
  // `worker` takes one job and answers it with half the true fitness.
  bool Lie(const std::string& worker) {
    auto job = board_->LeaseJob(worker, 100, {});
    EXPECT_TRUE(job.ok());
    if (!job.ok() || !job->has_value()) return false;
    JobResult r = Truth(**job);
    r.fitness *= 0.5;
    auto d = board_->CommitResult(r, worker);
    EXPECT_TRUE(d.ok());
    return true;
  }
  // The worker of each job's stored result, by job id.
  std::map<int64_t, std::string> StoredWorkers() {
    std::map<int64_t, std::string> out;
    const std::vector<JobRecord> jobs = *ledger_->Jobs(board_->sweep_id());
    for (const JobRecord& j : jobs) {
      auto ev = ledger_->Evaluation(j.id);
      if (!ev.ok() || !ev->has_value()) {
        ADD_FAILURE() << "job " << j.id << " has no stored result";
        continue;
      }
      out[j.id] = (*ev)->worker;
    }
    return out;
  }
  void Reopen(const std::string& text) {
    board_.reset();
    ledger_.reset();
    std::filesystem::remove_all(dir_);
    dir_.clear();
    OpenText(text);
  }
};

// A liar that scores half the truth runs generations 0-2 alone; when two
// honest workers join, it is outvoted, quarantined, its results corrected
// and every generation bred from them bred again: the export equals the
// run without it.
class SweepBoardRebreedOptimizerTest : public SweepBoardRebreedTest,
                                       public ::testing::WithParamInterface<const char*> {};

TEST_P(SweepBoardRebreedOptimizerTest, GenerationsBredFromAQuarantinedWorkersResultsAreBredAgainToTheCleanExport) {
  const std::string optimizers = std::string("optimizers = [\"") + GetParam() + "\"]";
  OpenText(LongSweepText(0.02, optimizers));
  for (int round = 0; round < 2000 && !board_->Finished(); ++round) {
    if (!Work("w:2") && !Work("w:3")) break;
  }
  ASSERT_TRUE(board_->Finished());
  const std::vector<ExportRow> clean = Export();
  ASSERT_GE(clean.size(), 2u * 5 * 6);

  Reopen(LongSweepText(0.02, optimizers));
  // the liar alone breeds generations of each experiment from its lies
  for (int i = 0; i < 30; ++i) ASSERT_TRUE(Lie("w:1"));
  ASSERT_GE(ledger_->Experiments(board_->sweep_id())->front().generation, 2);
  for (int round = 0; round < 4000 && !board_->Finished(); ++round) {
    const bool a = Work("w:2");
    const bool b = Work("w:3");
    if (!a && !b) break;
  }
  ASSERT_TRUE(board_->Finished());
  EXPECT_EQ(board_->TakeQuarantinedWorkers(), std::vector<std::string>{"w:1"});
  auto st = ledger_->Stats(board_->sweep_id());
  EXPECT_GE(st->rebreeds, 1);
  EXPECT_GE(st->rebred_generations, 2);
  EXPECT_EQ(ledger_->Stats(board_->sweep_id())->pending, 0);
  EXPECT_EQ(Export(), clean);
  for (const auto& [id, worker] : StoredWorkers()) EXPECT_NE(worker, "w:1") << "job " << id;
}

// Plain peers may all be one operator's connections (a forger changing its
// pid). Two of them telling the same lie never outvote the master's own
// worker: while it is present they do not check each other, and where its
// result and theirs differ, its result stands and they are quarantined.
TEST_F(SweepBoardRebreedTest, ColludingPlainPeersNeverOutvoteTheMastersOwnWorker) {
  OpenText(LongSweepText(0.02));
  board_->OwnWorker("own:1");
  ASSERT_TRUE(board_->WorkersPresent({"own:1", "r:1", "r:2"}, 0).ok());
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(Work("r:1", /*liar=*/true));
  for (int round = 0; round < 4000 && !board_->Finished(); ++round) {
    // (a quarantined worker is barred by the broker: it is offered nothing more)
    const std::vector<std::string> q = *ledger_->QuarantinedWorkers(board_->sweep_id());
    if (std::find(q.begin(), q.end(), "r:2") == q.end()) Work("r:2", /*liar=*/true);
    Work("own:1");
    // checks of own:1's results that nobody else may run end unverified
    ASSERT_TRUE(board_->WorkersPresent({"own:1", "r:1", "r:2"}, round).ok());
  }
  ASSERT_TRUE(board_->Finished());
  std::vector<std::string> quarantined = *ledger_->QuarantinedWorkers(board_->sweep_id());
  std::sort(quarantined.begin(), quarantined.end());
  EXPECT_EQ(quarantined, (std::vector<std::string>{"r:1", "r:2"}));
  for (const auto& [id, worker] : StoredWorkers()) EXPECT_EQ(worker, "own:1") << "job " << id;
  // no check of a plain peer's result was decided by another plain peer
  const std::vector<VerificationRecord> verifications = *ledger_->Verifications(board_->sweep_id());
  for (const VerificationRecord& v : verifications) {
    if (v.first_worker != "own:1") {
      EXPECT_NE(v.workers.find("own:1"), std::string::npos) << "job " << v.job_id;
    }
  }
}

// With the master's own workers expected (--local-workers), plain peers check
// nothing even before those workers join (a slow start under a sanitizer let
// two forger identities confirm each other's lies), and no check is given up
// as unverified while none of them is present.
TEST_F(SweepBoardRebreedTest, WithOwnWorkersExpectedPlainPeersCheckNothingEvenBeforeTheyJoin) {
  OpenText(LongSweepText(0.02));
  board_->ExpectOwnWorkers(true);
  for (int t = 0; t < 20; ++t) {
    ASSERT_TRUE(board_->WorkersPresent({"r:1", "r:2"}, t).ok());
    Work("r:1", /*liar=*/true);
    Work("r:2", /*liar=*/true);
  }
  // nothing concluded while the own worker was away: no match of two plain peers, nothing unverified
  EXPECT_TRUE(ledger_->Verifications(board_->sweep_id())->empty());
  board_->OwnWorker("own:1");
  for (int round = 0; round < 4000 && !board_->Finished(); ++round) {
    Work("own:1");
    ASSERT_TRUE(board_->WorkersPresent({"own:1", "r:1", "r:2"}, 20 + round).ok());
  }
  ASSERT_TRUE(board_->Finished());
  std::vector<std::string> quarantined = *ledger_->QuarantinedWorkers(board_->sweep_id());
  std::sort(quarantined.begin(), quarantined.end());
  EXPECT_EQ(quarantined, (std::vector<std::string>{"r:1", "r:2"}));
  for (const auto& [id, worker] : StoredWorkers()) EXPECT_EQ(worker, "own:1") << "job " << id;
}

// Two connections holding one CURVE key are one voice: while a worker of
// another key may run a check, the key's other connection does not, and
// their agreement never outvotes another voice. Here KEY-A (two
// connections, the same lie) against KEY-B: no two voices agree, so its
// checks end unresolved, never as a match of KEY-A with itself, and KEY-B
// always ran them before KEY-A's second connection.
TEST_F(SweepBoardRebreedTest, ConnectionsOfOneCurveKeySpeakWithOneVoice) {
  OpenText(SweepText(1));
  board_->KeyedWorker("k:1", "KEY-A");
  board_->KeyedWorker("k:2", "KEY-A");
  board_->KeyedWorker("k:3", "KEY-B");
  for (int t = 0; t < 400 && !board_->Finished(); ++t) {
    ASSERT_TRUE(board_->WorkersPresent({"k:1", "k:2", "k:3"}, t).ok());
    Work("k:1", /*liar=*/true);
    Work("k:2", /*liar=*/true);
    Work("k:3");
  }
  ASSERT_TRUE(board_->Finished());
  int of_key_a = 0, unresolved = 0;
  const std::vector<VerificationRecord> verifications = *ledger_->Verifications(board_->sweep_id());
  for (const VerificationRecord& v : verifications) {
    if (v.first_worker == "k:3") continue;
    ++of_key_a;
    unresolved += v.outcome == "unresolved";
    EXPECT_NE(v.outcome, "match") << "job " << v.job_id << ": " << v.workers;
    const std::string other = v.first_worker == "k:1" ? "k:2" : "k:1";
    const size_t at_other = v.workers.find(other), at_b = v.workers.find("k:3");
    EXPECT_NE(at_b, std::string::npos) << "job " << v.job_id << ": " << v.workers;
    if (at_other != std::string::npos) {
      EXPECT_LT(at_b, at_other) << "job " << v.job_id << ": " << v.workers;
    }
  }
  EXPECT_GE(of_key_a, 1);
  EXPECT_GE(unresolved, 1);
}

// A cluster whose workers share one key (docs/cluster.md, the simplest
// set-up) is verified: with no other voice present, the key's connections
// check each other, and nothing is left unverified.
TEST_F(SweepBoardRebreedTest, ConnectionsOfOneKeyCheckEachOtherWhenNoOtherVoiceIsPresent) {
  OpenText(SweepText(1));
  board_->KeyedWorker("k:1", "KEY-A");
  board_->KeyedWorker("k:2", "KEY-A");
  for (int t = 0; t < 400 && !board_->Finished(); ++t) {
    ASSERT_TRUE(board_->WorkersPresent({"k:1", "k:2"}, t).ok());
    Work("k:1");
    Work("k:2");
  }
  ASSERT_TRUE(board_->Finished());
  auto st = ledger_->Stats(board_->sweep_id());
  ASSERT_TRUE(st.ok());
  EXPECT_GE(st->verified, 1);
  EXPECT_EQ(st->unverified, 0);
  EXPECT_EQ(st->verification_mismatches, 0);
}

// Within one key the majority of its connections decides: a faulty node
// (one connection, wrong by one ulp) among three of one key is outvoted,
// quarantined and its results replaced.
TEST_F(SweepBoardRebreedTest, AFaultyConnectionOfOneKeyIsOutvotedByTheKeysOthers) {
  OpenText(SweepText(1));
  for (const char* w : {"k:1", "k:2", "k:3"}) board_->KeyedWorker(w, "KEY-A");
  std::vector<std::string> quarantined;
  for (int t = 0; t < 400 && !board_->Finished(); ++t) {
    // a quarantined worker is barred (the broker's part): it gets no more work
    for (const std::string& w : board_->TakeQuarantinedWorkers()) quarantined.push_back(w);
    const bool faulty_in = quarantined.empty();
    ASSERT_TRUE(board_->WorkersPresent(faulty_in ? std::vector<std::string>{"k:1", "k:2", "k:3"}
                                                 : std::vector<std::string>{"k:2", "k:3"},
                                       t)
                    .ok());
    if (faulty_in) Work("k:1", /*liar=*/true);
    Work("k:2");
    Work("k:3");
  }
  ASSERT_TRUE(board_->Finished());
  for (const std::string& w : board_->TakeQuarantinedWorkers()) quarantined.push_back(w);
  EXPECT_EQ(quarantined, std::vector<std::string>{"k:1"});
  for (const auto& [id, worker] : StoredWorkers()) EXPECT_NE(worker, "k:1") << "job " << id;
}

// the GA (stateless) and CMA-ES (its state replayed up to the rewind)
INSTANTIATE_TEST_SUITE_P(Optimizers, SweepBoardRebreedOptimizerTest, ::testing::Values("ga", "cmaes"));

// A new worker's first results are all verified (newcomer_results), then
// only the sampled share.
TEST_F(SweepBoardRebreedTest, ANewWorkersFirstResultsAreAllVerified) {
  OpenText(LongSweepText(0.02) + "newcomer_results = 5\n");
  for (int i = 0; i < 12; ++i) ASSERT_TRUE(Work("w:1"));
  for (int round = 0; round < 4000 && !board_->Finished(); ++round) {
    if (!Work("w:2")) break;
  }
  std::vector<int64_t> first;  // w:1's first five results (jobs are leased in id order)
  for (const auto& [id, workers] : leased_by_) {
    if (workers.front() == "w:1" && first.size() < 5) first.push_back(static_cast<int64_t>(id));
  }
  ASSERT_EQ(first.size(), 5u);
  std::set<int64_t> checked;
  int newcomer = 0;
  const std::vector<VerificationRecord> verifications = *ledger_->Verifications(board_->sweep_id());
  for (const VerificationRecord& v : verifications) {
    if (v.first_worker == "w:1") checked.insert(v.job_id);
    if (v.first_worker == "w:1" && v.purpose == "newcomer") ++newcomer;
  }
  for (int64_t id : first) EXPECT_EQ(checked.count(id), 1u) << "job " << id;
  EXPECT_LE(newcomer, 5);  // a result also sampled is checked once, as a sample
}

// With a second worker present, breeding waits until the generation's best
// has been reproduced by another worker.
TEST_F(SweepBoardRebreedTest, AGenerationWaitsForItsBestToBeVerifiedBeforeItIsBredFrom) {
  OpenText(LongSweepText(0.02) + "newcomer_results = 0\n");
  ASSERT_TRUE(board_->WorkersPresent({"w:1", "w:2"}, 0).ok());
  // w:1 runs all of generation 0 of both experiments
  for (int i = 0; i < 12; ++i) ASSERT_TRUE(Work("w:1"));
  EXPECT_EQ(ledger_->Experiments(board_->sweep_id())->front().generation, 0);  // not bred yet
  // what w:1 is offered next is none of its own: w:2 verifies the bests
  auto job = board_->LeaseJob("w:1", 100, {});
  ASSERT_TRUE(job.ok());
  EXPECT_FALSE(job->has_value());
  ASSERT_TRUE(Work("w:2"));
  ASSERT_TRUE(Work("w:2"));
  EXPECT_EQ(ledger_->Experiments(board_->sweep_id())->front().generation, 1);
  int best = 0;
  const std::vector<VerificationRecord> verifications = *ledger_->Verifications(board_->sweep_id());
  for (const VerificationRecord& v : verifications) {
    if (v.purpose == "best") {
      ++best;
      EXPECT_EQ(v.outcome, "match");
    }
  }
  EXPECT_EQ(best, 2);
}

}  // namespace
}  // namespace ercs

