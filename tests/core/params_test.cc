// Parameter specs, resolution and the seeded noise source.
#include <catch2/catch.hpp>

#include <cmath>

#include "rollout/core/measurement.h"
#include "rollout/core/scenario.h"

using namespace rollout::core;

TEST_CASE("ParamSpec checks types, bounds and exclusivity, naming the field", "[params]") {
  const ParamSpec tf = PositiveNumber("t_f", "s", 5.0, 100.0, "arrival time");
  CHECK(tf.Check(5.0).ok());
  CHECK(tf.Check(100.0).ok());
  CHECK_FALSE(tf.Check(0.0).ok());
  CHECK(tf.Check(0.0).field() == "t_f");
  CHECK(tf.Check(0.0).message() == "must be in (0, 100] s");
  CHECK_FALSE(tf.Check(100.5).ok());
  CHECK_FALSE(tf.Check(std::nan("")).ok());
  CHECK_FALSE(tf.Check(std::string("5")).ok());

  const ParamSpec n = Integer("max_cycles", 30, 1, 1000, "cycles");
  CHECK(n.Check(30.0).ok());
  CHECK_FALSE(n.Check(2.5).ok());

  const ParamSpec mode = Choice("gamma_mode", "exact", {"exact", "paper"}, "gamma");
  CHECK(mode.Check(std::string("paper")).ok());
  CHECK_FALSE(mode.Check(std::string("fast")).ok());
  CHECK(mode.Check(std::string("fast")).message() == "must be one of \"exact\", \"paper\"");

  const ParamSpec links = Vector("l", "m", {1.0, 1.5, 0.5}, 0.0, 10.0, 2, 8, "link lengths");
  CHECK(links.Check(std::vector<double>{1, 2}).ok());
  CHECK_FALSE(links.Check(std::vector<double>{1}).ok());
  CHECK(links.Check(std::vector<double>{1}).field() == "l");
  CHECK(links.Check(std::vector<double>{1, 20}).field() == "l/1");
}

TEST_CASE("ResolveParams fills defaults and rejects unknown names", "[params]") {
  ScenarioInfo info;
  info.id = "test.s";
  info.params = {Number("a", "m", 1.0, 0.0, 2.0, "a"), Choice("m", "x", {"x", "y"}, "m")};
  auto r = ResolveParams(info, {{"a", 1.5}});
  REQUIRE(r.ok());
  CHECK(r->number("a") == 1.5);
  CHECK(r->choice("m") == "x");
  auto bad = ResolveParams(info, {{"b", 1.0}});
  REQUIRE_FALSE(bad.ok());
  CHECK(bad.status().field() == "b");
}

TEST_CASE("NoiseSource is seeded, zero-mean and has the requested deviation", "[params]") {
  NoiseSource a(42), b(42), c(43);
  double sum = 0, sum2 = 0;
  bool same = true, differs = false;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = a.Gaussian(0.002);
    const double y = b.Gaussian(0.002);
    same = same && x == y;
    differs = differs || x != c.Gaussian(0.002);
    sum += x;
    sum2 += x * x;
  }
  CHECK(same);
  CHECK(differs);
  // Standard error of the mean: 0.002/sqrt(n) = 4.5e-6; 5 sigma.
  CHECK(std::abs(sum / n) < 2.3e-5);
  // Relative standard error of the sample std: 1/sqrt(2n) = 0.0016; 5 sigma.
  CHECK(std::sqrt(sum2 / n) == Approx(0.002).epsilon(0.008));
  CHECK(a.Gaussian(0.0) == 0.0);
}
