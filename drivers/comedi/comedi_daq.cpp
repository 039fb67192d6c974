// Daq over libcomedi: comedi_data_read/-write with the physical conversion of the channel's range
// (comedi_to_phys / comedi_from_phys), counters read as 32-bit two's complement.
#include <comedilib.h>

#include <map>
#include <stdexcept>
#include <utility>

#include "daq.hpp"

namespace rotorlab::comedi {
namespace {

unsigned Aref(const std::string& a) {
  if (a == "common") return AREF_COMMON;
  if (a == "diff") return AREF_DIFF;
  if (a == "other") return AREF_OTHER;
  return AREF_GROUND;
}

class ComediDaq final : public Daq {
 public:
  explicit ComediDaq(const std::string& device) : device_(device), dev_(comedi_open(device.c_str())) {
    if (dev_ == nullptr) throw std::runtime_error("comedi: cannot open " + device + ": " + comedi_strerror(comedi_errno()));
  }
  ~ComediDaq() override { comedi_close(dev_); }

  void Prepare(const config::ComediChannelConfig& c) override {
    const auto sub = static_cast<unsigned>(c.subdevice), chan = static_cast<unsigned>(c.channel);
    if (comedi_get_n_channels(dev_, sub) <= static_cast<int>(chan)) {
      throw std::runtime_error("comedi: " + device_ + " has no channel " + std::to_string(c.channel) + " on subdevice " + std::to_string(c.subdevice));
    }
    Info info;
    info.maxdata = comedi_get_maxdata(dev_, sub, chan);
    if (c.kind == "analog") {
      info.range = comedi_get_range(dev_, sub, chan, static_cast<unsigned>(c.range));
      if (info.range == nullptr) throw std::runtime_error("comedi: no range " + std::to_string(c.range) + " for channel '" + c.name + "'");
    }
    info_[{c.subdevice, c.channel}] = info;
  }

  Result<double, DaqError> ReadVolts(const config::ComediChannelConfig& c) noexcept override {
    const auto it = info_.find({c.subdevice, c.channel});  // find, never [] (no allocation here)
    if (it == info_.end()) return MakeErr(DaqError::kIo);
    const Info& info = it->second;
    lsampl_t raw = 0;
    if (comedi_data_read(dev_, static_cast<unsigned>(c.subdevice), static_cast<unsigned>(c.channel), static_cast<unsigned>(c.range), Aref(c.aref), &raw) < 0) {
      return MakeErr(DaqError::kIo);
    }
    const double v = comedi_to_phys(raw, info.range, info.maxdata);
    if (v != v) return MakeErr(DaqError::kRange);  // out of range: comedi_to_phys gives NaN
    return v;
  }

  Result<int64_t, DaqError> ReadCount(const config::ComediChannelConfig& c) noexcept override {
    lsampl_t raw = 0;
    if (comedi_data_read(dev_, static_cast<unsigned>(c.subdevice), static_cast<unsigned>(c.channel), 0, 0, &raw) < 0) return MakeErr(DaqError::kIo);
    return static_cast<int64_t>(static_cast<int32_t>(raw));  // quadrature counters wrap as 32-bit signed
  }

  Status<DaqError> WriteVolts(const config::ComediChannelConfig& c, double volts) noexcept override {
    const auto it = info_.find({c.subdevice, c.channel});
    if (it == info_.end()) return MakeErr(DaqError::kIo);
    const Info& info = it->second;
    const lsampl_t raw = comedi_from_phys(volts, info.range, info.maxdata);
    if (comedi_data_write(dev_, static_cast<unsigned>(c.subdevice), static_cast<unsigned>(c.channel), static_cast<unsigned>(c.range), Aref(c.aref), raw) < 0) {
      return MakeErr(DaqError::kIo);
    }
    return {};
  }

  Status<DaqError> ResetCount(const config::ComediChannelConfig& c) noexcept override {
    if (comedi_data_write(dev_, static_cast<unsigned>(c.subdevice), static_cast<unsigned>(c.channel), 0, 0, 0) < 0) return MakeErr(DaqError::kIo);
    return {};
  }

 private:
  struct Info {
    comedi_range* range = nullptr;
    lsampl_t maxdata = 0;
  };
  std::string device_;
  comedi_t* dev_;
  std::map<std::pair<int, int>, Info> info_;  // filled by Prepare; only read afterwards
};

}  // namespace

std::unique_ptr<Daq> OpenComedi(const std::string& device) { return std::make_unique<ComediDaq>(device); }

}  // namespace rotorlab::comedi
