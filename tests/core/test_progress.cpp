// The progress line's counted part (core/progress.hpp): whole units done, fraction for the rest.
#include <gtest/gtest.h>

#include <string>

#include "core/progress.hpp"

namespace fluidize {
namespace {

TEST(Progress, TheUnitUnderWayIsNotCountedAsDone) {
  // 2.6 levels done of 24: the third level runs, so 2 are done (rounding said 3); the percentage
  // is the fraction's, 100 x 2.6 / 24 = 10.8 %
  const std::string line = progress_text("inject", "levels", 2.6, 24, 10.0);
  EXPECT_NE(line.find("inject: 2/24 levels (10.8%)"), std::string::npos) << line;
  // just below a whole unit: still the lower count
  EXPECT_NE(progress_text("inject", "levels", 2.9999, 24, 10.0).find(": 2/24 levels"), std::string::npos);
  // a whole count is itself
  EXPECT_NE(progress_text("deposit", "steps", 1200, 5000, 3.0).find("deposit: 1200/5000 steps (24.0%)"),
            std::string::npos);
  // unknown total: the count alone, no ETA
  const std::string open = progress_text("measure", "levels", 3.5, 0, 1.0);
  EXPECT_NE(open.find("measure: 3 levels"), std::string::npos) << open;
  EXPECT_NE(open.find("ETA ?"), std::string::npos) << open;
}

TEST(Progress, RateAndEtaFollowTheFraction) {
  // 2.5 levels in 10 s: 0.25 levels/s, 21.5 levels left -> 86 s = 1m26s
  const std::string line = progress_text("inject", "levels", 2.5, 24, 10.0);
  EXPECT_NE(line.find("0.25 levels/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 1m26s"), std::string::npos) << line;
}

}  // namespace
}  // namespace fluidize
