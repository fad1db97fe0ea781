#pragma once
// Constants of the ULog file format (docs.px4.io, "ULog File Format", version 1): file header,
// message header, message type bytes and flag bits. Everything is little endian.

#include <cstddef>
#include <cstdint>

namespace ulog {

// "ULog" 0x01 0x12 0x35, then the version byte, then a uint64 start timestamp (us).
inline constexpr uint8_t kMagic[7] = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
inline constexpr uint8_t kVersion = 1;
inline constexpr size_t kFileHeaderSize = 16;
// Every message after the file header: uint16 msg_size (payload bytes, header excluded), uint8 msg_type.
inline constexpr size_t kMessageHeaderSize = 3;
inline constexpr size_t kMaxPayload = 0xFFFF;

enum class MsgType : uint8_t {
  FlagBits = 'B',
  Format = 'F',
  Info = 'I',
  InfoMultiple = 'M',
  Parameter = 'P',
  ParameterDefault = 'Q',
  AddLogged = 'A',
  RemoveLogged = 'R',
  Data = 'D',
  Logging = 'L',
  LoggingTagged = 'C',
  Sync = 'S',
  Dropout = 'O',
};

// 'B' payload: uint8 compat_flags[8], uint8 incompat_flags[8], uint64 appended_offsets[3].
inline constexpr size_t kFlagBitsPayload = 40;
inline constexpr uint8_t kCompatFlag0DefaultParameters = 0x01;  // the log has 'Q' messages
inline constexpr uint8_t kIncompatFlag0DataAppended = 0x01;

// 'Q' default_types bits.
inline constexpr uint8_t kDefaultSystem = 0x01;
inline constexpr uint8_t kDefaultConfiguration = 0x02;  // airframe default

// 'S' payload.
inline constexpr uint8_t kSyncMagic[8] = {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};

// 'L' log_level: the syslog level as an ASCII digit.
enum class LogLevel : uint8_t {
  Emerg = '0',
  Alert = '1',
  Crit = '2',
  Err = '3',
  Warning = '4',
  Notice = '5',
  Info = '6',
  Debug = '7',
};

}  // namespace ulog
