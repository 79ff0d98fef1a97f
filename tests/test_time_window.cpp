/// sph::TimeWindowMean (include/sph/probe/time_window.hpp): the window mean against the exact
/// mean of analytical signals, the start of a run, the checkpoint round trip, and bad input.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <sph/sph.hpp>
#include <string>
#include <vector>

namespace {

/// Irregular step times, as a variable time step gives them: dt between 0.5 and 1.5 of dt0.
std::vector<double> step_times(double dt0, double t_end) {
  std::vector<double> t{0};
  for (int k = 1; t.back() < t_end; ++k) t.push_back(t.back() + dt0 * (1 + 0.5 * std::sin(k)));
  return t;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("time window: a linear signal's mean is its value at the window's middle, exactly") {
  const double W = 0.01;
  sph::TimeWindowMean window(W);
  for (const double t : step_times(1e-4, 0.05)) {
    window.add(t, 3 + 200 * t);
    // the window is (t - W, t] once t >= W, else [0, t]
    const double middle = t >= W ? t - W / 2 : t / 2;
    CHECK(window.mean() == doctest::Approx(3 + 200 * middle).epsilon(1e-12));
  }
}

TEST_CASE("time window: a sine's mean converges to the exact window mean at second order") {
  // p = sin(omega t): the mean over (t - W, t] is (cos(omega (t - W)) - cos(omega t)) / (omega W).
  const double omega = 2 * std::numbers::pi * 50, W = 0.01;
  double previous_error = 0;
  for (const double dt0 : {4e-4, 2e-4, 1e-4}) {
    sph::TimeWindowMean window(W);
    double error = 0;
    for (const double t : step_times(dt0, 0.1)) {
      window.add(t, std::sin(omega * t));
      if (t < W) continue;
      const double exact = (std::cos(omega * (t - W)) - std::cos(omega * t)) / (omega * W);
      error = std::max(error, std::abs(window.mean() - exact));
    }
    CAPTURE(dt0);
    // the trapezoid rule's error, (omega dt)^2 / 12 of the amplitude, bounds it
    CHECK(error < std::pow(omega * 1.5 * dt0, 2) / 12);
    if (previous_error > 0) CHECK(error < 0.35 * previous_error);  // 1/4 at second order
    previous_error = error;
  }
}

TEST_CASE("time window: W = 0 and a single reading report the reading itself") {
  sph::TimeWindowMean none;
  none.add(0.1, 5);
  none.add(0.2, 7);
  CHECK(none.mean() == 7);
  sph::TimeWindowMean one(0.01);
  one.add(0.3, -2);
  CHECK(one.mean() == -2);
}

TEST_CASE("time window: a mean resumed from a checkpoint goes on as the straight one") {
  const auto times = step_times(3e-4, 0.06);
  sph::TimeWindowMean straight(0.01), first(0.01);
  std::size_t k = 0;
  for (; times[k] < 0.03; ++k) {
    straight.add(times[k], std::cos(90 * times[k]));
    first.add(times[k], std::cos(90 * times[k]));
  }
  sph::StateWriter w;
  first.save(w);
  sph::TimeWindowMean resumed(0.01);
  sph::StateReader r(w.bytes());
  resumed.load(r);
  CHECK(r.at_end());
  for (; k < times.size(); ++k) {
    straight.add(times[k], std::cos(90 * times[k]));
    resumed.add(times[k], std::cos(90 * times[k]));
    CHECK(resumed.mean() == straight.mean());  // bit for bit
  }
  // a checkpoint of another window is refused, naming both
  sph::TimeWindowMean other(0.02);
  sph::StateReader r2(w.bytes());
  CHECK(error_of([&] { other.load(r2); }).find("time window 0.01 s in the checkpoint, 0.02 s") !=
        std::string::npos);
}

TEST_CASE("time window: bad input names the parameter and its range") {
  CHECK(error_of([] { sph::TimeWindowMean(-1); }).find("time window = -1: must be in [0, 10] s") !=
        std::string::npos);
  CHECK(error_of([] { sph::TimeWindowMean(NAN); }).find("time window") != std::string::npos);
  sph::TimeWindowMean window(0.01);
  CHECK(error_of([&] { window.mean(); }).find("readings") != std::string::npos);
  window.add(1, 0);
  CHECK(error_of([&] { window.add(1, 0); }).find("t = 1: must be finite and later") !=
        std::string::npos);
}
