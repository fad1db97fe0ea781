#pragma once
// The one place that talks to Fast DDS (2.9, DDS API). Everything above it (the bridge, the
// companion tools, the tests) sees plain types: no Fast DDS header is included from here, so only
// DdsParticipant.cpp pays the ~5 s compile of the Fast DDS headers, and a move to Fast DDS 2.14/3.x
// touches this pair of files.
//
// - A participant is loopback-only unless an XML profile is given (../shared/DESIGN.md section 3):
//   builtin transports off, UDPv4 whitelisted to 127.0.0.1, static peer 127.0.0.1 (well-known
//   ports, 32 participant ids), discovery unicast on 127.0.0.1 only, no multicast, plus shared
//   memory. With an XML file the profile is loaded first and the participant is created from it
//   by name, so the XML really applies (a participant created from a modified default QoS would
//   silently ignore it).
// - Writers never block: data-sharing off (2.9 blocks write() when its pool has no acknowledged
//   sample, whatever the reliability), KEEP_LAST history (the oldest sample is replaced), zero
//   max_blocking_time, non-blocking UDP sends. A stalled or vanished reader loses samples, never
//   delays the writer (test: DdsParticipant_test.StalledReaderNeverBlocksTheWriter). Intra-process
//   delivery is off (process-wide), so even a reader in the same process cannot run its listener
//   on the writer's thread.
// - Every endpoint carries the ROS 2 type hash in USER_DATA ("typehash=RIHS01_<hex>;", as Jazzy's
//   rmw does). Remote endpoints on our topics whose hash differs are counted and reported, and
//   samples from such writers are flagged so the bridge can refuse them.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dds/CdrCodec.hpp"

namespace omnindt::dds {

struct QosSpec {
  bool reliable{false};
  bool transient_local{false};
  uint16_t depth{1};  // KEEP_LAST depth
  bool operator==(const QosSpec &) const = default;
};

struct ParticipantConfig {
  int domain_id{0};
  std::string name{"omnindt"};
  std::string xml_file;     // empty: the loopback-only participant
  std::string xml_profile;  // participant profile in xml_file
  bool shared_memory{true};
};

// What a remote participant announced (discovery), for tests and `dds_bridge status`.
struct RemoteParticipant {
  std::string name;
  std::vector<std::string> metatraffic_unicast;  // "UDPv4:127.0.0.1:7412", "SHM:...", ...
  std::vector<std::string> metatraffic_multicast;
  std::vector<std::string> default_unicast;
  std::vector<std::string> default_multicast;
};

// A remote endpoint seen on one of our topics.
struct RemoteEndpoint {
  std::string topic;
  std::string type_name;
  std::string type_hash;  // from USER_DATA; empty when the remote sends none (Humble, plain DDS)
  bool is_writer{false};
};

struct WriteStats {
  std::atomic<uint64_t> samples{0};
  std::atomic<uint32_t> errors{0};
  std::atomic<uint32_t> max_write_us{0};  // longest write() call (wall clock)
};

class DdsWriter {
 public:
  virtual ~DdsWriter() = default;
  // Serialises the uORB struct with the writer's codec and writes it. Never blocks.
  virtual bool write(const void *uorb_struct) = 0;
  virtual int matched_readers() const = 0;
  virtual const WriteStats &stats() const = 0;
  virtual const std::string &topic() const = 0;
};

struct SampleMeta {
  DecodeError error{DecodeError::None};
  bool type_mismatch{false};  // the writer announced a different type hash
};
// Called on a Fast DDS thread with the decoded uORB struct (valid until the call returns).
using ReaderCallback = std::function<void(const void *uorb_struct, const SampleMeta &meta)>;

class DdsReader {
 public:
  virtual ~DdsReader() = default;
  virtual int matched_writers() const = 0;
  virtual const std::string &topic() const = 0;
};

class DdsParticipant {
 public:
  static Expected<std::unique_ptr<DdsParticipant>> create(const ParticipantConfig &config);
  virtual ~DdsParticipant() = default;

  // `codec` must outlive the endpoint.
  virtual Expected<std::unique_ptr<DdsWriter>> create_writer(const std::string &topic, const CdrCodec &codec,
                                                             const QosSpec &qos) = 0;
  virtual Expected<std::unique_ptr<DdsReader>> create_reader(const std::string &topic, const CdrCodec &codec,
                                                             const QosSpec &qos, ReaderCallback callback) = 0;

  // Remote endpoints on our topics with a different type hash, since start.
  virtual uint32_t type_mismatches() const = 0;
  // Human-readable mismatch reports not yet taken (the bridge logs them from its own thread).
  virtual std::vector<std::string> take_mismatch_reports() = 0;
  virtual std::vector<RemoteParticipant> remote_participants() const = 0;
  virtual std::vector<RemoteEndpoint> remote_endpoints() const = 0;
  // The name this participant announces (from the XML profile when one is used).
  virtual std::string announced_name() const = 0;
  virtual int domain_id() const = 0;
};

// "typehash=RIHS01_...;" as Jazzy's rmw puts it in USER_DATA; parse returns "" if absent.
std::string user_data_for_hash(const char *type_hash);
std::string type_hash_from_user_data(const std::string &user_data);

}  // namespace omnindt::dds
