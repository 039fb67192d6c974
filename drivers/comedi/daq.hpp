#pragma once
// The thin interface between rotorlab-comedi and a DAQ card (issue 8): read a channel's volts or
// an encoder's count, write an output's volts, reset a counter. ComediDaq implements it over
// libcomedi; the unit tests use a fake card. Realtime-safe: the read/write calls (one ioctl each);
// construction and Open are configuration time.

#include <cstdint>
#include <memory>
#include <string>

#include "rotorlab/common/result.hpp"
#include "rotorlab/config/deployment.hpp"

namespace rotorlab::comedi {

enum class DaqError : uint8_t { kIo, kRange };

class Daq {
 public:
  virtual ~Daq() = default;
  /// Prepare a channel (range and resolution lookups). Configuration time. @throws std::runtime_error.
  virtual void Prepare(const config::ComediChannelConfig& channel) = 0;
  virtual Result<double, DaqError> ReadVolts(const config::ComediChannelConfig& channel) noexcept = 0;
  virtual Result<int64_t, DaqError> ReadCount(const config::ComediChannelConfig& channel) noexcept = 0;
  virtual Status<DaqError> WriteVolts(const config::ComediChannelConfig& channel, double volts) noexcept = 0;
  virtual Status<DaqError> ResetCount(const config::ComediChannelConfig& channel) noexcept = 0;
};

/// libcomedi on `device` (e.g. /dev/comedi0). @throws std::runtime_error naming the device.
std::unique_ptr<Daq> OpenComedi(const std::string& device);

}  // namespace rotorlab::comedi
