// LocalWorkerPool with stand-in worker binaries (small shell scripts), so the
// process handling is tested without Bullet or sockets.
#include "master/launcher.h"

#include <signal.h>
#include <sys/wait.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>

#include "common/clock.h"

namespace ercs {
namespace {

namespace fs = std::filesystem;

class LauncherTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ercs_launcher_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Script(const std::string& name, const std::string& body) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << "#!/bin/sh\n" << body << "\n";
    fs::permissions(p, fs::perms::owner_all);
    return p.string();
  }

  LocalWorkerPoolOptions Options(const std::string& binary, int count) {
    LocalWorkerPoolOptions o;
    o.count = count;
    o.endpoint = "tcp://127.0.0.1:1";
    o.worker_binary = binary;
    o.restart_backoff_s = 0.5;
    o.stop_timeout_s = 1;
    return o;
  }

  static bool Alive(pid_t pid) { return kill(pid, 0) == 0; }

  fs::path dir_;
};

TEST_F(LauncherTest, StartsWorkersWithServeConnectArguments) {
  const std::string out = (dir_ / "args").string();
  const std::string bin = Script("worker", "echo \"$@\" > " + out + ".$$\nexec sleep 30");
  SteadyClock clock;
  LocalWorkerPoolOptions o = Options(bin, 2);
  o.extra_args = {"--capacity", "3"};
  auto pool = LocalWorkerPool::Start(o, clock);
  ASSERT_TRUE(pool.ok()) << pool.status().message();
  EXPECT_EQ((*pool)->running(), 2);
  const std::vector<pid_t> pids = (*pool)->pids();
  ASSERT_EQ(pids.size(), 2u);
  // wait for the script to have written its arguments
  const fs::path args_file = out + "." + std::to_string(pids[0]);
  std::error_code ec;
  for (int i = 0; i < 200 && (fs::file_size(args_file, ec) == 0 || ec); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::ifstream in(args_file);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "serve --connect tcp://127.0.0.1:1 --capacity 3");
  (*pool)->Stop();
  EXPECT_EQ((*pool)->running(), 0);
  for (pid_t pid : pids) EXPECT_FALSE(Alive(pid));
}

TEST_F(LauncherTest, RestartsAWorkerThatDiesAfterTheBackoff) {
  ManualClock clock;
  auto pool = LocalWorkerPool::Start(Options(Script("worker", "exec sleep 30"), 2), clock);
  ASSERT_TRUE(pool.ok()) << pool.status().message();
  const pid_t victim = (*pool)->pids()[0];
  kill(victim, SIGKILL);
  // reaped on the next Poll, but not restarted before the backoff
  for (int i = 0; i < 200 && (*pool)->running() == 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    (*pool)->Poll();
  }
  EXPECT_EQ((*pool)->running(), 1);
  EXPECT_EQ((*pool)->restarts(), 0);
  clock.Advance(0.5);
  (*pool)->Poll();
  EXPECT_EQ((*pool)->running(), 2);
  EXPECT_EQ((*pool)->restarts(), 1);
  for (pid_t pid : (*pool)->pids()) EXPECT_NE(pid, victim);
}

TEST_F(LauncherTest, StopKillsWorkersThatIgnoreSigterm) {
  SteadyClock clock;
  const std::string bin = Script("stubborn", "trap '' TERM\n: > \"$0.trapped\"\nwhile true; do sleep 0.05; done");
  auto pool = LocalWorkerPool::Start(Options(bin, 1), clock);
  ASSERT_TRUE(pool.ok()) << pool.status().message();
  const pid_t pid = (*pool)->pids()[0];
  // the script says when its trap is set
  for (int i = 0; i < 1000 && !fs::exists(bin + ".trapped"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(fs::exists(bin + ".trapped")) << "the script never set its trap";
  const auto t0 = std::chrono::steady_clock::now();
  pool->reset();  // the destructor stops the pool
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(Alive(pid));
  EXPECT_GE(took, 0.9);  // waited out the SIGTERM grace first
}

TEST_F(LauncherTest, MissingBinaryIsAnError) {
  SteadyClock clock;
  auto pool = LocalWorkerPool::Start(Options((dir_ / "nope").string(), 1), clock);
  ASSERT_FALSE(pool.ok());
  EXPECT_EQ(pool.status().message(),
            "worker binary " + (dir_ / "nope").string() + " is not executable: No such file or directory");
}

TEST_F(LauncherTest, ExecFailureIsReportedByTheChild) {
  SteadyClock clock;
  // executable bit but no valid interpreter: access() passes, exec fails
  const fs::path p = dir_ / "broken";
  std::ofstream(p) << "#!/nonexistent/interpreter\n";
  fs::permissions(p, fs::perms::owner_all);
  auto pool = LocalWorkerPool::Start(Options(p.string(), 1), clock);
  ASSERT_FALSE(pool.ok());
  EXPECT_EQ(pool.status().message(), "cannot exec " + p.string() + ": No such file or directory");
}

TEST_F(LauncherTest, WorkersDieWithTheMasterEvenOnKill9) {
  // a child process plays the master: it starts a pool, reports the worker's
  // pid, then is SIGKILLed; PR_SET_PDEATHSIG must take the worker with it
  const std::string bin = Script("worker", "exec sleep 30");
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t master = fork();
  ASSERT_GE(master, 0);
  if (master == 0) {
    close(fds[0]);
    SteadyClock clock;
    auto pool = LocalWorkerPool::Start(Options(bin, 1), clock);
    pid_t worker = pool.ok() ? (*pool)->pids()[0] : -1;
    (void)!write(fds[1], &worker, sizeof(worker));
    for (;;) pause();
  }
  close(fds[1]);
  pid_t worker = -1;
  ASSERT_EQ(read(fds[0], &worker, sizeof(worker)), static_cast<ssize_t>(sizeof(worker)));
  close(fds[0]);
  ASSERT_GT(worker, 0);
  EXPECT_TRUE(Alive(worker));
  kill(master, SIGKILL);
  waitpid(master, nullptr, 0);
  // the worker is the dead master's child, reparented to init (or a subreaper)
  bool gone = false;
  for (int i = 0; i < 300 && !gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    gone = !Alive(worker) || waitpid(worker, nullptr, WNOHANG) == worker;
    if (!gone) {
      // a zombie still answers kill(0): check /proc for its state
      std::ifstream stat("/proc/" + std::to_string(worker) + "/stat");
      std::string pid_s, comm, state;
      stat >> pid_s >> comm >> state;
      gone = !stat || state == "Z";
    }
  }
  EXPECT_TRUE(gone);
}

}  // namespace
}  // namespace ercs
