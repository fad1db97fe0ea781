#pragma once
// A plain Fast DDS writer of a fastddsgen type, for the benchmark's baseline: what a program
// without the bridge pays to put the same samples on the wire (Fast DDS defaults, the same
// transports as the bridge: UDPv4 on 127.0.0.1 plus shared memory, and the same QoS).
// Test/bench only.

#include <cstdint>
#include <memory>
#include <string>

#include "dds/DdsParticipant.hpp"
#include "util/Expected.hpp"

namespace omnindt::dds {

class BareWriter {
 public:
  virtual ~BareWriter() = default;
  // Writes the type's zero sample with this timestamp (every generated type starts with it).
  virtual bool write(uint64_t timestamp) = 0;
  virtual int matched_readers() const = 0;
};

class BareParticipant {
 public:
  static Expected<std::unique_ptr<BareParticipant>> create(int domain_id);
  virtual ~BareParticipant() = default;
  virtual Expected<std::unique_ptr<BareWriter>> writer(const std::string &topic, const std::string &ros_type,
                                                       const QosSpec &qos) = 0;
};

}  // namespace omnindt::dds
