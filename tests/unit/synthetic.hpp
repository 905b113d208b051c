#pragma once
// Known trajectories for tests: frames of a vehicle driving a curve given in closed form.
#include <cmath>
#include <filesystem>
#include <functional>
#include <random>
#include <string>

#include "dgkit/core/dataset.hpp"
#include "dgkit/core/pose.hpp"

namespace dgkit::test {

struct State {
  double x, y, yaw, vx, vy;
};

// n frames every dt seconds from t0_ns; state(t) gives the pose at time t (s).
inline Sequence make_sequence(const std::string& name, const std::string& env, int n, double dt,
                              const std::function<State(double)>& state,
                              std::int64_t t0_ns = 1'000'000'000'000'000'000LL) {
  Sequence s;
  s.info.name = name;
  s.info.env = env;
  s.info.source = "synthetic";
  for (int i = 0; i < n; ++i) {
    const double t = i * dt;
    const State st = state(t);
    Frame f;
    f.index = i;
    f.t_ns = t0_ns + static_cast<std::int64_t>(std::llround(t * 1e9));
    f.p = {st.x, st.y, 0.0};
    f.yaw = wrap_angle(st.yaw);
    f.v = {st.vx, st.vy, 0.0};
    f.speed = f.v.norm();
    f.geo = {49.0, 8.4, 100.0};
    char img[64];
    std::snprintf(img, sizeof img, "images/%s/%06d.png", name.c_str(), i);
    f.image = img;
    s.frames.push_back(f);
  }
  s.info.frames = n;
  return s;
}

// Straight line at speed v along heading h.
inline std::function<State(double)> straight(double v, double h, double x0 = 0, double y0 = 0) {
  return [=](double t) {
    return State{x0 + v * t * std::cos(h), y0 + v * t * std::sin(h), h, v * std::cos(h), v * std::sin(h)};
  };
}

// Circle of radius r, counter-clockwise, at speed v, starting at (0,0) heading east.
inline std::function<State(double)> circle(double v, double r) {
  return [=](double t) {
    const double a = v * t / r;
    return State{r * std::sin(a), r * (1 - std::cos(a)), a, v * std::cos(a), v * std::sin(a)};
  };
}

inline std::filesystem::path temp_dir(const std::string& tag) {
  std::random_device rd;
  const auto p = std::filesystem::temp_directory_path() / ("dgkit-test-" + tag + "-" + std::to_string(rd()));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace dgkit::test
