// Tests of the periodic gait schedule against independent references: dense sampling, a
// long-double phase, and event times found by bracketing and bisection.
#include "quietstep/gait/gait_schedule.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace quietstep::gait {
namespace {

using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A deliberately irregular gait: period not a binary fraction, duty not 0.5 or 0.75.
GaitSchedule oddGait() {
  GaitParams p;
  p.name = "odd";
  p.period = 0.7;
  p.duty_factor = 0.37;
  p.phase_offsets << 0.13, 0.0, 0.61, 0.999;
  return GaitSchedule(p);
}

std::vector<GaitSchedule> allGaits() {
  return {GaitSchedule::trot(0.25, 0.25), GaitSchedule::trot(0.2, 0.35), GaitSchedule::walk(0.3), oddGait(),
          GaitSchedule::stand()};
}

// Independent phase reference in long double: frac(t / period + offset) with floorl.
long double referencePhase(const GaitSchedule& g, Leg leg, long double t) {
  const long double x = t / static_cast<long double>(g.period()) + g.params().phase_offsets[legIndex(leg)];
  return x - std::floor(x);
}

// Phase distance on the circle, so 0.9999999 and 0.0000001 are close; a, b need not be wrapped.
double circularDistance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 1.0);
  return std::min(d, 1.0 - d);
}

// First time >= t at which inStance(leg, .) == target (t itself if it already holds): scan with
// a coarse step to bracket the change, then bisect to 1e-13 s. The returned time satisfies the
// target. Independent of timeToTouchdown / timeToLiftoff.
double findFirst(const GaitSchedule& g, Leg leg, double t, bool target) {
  if (g.inStance(leg, t) == target) return t;
  const double step = g.period() / 997.0;
  double lo = t;
  double hi = t + step;
  while (g.inStance(leg, hi) != target) {
    lo = hi;
    hi += step;
  }
  while (hi - lo > 1e-13) {
    const double mid = 0.5 * (lo + hi);
    (g.inStance(leg, mid) == target ? hi : lo) = mid;
  }
  return hi;
}

TEST(GaitFactories, TrotParameters) {
  const GaitSchedule trot = GaitSchedule::trot(0.2, 0.3);
  EXPECT_EQ(trot.params().name, "trot");
  EXPECT_DOUBLE_EQ(trot.period(), 0.5);
  EXPECT_DOUBLE_EQ(trot.params().duty_factor, 0.6);
  EXPECT_DOUBLE_EQ(trot.stanceTime(), 0.3);
  EXPECT_DOUBLE_EQ(trot.swingTime(), 0.2);
  EXPECT_EQ(trot.params().phase_offsets[legIndex(Leg::FR)], 0.0);
  EXPECT_EQ(trot.params().phase_offsets[legIndex(Leg::FL)], 0.5);
  EXPECT_EQ(trot.params().phase_offsets[legIndex(Leg::RR)], 0.5);
  EXPECT_EQ(trot.params().phase_offsets[legIndex(Leg::RL)], 0.0);
  EXPECT_FALSE(trot.isStanding());
  // Equal swing and stance: period = 2 * swing_time, duty 0.5 (no double support).
  const GaitSchedule even = GaitSchedule::trot(0.25, 0.25);
  EXPECT_DOUBLE_EQ(even.period(), 0.5);
  EXPECT_DOUBLE_EQ(even.params().duty_factor, 0.5);
}

TEST(GaitFactories, WalkAndStandParameters) {
  const GaitSchedule walk = GaitSchedule::walk(0.3);
  EXPECT_EQ(walk.params().name, "walk");
  EXPECT_DOUBLE_EQ(walk.period(), 1.2);
  EXPECT_DOUBLE_EQ(walk.params().duty_factor, 0.75);
  EXPECT_DOUBLE_EQ(walk.swingTime(), 0.3);
  const GaitSchedule stand = GaitSchedule::stand();
  EXPECT_EQ(stand.params().name, "stand");
  EXPECT_EQ(stand.period(), 1.0);
  EXPECT_EQ(stand.params().duty_factor, 1.0);
  EXPECT_TRUE(stand.isStanding());
}

