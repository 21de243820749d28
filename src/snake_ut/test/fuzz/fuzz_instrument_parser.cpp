/**
 * @file fuzz_instrument_parser.cpp
 * @brief libFuzzer target: arbitrary bytes through the instrument stream parser (both directions, split into
 *        chunks chosen by the input) and every typed payload decoder. Any crash, sanitizer report or leak fails.
 */
#include <cstddef>
#include <cstdint>
#include <vector>

#include "snake_ut/errors.h"
#include "snake_ut/instrument_protocol.h"

namespace {

void decodeAny(const snake_ut::Message& m) {
  using snake_ut::MessageType;
  try {
    switch (m.header.type) {
      case MessageType::kHello: snake_ut::decodeHello(m.payload); break;
      case MessageType::kInfo: snake_ut::decodeInfo(m.payload); break;
      case MessageType::kConfigure: snake_ut::decodeConfigure(m.payload).validate(); break;
      case MessageType::kAck: snake_ut::decodeAck(m.payload); break;
      case MessageType::kFmcFrame: snake_ut::decodeFmcFrame(m.payload); break;
      case MessageType::kStatus: snake_ut::decodeStatus(m.payload); break;
      case MessageType::kError: snake_ut::decodeError(m.payload); break;
      case MessageType::kTrigger:
      case MessageType::kStatusRequest: snake_ut::expectEmptyPayload(m.payload, m.header.type); break;
    }
  } catch (const snake_ut::InstrumentError&) {
  } catch (const snake_common::OptionsError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 32;  // first byte: how the stream is split
  for (auto direction : {snake_ut::StreamDirection::kToInstrument, snake_ut::StreamDirection::kToHost}) {
    snake_ut::StreamParser parser(direction);
    for (std::size_t pos = 1; pos < size; pos += chunk) {
      parser.feed(data + pos, pos + chunk < size ? chunk : size - pos);
      while (auto event = parser.next()) {
        if (event->message) decodeAny(*event->message);
      }
    }
  }
  return 0;
}
