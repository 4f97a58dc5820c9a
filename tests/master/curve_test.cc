// CURVE access control: key files (proto/curve_keys.h), the bind rules
// (master/master_access.h), the broker's ZAP handler (master/zap_handler.h)
// over real loopback sockets (allowed, unknown, plain and mis-keyed workers),
// and the real binaries' refusals (ercs-master, ercs-worker serve).
#include "proto/curve_keys.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <zmq.hpp>

#include "common/clock.h"
#include "common/log.h"
#include "master/broker.h"
#include "master/master_access.h"
#include "proto/endpoint.h"
#include "proto/wire_codec.h"
#include "tests/master/broker_test_util.h"
#include "tests/master/fake_board.h"

namespace ercs {
namespace {

namespace fs = std::filesystem;
using testing::FakeBoard;
using testing::PumpUntil;

// A fresh folder, removed with its contents.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "ercs-curve-test.XXXXXX").string();
    path_ = mkdtemp(pattern.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void WriteText(const std::string& path, const std::string& text, mode_t mode = 0644) {
  std::ofstream(path) << text;
  chmod(path.c_str(), mode);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

mode_t ModeOf(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 07777;
}

std::string BinDir() {
  const char* dir = std::getenv("ERCS_BIN_DIR");
  return dir ? dir : ".";
}
std::string SourceDir() {
  const char* dir = std::getenv("ERCS_SOURCE_DIR");
  return dir ? dir : ".";
}

// Runs a shell command; its exit status and combined output.
struct Ran {
  int status = -1;
  std::string output;
};
Ran RunShell(const std::string& command) {
  Ran ran;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return ran;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) ran.output.append(buf, n);
  const int raw = pclose(pipe);
  ran.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return ran;
}

// --- key files -------------------------------------------------------------------

TEST(CurveKeys, KeygenWritesSecretWithMode0600AndMatchingPublicKey) {
  TempDir dir;
  const mode_t old_umask = umask(0);  // the mode must not depend on the umask
  StatusOr<std::string> public_key = WriteKeyPairFiles(dir / "w1");
  umask(old_umask);
  ASSERT_TRUE(public_key.ok()) << public_key.status().message();
  EXPECT_EQ(ModeOf(dir / "w1.key"), 0600u);
  EXPECT_EQ(ModeOf(dir / "w1.pub"), 0644u);
  StatusOr<std::string> secret = ReadKeyFile(dir / "w1.key", true);
  StatusOr<std::string> pub = ReadKeyFile(dir / "w1.pub", false);
  ASSERT_TRUE(secret.ok()) << secret.status().message();
  ASSERT_TRUE(pub.ok()) << pub.status().message();
  EXPECT_EQ(*pub, *public_key);
  EXPECT_EQ(CurvePublicKey(*secret).value(), *pub);
  EXPECT_EQ(ReadText(dir / "w1.pub").find(*secret), std::string::npos);
}

TEST(CurveKeys, KeygenRefusesToOverwrite) {
  TempDir dir;
  WriteText(dir / "m.pub", "precious\n");
  StatusOr<std::string> again = WriteKeyPairFiles(dir / "m");
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.status().message(), "refusing to overwrite '" + (dir / "m.pub") + "'");
  EXPECT_FALSE(fs::exists(dir / "m.key"));
  EXPECT_EQ(ReadText(dir / "m.pub"), "precious\n");
}

TEST(CurveKeys, SecretKeyAccessibleByOthersIsRefused) {
  TempDir dir;
  ASSERT_TRUE(WriteKeyPairFiles(dir / "w").ok());
  chmod((dir / "w.key").c_str(), 0640);
  StatusOr<std::string> secret = ReadKeyFile(dir / "w.key", true);
  ASSERT_FALSE(secret.ok());
  EXPECT_EQ(secret.status().message(), "CURVE secret key file '" + (dir / "w.key") +
                                           "' is accessible by group or others (mode 0640); run chmod 600 on it");
}

TEST(CurveKeys, BadLineIsNamedByNumberWithoutItsContents) {
  TempDir dir;
  WriteText(dir / "x.pub", "# a comment\nthis-is-not-a-key-but-could-be-secret\n");
  StatusOr<std::string> key = ReadKeyFile(dir / "x.pub", false);
  ASSERT_FALSE(key.ok());
  EXPECT_EQ(key.status().message(),
            "CURVE public key file '" + (dir / "x.pub") + "' line 2 is not a 40-character Z85 key");
  StatusOr<std::string> missing = ReadKeyFile(dir / "none.key", true);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(),
            "cannot read CURVE secret key file '" + (dir / "none.key") + "': No such file or directory");
}

TEST(CurveKeys, AllowListIsAFileWithCommentsOrAFolderOfPubFiles) {
  TempDir dir;
  const CurveKeyPair a = GenerateCurveKeyPair().value();
  const CurveKeyPair b = GenerateCurveKeyPair().value();
  WriteText(dir / "allow", "# workers\n\n" + a.public_key + "   # node a\n  " + b.public_key + "\n# " +
                               b.public_key + " disabled\n");
  EXPECT_EQ(ReadAllowList(dir / "allow").value(), (std::vector<std::string>{a.public_key, b.public_key}));

  fs::create_directory(dir / "keys");
  WriteText(dir / "keys/a.pub", a.public_key + "\n");
  WriteText(dir / "keys/b.pub", "# b\n" + b.public_key + "\n");
  WriteText(dir / "keys/b.key", "ignored: not a .pub file\n", 0600);
  EXPECT_EQ(ReadAllowList(dir / "keys").value(), (std::vector<std::string>{a.public_key, b.public_key}));

  WriteText(dir / "empty", "# nobody\n");
  EXPECT_EQ(ReadAllowList(dir / "empty").status().message(),
            "CURVE allow-list '" + (dir / "empty") + "' lists no keys");
}

// --- bind rules ------------------------------------------------------------------

TEST(MasterAccess, ALocalhostBindIsTheLoopbackAddressForLibzmq) {
  EXPECT_EQ(BindableEndpoint("tcp://localhost:5555"), "tcp://127.0.0.1:5555");
  EXPECT_EQ(BindableEndpoint("tcp://127.0.0.1:*"), "tcp://127.0.0.1:*");
  EXPECT_EQ(BindableEndpoint("ipc:///tmp/x"), "ipc:///tmp/x");
  // and a broker really binds it
  testing::FakeBoard board;
  ManualClock clock;
  BrokerOptions options;
  options.bind = "tcp://localhost:*";
  Broker broker(options, board, clock);
  ASSERT_TRUE(broker.Bind().ok());
  EXPECT_EQ(broker.endpoint().rfind("tcp://127.0.0.1:", 0), 0u) << broker.endpoint();
}

TEST(MasterAccess, OnlyLoopbackIpcAndInprocAreLocalOnly) {
  for (const char* local : {"tcp://127.0.0.1:5555", "tcp://127.3.2.1:1", "tcp://localhost:5555",
                            "tcp://[::1]:5555", "ipc:///tmp/ercs.sock", "inproc://x"}) {
    EXPECT_TRUE(IsLocalOnlyEndpoint(local)) << local;
  }
  for (const char* remote : {"tcp://0.0.0.0:5555", "tcp://*:5555", "tcp://10.1.0.1:5555", "tcp://[::]:5555",
                             "tcp://eth0:5555", "tcp://128.0.0.1:5555", "tcp://example.org:5555",
                             "ws://127.0.0.1:5555", "tcp://127.0.0.1"}) {
    EXPECT_FALSE(IsLocalOnlyEndpoint(remote)) << remote;
    EXPECT_TRUE(BindNeedsCurve(remote)) << remote;
  }
  EXPECT_FALSE(BindNeedsCurve("tcp://127.0.0.1:5555"));
  EXPECT_FALSE(BindNeedsCurve("bogus://nowhere"));  // libzmq refuses it itself
}

TEST(MasterAccess, NonLoopbackBindWithoutCurveIsRefused) {
  StatusOr<MasterAccess> access = ResolveMasterAccess("tcp://0.0.0.0:5555", "", "");
  ASSERT_FALSE(access.ok());
  EXPECT_EQ(access.status().message(),
            "binding tcp://0.0.0.0:5555 needs --curve-secret-key and --curve-allow: only loopback binds may run "
            "without encryption");
  StatusOr<MasterAccess> loopback = ResolveMasterAccess("tcp://127.0.0.1:5555", "", "");
  ASSERT_TRUE(loopback.ok());
  EXPECT_FALSE(loopback->curve);
}

TEST(MasterAccess, CurveNeedsBothFlagsAndDerivesThePublicKey) {
  TempDir dir;
  const std::string master_public = WriteKeyPairFiles(dir / "master").value();
  const std::string worker_public = WriteKeyPairFiles(dir / "worker").value();
  EXPECT_EQ(ResolveMasterAccess("tcp://0.0.0.0:5555", dir / "master.key", "").status().message(),
            "--curve-secret-key needs --curve-allow (the worker public keys to admit)");
  EXPECT_EQ(ResolveMasterAccess("tcp://0.0.0.0:5555", "", dir / "worker.pub").status().message(),
            "--curve-allow needs --curve-secret-key (the master's secret key)");
  StatusOr<MasterAccess> access = ResolveMasterAccess("tcp://0.0.0.0:5555", dir / "master.key", dir / "worker.pub");
  ASSERT_TRUE(access.ok()) << access.status().message();
  EXPECT_TRUE(access->curve);
  EXPECT_EQ(access->public_key, master_public);
  EXPECT_EQ(access->allowed_keys, std::vector<std::string>{worker_public});
}

TEST(MasterAccess, BrokerRefusesAPlainNonLoopbackBind) {
  FakeBoard board;
  SteadyClock clock;
  BrokerOptions options;
  options.bind = "tcp://0.0.0.0:*";
  Broker broker(options, board, clock);
  Status s = broker.Bind();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), CurveRequiredMessage("tcp://0.0.0.0:*"));
}