TEST(GaitSchedule, PhaseMatchesLongDoubleReference) {
  for (const GaitSchedule& g : allGaits()) {
    for (int k = -500; k <= 500; ++k) {
      const double t = 0.01237 * k;
      for (Leg leg : kAllLegs) {
        const double phi = g.cyclePhase(leg, t);
        ASSERT_GE(phi, 0.0);
        ASSERT_LT(phi, 1.0);
        ASSERT_LT(circularDistance(phi, static_cast<double>(referencePhase(g, leg, t))), 1e-14)
            << g.params().name << " " << legName(leg) << " t=" << t;
      }
    }
  }
}

TEST(GaitSchedule, StanceFractionBySamplingEqualsDuty) {
  constexpr int kPeriods = 3;
  constexpr int kSamplesPerPeriod = 20000;
  for (const GaitSchedule& g : allGaits()) {
    for (Leg leg : kAllLegs) {
      int stance = 0;
      const int n = kPeriods * kSamplesPerPeriod;
      for (int k = 0; k < n; ++k) {
        stance += g.inStance(leg, (k + 0.5) * g.period() / kSamplesPerPeriod) ? 1 : 0;
      }
      // Midpoint sampling misclassifies at most one sample per stance/swing transition (two per period).
      const double tol = 2.0 / kSamplesPerPeriod;
      EXPECT_NEAR(static_cast<double>(stance) / n, g.params().duty_factor, tol)
          << g.params().name << legName(leg);
    }
  }
}

TEST(GaitSchedule, TrotDiagonalPairsSynchronousAndOpposite) {
  for (const GaitSchedule& g : {GaitSchedule::trot(0.25, 0.25), GaitSchedule::trot(0.2, 0.35)}) {
    const bool no_double_support = g.stanceTime() == g.swingTime();
    constexpr int kSamples = 4000;
    for (int k = 0; k < 3 * kSamples; ++k) {
      // Midpoints of a grid on which every transition lies, so no sample sits on a boundary.
      const double t = (k + 0.5) * g.period() / kSamples;
      const ContactFlags c = g.contacts(t);
      ASSERT_EQ(c[legIndex(Leg::FR)], c[legIndex(Leg::RL)]) << t;
      ASSERT_EQ(c[legIndex(Leg::FL)], c[legIndex(Leg::RR)]) << t;
      // The pairs are half a period apart, so they are never both in swing.
      ASSERT_TRUE(c[legIndex(Leg::FR)] || c[legIndex(Leg::FL)]) << t;
      if (no_double_support) {
        ASSERT_NE(c[legIndex(Leg::FR)], c[legIndex(Leg::FL)]) << t;
      }
      ASSERT_LT(circularDistance(g.cyclePhase(Leg::FL, t), g.cyclePhase(Leg::FR, t) + 0.5), 1e-12);
    }
  }
}

TEST(GaitSchedule, WalkHasOneLegInSwingInLateralSequence) {
  const GaitSchedule walk = GaitSchedule::walk(0.3);
  constexpr int kSamples = 4000;  // per period, a multiple of 4 so all transitions are grid points
  std::vector<Leg> liftoff_order;
  ContactFlags previous = walk.contacts(0.5 * walk.period() / kSamples);
  for (int k = 1; k < 3 * kSamples; ++k) {
    const ContactFlags c = walk.contacts((k + 0.5) * walk.period() / kSamples);
    int swinging = 0;
    for (Leg leg : kAllLegs) {
      swinging += c[legIndex(leg)] ? 0 : 1;
      if (previous[legIndex(leg)] && !c[legIndex(leg)]) liftoff_order.push_back(leg);
    }
    // At most one leg in the air; with duty 0.75 and four legs, also never none.
    ASSERT_EQ(swinging, 1) << k;
    previous = c;
  }
  // Lateral sequence: each hind leg is followed by the fore leg of the same side.
  const std::vector<Leg> cycle = {Leg::RL, Leg::FL, Leg::RR, Leg::FR};
  ASSERT_GE(liftoff_order.size(), 8u);
  const auto start =
      static_cast<std::size_t>(std::find(cycle.begin(), cycle.end(), liftoff_order.front()) - cycle.begin());
  for (std::size_t i = 0; i < liftoff_order.size(); ++i) {
    EXPECT_EQ(liftoff_order[i], cycle[(start + i) % cycle.size()]) << i;
  }
}

