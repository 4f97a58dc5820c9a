// ReceiveRestOfMessage over an inproc:// pair: whole messages are read,
// at most kMaxKeptFrames kept, and the next message starts clean.
#include "proto/frames.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <zmq.hpp>

namespace ercs {
namespace {

class FramesTest : public ::testing::Test {
 protected:
  FramesTest() : out_(context_, zmq::socket_type::pair), in_(context_, zmq::socket_type::pair) {
    out_.bind("inproc://frames-test");
    in_.connect("inproc://frames-test");
  }
  void SendParts(int count, const std::string& prefix) {
    for (int i = 0; i < count; ++i) {
      const auto flags = i + 1 < count ? zmq::send_flags::sndmore : zmq::send_flags::none;
      ASSERT_TRUE(out_.send(zmq::buffer(prefix + std::to_string(i)), flags));
    }
  }

  zmq::context_t context_;
  zmq::socket_t out_;
  zmq::socket_t in_;
};

TEST_F(FramesTest, ReadsAWholeMessageWhenAskedForMore) {
  SendParts(3, "a");
  std::vector<zmq::message_t> frames;
  ASSERT_TRUE(ReceiveRestOfMessage(in_, /*more=*/true, frames).ok());
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].to_string(), "a0");
  EXPECT_EQ(frames[2].to_string(), "a2");
}

TEST_F(FramesTest, ReadsNothingWhenNoPartIsToCome) {
  SendParts(1, "a");
  std::vector<zmq::message_t> frames;
  ASSERT_TRUE(ReceiveRestOfMessage(in_, /*more=*/false, frames).ok());
  EXPECT_TRUE(frames.empty());
  zmq::message_t waiting;
  ASSERT_TRUE(in_.recv(waiting, zmq::recv_flags::dontwait));  // still there
  EXPECT_EQ(waiting.to_string(), "a0");
}

TEST_F(FramesTest, KeepsAtMostTheLimitAndDrainsTheRest) {
  SendParts(static_cast<int>(kMaxKeptFrames) + 9, "a");
  SendParts(2, "b");
  std::vector<zmq::message_t> frames;
  ASSERT_TRUE(ReceiveRestOfMessage(in_, /*more=*/true, frames).ok());
  ASSERT_EQ(frames.size(), kMaxKeptFrames);
  EXPECT_EQ(frames.back().to_string(), "a" + std::to_string(kMaxKeptFrames - 1));
  // the next message starts at its first part
  std::vector<zmq::message_t> next;
  ASSERT_TRUE(ReceiveRestOfMessage(in_, /*more=*/true, next).ok());
  ASSERT_EQ(next.size(), 2u);
  EXPECT_EQ(next[0].to_string(), "b0");
}

TEST_F(FramesTest, CountsFramesAlreadyHeldTowardsTheLimit) {
  SendParts(static_cast<int>(kMaxKeptFrames), "a");
  zmq::message_t first;
  ASSERT_TRUE(in_.recv(first, zmq::recv_flags::none));
  std::vector<zmq::message_t> frames;
  const bool more = first.more();
  frames.push_back(std::move(first));
  frames.push_back(zmq::message_t(std::string("held")));
  ASSERT_TRUE(ReceiveRestOfMessage(in_, more, frames).ok());
  EXPECT_EQ(frames.size(), kMaxKeptFrames);
}

TEST_F(FramesTest, ASocketErrorIsAStatusNotAnException) {
  // a PUB socket cannot receive: libzmq fails the call (ENOTSUP)
  zmq::socket_t pub(context_, zmq::socket_type::pub);
  std::vector<zmq::message_t> frames;
  const Status s = ReceiveRestOfMessage(pub, /*more=*/true, frames);
  EXPECT_TRUE(s.IsIOError()) << s.ToString();
  EXPECT_TRUE(frames.empty());
}

}  // namespace
}  // namespace ercs