// --- the broker with CURVE over loopback ------------------------------------------

// A DEALER playing a worker, with CURVE keys (or none: a plain client).
class Client {
 public:
  Client(zmq::context_t& context, const std::string& endpoint, const std::string& server_key,
         const CurveKeyPair* keys)
      : socket_(context, zmq::socket_type::dealer) {
    socket_.set(zmq::sockopt::linger, 0);
    if (keys) {
      socket_.set(zmq::sockopt::curve_serverkey, server_key);
      socket_.set(zmq::sockopt::curve_publickey, keys->public_key);
      socket_.set(zmq::sockopt::curve_secretkey, keys->secret_key);
    }
    socket_.connect(endpoint);
    wire::Envelope hello;
    hello.mutable_hello()->set_host("curvehost");
    hello.mutable_hello()->set_pid(77);
    hello.mutable_hello()->set_capacity(1);
    (void)socket_.send(zmq::buffer(EncodeEnvelope(hello)), zmq::send_flags::dontwait);
    (void)socket_.send(zmq::buffer(EncodeReady(1)), zmq::send_flags::dontwait);
  }
  void Drain() {
    for (;;) {
      zmq::message_t m;
      if (!socket_.recv(m, zmq::recv_flags::dontwait)) return;
      StatusOr<wire::Envelope> e = DecodeFrame(m.to_string_view());
      if (e.ok() && e->body_case() == wire::Envelope::kJob) ++jobs;
    }
  }
  int jobs = 0;

