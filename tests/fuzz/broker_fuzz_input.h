// The broker fuzzer's input format, shared by the harness and the seed
// generator: a sequence of records, each one ZeroMQ frame sent by one of
// kPeers fake workers (DEALER sockets).
//
//   byte 0   control: bits 0-1 peer (mod kPeers); bit 2 "more": the next
//            record's frame belongs to the same message; bits 3-5 an index
//            into kClockSteps, how far the broker's manual clock moves before
//            the message is sent; bit 7: the length takes two bytes
//   byte 1   frame length (low byte), byte 2 its high byte if bit 7 is set
//   ...      the frame (cut short at the end of the input)
//
// A continuation record's peer and clock bits are ignored: the frames of
// one message go to one peer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ercs::fuzz {

inline constexpr int kPeers = 3;
// Seconds: mostly none; one heartbeat interval and more; past liveness
// (3 x 1 s) and past the job deadline (60 s, see the harness).
inline constexpr double kClockSteps[8] = {0, 0, 0, 0, 0.5, 1.5, 5, 200};

struct FuzzMessage {
  int peer = 0;
  int clock_step = 0;  // index into kClockSteps
  std::vector<std::string> frames;
};

inline std::vector<FuzzMessage> SplitInput(std::string_view in) {
  std::vector<FuzzMessage> messages;
  bool continues = false;
  size_t i = 0;
  while (i < in.size()) {
    const auto control = static_cast<uint8_t>(in[i++]);
    size_t length = 0;
    if (i < in.size()) length = static_cast<uint8_t>(in[i++]);
    if ((control & 0x80) && i < in.size()) length |= static_cast<size_t>(static_cast<uint8_t>(in[i++])) << 8;
    const std::string_view frame = in.substr(i, length);
    i += frame.size();
    if (!continues) {
      messages.push_back({(control & 3) % kPeers, (control >> 3) & 7, {}});
    }
    messages.back().frames.emplace_back(frame);
    continues = (control & 4) != 0;
  }
  return messages;
}

// The inverse, for seeds.
inline std::string JoinInput(const std::vector<FuzzMessage>& messages) {
  std::string out;
  for (const FuzzMessage& m : messages) {
    for (size_t f = 0; f < m.frames.size(); ++f) {
      const std::string& frame = m.frames[f];
      uint8_t control = static_cast<uint8_t>((m.peer % kPeers) | ((m.clock_step & 7) << 3));
      if (f + 1 < m.frames.size()) control |= 4;
      const bool wide = frame.size() > 255;
      if (wide) control |= 0x80;
      out.push_back(static_cast<char>(control));
      out.push_back(static_cast<char>(frame.size() & 0xff));
      if (wide) out.push_back(static_cast<char>((frame.size() >> 8) & 0xff));
      out += frame.substr(0, 0xffff);
    }
  }
  return out;
}

}  // namespace ercs::fuzz