TEST(GaitSchedule, ProgressIsLinearWithinEachPhase) {
  for (const GaitSchedule& g : {GaitSchedule::trot(0.2, 0.35), GaitSchedule::walk(0.3), oddGait()}) {
    const double duty = g.params().duty_factor;
    for (int k = 0; k < 2000; ++k) {
      const double t = 0.0007 * k + 0.00013;
      for (Leg leg : kAllLegs) {
        const double phi = static_cast<double>(referencePhase(g, leg, t));
        const double stance = g.stanceProgress(leg, t);
        const double swing = g.swingProgress(leg, t);
        ASSERT_GE(stance, 0.0);
        ASSERT_LT(stance, 1.0);
        ASSERT_GE(swing, 0.0);
        ASSERT_LT(swing, 1.0);
        if (g.inStance(leg, t)) {
          ASSERT_NEAR(stance, phi / duty, 1e-12);
          ASSERT_EQ(swing, 0.0);
        } else {
          ASSERT_NEAR(swing, (phi - duty) / (1.0 - duty), 1e-12);
          ASSERT_EQ(stance, 0.0);
        }
      }
    }
  }
}

TEST(GaitSchedule, TimeToTouchdownAndLiftoffMatchSampledPhaseChanges) {
  for (const GaitSchedule& g :
       {GaitSchedule::trot(0.25, 0.25), GaitSchedule::trot(0.2, 0.35), GaitSchedule::walk(0.3), oddGait()}) {
    for (int k = 0; k < 150; ++k) {
      const double t = 0.01913 * k + 3.0;
      for (Leg leg : kAllLegs) {
        const double td = g.timeToTouchdown(leg, t);
        const double lo = g.timeToLiftoff(leg, t);
        // Touchdown: first stance time from t; lift-off: first swing time after that.
        const double t_td = findFirst(g, leg, t, /*target=*/true);
        const double ref_td = t_td - t;
        const double ref_lo = findFirst(g, leg, t_td, /*target=*/false) - t;
        if (g.inStance(leg, t)) {
          ASSERT_EQ(td, 0.0);
        }
        ASSERT_NEAR(td, ref_td, 1e-9) << g.params().name << legName(leg) << " t=" << t;
        ASSERT_NEAR(lo, ref_lo, 1e-9) << g.params().name << legName(leg) << " t=" << t;
        ASSERT_GE(td, 0.0);
        ASSERT_LE(td, g.swingTime() + 1e-12);
        ASSERT_GT(lo, 0.0);
        ASSERT_LE(lo, g.period() + 1e-12);
      }
    }
  }
}

TEST(GaitSchedule, StandNeverSwings) {
  const GaitSchedule stand = GaitSchedule::stand();
  for (int k = -50; k <= 50; ++k) {
    const double t = 0.173 * k;
    for (Leg leg : kAllLegs) {
      EXPECT_TRUE(stand.inStance(leg, t));
      EXPECT_EQ(stand.timeToTouchdown(leg, t), 0.0);
      EXPECT_EQ(stand.timeToLiftoff(leg, t), kInf);
      EXPECT_EQ(stand.swingProgress(leg, t), 0.0);
    }
  }
  for (const ContactFlags& row : stand.contactTable(12.3, 20, 0.02)) {
    for (Leg leg : kAllLegs) EXPECT_TRUE(row[legIndex(leg)]);
  }
}