 private:
  zmq::socket_t socket_;
};

class CurveBrokerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // capture what the broker and its ZAP handler log (loggers are shared
    // by name)
    sink_ = std::make_shared<spdlog::sinks::ostream_sink_mt>(log_);
    for (const char* name : {"ercs.broker", "ercs.zap"}) {
      loggers_.push_back(Logger(name));
      loggers_.back()->sinks().push_back(sink_);
    }

    master_ = GenerateCurveKeyPair().value();
    allowed_ = GenerateCurveKeyPair().value();
    unknown_ = GenerateCurveKeyPair().value();
    for (uint64_t id = 1; id <= 3; ++id) {
      Job job;
      job.id = id;
      board_.Add(job);
    }
    BrokerOptions options;
    options.bind = "tcp://127.0.0.1:*";
    options.heartbeat_interval_s = 0.2;
    options.curve_secret_key = master_.secret_key;
    options.curve_allowed_keys = {allowed_.public_key};
    broker_ = std::make_unique<Broker>(options, board_, clock_);
    ASSERT_TRUE(broker_->Bind().ok());
  }
  void TearDown() override {
    broker_.reset();  // stops the ZAP thread before the sink goes
    for (const std::shared_ptr<spdlog::logger>& logger : loggers_) {
      auto& sinks = logger->sinks();
      sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
    }
    // no secret ever reaches the log
    EXPECT_EQ(log_.str().find(master_.secret_key), std::string::npos);
    EXPECT_EQ(log_.str().find(allowed_.secret_key), std::string::npos);
    EXPECT_EQ(log_.str().find(unknown_.secret_key), std::string::npos);
  }

  // Pumps the broker for `seconds`, draining the clients.
  void PumpFor(double seconds, std::vector<Client*> clients) {
    (void)PumpUntil(*broker_, [] { return false; }, [&] {
      for (Client* c : clients) c->Drain();
    }, seconds);
  }

  int Count(const std::string& needle) const {
    const std::string text = log_.str();
    int n = 0;
    for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
    return n;
  }

  std::ostringstream log_;
  std::vector<std::shared_ptr<spdlog::logger>> loggers_;
  spdlog::sink_ptr sink_;
  CurveKeyPair master_, allowed_, unknown_;
  FakeBoard board_;
  SteadyClock clock_;
  std::unique_ptr<Broker> broker_;
  zmq::context_t context_;
};

