#include "client/teach/device.h"

#include "common/io/demo_csv.h"

namespace virep::client {

namespace {

class ReplayDevice final : public Device {
 public:
  explicit ReplayDevice(teach::Demonstration demo, std::string file) : demo_(std::move(demo)), file_(std::move(file)) {}
  bool Read(double t, DeviceSample* out) override {
    const double t0 = demo_.samples.front().t;
    while (next_ + 1 < demo_.samples.size() && demo_.samples[next_ + 1].t - t0 <= t) ++next_;
    const teach::DemoSample& s = demo_.samples[next_];
    out->X_WD = s.X_WD;
    out->grip = s.grip;
    return t <= demo_.samples.back().t - t0;
  }
  void Command(const Eigen::Vector3d&) override {}
  std::string name() const override { return "replay:" + file_; }
  DeviceSample Home() override { return {demo_.samples.front().X_WD, demo_.samples.front().grip}; }

 private:
  teach::Demonstration demo_;
  std::string file_;
  size_t next_{0};
};

}  // namespace

Result<std::unique_ptr<Device>> OpenDevice(const std::string& spec) {
  const std::string replay = "replay:";
  if (spec.rfind(replay, 0) == 0) {
    const std::string file = spec.substr(replay.size());
    Result<teach::Demonstration> demo = io::ReadDemoFile(file);
    if (!demo.ok()) return demo.status();
    if (demo->samples.empty()) return Status::InvalidArgument(file + ": no samples");
    return std::unique_ptr<Device>(new ReplayDevice(*std::move(demo), file));
  }
  return Status::InvalidArgument("unknown device '" + spec.substr(0, 60) +
                                 "' (this build has replay:FILE; spacemouse and force devices need their SDKs)");
}

}  // namespace virep::client