TEST(GaitSchedule, ContactTableMatchesDirectSampling) {
  struct Case {
    int horizon;
    double dt;
  };
  for (const GaitSchedule& g : allGaits()) {
    for (const Case c : {Case{10, 0.026}, Case{35, 0.01}, Case{67, 0.015}, Case{1, 0.5}, Case{0, 0.01}}) {
      for (const double t : {0.0, 0.0123, 7.77, 1e4 + 0.031}) {
        const ContactTable table = g.contactTable(t, c.horizon, c.dt);
        ASSERT_EQ(table.size(), static_cast<std::size_t>(c.horizon));
        for (int k = 0; k < c.horizon; ++k) {
          const double tk = t + (k + 0.5) * c.dt;
          for (Leg leg : kAllLegs) {
            ASSERT_EQ(table[k][legIndex(leg)], g.inStance(leg, tk)) << g.params().name << " k=" << k;
            // And against the long-double phase, away from the (measure-zero) boundaries.
            const long double phi = referencePhase(g, leg, tk);
            const long double duty = g.params().duty_factor;
            if (std::abs(phi - duty) > 1e-9L && phi > 1e-9L && phi < 1.0L - 1e-9L) {
              ASSERT_EQ(table[k][legIndex(leg)], phi < duty) << g.params().name << " k=" << k;
            }
          }
        }
        // A shorter horizon is a prefix of a longer one with the same dt.
        const ContactTable longer = g.contactTable(t, c.horizon + 7, c.dt);
        for (int k = 0; k < c.horizon; ++k) ASSERT_EQ(table[k], longer[k]);
      }
    }
  }
}

TEST(GaitSchedule, LargeTimesKeepFullPhaseResolution) {
  // 1e7 s is ~116 days: t / period in double would already be off by ~1e-9 of a cycle there.
  // The long-double reference itself is good to ~1e-12 of a cycle at 1e7 s.
  for (const GaitSchedule& g : allGaits()) {
    for (const double t0 : {1e4, 1e4 + 0.123456, 3.6e6 + 0.05, 1e7 + 0.3}) {
      for (Leg leg : kAllLegs) {
        const double phi = g.cyclePhase(leg, t0);
        EXPECT_LT(circularDistance(phi, static_cast<double>(referencePhase(g, leg, t0))), 5e-12)
            << g.params().name << legName(leg) << " t=" << t0;
      }
    }
  }
  // 1e4 s is a whole number of trot periods: every leg is back at its offset.
  const GaitSchedule trot = GaitSchedule::trot(0.25, 0.25);
  for (Leg leg : kAllLegs) EXPECT_EQ(trot.cyclePhase(leg, 1e4), trot.params().phase_offsets[legIndex(leg)]);
  EXPECT_TRUE(trot.inStance(Leg::FR, 1e4 + 0.1));
  EXPECT_FALSE(trot.inStance(Leg::FR, 1e4 + 0.3));
  EXPECT_NEAR(trot.timeToTouchdown(Leg::FL, 1e4 + 0.1), 0.15, 1e-10);
  EXPECT_NEAR(trot.timeToLiftoff(Leg::FR, 1e4 + 0.1), 0.15, 1e-10);
}

TEST(GaitSchedule, NegativeTimeContinuesPeriodically) {
  for (const GaitSchedule& g : allGaits()) {
    for (int k = 1; k < 200; ++k) {
      const double t = -0.0271 * k;
      for (Leg leg : kAllLegs) {
        const double phi = g.cyclePhase(leg, t);
        ASSERT_GE(phi, 0.0);
        ASSERT_LT(phi, 1.0);
        ASSERT_LT(circularDistance(phi, g.cyclePhase(leg, t + 3.0 * g.period())), 1e-13);
        ASSERT_LT(circularDistance(phi, static_cast<double>(referencePhase(g, leg, t))), 1e-14);
      }
    }
  }
}