TEST_F(CurveBrokerTest, WorkerWithAnAllowedKeyGetsJobs) {
  Client worker(context_, broker_->endpoint(), master_.public_key, &allowed_);
  ASSERT_TRUE(PumpUntil(*broker_, [&] { return worker.jobs >= 1; }, [&] { worker.Drain(); }));
  EXPECT_EQ(broker_->worker_count(), 1u);
  EXPECT_EQ(broker_->curve_refusals(), 0);
  // the join line names the worker's public key
  EXPECT_EQ(Count("joined (capacity 1 jobs: 1 evaluation thread(s) + 0 prefetched, version ?, key " + allowed_.public_key + ")"), 1) << log_.str();
}

TEST_F(CurveBrokerTest, WorkerWithAnUnknownKeyIsRefusedAndLoggedOnce) {
  Client stranger(context_, broker_->endpoint(), master_.public_key, &unknown_);
  PumpFor(1.5, {&stranger});
  EXPECT_EQ(stranger.jobs, 0);
  EXPECT_EQ(broker_->worker_count(), 0u);
  EXPECT_GE(broker_->curve_refusals(), 1);
  // one line however often it retries (repeats are summarised per minute)
  EXPECT_EQ(Count("refused CURVE key " + unknown_.public_key + " from 127.0.0.1: key not in the allow-list"), 1)
      << log_.str();
  // an allowed worker still gets in beside it
  Client worker(context_, broker_->endpoint(), master_.public_key, &allowed_);
  ASSERT_TRUE(PumpUntil(*broker_, [&] { return worker.jobs >= 1; }, [&] {
    worker.Drain();
    stranger.Drain();
  }));
  EXPECT_EQ(stranger.jobs, 0);
}

TEST_F(CurveBrokerTest, PlainWorkerIsRefused) {
  Client plain(context_, broker_->endpoint(), "", nullptr);
  PumpFor(1.5, {&plain});
  EXPECT_EQ(plain.jobs, 0);
  EXPECT_EQ(broker_->worker_count(), 0u);
  EXPECT_GE(broker_->curve_refusals(), 1);
  EXPECT_EQ(Count("refused a connection on"), 1) << log_.str();
}

TEST_F(CurveBrokerTest, WorkerWithTheWrongMasterKeyIsRefused) {
  Client confused(context_, broker_->endpoint(), unknown_.public_key, &allowed_);
  PumpFor(1.5, {&confused});
  EXPECT_EQ(confused.jobs, 0);
  EXPECT_EQ(broker_->worker_count(), 0u);
}

// --- the binaries -------------------------------------------------------------------

TEST(CurveBinaries, MasterRefusesNonLoopbackBindWithoutCurve) {
  const std::string master = BinDir() + "/ercs-master";
  if (access(master.c_str(), X_OK) != 0) GTEST_SKIP() << master << " not built";
  TempDir dir;
  const Ran ran = RunShell(master + " run --sweep " + SourceDir() + "/tests/e2e/tiny.toml --db " + (dir / "x.db") +
                      " --bind tcp://0.0.0.0:5555");
  EXPECT_EQ(ran.status, 2) << ran.output;
  EXPECT_NE(ran.output.find("binding tcp://0.0.0.0:5555 needs --curve-secret-key and --curve-allow: only "
                            "loopback binds may run without encryption"),
            std::string::npos)
      << ran.output;
  EXPECT_FALSE(fs::exists(dir / "x.db"));
}

