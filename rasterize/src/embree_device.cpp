#include "dgkit/rasterize/embree_device.hpp"

#include <stdexcept>
#include <string>

namespace dgkit::rasterize {

RTCDevice new_embree_device() {
  RTCDevice dev = rtcNewDevice(nullptr);
  if (!dev)
    throw std::runtime_error("embree: cannot create a device (error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  return dev;
}

void check_embree(RTCDevice dev, const char* what) {
  const RTCError e = rtcGetDeviceError(dev);
  if (e != RTC_ERROR_NONE)
    throw std::runtime_error(std::string("embree: ") + what + " failed (error " + std::to_string(static_cast<int>(e)) +
                             ")");
}

}  // namespace dgkit::rasterize