TEST(GaitSchedule, PhaseStaysInUnitIntervalAtWrapPoints) {
  const GaitSchedule g = oddGait();  // includes an offset of 0.999
  GaitParams edge;
  edge.period = 0.3;
  edge.duty_factor = 0.5;
  edge.phase_offsets.setConstant(std::nextafter(1.0, 0.0));
  const GaitSchedule near_one(edge);
  for (const GaitSchedule* s : {&g, &near_one}) {
    const double T = s->period();
    for (const double t :
         {0.0, -0.0, T, -T, std::nextafter(T, 0.0), std::nextafter(-T, 0.0), -1e-300, 1e-300,
          -std::numeric_limits<double>::denorm_min(), 1e4 * T, std::nextafter(1e4 * T, 0.0)}) {
      for (Leg leg : kAllLegs) {
        const double phi = s->cyclePhase(leg, t);
        EXPECT_GE(phi, 0.0) << t;
        EXPECT_LT(phi, 1.0) << t;
      }
    }
  }
}

// Expects `f` to throw std::invalid_argument whose message contains every one of `parts`.
template <typename F>
void expectInvalid(F f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning " << parts.front();
  } catch (const std::invalid_argument& e) {
    for (const std::string& part : parts) EXPECT_THAT(e.what(), HasSubstr(part));
  }
}

TEST(GaitSchedule, InvalidParamsThrowNamingTheParameter) {
  auto make = [](double period, double duty, double offset) {
    GaitParams p;
    p.period = period;
    p.duty_factor = duty;
    p.phase_offsets << 0.0, offset, 0.0, 0.0;
    return [p] { GaitSchedule s(p); };
  };
  expectInvalid(make(0.0, 0.5, 0.0), {"period", "0"});
  expectInvalid(make(-1.5, 0.5, 0.0), {"period", "-1.5"});
  expectInvalid(make(kNaN, 0.5, 0.0), {"period", "nan"});
  expectInvalid(make(kInf, 0.5, 0.0), {"period", "inf"});
  expectInvalid(make(1.0, 0.0, 0.0), {"duty_factor", "0"});
  expectInvalid(make(1.0, 1.25, 0.0), {"duty_factor", "1.25"});
  expectInvalid(make(1.0, kNaN, 0.0), {"duty_factor"});
  expectInvalid(make(1.0, 0.5, 1.0), {"phase_offsets[FL]", "1"});
  expectInvalid(make(1.0, 0.5, -0.25), {"phase_offsets[FL]", "-0.25"});
  expectInvalid(make(1.0, 0.5, kNaN), {"phase_offsets[FL]"});
  EXPECT_NO_THROW(make(1.0, 1.0, 0.0)());
  EXPECT_NO_THROW(make(1.0, 0.5, std::nextafter(1.0, 0.0))());

  expectInvalid([] { GaitSchedule::trot(0.0, 0.25); }, {"swing_time", "0"});
  expectInvalid([] { GaitSchedule::trot(0.25, -0.1); }, {"stance_time", "-0.1"});
  expectInvalid([] { GaitSchedule::trot(kNaN, 0.25); }, {"swing_time"});
  expectInvalid([] { GaitSchedule::walk(0.0); }, {"swing_time"});
  expectInvalid([] { GaitSchedule::walk(kInf); }, {"swing_time"});

  const GaitSchedule trot = GaitSchedule::trot(0.25, 0.25);
  expectInvalid([&] { trot.contactTable(0.0, -1, 0.01); }, {"horizon", "-1"});
  expectInvalid([&] { trot.contactTable(0.0, 10, 0.0); }, {"dt", "0"});
  expectInvalid([&] { trot.cyclePhase(Leg::FR, kNaN); }, {"t"});
  expectInvalid([&] { trot.inStance(Leg::FR, kInf); }, {"t"});
}

}  // namespace
}  // namespace quietstep::gait