TEST(CurveBinaries, KeygenWritesTheFilesAndRefusesToOverwrite) {
  const std::string master = BinDir() + "/ercs-master";
  if (access(master.c_str(), X_OK) != 0) GTEST_SKIP() << master << " not built";
  TempDir dir;
  const Ran first = RunShell(master + " keygen --out " + (dir / "node1"));
  EXPECT_EQ(first.status, 0) << first.output;
  EXPECT_EQ(ModeOf(dir / "node1.key"), 0600u);
  const std::string secret = ReadKeyFile(dir / "node1.key", true).value();
  EXPECT_EQ(first.output.find(secret), std::string::npos) << "keygen printed the secret";
  const Ran second = RunShell(master + " keygen --out " + (dir / "node1"));
  EXPECT_EQ(second.status, 2);
  EXPECT_NE(second.output.find("refusing to overwrite"), std::string::npos) << second.output;
  EXPECT_EQ(ReadKeyFile(dir / "node1.key", true).value(), secret);
}

TEST(CurveBinaries, WorkerWithBadOrMissingKeyFilesExitsWith2) {
  const std::string worker = BinDir() + "/ercs-worker";
  if (access(worker.c_str(), X_OK) != 0) GTEST_SKIP() << worker << " not built";
  TempDir dir;
  ASSERT_TRUE(WriteKeyPairFiles(dir / "w").ok());
  const std::string serve = worker + " serve --connect tcp://127.0.0.1:1";
  Ran ran = RunShell(serve + " --curve-server-key " + (dir / "missing.pub") + " --curve-secret-key " + (dir / "w.key"));
  EXPECT_EQ(ran.status, 2);
  EXPECT_NE(ran.output.find("cannot read CURVE public key file '" + (dir / "missing.pub") + "'"), std::string::npos)
      << ran.output;
  ran = RunShell(serve + " --curve-server-key " + (dir / "w.pub"));
  EXPECT_EQ(ran.status, 2);
  EXPECT_NE(ran.output.find("--curve-server-key and --curve-secret-key go together"), std::string::npos)
      << ran.output;
  chmod((dir / "w.key").c_str(), 0644);
  ran = RunShell(serve + " --curve-server-key " + (dir / "w.pub") + " --curve-secret-key " + (dir / "w.key"));
  EXPECT_EQ(ran.status, 2);
  EXPECT_NE(ran.output.find("is accessible by group or others"), std::string::npos) << ran.output;
}

// A CURVE master on loopback with local workers: they get an ephemeral key
// of their own, the sweep finishes, and the private key folder is removed.
TEST(CurveBinaries, LocalWorkersOfACurveMasterFinishTheSweep) {
  const std::string master = BinDir() + "/ercs-master";
  if (access(master.c_str(), X_OK) != 0 || access((BinDir() + "/ercs-worker").c_str(), X_OK) != 0) {
    GTEST_SKIP() << "binaries not built";
  }
  TempDir dir;
  ASSERT_TRUE(WriteKeyPairFiles(dir / "master").ok());
  ASSERT_TRUE(WriteKeyPairFiles(dir / "remote").ok());
  fs::create_directory(dir / "tmp");
  const Ran ran = RunShell("TMPDIR=" + (dir / "tmp") + " " + master + " run --sweep " + SourceDir() +
                      "/tests/e2e/tiny.toml --db " + (dir / "x.db") +
                      " --bind 'tcp://127.0.0.1:*' --local-workers 1 --curve-secret-key " + (dir / "master.key") +
                      " --curve-allow " + (dir / "remote.pub"));
  EXPECT_EQ(ran.status, 0) << ran.output;
  EXPECT_NE(ran.output.find("sweep 'tiny' finished"), std::string::npos) << ran.output;
  EXPECT_NE(ran.output.find("2 worker key(s) allowed"), std::string::npos) << ran.output;
  EXPECT_TRUE(fs::is_empty(dir / "tmp")) << "the local workers' key folder was left behind";
  EXPECT_EQ(ran.output.find(ReadKeyFile(dir / "master.key", true).value()), std::string::npos);
}

}  // namespace
}  // namespace ercs
