#include "common/os/subprocess.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <thread>

#include "common/os/file.h"

namespace ercs {
namespace {

namespace fs = std::filesystem;

// Options for `argv`, the rest at their defaults (designated initializers
// would leave GCC's -Wmissing-field-initializers unhappy).
SubprocessOptions Argv(std::vector<std::string> argv) {
  SubprocessOptions options;
  options.argv = std::move(argv);
  return options;
}

class SubprocessTest : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ercs-subprocess-" + std::to_string(getpid()) + "-" +
                                        testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Runs `script` with /bin/sh to the end; its output in log().
  ExitStatus Sh(const std::string& script, SubprocessOptions options = {}) {
    options.argv = {"/bin/sh", "-c", script};
    if (options.log.empty()) options.log = log();
    StatusOr<Subprocess> child = Subprocess::Start(options);
    EXPECT_TRUE(child.ok()) << child.status().ToString();
    return child.ok() ? child->Wait() : ExitStatus{};
  }
  std::string log() const { return (dir_ / "out.log").string(); }
  std::string Log() const {
    StatusOr<std::string> text = ReadFile(log());
    return text.ok() ? *text : "(" + text.status().ToString() + ")";
  }

  fs::path dir_;
};

TEST_F(SubprocessTest, ExitCodeComesBack) {
  const ExitStatus status = Sh("exit 3");
  EXPECT_EQ(status.kind, ExitStatus::Kind::kExited);
  EXPECT_EQ(status.value, 3);
  EXPECT_EQ(status.ShellCode(), 3);
  EXPECT_FALSE(status.Success());
  EXPECT_EQ(status.ToString(), "exited with code 3");
  EXPECT_TRUE(Sh("true").Success());
}

TEST_F(SubprocessTest, KilledChildReportsTheSignal) {
  const ExitStatus status = Sh("kill -9 $$");
  EXPECT_EQ(status.kind, ExitStatus::Kind::kSignaled);
  EXPECT_EQ(status.value, SIGKILL);
  EXPECT_EQ(status.ShellCode(), 137);
  EXPECT_EQ(status.ToString(), "killed by signal 9 (Killed)");
}

TEST_F(SubprocessTest, MissingProgramIsAnIOErrorFromStartNotAnExit127) {
  StatusOr<Subprocess> child = Subprocess::Start(Argv({(dir_ / "no-such-program").string()}));
  ASSERT_FALSE(child.ok());
  EXPECT_TRUE(child.status().IsIOError());
  EXPECT_EQ(child.status().message(), "No such file or directory");
}

TEST_F(SubprocessTest, SearchPathFindsAProgramByNameAndOnlyWithSearchPath) {
  SubprocessOptions options = Argv({"sh", "-c", "exit 4"});
  options.search_path = true;
  StatusOr<Subprocess> found = Subprocess::Start(options);
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  EXPECT_EQ(found->Wait().ShellCode(), 4);

  options.argv = {"ercs-no-such-program-anywhere"};
  StatusOr<Subprocess> missing = Subprocess::Start(options);
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(missing.status().IsIOError());
  EXPECT_EQ(missing.status().message(), "No such file or directory");

  // without search_path, a bare name is relative to the working directory
  SubprocessOptions bare_name = Argv({"sh", "-c", "exit 0"});
  bare_name.cwd = dir_.string();
  StatusOr<Subprocess> bare = Subprocess::Start(bare_name);
  ASSERT_FALSE(bare.ok());
  EXPECT_EQ(bare.status().message(), "No such file or directory");
}

TEST_F(SubprocessTest, FileWithoutExecuteBitIsPermissionDenied) {
  const fs::path script = dir_ / "not-executable";
  ASSERT_EQ(std::system(("printf '#!/bin/sh\\n' > " + script.string()).c_str()), 0);
  chmod(script.c_str(), 0644);
  StatusOr<Subprocess> child = Subprocess::Start(Argv({script.string()}));
  ASSERT_FALSE(child.ok());
  EXPECT_TRUE(child.status().IsIOError());
  EXPECT_EQ(child.status().message(), "Permission denied");
}

TEST_F(SubprocessTest, EmptyArgvIsInvalidArgument) {
  StatusOr<Subprocess> child = Subprocess::Start({});
  ASSERT_FALSE(child.ok());
  EXPECT_TRUE(child.status().IsInvalidArgument());
}

TEST_F(SubprocessTest, LogTakesStdoutAndStderrTruncatedUnlessAppending) {
  ASSERT_TRUE(Sh("echo out; echo err >&2").Success());
  EXPECT_EQ(Log(), "out\nerr\n");
  ASSERT_TRUE(Sh("echo again").Success());
  EXPECT_EQ(Log(), "again\n");
  SubprocessOptions append;
  append.append_log = true;
  ASSERT_TRUE(Sh("echo more", append).Success());
  EXPECT_EQ(Log(), "again\nmore\n");
}

TEST_F(SubprocessTest, LogThatCannotBeOpenedIsAnIOErrorNamingIt) {
  const std::string bad = (dir_ / "missing-dir" / "x.log").string();
  SubprocessOptions options = Argv({"/bin/true"});
  options.log = bad;
  StatusOr<Subprocess> child = Subprocess::Start(options);
  ASSERT_FALSE(child.ok());
  EXPECT_TRUE(child.status().IsIOError());
  EXPECT_EQ(child.status().message(), "open " + bad + ": No such file or directory");
}

TEST_F(SubprocessTest, RunsInTheGivenDirectoryOrSaysWhyNot) {
  SubprocessOptions in_dir;
  in_dir.cwd = dir_.string();
  ASSERT_TRUE(Sh("pwd", in_dir).Success());
  EXPECT_EQ(Log(), fs::canonical(dir_).string() + "\n");

  const std::string bad = (dir_ / "missing-dir").string();
  SubprocessOptions missing = Argv({"/bin/true"});
  missing.cwd = bad;
  StatusOr<Subprocess> child = Subprocess::Start(missing);
  ASSERT_FALSE(child.ok());
  EXPECT_EQ(child.status().message(), "chdir " + bad + ": No such file or directory");
}

TEST_F(SubprocessTest, EnvironmentAdditionsReachTheChildAndReplaceSameNames) {
  ASSERT_EQ(setenv("ERCS_SUBPROCESS_TEST_KEPT", "kept", 1), 0);
  ASSERT_EQ(setenv("ERCS_SUBPROCESS_TEST_REPLACED", "old", 1), 0);
  SubprocessOptions options;
  options.env = {{"ERCS_SUBPROCESS_TEST_REPLACED", "new"}, {"ERCS_SUBPROCESS_TEST_ADDED", "a=b"}};
  ASSERT_TRUE(Sh("echo $ERCS_SUBPROCESS_TEST_KEPT $ERCS_SUBPROCESS_TEST_REPLACED $ERCS_SUBPROCESS_TEST_ADDED; "
                 "env | grep -c ERCS_SUBPROCESS_TEST_REPLACED",
                 options)
                  .Success());
  EXPECT_EQ(Log(), "kept new a=b\n1\n");
  unsetenv("ERCS_SUBPROCESS_TEST_KEPT");
  unsetenv("ERCS_SUBPROCESS_TEST_REPLACED");
}

TEST_F(SubprocessTest, NullStdinGivesEndOfFile) {
  SubprocessOptions options;
  options.null_stdin = true;
  ASSERT_TRUE(Sh("cat; echo done", options).Success());
  EXPECT_EQ(Log(), "done\n");
}

TEST_F(SubprocessTest, PollIsEmptyWhileRunningAndKillEndsIt) {
  StatusOr<Subprocess> child = Subprocess::Start(Argv({"/bin/sleep", "30"}));
  ASSERT_TRUE(child.ok()) << child.status().ToString();
  EXPECT_TRUE(child->running());
  EXPECT_FALSE(child->Poll().has_value());
  ASSERT_TRUE(child->Kill(SIGTERM));
  const ExitStatus status = child->Wait();
  EXPECT_EQ(status.kind, ExitStatus::Kind::kSignaled);
  EXPECT_EQ(status.value, SIGTERM);
  EXPECT_FALSE(child->running());
  EXPECT_EQ(child->pid(), -1);
  EXPECT_FALSE(child->Kill(SIGTERM));  // nothing left to signal
}

TEST_F(SubprocessTest, PollReapsAChildThatEnded) {
  StatusOr<Subprocess> child = Subprocess::Start(Argv({"/bin/sh", "-c", "exit 5"}));
  ASSERT_TRUE(child.ok());
  std::optional<ExitStatus> status;
  for (int i = 0; i < 500 && !status; ++i) {
    status = child->Poll();
    if (!status) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(status->ShellCode(), 5);
  EXPECT_FALSE(child->running());
}

TEST_F(SubprocessTest, DestructorKillsAndReapsARunningChild) {
  pid_t pid = -1;
  {
    StatusOr<Subprocess> child = Subprocess::Start(Argv({"/bin/sleep", "30"}));
    ASSERT_TRUE(child.ok());
    pid = child->pid();
    ASSERT_GT(pid, 0);
  }
  // reaped, not a zombie: the pid no longer exists
  EXPECT_NE(kill(pid, 0), 0);
  EXPECT_EQ(errno, ESRCH);
}

TEST_F(SubprocessTest, ReleaseLeavesTheChildToTheCaller) {
  pid_t pid = -1;
  {
    StatusOr<Subprocess> child = Subprocess::Start(Argv({"/bin/sh", "-c", "exit 6"}));
    ASSERT_TRUE(child.ok());
    pid = child->Release();
  }
  int wait_status = 0;
  ASSERT_EQ(waitpid(pid, &wait_status, 0), pid);
  EXPECT_TRUE(WIFEXITED(wait_status));
  EXPECT_EQ(WEXITSTATUS(wait_status), 6);
}

TEST_F(SubprocessTest, NewProcessGroupIsLedByTheChild) {
  SubprocessOptions options = Argv({"/bin/sleep", "30"});
  options.new_process_group = true;
  StatusOr<Subprocess> own = Subprocess::Start(options);
  StatusOr<Subprocess> shared = Subprocess::Start(Argv({"/bin/sleep", "30"}));
  ASSERT_TRUE(own.ok() && shared.ok());
  EXPECT_EQ(getpgid(own->pid()), own->pid());
  EXPECT_EQ(getpgid(shared->pid()), getpgrp());
}

TEST_F(SubprocessTest, DefaultSignalsUndoWhatTheParentIgnored) {
  struct sigaction ignore {}, old {};
  ignore.sa_handler = SIG_IGN;
  ASSERT_EQ(sigaction(SIGTERM, &ignore, &old), 0);
  SubprocessOptions options = Argv({"/bin/sleep", "30"});
  options.default_signals = true;
  StatusOr<Subprocess> child = Subprocess::Start(options);
  sigaction(SIGTERM, &old, nullptr);
  ASSERT_TRUE(child.ok());
  ASSERT_TRUE(child->Kill(SIGTERM));
  const ExitStatus status = child->Wait();  // an inherited SIG_IGN would leave it sleeping 30 s
  EXPECT_EQ(status.kind, ExitStatus::Kind::kSignaled);
  EXPECT_EQ(status.value, SIGTERM);
}

TEST_F(SubprocessTest, DieWithParentKillsTheChildWhenTheStartingThreadEnds) {
  std::optional<StatusOr<Subprocess>> child;
  SubprocessOptions options = Argv({"/bin/sleep", "30"});
  options.die_with_parent = true;
  std::thread([&] { child = Subprocess::Start(options); }).join();
  ASSERT_TRUE(child->ok()) << child->status().ToString();
  const ExitStatus status = (*child)->Wait();
  EXPECT_EQ(status.kind, ExitStatus::Kind::kSignaled);
  EXPECT_EQ(status.value, SIGKILL);
}

}  // namespace
}  // namespace ercs
